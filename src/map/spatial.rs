//! What the map of a spatial scenario draws: contact points in 3-D, each with
//! the shown term's value, the object's box, the best candidates and pairs,
//! and the arms' bases, all in the object frame. [`views`](super::views)
//! draws it in three orthographic views.
//!
//! Frames and units: the object frame (origin at the object's centre of
//! mass), m; values are the shown term's, dimensionless.

use nalgebra::Vector3;

use crate::service::scenario::spatial::SpatialScenario;

/// One candidate of a spatial map.
#[derive(Debug, Clone, PartialEq)]
pub struct SpatialPoint {
    /// Its label.
    pub id: String,
    /// The contact point in the object frame, m.
    pub point: Vector3<f64>,
    /// The shown value; `None` (infeasible, or no value of this term) is
    /// drawn as an open marker.
    pub value: Option<f64>,
}

/// Where an arm's base is, for the map.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmBase {
    /// The arm's name.
    pub name: String,
    /// The origin of its base link in the object frame at the task's start, m.
    pub point: Vector3<f64>,
}

/// Everything the three-view map draws.
#[derive(Debug, Clone, PartialEq)]
pub struct SpatialMapInput {
    /// The box's edges `[lx, ly, lz]` (centred on the origin along the
    /// object's axes), m, when the scenario gives one.
    pub size: Option<Vector3<f64>>,
    /// The candidates.
    pub points: Vec<SpatialPoint>,
    /// Indices into `points` of the candidates ringed as best.
    pub best: Vec<usize>,
    /// Pairs of indices into `points` drawn as segments, best first.
    pub segments: Vec<(usize, usize)>,
    /// The arms' bases.
    pub bases: Vec<ArmBase>,
    /// Whether a lower value is the better one (the peak torque ratio).
    pub lower_is_better: bool,
    /// The map's title.
    pub title: String,
    /// What the colours show, for the colour bar.
    pub label: String,
}

impl SpatialMapInput {
    /// What a spatial scenario gives the map before any answer: its box,
    /// its candidates (without values), and the bases of the arms named in
    /// `arms` (every arm when empty) in the object frame at the task's
    /// start, `object_from_world(t0) · base`. The caller fills the values,
    /// the best and the segments from an answer, and the title and label.
    pub fn of_scenario(scenario: &SpatialScenario, arms: &[&str]) -> Self {
        let start = scenario.trajectory.state_at(scenario.trajectory.t0);
        let object_from_world = start.world_from_object.inverse();
        let bases = scenario
            .arms
            .iter()
            .filter(|a| arms.is_empty() || arms.contains(&a.name.as_str()))
            .map(|a| ArmBase {
                name: a.name.clone(),
                point: object_from_world
                    .transform_point(&a.base_in_world.into())
                    .coords,
            })
            .collect();
        Self {
            size: scenario.object.size,
            points: scenario
                .candidates
                .iter()
                .map(|c| SpatialPoint {
                    id: c.id.clone(),
                    point: c.point,
                    value: None,
                })
                .collect(),
            best: Vec::new(),
            segments: Vec::new(),
            bases,
            lower_is_better: false,
            title: String::new(),
            label: String::new(),
        }
    }
}
