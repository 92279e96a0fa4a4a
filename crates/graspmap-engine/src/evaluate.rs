//! One arm (docs/model.md §4, branch selection): every candidate × requested branch,
//! the best branch per candidate, the best configuration, the recommended
//! branch and a per-branch summary.

use super::cooperate::{Partial, Row, RANK_TIE};
use super::mag::{ConfigSet, Scores};
use super::model::Branch;
use super::track::Infeasible;

/// One candidate's result.
#[derive(Debug, Clone, PartialEq)]
pub struct CandidateResult {
    /// Per requested branch (canonical order): scores, or why infeasible.
    pub branches: Vec<(Branch, Result<Scores, Infeasible>)>,
    /// The feasible branch with the higher `mag` (positive on a tie).
    pub best_branch: Option<Branch>,
}

/// The best configuration of the evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Best {
    /// The candidate's index in the scenario.
    pub candidate: usize,
    /// The IK branch.
    pub branch: Branch,
    /// Its index and terms.
    pub scores: Scores,
}

/// The candidates feasible on one branch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BranchSummary {
    /// The IK branch.
    pub branch: Branch,
    /// How many candidates are feasible on it.
    pub feasible: usize,
    /// Mean `mag` over them (`None` when there are none).
    pub mean_mag: Option<f64>,
    /// The largest `mag` among them (`None` when there are none).
    pub best_mag: Option<f64>,
}

/// The answer for one arm.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// Per candidate, in the scenario's order.
    pub results: Vec<CandidateResult>,
    /// The feasible configuration with the highest `mag` (`None` when none
    /// is feasible).
    pub best: Option<Best>,
    /// The branch with the higher mean `mag` over the candidates feasible on
    /// every requested branch (positive on a tie; `None` without such a
    /// candidate).
    pub recommended_branch: Option<Branch>,
    /// Per requested branch.
    pub branch_summary: Vec<BranchSummary>,
    /// The feasible configurations no other dominates on `(c, d, r)`,
    /// ordered as a ranking (`mag` descending).
    pub pareto: Vec<Best>,
}

/// `a` beats `b` by more than the tie tolerance.
fn beats(a: f64, b: f64) -> bool {
    a - b > RANK_TIE
}

/// The evaluation of a one-slot set.
pub fn evaluation(set: &ConfigSet) -> Evaluation {
    let branches = set.branches().to_vec();
    let k = set.scenario.candidates.len();
    let mut ranking = Partial::with_pareto(1);
    let mut results = Vec::with_capacity(k);
    for cand in 0..k {
        let grasp = set.grasp(&[cand]);
        let mut per_branch = Vec::with_capacity(branches.len());
        let mut best_branch: Option<(Branch, f64)> = None;
        for (b, &branch) in branches.iter().enumerate() {
            let outcome = set.score(&[cand], &[b], &grasp);
            if let Ok(s) = outcome {
                ranking.push(Row {
                    scores: s,
                    assignment: cand as u64,
                    combo: b as u32,
                });
                if best_branch.is_none_or(|(_, m)| beats(s.mag, m)) {
                    best_branch = Some((branch, s.mag));
                }
            }
            per_branch.push((branch, outcome));
        }
        results.push(CandidateResult {
            branches: per_branch,
            best_branch: best_branch.map(|(b, _)| b),
        });
    }
    let as_best = |row: &Row| Best {
        candidate: row.assignment as usize,
        branch: branches[row.combo as usize],
        scores: row.scores,
    };
    let (top, front) = ranking.into_ranking_and_front();
    let best = top.first().map(as_best);
    let pareto = front.unwrap_or_default().iter().map(as_best).collect();
    let branch_summary = branches
        .iter()
        .enumerate()
        .map(|(b, &branch)| {
            let mags: Vec<f64> = results
                .iter()
                .filter_map(|r| r.branches[b].1.ok().map(|s| s.mag))
                .collect();
            BranchSummary {
                branch,
                feasible: mags.len(),
                mean_mag: mean(&mags),
                best_mag: mags.iter().copied().reduce(f64::max),
            }
        })
        .collect();
    Evaluation {
        recommended_branch: recommended(&results, &branches),
        results,
        best,
        branch_summary,
        pareto,
    }
}

fn mean(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// docs/model.md §4: compare the branches' mean `mag` over the candidates feasible on
/// every requested branch.
fn recommended(results: &[CandidateResult], branches: &[Branch]) -> Option<Branch> {
    let everywhere: Vec<&CandidateResult> = results
        .iter()
        .filter(|r| r.branches.iter().all(|(_, o)| o.is_ok()))
        .collect();
    let mut best: Option<(Branch, f64)> = None;
    for (b, &branch) in branches.iter().enumerate() {
        let mags: Vec<f64> = everywhere
            .iter()
            .filter_map(|r| r.branches[b].1.ok().map(|s| s.mag))
            .collect();
        let m = mean(&mags)?;
        if best.is_none_or(|(_, bm)| beats(m, bm)) {
            best = Some((branch, m));
        }
    }
    best.map(|(b, _)| b)
}
