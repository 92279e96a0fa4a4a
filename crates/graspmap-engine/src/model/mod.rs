//! Valid domain types: the scenario the engine computes on (docs/model.md §1, §5).
//!
//! Frames and units: the world frame is the plane of motion, `x` right, `y`
//! up; the object frame has its origin at the object's centre of mass (CoM)
//! and its axes along the object's principal axes. Lengths are metres, masses
//! kilograms, inertias kg·m², angles radians, times seconds, joint rates
//! rad/s, torques N·m.
//!
//! Every type is built by a checked constructor from a plain `…Spec` (or
//! from its few arguments) and refuses, with a [`ModelError`] that names the
//! invariant and the value, anything the maths cannot take: a mass or length
//! below [`MIN_POSITIVE`], a negative inertia, an actuator limit of 0 or
//! below, a number that is not finite, an arm without [`RRR_LINKS`] links, a
//! joint limit with `min > max`, a task shorter than [`MIN_DURATION`] or with
//! fewer than 2 samples, weights that are negative or do not sum to 1 within
//! [`WEIGHT_SUM_TOLERANCE`], repeated branches, arm names or candidate ids.
//! The fields are private (read through accessors), so no caller can hand
//! the engine an invalid model.
//!
//! Reading order: [`Link`], [`JointLimit`], [`Arm`]; [`Object`];
//! [`Trajectory`] and its [`Axis`]; [`Weights`], [`LimitChecks`] and
//! [`Settings`]; [`Candidate`] and [`Scenario`]; [`ModelError`].

mod arm;
mod error;
mod object;
mod scenario;
mod settings;
mod trajectory;

pub use arm::{Arm, ArmSpec, JointLimit, Link, LinkSpec};
pub use error::{AxisName, AxisValue, Field, ModelError, Polygon, Term};
pub use object::{Object, ObjectSpec};
pub use scenario::{Candidate, Scenario};
pub use settings::{
    Branch, Dexterity, LimitChecks, Normalization, Power, Settings, SettingsSpec, Weights,
    WeightsSpec,
};
pub use trajectory::{Axis, Trajectory, TrajectorySpec};

/// The number of links graspmap solves inverse kinematics for in closed form.
pub const RRR_LINKS: usize = 3;

/// The smallest mass (kg), link length (m) or length scale (m): below it the
/// mass matrix and the grasp matrix are singular to rounding.
pub const MIN_POSITIVE: f64 = 1e-9;

/// The shortest task, s. A rest-to-rest axis over a duration `T` has
/// coefficients of order `1/T⁵` and accelerations of order `1/T²`: below
/// 1e-20 s or so they overflow to infinity, and the positions computed from
/// them are NaN. From 1e-9 s on, with every other number at most 1e6 in
/// magnitude, the joint rates, torques and powers stay far inside the range
/// of `f64`.
pub const MIN_DURATION: f64 = 1e-9;

/// How far the weights' sum may be from 1 (docs/model.md §3).
pub const WEIGHT_SUM_TOLERANCE: f64 = 1e-6;
