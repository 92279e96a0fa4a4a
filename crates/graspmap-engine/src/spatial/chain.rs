//! The spatial serial chain the engine computes on, built by a checked
//! constructor from what a URDF describes: the joints from `base_link` to
//! `tip_link` in chain order, the links' bodies, locked joints, bodies
//! riding rigidly on chain links, the base pose and the tool frame.
//!
//! Fixed and locked joints fold into fixed transforms, so the chain keeps
//! exactly [`ACTIVE_JOINTS`] active joints; every body merges (exactly, by
//! the parallel-axis theorem) into the moving frame it rides on. Bodies that
//! ride on the base do no work and take no part.
//!
//! Frames and units: URDF's. A joint's frame is its parent link's frame
//! times its `origin`; its child link's frame is the joint frame moved by
//! `q` (a rotation about, or a translation along, the unit `axis` given in
//! the joint frame). Active frame `k` is the child frame of active joint `k`.
//! Lengths m, angles rad, masses kg, inertias kg·m², rates rad/s (m/s),
//! torques N·m (N).

use nalgebra::{Isometry3, IsometryMatrix3, Rotation3, Translation3, Unit, Vector3};

use super::inertia::Inertia;

/// The number of active joints a spatial arm must have.
pub const ACTIVE_JOINTS: usize = 6;

/// A joint's type, as URDF names it (`floating` and `planar` are refused
/// before the engine).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// A rotation about the axis within `[lower, upper]`.
    Revolute,
    /// A rotation about the axis without position limits.
    Continuous,
    /// A translation along the axis within `[lower, upper]`.
    Prismatic,
    /// No motion.
    Fixed,
}

/// A joint's limits (URDF `<limit>`): position bounds (rad or m; ignored
/// for continuous and fixed joints), speed (rad/s or m/s) and effort (N·m or
/// N); `None` is no limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// The lower position bound, rad or m.
    pub lower: f64,
    /// The upper position bound, rad or m.
    pub upper: f64,
    /// The speed limit, rad/s or m/s.
    pub velocity: Option<f64>,
    /// The effort limit, N·m or N.
    pub effort: Option<f64>,
}

/// One joint of the chain as the URDF gives it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointSpec {
    /// How the joint moves (URDF `type`).
    pub kind: JointKind,
    /// The joint frame in its parent link's frame (URDF `origin`).
    pub parent_from_joint: Isometry3<f64>,
    /// The axis in the joint frame, any non-zero length (normalised here).
    pub axis: Vector3<f64>,
    /// Its limits.
    pub limits: JointLimits,
    /// `Some(value)` holds a movable joint at `value` (rad or m) for the whole task.
    pub locked: Option<f64>,
}

/// A body riding rigidly on a link of the chain (an off-chain link, with its
/// joints held at their values, or anything welded to a link).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttachedBody {
    /// The chain link it rides on: 0 for `base_link`, `i + 1` for the child of joint `i`.
    pub link: usize,
    /// The body's frame in that link's frame.
    pub link_from_body: Isometry3<f64>,
    /// The body in its own frame.
    pub inertia: Inertia,
}

/// Everything the engine needs to know about one arm, before checking.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainSpec {
    /// `base_link` in the world.
    pub world_from_base: Isometry3<f64>,
    /// The joints from `base_link` to `tip_link`, in chain order.
    pub joints: Vec<JointSpec>,
    /// The chain links' own bodies, each in its link's frame: `joints.len() + 1`
    /// of them, `base_link` first (a link without `<inertial>` is [`Inertia::zero`]).
    pub links: Vec<Inertia>,
    /// Bodies riding on chain links.
    pub attached: Vec<AttachedBody>,
    /// The tool frame (welded to the object while grasping) in the tip link's frame.
    pub tip_from_tool: Isometry3<f64>,
}

/// Why a chain was refused. Joints are numbered from 0 in chain order,
/// attached bodies in their list's order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum ChainError {
    /// `links` does not hold one body per chain link.
    #[error("the chain needs one body per link: {expected} (joints + 1), found {found}")]
    LinkCount {
        /// The joints' count + 1.
        expected: usize,
        /// The bodies given.
        found: usize,
    },
    /// Not exactly [`ACTIVE_JOINTS`] joints are free to move.
    #[error(
        "the chain has {found} active joints; it needs exactly {ACTIVE_JOINTS} (lock the others)"
    )]
    ActiveJoints {
        /// The active joints given.
        found: usize,
    },
    /// A joint's origin, axis, limits or locked value is not finite.
    #[error("joint {joint}: a number is not finite")]
    NotFinite {
        /// The joint.
        joint: usize,
    },
    /// A moving joint's axis is zero.
    #[error("joint {joint}: the axis is zero")]
    ZeroAxis {
        /// The joint.
        joint: usize,
    },
    /// The lower position limit is above the upper one.
    #[error("joint {joint}: lower limit above upper limit")]
    Limits {
        /// The joint.
        joint: usize,
    },
    /// A velocity or effort limit is 0 or below.
    #[error("joint {joint}: a velocity or effort limit must be > 0 (or absent)")]
    ActuatorLimit {
        /// The joint.
        joint: usize,
    },
    /// A fixed joint is given a locked value.
    #[error("joint {joint}: a fixed joint cannot be locked")]
    LockedFixed {
        /// The joint.
        joint: usize,
    },
    /// A locked value lies outside the joint's position limits.
    #[error("joint {joint}: the locked value lies outside the joint's limits")]
    LockedOutsideLimits {
        /// The joint.
        joint: usize,
    },
    /// An attached body names a link the chain does not have.
    #[error("attached body {body}: no such chain link")]
    AttachedLink {
        /// The body, in the attached list's order.
        body: usize,
    },
    /// An attached body's pose is not finite.
    #[error("attached body {body}: its pose is not finite")]
    AttachedPose {
        /// The body, in the attached list's order.
        body: usize,
    },
    /// The base pose or the tool frame is not finite.
    #[error("the base pose or the tool frame is not finite")]
    Pose,
}

/// How an active joint moves, with its position limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Motion {
    /// Turns between two angles.
    Revolute {
        /// The lower bound, rad.
        lower: f64,
        /// The upper bound, rad.
        upper: f64,
    },
    /// Turns without bounds.
    Continuous,
    /// Slides between two positions.
    Prismatic {
        /// The lower bound, m.
        lower: f64,
        /// The upper bound, m.
        upper: f64,
    },
}

impl Motion {
    /// Whether the joint turns (its angle is taken modulo 2π).
    pub fn is_rotation(self) -> bool {
        !matches!(self, Motion::Prismatic { .. })
    }

    /// The position limits, `None` for a continuous joint.
    pub fn bounds(self) -> Option<(f64, f64)> {
        match self {
            Motion::Revolute { lower, upper } | Motion::Prismatic { lower, upper } => {
                Some((lower, upper))
            }
            Motion::Continuous => None,
        }
    }
}

/// One active joint of a folded chain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActiveJoint {
    /// The joint frame in the previous active frame (the world for the first).
    pub prev_from_joint: IsometryMatrix3<f64>,
    /// The unit axis in the joint frame (and in its child frame).
    pub axis: Unit<Vector3<f64>>,
    /// How it moves, with its position limits.
    pub motion: Motion,
    /// rad/s (m/s), `None` for none.
    pub velocity_limit: Option<f64>,
    /// N·m (N), `None` for none.
    pub torque_limit: Option<f64>,
    /// Its position among the spec's joints.
    pub chain_index: usize,
}

impl ActiveJoint {
    /// The child frame in the joint frame at `q`.
    pub fn joint_from_child(&self, q: f64) -> IsometryMatrix3<f64> {
        match self.motion {
            Motion::Prismatic { .. } => IsometryMatrix3::from_parts(
                Translation3::from(self.axis.into_inner() * q),
                Rotation3::identity(),
            ),
            _ => IsometryMatrix3::from_parts(
                Translation3::identity(),
                Rotation3::from_axis_angle(&self.axis, q),
            ),
        }
    }

    /// The child frame in the previous active frame at `q`.
    pub fn prev_from_child(&self, q: f64) -> IsometryMatrix3<f64> {
        self.prev_from_joint * self.joint_from_child(q)
    }
}

/// A checked chain with exactly six active joints.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    joints: [ActiveJoint; ACTIVE_JOINTS],
    /// The bodies riding on each active frame, in that frame.
    bodies: [Inertia; ACTIVE_JOINTS],
    /// The tip link in the last active frame.
    last_from_tip: IsometryMatrix3<f64>,
    /// The tool frame in the last active frame.
    last_from_tool: IsometryMatrix3<f64>,
}

fn finite_pose(p: &Isometry3<f64>) -> bool {
    p.translation
        .vector
        .iter()
        .chain(p.rotation.coords.iter())
        .all(|v| v.is_finite())
}

pub(crate) fn as_matrix(p: &Isometry3<f64>) -> IsometryMatrix3<f64> {
    IsometryMatrix3::from_parts(p.translation, p.rotation.to_rotation_matrix())
}

impl Chain {
    /// Checks every invariant of `spec` and folds it.
    pub fn new(spec: &ChainSpec) -> Result<Self, ChainError> {
        let n = spec.joints.len();
        if spec.links.len() != n + 1 {
            return Err(ChainError::LinkCount {
                expected: n + 1,
                found: spec.links.len(),
            });
        }
        if !finite_pose(&spec.world_from_base) || !finite_pose(&spec.tip_from_tool) {
            return Err(ChainError::Pose);
        }
        for (i, j) in spec.joints.iter().enumerate() {
            check_joint(i, j)?;
        }
        let found = spec
            .joints
            .iter()
            .filter(|j| j.kind != JointKind::Fixed && j.locked.is_none())
            .count();
        if found != ACTIVE_JOINTS {
            return Err(ChainError::ActiveJoints { found });
        }
        for (b, body) in spec.attached.iter().enumerate() {
            if body.link > n {
                return Err(ChainError::AttachedLink { body: b });
            }
            if !finite_pose(&body.link_from_body) {
                return Err(ChainError::AttachedPose { body: b });
            }
        }
        // Fold: `cur` is the current link's frame in the current active
        // frame (`active = None`: the world).
        let mut cur = as_matrix(&spec.world_from_base);
        let mut active: Option<usize> = None;
        let mut joints = Vec::with_capacity(ACTIVE_JOINTS);
        let mut bodies = [Inertia::zero(); ACTIVE_JOINTS];
        // Each link's (active frame, active_from_link).
        let mut link_frames = Vec::with_capacity(n + 1);
        link_frames.push((None, cur));
        for (i, j) in spec.joints.iter().enumerate() {
            let origin = as_matrix(&j.parent_from_joint);
            let axis = Unit::new_normalize(j.axis);
            let motion = match j.kind {
                JointKind::Revolute => Motion::Revolute {
                    lower: j.limits.lower,
                    upper: j.limits.upper,
                },
                JointKind::Continuous => Motion::Continuous,
                JointKind::Prismatic => Motion::Prismatic {
                    lower: j.limits.lower,
                    upper: j.limits.upper,
                },
                JointKind::Fixed => Motion::Continuous,
            };
            let joint = ActiveJoint {
                prev_from_joint: cur * origin,
                axis,
                motion,
                velocity_limit: j.limits.velocity,
                torque_limit: j.limits.effort,
                chain_index: i,
            };
            match (j.kind, j.locked) {
                (JointKind::Fixed, _) => cur = joint.prev_from_joint,
                (_, Some(value)) => cur = joint.prev_from_child(value),
                (_, None) => {
                    joints.push(joint);
                    active = Some(joints.len() - 1);
                    cur = IsometryMatrix3::identity();
                }
            }
            link_frames.push((active, cur));
        }
        let ride = |bodies: &mut [Inertia; ACTIVE_JOINTS],
                    link: usize,
                    frame_from_body: IsometryMatrix3<f64>,
                    body: &Inertia| {
            let (on, frame_from_link) = link_frames[link];
            if let Some(k) = on {
                let pose = frame_from_link * frame_from_body;
                bodies[k] = bodies[k].combined(&body.transformed(&pose));
            }
        };
        for (link, body) in spec.links.iter().enumerate() {
            ride(&mut bodies, link, IsometryMatrix3::identity(), body);
        }
        for body in &spec.attached {
            ride(
                &mut bodies,
                body.link,
                as_matrix(&body.link_from_body),
                &body.inertia,
            );
        }
        let joints: [ActiveJoint; ACTIVE_JOINTS] = joints
            .try_into()
            .map_err(|_| ChainError::ActiveJoints { found })?;
        Ok(Self {
            joints,
            bodies,
            last_from_tip: cur,
            last_from_tool: cur * as_matrix(&spec.tip_from_tool),
        })
    }

    /// The six active joints in chain order.
    pub fn joints(&self) -> &[ActiveJoint; ACTIVE_JOINTS] {
        &self.joints
    }

    /// The bodies on each active frame, in that frame, without any payload.
    pub fn bodies(&self) -> &[Inertia; ACTIVE_JOINTS] {
        &self.bodies
    }

    /// The tool frame in the last active frame.
    pub fn last_from_tool(&self) -> &IsometryMatrix3<f64> {
        &self.last_from_tool
    }

    /// The bodies with a payload welded to the tip link: `payload` is given
    /// in its own frame, placed at `tip_from_payload`. For the object's share
    /// `tip_from_payload = tip_from_tool · (object_from_contact)⁻¹` and
    /// `payload` the object's [`Inertia::share`].
    pub fn bodies_with_payload(
        &self,
        payload: &Inertia,
        tip_from_payload: &Isometry3<f64>,
    ) -> [Inertia; ACTIVE_JOINTS] {
        let mut bodies = self.bodies;
        let pose = self.last_from_tip * as_matrix(tip_from_payload);
        bodies[ACTIVE_JOINTS - 1] = bodies[ACTIVE_JOINTS - 1].combined(&payload.transformed(&pose));
        bodies
    }
}

fn check_joint(i: usize, j: &JointSpec) -> Result<(), ChainError> {
    let l = &j.limits;
    let numbers = [
        l.lower,
        l.upper,
        l.velocity.unwrap_or(1.0),
        l.effort.unwrap_or(1.0),
        j.locked.unwrap_or(0.0),
    ];
    if !finite_pose(&j.parent_from_joint)
        || j.axis.iter().chain(numbers.iter()).any(|v| !v.is_finite())
    {
        return Err(ChainError::NotFinite { joint: i });
    }
    if j.kind == JointKind::Fixed {
        return match j.locked {
            Some(_) => Err(ChainError::LockedFixed { joint: i }),
            None => Ok(()),
        };
    }
    if j.axis.norm() == 0.0 {
        return Err(ChainError::ZeroAxis { joint: i });
    }
    let bounded = j.kind != JointKind::Continuous;
    if bounded && l.lower > l.upper {
        return Err(ChainError::Limits { joint: i });
    }
    if l.velocity.is_some_and(|v| v <= 0.0) || l.effort.is_some_and(|e| e <= 0.0) {
        return Err(ChainError::ActuatorLimit { joint: i });
    }
    if let Some(value) = j.locked {
        if bounded && !(l.lower..=l.upper).contains(&value) {
            return Err(ChainError::LockedOutsideLimits { joint: i });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spatial::fixtures;

    #[test]
    fn every_broken_invariant_is_refused_with_its_joint() {
        let good = fixtures::panda();
        assert!(Chain::new(&good).is_ok());
        let with = |f: &dyn Fn(&mut ChainSpec)| {
            let mut s = good.clone();
            f(&mut s);
            Chain::new(&s).expect_err("refused")
        };
        assert_eq!(
            with(&|s| s.joints[6].locked = None),
            ChainError::ActiveJoints { found: 7 }
        );
        assert_eq!(
            with(&|s| s.joints[2].locked = Some(0.1)),
            ChainError::ActiveJoints { found: 5 }
        );
        assert_eq!(
            with(&|s| s.joints[1].axis = Vector3::zeros()),
            ChainError::ZeroAxis { joint: 1 }
        );
        assert_eq!(
            with(&|s| s.joints[3].limits.lower = 1.0),
            ChainError::Limits { joint: 3 }
        );
        assert_eq!(
            with(&|s| s.joints[0].limits.velocity = Some(0.0)),
            ChainError::ActuatorLimit { joint: 0 }
        );
        assert_eq!(
            with(&|s| s.joints[6].locked = Some(3.0)),
            ChainError::LockedOutsideLimits { joint: 6 }
        );
        assert_eq!(
            with(&|s| s.joints[7].locked = Some(0.0)),
            ChainError::LockedFixed { joint: 7 }
        );
        assert_eq!(
            with(&|s| s.joints[0].axis.x = f64::NAN),
            ChainError::NotFinite { joint: 0 }
        );
        assert_eq!(
            with(&|s| s.links.pop().map(drop).unwrap_or(())),
            ChainError::LinkCount {
                expected: 9,
                found: 8
            }
        );
        assert_eq!(
            with(&|s| s.attached[0].link = 99),
            ChainError::AttachedLink { body: 0 }
        );
    }

    #[test]
    fn a_locked_joint_folds_into_the_transform_it_holds() {
        // Locking joint 7 at 0.785 equals turning it there: the tip seen from
        // the sixth active frame is origin_7 · Rz(0.785) · origin_8.
        let spec = fixtures::panda();
        let chain = Chain::new(&spec).expect("valid");
        let o7 = as_matrix(&spec.joints[6].parent_from_joint);
        let o8 = as_matrix(&spec.joints[7].parent_from_joint);
        let turn = IsometryMatrix3::from_parts(
            Translation3::identity(),
            Rotation3::from_axis_angle(&Vector3::z_axis(), 0.785),
        );
        let expected = o7 * turn * o8;
        let got = chain.last_from_tool();
        assert!(
            (got.to_homogeneous() - expected.to_homogeneous())
                .abs()
                .max()
                < 1e-15
        );
    }
}
