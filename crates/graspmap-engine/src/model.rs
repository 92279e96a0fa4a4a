//! Validated domain types: the scenario the engine computes on (SPEC §1, §5).
//!
//! Frames and units: the world frame is the plane of motion, `x` right, `y`
//! up; the object frame has its origin at the object's centre of mass (CoM)
//! and its axes along the object's principal axes. Lengths are metres, masses
//! kilograms, inertias kg·m², angles radians, times seconds.
//!
//! Values of these types are produced only by the validation at the edge
//! (`api::scenario`), so the engine never sees a negative mass, a trajectory
//! with `tf <= t0` or an arm without three links. Fields are crate-visible and
//! read through accessors outside the crate.

use nalgebra::Vector2;

/// The number of links graspmap solves inverse kinematics for in closed form.
pub const RRR_LINKS: usize = 3;

/// One rigid link of a planar serial arm.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// Joint-to-joint length, m (> 0).
    pub length: f64,
    /// Mass, kg (> 0).
    pub mass: f64,
    /// Distance from the link's own joint to its CoM along the link, m.
    pub com: f64,
    /// Moment of inertia about the link's CoM, normal to the plane, kg·m² (>= 0).
    pub inertia: f64,
}

impl Link {
    /// A link; the caller guarantees the ranges documented on the fields.
    pub fn new(length: f64, mass: f64, com: f64, inertia: f64) -> Self {
        Self {
            length,
            mass,
            com,
            inertia,
        }
    }
    /// Joint-to-joint length, m.
    pub fn length(&self) -> f64 {
        self.length
    }
}

/// A closed joint range `[min, max]`, rad, compared with the joint angle
/// wrapped into `(-pi, pi]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimit {
    /// Lower bound, rad.
    pub min: f64,
    /// Upper bound, rad.
    pub max: f64,
}

impl JointLimit {
    pub fn new(min: f64, max: f64) -> Self {
        Self { min, max }
    }
    /// Whether a wrapped joint angle lies within the range (bounds included).
    pub fn contains(&self, angle: f64) -> bool {
        angle >= self.min && angle <= self.max
    }
}

/// A planar serial arm of revolute joints holding the object with a solid
/// grasp at its end-effector (EE).
#[derive(Debug, Clone, PartialEq)]
pub struct Arm {
    /// Unique name, used by requests to pick arms.
    pub name: String,
    /// Position of the first joint in the world frame, m.
    pub base_in_world: Vector2<f64>,
    /// EE orientation relative to the object's frame, rad: the EE is held at
    /// `psi + grasp_angle`.
    pub grasp_angle: f64,
    /// Links from the base outwards (exactly [`RRR_LINKS`]).
    pub links: Vec<Link>,
    /// Optional limits, one per joint.
    pub joint_limits: Option<Vec<JointLimit>>,
}

impl Arm {
    pub fn new(
        name: String,
        base_in_world: Vector2<f64>,
        grasp_angle: f64,
        links: Vec<Link>,
        joint_limits: Option<Vec<JointLimit>>,
    ) -> Self {
        Self {
            name,
            base_in_world,
            grasp_angle,
            links,
            joint_limits,
        }
    }
    /// The arm's name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The arm's links, base first.
    pub fn links(&self) -> &[Link] {
        &self.links
    }
    /// Position of the first joint in the world frame, m.
    pub fn base_in_world(&self) -> Vector2<f64> {
        self.base_in_world
    }
}

/// The rigid object: its inertial parameters and, optionally, its shape.
#[derive(Debug, Clone, PartialEq)]
pub struct Object {
    /// Mass, kg (> 0).
    pub mass: f64,
    /// Principal moments of inertia about the CoM, kg·m² (>= 0). Only `izz`
    /// (normal to the plane) enters the planar dynamics.
    pub ixx: f64,
    pub iyy: f64,
    pub izz: f64,
    /// The outline in the object frame, m: a simple polygon, or `None`.
    pub outline: Option<Vec<Vector2<f64>>>,
    /// Holes inside the outline, each a simple polygon in the object frame, m.
    pub holes: Vec<Vec<Vector2<f64>>>,
}

impl Object {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        mass: f64,
        ixx: f64,
        iyy: f64,
        izz: f64,
        outline: Option<Vec<Vector2<f64>>>,
        holes: Vec<Vec<Vector2<f64>>>,
    ) -> Self {
        Self {
            mass,
            ixx,
            iyy,
            izz,
            outline,
            holes,
        }
    }
    /// Mass, kg.
    pub fn mass(&self) -> f64 {
        self.mass
    }
    /// The outline in the object frame, m, if one was given.
    pub fn outline(&self) -> Option<&[Vector2<f64>]> {
        self.outline.as_deref()
    }
    /// The holes in the object frame, m.
    pub fn holes(&self) -> &[Vec<Vector2<f64>>] {
        &self.holes
    }
}

/// One coordinate of the object's CoM trajectory as a function of time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Axis {
    /// A constant value (m or rad).
    Constant(f64),
    /// `a0 + a1 s + ... + a5 s^5` with `s = t - t0` (SI units of the axis per
    /// second to the power of the coefficient's index).
    Quintic([f64; 6]),
    /// The quintic from `from` to `to` over `[t0, tf]` with zero velocity and
    /// acceleration at both ends.
    RestToRest { from: f64, to: f64 },
}

/// The CoM trajectory `X(t) = (x, y, psi)` sampled uniformly on `[t0, tf]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Start time, s.
    pub t0: f64,
    /// End time, s (> t0).
    pub tf: f64,
    /// Number of uniform samples N (>= 2).
    pub samples: usize,
    pub x: Axis,
    pub y: Axis,
    pub psi: Axis,
}

impl Trajectory {
    pub fn new(t0: f64, tf: f64, samples: usize, x: Axis, y: Axis, psi: Axis) -> Self {
        Self {
            t0,
            tf,
            samples,
            x,
            y,
            psi,
        }
    }
    /// Number of samples N.
    pub fn samples(&self) -> usize {
        self.samples
    }
    /// Start and end time, s.
    pub fn span(&self) -> (f64, f64) {
        (self.t0, self.tf)
    }
}

/// A candidate contact point in the object frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// Unique id (defaults to the 1-based position as text).
    pub id: String,
    /// Contact point in the object frame, m.
    pub point_in_object: Vector2<f64>,
}

impl Candidate {
    pub fn new(id: String, point_in_object: Vector2<f64>) -> Self {
        Self {
            id,
            point_in_object,
        }
    }
    /// The candidate's id.
    pub fn id(&self) -> &str {
        &self.id
    }
    /// Contact point in the object frame, m.
    pub fn point_in_object(&self) -> Vector2<f64> {
        self.point_in_object
    }
}

/// The weights `W1, W2, W3` of eq. (7), each >= 0, summing to one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weights {
    pub c: f64,
    pub d: f64,
    pub r: f64,
}

/// How `D_max` and `P_max` are taken (SPEC §3).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Normalization {
    /// Over every feasible configuration and every sample.
    Global,
    /// Over every feasible configuration at the same sample.
    PerInstant,
}

/// Which `J*` the dexterity term uses (SPEC §2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dexterity {
    /// `J*_i = (G_i^T)^# J_i`: `D_i = det(J_i)^2`.
    Contact,
    /// `J*_i = (G G^T)^-1 G_i J_i`: `D_i = det(J_i)^2 / det(G G^T)^2`.
    Grasp,
}

/// How an arm's power is summed over its joints (SPEC §2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Power {
    /// `|qdot . tau|`, eq. (6).
    Net,
    /// `sum_j |qdot_j tau_j|`.
    Absolute,
}

/// The two closed-form RRR inverse-kinematics branches (SPEC §2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Branch {
    /// The `+` sign in the `theta1` formula.
    Positive,
    /// The `-` sign.
    Negative,
}

impl Branch {
    /// The branch's wire name.
    pub fn as_str(self) -> &'static str {
        match self {
            Branch::Positive => "positive",
            Branch::Negative => "negative",
        }
    }
    /// The sign of the square-root term in the `theta1` formula.
    pub fn sign(self) -> f64 {
        match self {
            Branch::Positive => 1.0,
            Branch::Negative => -1.0,
        }
    }
}

/// The evaluation's settings, echoed in every answer.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    pub weights: Weights,
    pub normalization: Normalization,
    pub dexterity: Dexterity,
    pub power: Power,
    /// The length that the grasp matrix's offsets are divided by, m (> 0).
    pub length_scale: f64,
    /// Gravitational acceleration in the world frame, m/s².
    pub gravity: Vector2<f64>,
    /// The requested branches: distinct, in canonical order (positive first).
    pub branches: Vec<Branch>,
}

/// A complete, validated scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    pub object: Object,
    pub arms: Vec<Arm>,
    pub trajectory: Trajectory,
    pub candidates: Vec<Candidate>,
    pub settings: Settings,
}

impl Scenario {
    pub fn new(
        object: Object,
        arms: Vec<Arm>,
        trajectory: Trajectory,
        candidates: Vec<Candidate>,
        settings: Settings,
    ) -> Self {
        Self {
            object,
            arms,
            trajectory,
            candidates,
            settings,
        }
    }
    /// The object.
    pub fn object(&self) -> &Object {
        &self.object
    }
    /// The arms, in the order given.
    pub fn arms(&self) -> &[Arm] {
        &self.arms
    }
    /// Index of the arm with this name.
    pub fn arm_index(&self, name: &str) -> Option<usize> {
        self.arms.iter().position(|a| a.name == name)
    }
    /// The trajectory.
    pub fn trajectory(&self) -> &Trajectory {
        &self.trajectory
    }
    /// The candidates, in the order given.
    pub fn candidates(&self) -> &[Candidate] {
        &self.candidates
    }
    /// The settings.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }
}
