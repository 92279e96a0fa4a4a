//! The candidates and the whole scenario: the object, the arms, the
//! trajectory, the candidates and the settings. Contact points are in the
//! object frame, m.

use std::collections::HashMap;

use nalgebra::Vector2;

use super::error::{finite, Field, ModelError};
use super::{Arm, Object, Settings, Trajectory};

/// A candidate contact point in the object frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    pub(crate) id: String,
    pub(crate) point_in_object: Vector2<f64>,
}

impl Candidate {
    /// The candidate `id` (unique within a scenario) at `point_in_object`,
    /// m, whose coordinates must be finite.
    pub fn new(id: String, point_in_object: Vector2<f64>) -> Result<Self, ModelError> {
        for (c, v) in point_in_object.iter().enumerate() {
            finite(Field::Point(c), *v)?;
        }
        Ok(Self {
            id,
            point_in_object,
        })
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

/// A complete, valid scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    pub(crate) object: Object,
    pub(crate) arms: Vec<Arm>,
    pub(crate) trajectory: Trajectory,
    pub(crate) candidates: Vec<Candidate>,
    pub(crate) settings: Settings,
}

/// The index of the first item whose key repeats an earlier one's, with
/// that earlier one's.
fn first_repeat<'a>(keys: impl Iterator<Item = &'a str>) -> Option<(usize, usize)> {
    let mut seen: HashMap<&str, usize> = HashMap::new();
    for (index, key) in keys.enumerate() {
        if let Some(&first) = seen.get(key) {
            return Some((index, first));
        }
        seen.insert(key, index);
    }
    None
}

impl Scenario {
    /// The scenario of these parts: at least one arm, the arms' names
    /// distinct; at least one candidate, the candidates' ids distinct.
    pub fn new(
        object: Object,
        arms: Vec<Arm>,
        trajectory: Trajectory,
        candidates: Vec<Candidate>,
        settings: Settings,
    ) -> Result<Self, ModelError> {
        if arms.is_empty() {
            return Err(ModelError::NoArms);
        }
        if let Some((index, first)) = first_repeat(arms.iter().map(Arm::name)) {
            return Err(ModelError::RepeatedArmName { index, first });
        }
        if candidates.is_empty() {
            return Err(ModelError::NoCandidates);
        }
        if let Some((index, first)) = first_repeat(candidates.iter().map(Candidate::id)) {
            return Err(ModelError::RepeatedCandidateId { index, first });
        }
        Ok(Self {
            object,
            arms,
            trajectory,
            candidates,
            settings,
        })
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{ArmSpec, Axis, Link, LinkSpec, ObjectSpec, SettingsSpec, TrajectorySpec};

    fn arm(name: &str) -> Arm {
        let link = Link::new(LinkSpec {
            length: 0.5,
            mass: 1.0,
            com: 0.25,
            inertia: 0.02,
            velocity_limit: None,
            torque_limit: None,
        })
        .expect("valid");
        Arm::new(ArmSpec {
            name: name.into(),
            base_in_world: Vector2::zeros(),
            grasp_angle: 0.0,
            links: vec![link; 3],
            joint_limits: None,
        })
        .expect("valid")
    }

    fn candidate(id: &str) -> Candidate {
        Candidate::new(id.into(), Vector2::new(0.1, 0.0)).expect("valid")
    }

    fn scenario(arms: &[&str], ids: &[&str]) -> Result<Scenario, ModelError> {
        let object = Object::new(ObjectSpec {
            mass: 1.0,
            ixx: 0.0,
            iyy: 0.0,
            izz: 0.1,
            outline: None,
            holes: vec![],
        })
        .expect("valid");
        let trajectory = Trajectory::new(TrajectorySpec {
            t0: 0.0,
            tf: 1.0,
            samples: 2,
            x: Axis::Constant(0.5),
            y: Axis::Constant(0.5),
            psi: Axis::Constant(0.0),
        })
        .expect("valid");
        let settings = Settings::new(SettingsSpec::default()).expect("valid");
        Scenario::new(
            object,
            arms.iter().map(|n| arm(n)).collect(),
            trajectory,
            ids.iter().map(|i| candidate(i)).collect(),
            settings,
        )
    }

    #[test]
    fn a_candidate_lies_at_a_finite_point() {
        assert!(matches!(
            Candidate::new("1".into(), Vector2::new(0.0, f64::NAN)),
            Err(ModelError::NotFinite(Field::Point(1), _))
        ));
    }

    #[test]
    fn a_scenario_has_arms_and_candidates_with_distinct_names_and_ids() {
        assert!(scenario(&["A", "B"], &["1", "2"]).is_ok());
        assert_eq!(scenario(&[], &["1"]), Err(ModelError::NoArms));
        assert_eq!(scenario(&["A"], &[]), Err(ModelError::NoCandidates));
        assert_eq!(
            scenario(&["A", "B", "A"], &["1"]),
            Err(ModelError::RepeatedArmName { index: 2, first: 0 })
        );
        assert_eq!(
            scenario(&["A"], &["1", "2", "3", "2"]),
            Err(ModelError::RepeatedCandidateId { index: 3, first: 1 })
        );
    }
}
