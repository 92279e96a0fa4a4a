//! A planar serial arm: its links (with their joints' actuator limits),
//! joint limits, base and grasp angle. Lengths m, masses kg, inertias
//! kg·m², angles rad, rates rad/s, torques N·m, in the world frame.

use std::ops::RangeInclusive;

use nalgebra::Vector2;

use super::error::{finite, non_negative, positive, strictly_positive, Field, ModelError};
use super::RRR_LINKS;

/// One rigid link of a planar serial arm, with the actuator limits of the
/// joint that drives it (the joint at its base).
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    pub(crate) length: f64,
    pub(crate) mass: f64,
    pub(crate) com: f64,
    pub(crate) inertia: f64,
    pub(crate) velocity_limit: Option<f64>,
    pub(crate) torque_limit: Option<f64>,
}

/// What [`Link::new`] checks and builds a link from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkSpec {
    /// Joint-to-joint length, m: finite, at least [`super::MIN_POSITIVE`].
    pub length: f64,
    /// Mass, kg: finite, at least [`super::MIN_POSITIVE`].
    pub mass: f64,
    /// Distance from the link's own joint to its CoM along the link, m: finite.
    pub com: f64,
    /// Moment of inertia about the link's CoM, normal to the plane, kg·m²:
    /// finite, at least 0.
    pub inertia: f64,
    /// The largest `|thetadot|` of the link's joint, rad/s: finite and
    /// greater than 0, or `None` for no limit.
    pub velocity_limit: Option<f64>,
    /// The largest `|tau|` of the link's joint, N·m: finite and greater
    /// than 0, or `None` for no limit.
    pub torque_limit: Option<f64>,
}

impl Link {
    /// The link of `spec`, or the first of its values that breaks the rules
    /// documented on [`LinkSpec`].
    pub fn new(spec: LinkSpec) -> Result<Self, ModelError> {
        Ok(Self {
            length: positive(Field::LinkLength, spec.length)?,
            mass: positive(Field::LinkMass, spec.mass)?,
            com: finite(Field::LinkCom, spec.com)?,
            inertia: non_negative(Field::LinkInertia, spec.inertia)?,
            velocity_limit: spec
                .velocity_limit
                .map(|v| strictly_positive(Field::VelocityLimit, v))
                .transpose()?,
            torque_limit: spec
                .torque_limit
                .map(|v| strictly_positive(Field::TorqueLimit, v))
                .transpose()?,
        })
    }
    /// Joint-to-joint length, m.
    pub fn length(&self) -> f64 {
        self.length
    }
    /// Mass, kg.
    pub fn mass(&self) -> f64 {
        self.mass
    }
    /// Distance from the link's own joint to its CoM along the link, m.
    pub fn com(&self) -> f64 {
        self.com
    }
    /// Moment of inertia about the link's CoM, kg·m².
    pub fn inertia(&self) -> f64 {
        self.inertia
    }
    /// The largest `|thetadot|` of the link's joint, rad/s, if limited.
    pub fn velocity_limit(&self) -> Option<f64> {
        self.velocity_limit
    }
    /// The largest `|tau|` of the link's joint, N·m, if limited.
    pub fn torque_limit(&self) -> Option<f64> {
        self.torque_limit
    }
}

/// A closed joint range `[min, max]`, rad, compared with the joint angle
/// wrapped into `(-pi, pi]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimit {
    pub(crate) min: f64,
    pub(crate) max: f64,
}

impl JointLimit {
    /// The range `min..=max`, rad: both finite, `min <= max`.
    pub fn new(range: RangeInclusive<f64>) -> Result<Self, ModelError> {
        let (min, max) = range.into_inner();
        let min = finite(Field::LimitMin, min)?;
        let max = finite(Field::LimitMax, max)?;
        if min > max {
            return Err(ModelError::ReversedLimit { min, max });
        }
        Ok(Self { min, max })
    }
    /// Lower bound, rad.
    pub fn min(&self) -> f64 {
        self.min
    }
    /// Upper bound, rad.
    pub fn max(&self) -> f64 {
        self.max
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
    pub(crate) name: String,
    pub(crate) base_in_world: Vector2<f64>,
    pub(crate) grasp_angle: f64,
    pub(crate) links: Vec<Link>,
    pub(crate) joint_limits: Option<Vec<JointLimit>>,
}

/// What [`Arm::new`] checks and builds an arm from.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmSpec {
    /// The name requests pick the arm by (unique within a scenario).
    pub name: String,
    /// Position of the first joint in the world frame, m: finite.
    pub base_in_world: Vector2<f64>,
    /// EE orientation relative to the object's frame, rad: the EE is held
    /// at `psi + grasp_angle`. Finite.
    pub grasp_angle: f64,
    /// Links from the base outwards: exactly [`RRR_LINKS`].
    pub links: Vec<Link>,
    /// Limits, one per joint, or none.
    pub joint_limits: Option<Vec<JointLimit>>,
}

impl Arm {
    /// The arm of `spec`, or the first rule of [`ArmSpec`] it breaks.
    pub fn new(spec: ArmSpec) -> Result<Self, ModelError> {
        for (c, v) in spec.base_in_world.iter().enumerate() {
            finite(Field::Base(c), *v)?;
        }
        finite(Field::GraspAngle, spec.grasp_angle)?;
        if spec.links.len() != RRR_LINKS {
            return Err(ModelError::LinkCount(spec.links.len()));
        }
        if let Some(limits) = &spec.joint_limits {
            if limits.len() != spec.links.len() {
                return Err(ModelError::JointLimitCount {
                    links: spec.links.len(),
                    limits: limits.len(),
                });
            }
        }
        Ok(Self {
            name: spec.name,
            base_in_world: spec.base_in_world,
            grasp_angle: spec.grasp_angle,
            links: spec.links,
            joint_limits: spec.joint_limits,
        })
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
    /// EE orientation relative to the object's frame, rad.
    pub fn grasp_angle(&self) -> f64 {
        self.grasp_angle
    }
    /// The joint limits, one per joint, if any.
    pub fn joint_limits(&self) -> Option<&[JointLimit]> {
        self.joint_limits.as_deref()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LINK: LinkSpec = LinkSpec {
        length: 0.8,
        mass: 3.0,
        com: 0.4,
        inertia: 0.16,
        velocity_limit: None,
        torque_limit: None,
    };

    fn arm(links: usize, limits: Option<usize>) -> ArmSpec {
        ArmSpec {
            name: "A".into(),
            base_in_world: Vector2::new(0.1, -0.2),
            grasp_angle: 0.5,
            links: vec![Link::new(LINK).expect("valid"); links],
            joint_limits: limits.map(|n| vec![JointLimit::new(-1.0..=1.0).expect("valid"); n]),
        }
    }

    #[test]
    fn a_link_refuses_small_masses_and_lengths_negative_inertia_and_non_finite_values() {
        let with = |f: fn(&mut LinkSpec)| {
            let mut spec = LINK;
            f(&mut spec);
            Link::new(spec)
        };
        use ModelError::{Negative, NotFinite, TooSmall};
        assert_eq!(
            with(|s| s.length = 0.0),
            Err(TooSmall(Field::LinkLength, 0.0))
        );
        assert_eq!(
            with(|s| s.length = 0.9e-9),
            Err(TooSmall(Field::LinkLength, 0.9e-9))
        );
        assert_eq!(
            with(|s| s.mass = -3.0),
            Err(TooSmall(Field::LinkMass, -3.0))
        );
        assert_eq!(
            with(|s| s.inertia = -1e-12),
            Err(Negative(Field::LinkInertia, -1e-12))
        );
        assert_eq!(
            with(|s| s.com = f64::INFINITY),
            Err(NotFinite(Field::LinkCom, f64::INFINITY))
        );
        assert!(matches!(
            with(|s| s.mass = f64::NAN),
            Err(NotFinite(Field::LinkMass, _))
        ));
        assert_eq!(
            with(|s| s.velocity_limit = Some(0.0)),
            Err(ModelError::NotPositive(Field::VelocityLimit, 0.0))
        );
        assert_eq!(
            with(|s| s.torque_limit = Some(-2.0)),
            Err(ModelError::NotPositive(Field::TorqueLimit, -2.0))
        );
        assert!(matches!(
            with(|s| s.velocity_limit = Some(f64::NAN)),
            Err(NotFinite(Field::VelocityLimit, _))
        ));
        assert_eq!(
            with(|s| s.torque_limit = Some(f64::INFINITY)),
            Err(NotFinite(Field::TorqueLimit, f64::INFINITY))
        );
        // Any positive limit is allowed, however small.
        let limited = with(|s| {
            s.velocity_limit = Some(f64::MIN_POSITIVE);
            s.torque_limit = Some(1e-300);
        })
        .expect("positive limits");
        assert_eq!(
            (limited.velocity_limit(), limited.torque_limit()),
            (Some(f64::MIN_POSITIVE), Some(1e-300))
        );
        // The bounds themselves are allowed, and com may be negative.
        assert!(with(|s| {
            s.length = 1e-9;
            s.mass = 1e-9;
            s.inertia = 0.0;
            s.com = -0.2;
        })
        .is_ok());
    }

    #[test]
    fn a_joint_limit_needs_finite_bounds_in_order() {
        assert_eq!(
            JointLimit::new(0.5..=0.4),
            Err(ModelError::ReversedLimit { min: 0.5, max: 0.4 })
        );
        assert!(matches!(
            JointLimit::new(f64::NAN..=0.4),
            Err(ModelError::NotFinite(Field::LimitMin, _))
        ));
        assert_eq!(
            JointLimit::new(0.0..=f64::INFINITY),
            Err(ModelError::NotFinite(Field::LimitMax, f64::INFINITY))
        );
        let point = JointLimit::new(0.3..=0.3).expect("a single angle is a range");
        assert!(point.contains(0.3) && !point.contains(0.30000000000000004));
    }

    #[test]
    fn an_arm_has_three_links_one_limit_per_joint_and_a_finite_pose() {
        assert!(Arm::new(arm(3, None)).is_ok());
        assert!(Arm::new(arm(3, Some(3))).is_ok());
        assert_eq!(Arm::new(arm(2, None)), Err(ModelError::LinkCount(2)));
        assert_eq!(Arm::new(arm(4, None)), Err(ModelError::LinkCount(4)));
        assert_eq!(
            Arm::new(arm(3, Some(2))),
            Err(ModelError::JointLimitCount {
                links: 3,
                limits: 2
            })
        );
        let mut far = arm(3, None);
        far.base_in_world.y = f64::NEG_INFINITY;
        assert_eq!(
            Arm::new(far),
            Err(ModelError::NotFinite(Field::Base(1), f64::NEG_INFINITY))
        );
        let mut turned = arm(3, None);
        turned.grasp_angle = f64::NAN;
        assert!(matches!(
            Arm::new(turned),
            Err(ModelError::NotFinite(Field::GraspAngle, _))
        ));
    }
}
