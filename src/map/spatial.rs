//! What the map of a spatial scenario draws: contact points in 3-D, each with
//! the shown term's value, the object's box, the best candidates and pairs,
//! and the arms' bases, all in the object frame. [`views`](super::views)
//! draws it in three orthographic views.
//!
//! Frames and units: the object frame (origin at the object's centre of
//! mass), m; values are the shown term's, dimensionless.

use nalgebra::Vector3;

use super::input::{best_value, row_value, value, Ranked};
use super::MapError;
use crate::service::answer::FeasibleOut;
use crate::service::scenario::spatial::SpatialScenario;
use crate::service::scenario::Term;
use crate::service::spatial::answer::{
    SolutionOut, SpatialCandidateOut, SpatialEvaluateResponse, SpatialRankingResponse,
};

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

/// The scores of a candidate's best solution; none when no solution is
/// feasible (or it lists none: out of reach or singular at `t0`).
fn best_solution(c: &SpatialCandidateOut) -> Option<&FeasibleOut> {
    let best = c.best_solution?;
    c.solutions.iter().find_map(|s| match s {
        SolutionOut::Feasible(f) if f.label.solution == best => Some(&f.scores),
        SolutionOut::Feasible(_) | SolutionOut::Infeasible(_) => None,
    })
}

impl SpatialMapInput {
    /// The map of a one-arm evaluation of `scenario`: per candidate, `term`
    /// of its best solution (`best_solution`, the feasible one with the
    /// highest `mag`), a candidate with none feasible drawn open; the ringed
    /// candidate has the best shown value (the earlier within 1e-12), so for
    /// `mag` it is the answer's `best`; the evaluated arm's base.
    pub fn from_evaluation(
        scenario: &SpatialScenario,
        answer: &SpatialEvaluateResponse,
        term: Term,
    ) -> Self {
        let mut input = Self::of_scenario(scenario, &[answer.manipulator.as_str()]);
        for (p, c) in input.points.iter_mut().zip(&answer.results) {
            p.value = best_solution(c).and_then(|s| value(term, s));
        }
        input.best = best_value(input.points.iter().map(|p| p.value), term)
            .into_iter()
            .collect();
        input.titled(
            term,
            &format!("arm {}, each candidate's best solution", answer.manipulator),
        )
    }

    /// The map of a cooperative ranking of `scenario`: per candidate, the
    /// best `term` of the ranked configurations that use it (in any arm's
    /// place; none when none does; for the peak torque ratio a row's most
    /// loaded arm's, and the lowest of those), the best `top_pairs` distinct
    /// candidate sets as segments, the first row's candidates ringed, and
    /// the cooperating arms' bases. It reads only the rows the answer holds:
    /// rank every configuration for a map over all of them.
    pub fn from_ranking(
        scenario: &SpatialScenario,
        answer: &SpatialRankingResponse,
        term: Term,
        top_pairs: usize,
    ) -> Result<Self, MapError> {
        let arms: Vec<&str> = answer.arms.iter().map(String::as_str).collect();
        let mut input = Self::of_scenario(scenario, &arms);
        let rows = answer.ranking.iter().map(|row| {
            let scores = [row.mag, row.c, row.d, row.r];
            (
                &row.ids[..],
                row_value(term, scores, &row.peak_torque_ratio),
            )
        });
        let ids = scenario.candidates.iter().map(|c| c.id.as_str());
        let ranked = Ranked::of(ids, rows, term, top_pairs)?;
        for (p, value) in input.points.iter_mut().zip(ranked.values) {
            p.value = value;
        }
        input.best = ranked.best;
        input.segments = ranked.segments;
        Ok(input.titled(
            term,
            &format!(
                "arms {}, each candidate's best configuration",
                arms.join(" + ")
            ),
        ))
    }

    /// The input with the title and colour bar of `term`, for `what`.
    fn titled(self, term: Term, what: &str) -> Self {
        Self {
            lower_is_better: term.lower_is_better(),
            title: format!("Object Grasping Map: {} of {what}", term.label()),
            label: term.label().to_owned(),
            ..self
        }
    }
}
