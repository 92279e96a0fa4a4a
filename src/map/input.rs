//! What a grasp map draws, and how it is built from the service's answers:
//! a single-arm evaluation ([`MapInput::from_evaluation`]) or a cooperative
//! ranking ([`MapInput::from_ranking`]).
//!
//! Frames and units: points are in the object frame (origin at the object's
//! centre of mass), m; values are the shown term's, dimensionless (the
//! indices in `[0, 1]`; the peak torque ratio at least 0).

use std::collections::HashMap;

use nalgebra::Vector2;

use super::MapError;
use crate::service::answer::{
    CandidateOut, EvaluateResponse, FeasibleOut, Outcome, RankOut, RankingResponse,
};
use crate::service::scenario::{BranchChoice, Term, WireBranch};
use graspmap_engine::model::Scenario;

/// A feasible configuration's value of `term` (none: the peak torque ratio
/// of an arm without torque limits).
fn value(term: Term, s: &FeasibleOut) -> Option<f64> {
    match term {
        Term::Mag => Some(s.mag),
        Term::C => Some(s.c),
        Term::D => Some(s.d),
        Term::R => Some(s.r),
        Term::PeakTorqueRatio => s.peak_torque_ratio,
    }
}

/// A ranking row's value of `term`: for the peak torque ratio, its most
/// loaded arm's.
fn row_value(term: Term, row: &RankOut) -> Option<f64> {
    match term {
        Term::Mag => Some(row.mag),
        Term::C => Some(row.c),
        Term::D => Some(row.d),
        Term::R => Some(row.r),
        Term::PeakTorqueRatio => row
            .peak_torque_ratio
            .iter()
            .flatten()
            .copied()
            .reduce(f64::max),
    }
}

/// One candidate on the map.
#[derive(Debug, Clone, PartialEq)]
pub struct MapPoint {
    /// Its label.
    pub id: String,
    /// The contact point in the object frame, m.
    pub point: Vector2<f64>,
    /// The shown value; `None` (infeasible) is drawn but takes no part in
    /// the field.
    pub value: Option<f64>,
}

/// Everything a grasp map draws.
#[derive(Debug, Clone, PartialEq)]
pub struct MapInput {
    /// The object's outline in the object frame, m; empty: the candidates'
    /// convex hull.
    pub outline: Vec<Vector2<f64>>,
    /// The object's holes, m.
    pub holes: Vec<Vec<Vector2<f64>>>,
    /// The candidates.
    pub points: Vec<MapPoint>,
    /// Indices into `points` of the candidates marked best.
    pub best: Vec<usize>,
    /// Pairs of indices into `points` drawn as segments, best first.
    pub segments: Vec<(usize, usize)>,
    /// The map's title.
    pub title: String,
    /// What the colours show, for the colour bar (e.g. "MAG index").
    pub label: String,
}

/// The scenario's outline and holes (empty outline: none given).
fn shape(scenario: &Scenario) -> (Vec<Vector2<f64>>, Vec<Vec<Vector2<f64>>>) {
    let object = scenario.object();
    (
        object.outline().map(<[_]>::to_vec).unwrap_or_default(),
        object.holes().to_vec(),
    )
}

fn feasible(o: Option<&Outcome>) -> Option<&FeasibleOut> {
    match o {
        Some(Outcome::Feasible(s)) => Some(s),
        Some(Outcome::Infeasible(_)) | None => None,
    }
}

fn branch_outcome(c: &CandidateOut, b: WireBranch) -> Option<&Outcome> {
    match b {
        WireBranch::Positive => c.branches.positive.as_ref(),
        WireBranch::Negative => c.branches.negative.as_ref(),
    }
}

/// The index of the best value by `term` (the first on a tie), if any.
fn best_point(points: &[MapPoint], term: Term) -> Option<usize> {
    points
        .iter()
        .enumerate()
        .filter_map(|(i, p)| p.value.map(|v| (i, v)))
        .fold(None, |best: Option<(usize, f64)>, (i, v)| match best {
            Some((_, b)) if term.better(b, v) == b => best,
            _ => Some((i, v)),
        })
        .map(|(i, _)| i)
}

impl MapInput {
    /// The map of a single-arm evaluation: per candidate, `term` of the
    /// configuration `branch` chooses (`best`: its `best_branch`), infeasible
    /// (or not evaluated) ones drawn without a value. The marked candidate is
    /// the one with the highest shown value, so for `mag` on `best` it is the
    /// answer's `best` (for the peak torque ratio, the lowest).
    pub fn from_evaluation(
        scenario: &Scenario,
        answer: &EvaluateResponse,
        term: Term,
        branch: BranchChoice,
    ) -> Self {
        let points: Vec<MapPoint> = answer
            .results
            .iter()
            .map(|c| {
                let outcome = match branch {
                    BranchChoice::Best => c.best_branch.and_then(|b| branch_outcome(c, b)),
                    BranchChoice::Positive => branch_outcome(c, WireBranch::Positive),
                    BranchChoice::Negative => branch_outcome(c, WireBranch::Negative),
                };
                MapPoint {
                    id: c.id.clone(),
                    point: Vector2::new(c.point.0[0], c.point.0[1]),
                    value: feasible(outcome).and_then(|s| value(term, s)),
                }
            })
            .collect();
        let (outline, holes) = shape(scenario);
        let which = match branch {
            BranchChoice::Best => "each candidate's best branch".to_owned(),
            other => format!("{other} branch"),
        };
        Self {
            outline,
            holes,
            best: best_point(&points, term).into_iter().collect(),
            points,
            segments: Vec::new(),
            title: format!(
                "Object Grasping Map: {} of arm {}, {which}",
                term.label(),
                answer.manipulator
            ),
            label: term.label().to_owned(),
        }
    }

    /// The map of a cooperative ranking: per candidate, the best `term` of
    /// any ranked configuration that uses it (in any arm's place; no value
    /// when none does; for the peak torque ratio, a row's most loaded arm's
    /// and the lowest of those), the best `top_pairs` distinct candidate sets of the
    /// ranking drawn as segments (consecutive arms' candidates joined), and
    /// the best row's candidates marked. `branch` other than `best` keeps
    /// only the rows with every arm on that branch. The field reads only the
    /// rows the answer holds: rank every configuration (`top` = the set's
    /// size) for a field over all of them.
    pub fn from_ranking(
        scenario: &Scenario,
        answer: &RankingResponse,
        term: Term,
        branch: BranchChoice,
        top_pairs: usize,
    ) -> Result<Self, MapError> {
        let index: HashMap<&str, usize> = scenario
            .candidates()
            .iter()
            .enumerate()
            .map(|(i, c)| (c.id(), i))
            .collect();
        let mut points: Vec<MapPoint> = scenario
            .candidates()
            .iter()
            .map(|c| MapPoint {
                id: c.id().to_owned(),
                point: c.point_in_object(),
                value: None,
            })
            .collect();
        let mut rows: Vec<Vec<usize>> = Vec::with_capacity(answer.ranking.len());
        let kept = |row: &&RankOut| {
            let on = |wanted: WireBranch| row.branches.iter().all(|&b| b == wanted);
            match branch {
                BranchChoice::Best => true,
                BranchChoice::Positive => on(WireBranch::Positive),
                BranchChoice::Negative => on(WireBranch::Negative),
            }
        };
        for row in answer.ranking.iter().filter(kept) {
            let members = row
                .ids
                .iter()
                .map(|id| {
                    index
                        .get(id.as_str())
                        .copied()
                        .ok_or_else(|| MapError::UnknownCandidate { id: id.clone() })
                })
                .collect::<Result<Vec<usize>, MapError>>()?;
            if let Some(value) = row_value(term, row) {
                for &m in &members {
                    let v = &mut points[m].value;
                    *v = Some(v.map_or(value, |old: f64| term.better(old, value)));
                }
            }
            rows.push(members);
        }
        let mut seen: Vec<Vec<usize>> = Vec::new();
        let mut segments = Vec::new();
        for members in &rows {
            if seen.len() >= top_pairs {
                break;
            }
            let mut set = members.clone();
            set.sort_unstable();
            if seen.contains(&set) {
                continue;
            }
            seen.push(set);
            segments.extend(members.windows(2).map(|w| (w[0], w[1])));
        }
        let (outline, holes) = shape(scenario);
        let which = match branch {
            BranchChoice::Best => String::new(),
            other => format!(", every arm on the {other} branch"),
        };
        Ok(Self {
            outline,
            holes,
            best: rows.first().cloned().unwrap_or_default(),
            points,
            segments,
            title: format!(
                "Object Grasping Map: {} of arms {}, each candidate's best configuration{which}",
                term.label(),
                answer.arms.join(" + "),
            ),
            label: term.label().to_owned(),
        })
    }
}
