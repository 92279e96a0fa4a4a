//! One spatial arm (docs/model.md §4's branch selection with solutions and labels):
//! every candidate × listed solution with its scores or reason, the best
//! solution and the best branch per candidate, the best configuration, the
//! recommended branch and a per-label summary.
//!
//! A candidate's branch (label) is feasible when one of its listed
//! solutions is, and its `mag` is the largest of theirs. Ties (within
//! [`RANK_TIE`]) go to the lower solution number, to the label that sorts
//! first in code-point order (`"++" < "+-" < "-+" < "--"`), and, for the
//! overall best, to the earlier candidate and then the lower solution
//! number. The labels summarised are the arm's requested ones (sorted), or
//! every label that occurs among its solutions when it requests none; a
//! requested label that never occurs has no feasible candidate.

use super::kinematics::Joints;
use super::set::SpatialSet;
use crate::cooperate::{Partial, Row, RANK_TIE};
use crate::mag::Scores;
use crate::track::{Infeasible, Peaks};

/// A feasible solution's scores and actuator peaks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scored {
    /// `mag`, `c`, `d`, `r` (dimensionless, in `[0, 1]`).
    pub scores: Scores,
    /// The peak velocity and torque ratios (dimensionless).
    pub peaks: Peaks,
}

/// One listed solution's result.
#[derive(Debug, Clone, PartialEq)]
pub struct SolutionResult {
    /// Its number in the full order of the candidate's solutions.
    pub number: usize,
    /// Its branch label.
    pub branch: String,
    /// Its representative at t0 (rad, m), active joints in chain order.
    pub q0: Joints,
    /// Its scores, or why it is infeasible (the reason and the time, s).
    pub outcome: Result<Scored, Infeasible>,
}

/// One candidate's result.
#[derive(Debug, Clone, PartialEq)]
pub struct CandidateResult {
    /// The solutions on the requested branches, in number order (none when
    /// the candidate has no solution at t0, or only on other branches).
    pub solutions: Vec<SolutionResult>,
    /// Why there is no solution at t0 (`unreachable` or `singular`).
    pub unlisted: Option<Infeasible>,
    /// The number of the feasible solution with the highest `mag`.
    pub best_solution: Option<usize>,
    /// The feasible label with the highest `mag`.
    pub best_branch: Option<String>,
}

/// A configuration of the evaluation: candidate and solution.
#[derive(Debug, Clone, PartialEq)]
pub struct Best {
    /// The candidate's index in the set.
    pub candidate: usize,
    /// The solution's number.
    pub solution: usize,
    /// The solution's branch label.
    pub branch: String,
    /// Its scores.
    pub scores: Scores,
}

/// The candidates feasible on one label.
#[derive(Debug, Clone, PartialEq)]
pub struct BranchSummary {
    /// The label.
    pub branch: String,
    /// How many candidates are feasible on it.
    pub feasible: usize,
    /// Mean of the label's `mag` over them (`None` when there are none).
    pub mean_mag: Option<f64>,
    /// The largest of them (`None` when there are none).
    pub best_mag: Option<f64>,
}

/// The answer for one spatial arm.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// Per candidate, in the set's order.
    pub results: Vec<CandidateResult>,
    /// The best feasible configuration (`None` when none is feasible).
    pub best: Option<Best>,
    /// The label with the higher mean `mag` over the candidates feasible on
    /// every summarised label (`None` without such a candidate).
    pub recommended_branch: Option<String>,
    /// Per summarised label, in code-point order.
    pub branch_summary: Vec<BranchSummary>,
    /// The feasible configurations no other dominates on `(c, d, r)`,
    /// ordered as a ranking.
    pub pareto: Vec<Best>,
}

/// `a` beats `b` by more than the tie tolerance.
fn beats(a: f64, b: f64) -> bool {
    a - b > RANK_TIE
}

/// The first of `(key, value)` in order whose value no later one beats.
fn first_best<K>(items: impl IntoIterator<Item = (K, f64)>) -> Option<(K, f64)> {
    let mut best: Option<(K, f64)> = None;
    for (key, v) in items {
        if best.as_ref().is_none_or(|(_, b)| beats(v, *b)) {
            best = Some((key, v));
        }
    }
    best
}

fn mean(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// The evaluation of a one-slot spatial set.
pub fn evaluation(set: &SpatialSet) -> Evaluation {
    let k = set.candidates();
    let labels = labels(set);
    let mut ranking = Partial::with_pareto(1);
    let mut results = Vec::with_capacity(k);
    // Per candidate, each label's mag (None: not feasible on it).
    let mut label_mags: Vec<Vec<Option<f64>>> = Vec::with_capacity(k);
    for cand in 0..k {
        let grasp = set.grasp(&[cand]);
        let listed = set.listed(0, cand);
        let solutions: Vec<SolutionResult> = listed
            .iter()
            .enumerate()
            .map(|(position, conf)| {
                let outcome = set.score(&[cand], &[position], &grasp).map(|scores| {
                    ranking.push(Row {
                        scores,
                        assignment: cand as u64,
                        combo: position as u32,
                    });
                    Scored {
                        scores,
                        peaks: set.peaks(0, cand, position).unwrap_or_default(),
                    }
                });
                SolutionResult {
                    number: conf.number,
                    branch: conf.solution.branch.clone(),
                    q0: conf.solution.q0,
                    outcome,
                }
            })
            .collect();
        let feasible = || {
            solutions
                .iter()
                .filter_map(|s| Some((s, s.outcome.as_ref().ok()?.scores.mag)))
        };
        let best_solution = first_best(feasible().map(|(s, m)| (s.number, m))).map(|b| b.0);
        let mags: Vec<Option<f64>> = labels
            .iter()
            .map(|l| {
                feasible()
                    .filter(|(s, _)| &s.branch == l)
                    .map(|(_, m)| m)
                    .reduce(f64::max)
            })
            .collect();
        // Every listed label is among `labels` (the requested ones, or all).
        let best_branch = first_best(
            labels
                .iter()
                .zip(&mags)
                .filter_map(|(l, m)| Some((l, (*m)?))),
        )
        .map(|(l, _)| l.clone());
        results.push(CandidateResult {
            solutions,
            unlisted: set.unlisted(0, cand),
            best_solution,
            best_branch,
        });
        label_mags.push(mags);
    }
    let as_best = |row: &Row| {
        let conf = &set.listed(0, row.assignment as usize)[row.combo as usize];
        Best {
            candidate: row.assignment as usize,
            solution: conf.number,
            branch: conf.solution.branch.clone(),
            scores: row.scores,
        }
    };
    let (top, front) = ranking.into_ranking_and_front();
    let branch_summary = labels
        .iter()
        .enumerate()
        .map(|(l, label)| {
            let mags: Vec<f64> = label_mags.iter().filter_map(|m| m[l]).collect();
            BranchSummary {
                branch: label.clone(),
                feasible: mags.len(),
                mean_mag: mean(&mags),
                best_mag: mags.iter().copied().reduce(f64::max),
            }
        })
        .collect();
    // docs/model.md §4: the labels' mean mag over the candidates feasible on all.
    let everywhere: Vec<&Vec<Option<f64>>> = label_mags
        .iter()
        .filter(|m| m.iter().all(Option::is_some))
        .collect();
    let recommended_branch = first_best(labels.iter().enumerate().filter_map(|(l, label)| {
        let mags: Vec<f64> = everywhere.iter().filter_map(|m| m[l]).collect();
        Some((label, mean(&mags)?))
    }))
    .map(|(l, _)| l.clone());
    Evaluation {
        results,
        best: top.first().map(as_best),
        recommended_branch,
        branch_summary,
        pareto: front.unwrap_or_default().iter().map(as_best).collect(),
    }
}

/// The labels summarised, in code-point order: the arm's requested ones, or
/// every label among its listed solutions.
fn labels(set: &SpatialSet) -> Vec<String> {
    let mut labels: Vec<String> = match &set.spec().arms[0].branches {
        Some(requested) => requested.clone(),
        None => (0..set.candidates())
            .flat_map(|c| set.listed(0, c))
            .map(|s| s.solution.branch.clone())
            .collect(),
    };
    labels.sort();
    labels.dedup();
    labels
}
