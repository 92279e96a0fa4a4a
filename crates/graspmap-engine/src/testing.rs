//! Builders for the unit tests: the paper's arm and small trajectories,
//! through the checked constructors.

use nalgebra::Vector2;

use crate::model::{
    Arm, ArmSpec, Axis, JointLimit, Link, LinkSpec, Object, ObjectSpec, Trajectory, TrajectorySpec,
};

/// A link of `length` m and `mass` kg with its CoM `com` m out and
/// `inertia` kg·m² about it.
pub fn link(length: f64, mass: f64, com: f64, inertia: f64) -> Link {
    Link::new(LinkSpec {
        length,
        mass,
        com,
        inertia,
        velocity_limit: None,
        torque_limit: None,
    })
    .expect("a valid link")
}

/// The paper scenario's links: 0.8, 0.6 and 0.4 m uniform rods of 3, 2 and
/// 1 kg (`I = m L² / 12`).
pub fn paper_links() -> Vec<Link> {
    vec![
        link(0.8, 3.0, 0.4, 0.16),
        link(0.6, 2.0, 0.3, 0.06),
        link(0.4, 1.0, 0.2, 0.4 / 30.0),
    ]
}

/// Arm "A" with these links at `base` (m), holding the object at
/// `grasp_angle` (rad).
pub fn arm(
    base: Vector2<f64>,
    grasp_angle: f64,
    links: Vec<Link>,
    joint_limits: Option<Vec<JointLimit>>,
) -> Arm {
    Arm::new(ArmSpec {
        name: "A".into(),
        base_in_world: base,
        grasp_angle,
        links,
        joint_limits,
    })
    .expect("a valid arm")
}

/// The limit `min..=max`, rad.
pub fn limit(min: f64, max: f64) -> JointLimit {
    JointLimit::new(min..=max).expect("a valid limit")
}

/// The trajectory on `[t0, tf]` with `samples` samples and these axes.
pub fn trajectory(t0: f64, tf: f64, samples: usize, [x, y, psi]: [Axis; 3]) -> Trajectory {
    Trajectory::new(TrajectorySpec {
        t0,
        tf,
        samples,
        x,
        y,
        psi,
    })
    .expect("a valid trajectory")
}

/// The paper scenario's object: 5 kg, principal inertias 0.04, 0.25 and
/// 0.3 kg·m², no outline.
pub fn paper_object() -> Object {
    Object::new(ObjectSpec {
        mass: 5.0,
        ixx: 0.04,
        iyy: 0.25,
        izz: 0.3,
        outline: None,
        holes: vec![],
    })
    .expect("a valid object")
}
