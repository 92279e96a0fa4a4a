//! Validated work to answers: the one code path that the command line, the
//! HTTP handlers and the job workers share, so they give the same bits.

use std::sync::atomic::AtomicBool;

use super::answer::{arm_peaks, EvaluateResponse, ParetoOut, RankingResponse, SeriesOut};
use super::scenario::{EvaluateWork, Form, Pair, PairsWork};
use graspmap_engine::compute::Pool;
use graspmap_engine::cooperate::{Partial, Sweep};
use graspmap_engine::evaluate::evaluation;
use graspmap_engine::model::{Branch, Scenario};
use graspmap_engine::Error;

/// The one-arm answer for arm `arm` of `scenario`.
pub fn evaluate(pool: &Pool, scenario: &Scenario, arm: usize) -> EvaluateResponse {
    evaluate_with(pool, scenario, arm, &Extras::default())
}

/// What an answer adds on request.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Extras {
    /// The Pareto front on `(c, d, r)`.
    pub pareto: bool,
    /// The time series of these one-arm configurations (candidate, branch).
    pub series: Vec<(usize, Branch)>,
}

/// The one-arm answer with the requested extras.
pub fn evaluate_with(
    pool: &Pool,
    scenario: &Scenario,
    arm: usize,
    extras: &Extras,
) -> EvaluateResponse {
    let never = AtomicBool::new(false);
    evaluate_until(pool, scenario, arm, extras, &never)
        .expect("a stop flag that is never raised does not stop")
}

/// As [`evaluate_with`], polling `stop` while the arm configurations are
/// followed (nearly all of the work): [`Error::Cancelled`] once it is raised.
pub fn evaluate_until(
    pool: &Pool,
    scenario: &Scenario,
    arm: usize,
    extras: &Extras,
    stop: &AtomicBool,
) -> Result<EvaluateResponse, Error> {
    let set = pool.prepare_until(scenario, &[arm], stop)?;
    let ev = evaluation(&set);
    let mut answer = EvaluateResponse::new(&set, arm, &ev);
    let cands = scenario.candidates();
    if extras.pareto {
        let front = ev.pareto.iter().map(|b| {
            let peaks = arm_peaks(&set, 0, b.candidate, b.branch);
            ParetoOut {
                id: cands[b.candidate].id().to_owned(),
                point: Pair::from(cands[b.candidate].point_in_object()),
                branch: b.branch.into(),
                mag: b.scores.mag,
                c: b.scores.c,
                d: b.scores.d,
                r: b.scores.r,
                peak_velocity_ratio: peaks.velocity,
                peak_torque_ratio: peaks.torque,
            }
        });
        answer.pareto = Some(front.collect());
    }
    if !extras.series.is_empty() {
        let branches = set.branches();
        let series = extras.series.iter().filter_map(|&(c, b)| {
            // Validation keeps b among the requested branches.
            let bi = branches.iter().position(|x| *x == b)?;
            Some(SeriesOut::new(cands[c].id(), b, set.series(c, bi)))
        });
        answer.series = Some(series.collect());
    }
    Ok(answer)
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
    rank_with(pool, scenario, arms, top, false, stop, progress)
}

/// As [`rank`], with the Pareto front when `pareto` is set.
pub fn rank_with(
    pool: &Pool,
    scenario: &Scenario,
    arms: &[usize],
    top: usize,
    pareto: bool,
    stop: &AtomicBool,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<RankingResponse, Error> {
    let sweep = Sweep::new(pool.prepare_until(scenario, arms, stop)?)?;
    let empty = if pareto {
        Partial::with_pareto(top)
    } else {
        Partial::new(top)
    };
    let partial = pool.sweep_into(&sweep, &empty, stop, progress)?;
    let (evaluated, feasible) = (partial.evaluated, partial.feasible);
    let (rows, front) = partial.into_ranking_and_front();
    let answer = RankingResponse::new(&sweep, arms, evaluated, feasible, &rows);
    Ok(match front {
        Some(front) => answer.with_pareto(&sweep, &front),
        None => answer,
    })
}

impl EvaluateWork {
    /// The answer to this validated request: the body of `POST /v1/evaluate`,
    /// which `graspmap evaluate` prints too (with its Pareto front and time
    /// series when asked for, and its warnings). Polls `stop` as
    /// [`evaluate_until`].
    pub fn answer(&self, pool: &Pool, stop: &AtomicBool) -> Result<EvaluateResponse, Error> {
        let extras = Extras {
            pareto: self.pareto,
            series: self.series.clone(),
        };
        evaluate_until(pool, &self.scenario, self.arm, &extras, stop)
            .map(|answer| answer.warned(&self.warnings, ""))
    }
}

impl PairsWork {
    /// The answer to this validated request: the body of `POST /v1/pairs`,
    /// which `graspmap pairs` prints too (with its Pareto front when asked
    /// for, and its warnings). Polls `stop` and reports progress as
    /// [`rank_with`].
    pub fn answer(
        &self,
        pool: &Pool,
        stop: &AtomicBool,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<RankingResponse, Error> {
        rank_with(
            pool,
            &self.scenario,
            &self.arms,
            self.top,
            self.pareto,
            stop,
            progress,
        )
        .map(|answer| answer.warned(&self.warnings, ""))
    }
}

/// The size of a request before it runs: arm configurations to follow
/// (each costs one pass over the samples) and configurations to score.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Cost {
    /// Arm configurations × samples: the work of following them.
    pub samples: u64,
    /// Configurations of the set.
    pub configurations: u64,
    /// The scenario's form, which says how arm configurations are counted.
    pub form: Form,
}

impl Cost {
    /// How [`Cost::samples`] is counted, for a message.
    pub fn samples_counted(&self) -> &'static str {
        match self.form {
            Form::Planar => "arms × candidates × branches × samples",
            Form::Spatial => {
                "arms × candidates × 16 solutions, the most a 6-DOF arm has, × samples"
            }
        }
    }

    /// How [`Cost::configurations`] is counted, for a message.
    pub fn configurations_counted(&self) -> &'static str {
        match self.form {
            Form::Planar => "assignments × branch combinations",
            Form::Spatial => "assignments × 16 solutions per arm",
        }
    }
}

impl Cost {
    /// The cost of a set of `arms` slots over `scenario`, or `None` when it
    /// does not fit in 64 bits.
    pub fn of(scenario: &Scenario, slots: usize) -> Option<Self> {
        let k = scenario.candidates().len() as u64;
        let nb = scenario.settings().branches().len() as u64;
        let t = scenario.trajectory().samples() as u64;
        let samples = (slots as u64)
            .checked_mul(k)?
            .checked_mul(nb)?
            .checked_mul(t)?;
        let assignments = graspmap_engine::assignment::count(k as usize, slots)?;
        let configurations = assignments.checked_mul(nb.checked_pow(slots as u32)?)?;
        Some(Self {
            samples,
            configurations,
            form: Form::Planar,
        })
    }
}
