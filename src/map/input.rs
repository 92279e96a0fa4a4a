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
use graspmap_engine::cooperate::RANK_TIE;
use graspmap_engine::model::Scenario;

/// A feasible configuration's value of `term` (none: the peak torque ratio
/// of an arm without torque limits).
pub(super) fn value(term: Term, s: &FeasibleOut) -> Option<f64> {
    match term {
        Term::Mag => Some(s.mag),
        Term::C => Some(s.c),
        Term::D => Some(s.d),
        Term::R => Some(s.r),
        Term::PeakTorqueRatio => s.peak_torque_ratio,
    }
}

/// A ranking row's value of `term` from its scores `[mag, c, d, r]` and its
/// arms' peak torque ratios: for the peak torque ratio, its most loaded
/// arm's.
pub(super) fn row_value(term: Term, scores: [f64; 4], peaks: &[Option<f64>]) -> Option<f64> {
    let [mag, c, d, r] = scores;
    match term {
        Term::Mag => Some(mag),
        Term::C => Some(c),
        Term::D => Some(d),
        Term::R => Some(r),
        Term::PeakTorqueRatio => peaks.iter().flatten().copied().reduce(f64::max),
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

pub(super) fn feasible(o: Option<&Outcome>) -> Option<&FeasibleOut> {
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

/// The index of the best of `values` by `term`, if any: as the answers'
/// `best`, a later value wins only when it is better by more than
/// [`RANK_TIE`] (the earlier on a tie).
pub(super) fn best_value(values: impl Iterator<Item = Option<f64>>, term: Term) -> Option<usize> {
    let gain = |new: f64, old: f64| {
        if term.lower_is_better() {
            old - new
        } else {
            new - old
        }
    };
    values
        .enumerate()
        .filter_map(|(i, v)| v.map(|v| (i, v)))
        .fold(None, |best: Option<(usize, f64)>, (i, v)| match best {
            Some((_, b)) if gain(v, b) <= RANK_TIE => best,
            _ => Some((i, v)),
        })
        .map(|(i, _)| i)
}

/// What a ranking map draws from the rows kept: each candidate's best value
/// over the rows that use it, the rows' members as point indices, and the
/// segments of the best `top_pairs` distinct candidate sets.
pub(super) struct Ranked {
    /// Per point, its best value of the term over the rows that use it.
    pub values: Vec<Option<f64>>,
    /// The first row's members: the ringed candidates.
    pub best: Vec<usize>,
    /// Consecutive arms' candidates of the best distinct sets.
    pub segments: Vec<(usize, usize)>,
}

impl Ranked {
    /// The rows, best first, as their candidate ids (one per arm) and value
    /// of `term`, over `ids` (the scenario's candidates, in order).
    pub(super) fn of<'a>(
        ids: impl Iterator<Item = &'a str>,
        rows: impl Iterator<Item = (&'a [String], Option<f64>)>,
        term: Term,
        top_pairs: usize,
    ) -> Result<Self, MapError> {
        let ids: Vec<&str> = ids.collect();
        let index: HashMap<&str, usize> = ids.iter().enumerate().map(|(i, &id)| (id, i)).collect();
        let mut values: Vec<Option<f64>> = vec![None; ids.len()];
        let mut best = None;
        let mut seen: Vec<Vec<usize>> = Vec::new();
        let mut segments = Vec::new();
        for (row, value) in rows {
            let members = row
                .iter()
                .map(|id| {
                    index
                        .get(id.as_str())
                        .copied()
                        .ok_or_else(|| MapError::UnknownCandidate { id: id.clone() })
                })
                .collect::<Result<Vec<usize>, MapError>>()?;
            if let Some(value) = value {
                for &m in &members {
                    let v = &mut values[m];
                    *v = Some(v.map_or(value, |old: f64| term.better(old, value)));
                }
            }
            if seen.len() < top_pairs {
                let mut set = members.clone();
                set.sort_unstable();
                if !seen.contains(&set) {
                    seen.push(set);
                    segments.extend(members.windows(2).map(|w| (w[0], w[1])));
                }
            }
            best.get_or_insert(members);
        }
        Ok(Self {
            values,
            best: best.unwrap_or_default(),
            segments,
        })
    }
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
            best: best_value(points.iter().map(|p| p.value), term)
                .into_iter()
                .collect(),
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
        let kept = |row: &&RankOut| {
            let on = |wanted: WireBranch| row.branches.iter().all(|&b| b == wanted);
            match branch {
                BranchChoice::Best => true,
                BranchChoice::Positive => on(WireBranch::Positive),
                BranchChoice::Negative => on(WireBranch::Negative),
            }
        };
        let rows = answer.ranking.iter().filter(kept).map(|row| {
            let scores = [row.mag, row.c, row.d, row.r];
            (
                &row.ids[..],
                row_value(term, scores, &row.peak_torque_ratio),
            )
        });
        let cands = scenario.candidates();
        let ranked = Ranked::of(cands.iter().map(|c| c.id()), rows, term, top_pairs)?;
        let points = cands
            .iter()
            .zip(ranked.values)
            .map(|(c, value)| MapPoint {
                id: c.id().to_owned(),
                point: c.point_in_object(),
                value,
            })
            .collect();
        let (outline, holes) = shape(scenario);
        let which = match branch {
            BranchChoice::Best => String::new(),
            other => format!(", every arm on the {other} branch"),
        };
        Ok(Self {
            outline,
            holes,
            best: ranked.best,
            points,
            segments: ranked.segments,
            title: format!(
                "Object Grasping Map: {} of arms {}, each candidate's best configuration{which}",
                term.label(),
                answer.arms.join(" + "),
            ),
            label: term.label().to_owned(),
        })
    }
}
