//! What the map of a spatial scenario draws: contact points in 3-D, each with
//! the shown term's value, the object's box, the best candidates and pairs,
//! and the arms' bases, all in the object frame. [`views`](super::views)
//! draws it in three orthographic views.
//!
//! Frames and units: the object frame (origin at the object's centre of
//! mass), m; values are the shown term's, dimensionless.

use nalgebra::Vector3;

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
