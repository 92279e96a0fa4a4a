//! Validated work to answers: the one code path that the command line, the
//! HTTP handlers and the job workers share, so they give the same bits.

use std::sync::atomic::AtomicBool;

use super::answer::{EvaluateResponse, RankingResponse};
use crate::compute::Pool;
use crate::engine::cooperate::Sweep;
use crate::engine::model::Scenario;
use crate::engine::Error;

/// The one-arm answer for arm `arm` of `scenario`.
pub fn evaluate(pool: &Pool, scenario: &Scenario, arm: usize) -> EvaluateResponse {
    EvaluateResponse::new(scenario, arm, &pool.evaluate(scenario, arm))
}

/// The ranking of the cooperation of `arms` (scenario indices), the best
/// `top` rows. Polls `stop` between chunks; reports configurations done.
pub fn rank(
    pool: &Pool,
    scenario: &Scenario,
    arms: &[usize],
    top: usize,
    stop: &AtomicBool,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<RankingResponse, Error> {
    let sweep = Sweep::new(pool.prepare(scenario, arms))?;
    let partial = pool.sweep(&sweep, top, stop, progress)?;
    let (evaluated, feasible) = (partial.evaluated, partial.feasible);
    let rows = partial.into_ranking();
    Ok(RankingResponse::new(
        &sweep, arms, evaluated, feasible, &rows,
    ))
}

/// The size of a request before it runs: arm configurations to follow
/// (each costs one pass over the samples) and configurations to score.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Cost {
    /// Arm configurations × samples: the work of following them.
    pub samples: u64,
    /// Configurations of the set.
    pub configurations: u64,
}

impl Cost {
    /// The cost of a set of `arms` slots over `scenario`, or `None` when it
    /// does not fit in 64 bits.
    pub fn of(scenario: &Scenario, slots: usize) -> Option<Self> {
        let k = scenario.candidates().len() as u64;
        let nb = scenario.settings().branches.len() as u64;
        let t = scenario.trajectory().samples() as u64;
        let samples = (slots as u64)
            .checked_mul(k)?
            .checked_mul(nb)?
            .checked_mul(t)?;
        let assignments = crate::engine::cooperate::assignment_count(k as usize, slots)?;
        let configurations = assignments.checked_mul(nb.checked_pow(slots as u32)?)?;
        Some(Self {
            samples,
            configurations,
        })
    }
}
