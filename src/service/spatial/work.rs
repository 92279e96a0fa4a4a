//! Validated spatial work to answers: the one path of the command line, the
//! HTTP handlers and the job workers for a spatial scenario, as
//! [`crate::service::work`] is for a planar one.
//!
//! A set is prepared once ([`prepare`]: every IK solution at t0 of each
//! arm at each candidate, each followed along the task, then the
//! participation pass), on the CPU pool, polling the stop flag; an
//! evaluation then scores it, a ranking sweeps it in chunks.

use std::sync::atomic::AtomicBool;

use nalgebra::IsometryMatrix3;

use super::answer::{
    SeriesLimitsOut, SpatialEvaluateResponse, SpatialRankingResponse, SpatialSeriesOut,
};
use crate::service::answer::WireReason;
use crate::service::scenario::spatial::SpatialScenario;
use crate::service::scenario::FieldError;
use crate::service::scenario::{Form, SpatialEvaluateWork, SpatialPairsWork};
use crate::service::work::Cost;
use graspmap_engine::assignment;
use graspmap_engine::compute::{Pool, Prepared};
use graspmap_engine::cooperate::Partial;
use graspmap_engine::spatial::evaluate::evaluation;
use graspmap_engine::spatial::ik::MAX_SOLUTIONS;
use graspmap_engine::spatial::plan::{Configuration, SetSpec, SpatialArm};
use graspmap_engine::spatial::set::SpatialSet;
use graspmap_engine::spatial::sweep::SpatialSweep;
use graspmap_engine::track::Infeasible;
use graspmap_engine::Error;

/// How far a spatial request is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Progress {
    /// Preparing the set: each (arm, candidate) solved and followed, then
    /// each settled ([`Prepared`]).
    Preparing(Prepared),
    /// Sweeping: configurations scored of those in the set.
    Sweeping {
        /// Configurations scored so far.
        done: u64,
        /// Configurations in the set (known once the IK has run).
        total: u64,
    },
}

/// What a spatial set borrows from, owned: the engine's arms of the
/// evaluated slots and the candidates' contact frames.
#[derive(Debug, Clone)]
pub struct Parts {
    arms: Vec<SpatialArm>,
    candidates: Vec<IsometryMatrix3<f64>>,
}

impl Parts {
    /// The parts of the set of the arms `arms` (scenario indices) of `scenario`.
    pub fn new(scenario: &SpatialScenario, arms: &[usize]) -> Self {
        Self {
            arms: arms
                .iter()
                .map(|&a| {
                    let arm = &scenario.arms[a];
                    SpatialArm {
                        chain: arm.chain.clone(),
                        branch_joints: arm.branch_signs.clone(),
                        branches: arm.branches.clone(),
                    }
                })
                .collect(),
            candidates: scenario
                .candidates
                .iter()
                .map(|c| c.object_from_contact)
                .collect(),
        }
    }

    /// The arm slots, as [`Parts::spec`] takes them.
    pub fn slots(&self) -> Vec<&SpatialArm> {
        self.arms.iter().collect()
    }

    /// The set's specification: `slots` are [`Parts::slots`].
    pub fn spec<'a>(
        &'a self,
        scenario: &'a SpatialScenario,
        slots: &'a [&'a SpatialArm],
    ) -> SetSpec<'a> {
        let s = &scenario.settings;
        SetSpec {
            arms: slots,
            candidates: &self.candidates,
            object: scenario.object.body,
            trajectory: &scenario.trajectory,
            gravity: s.gravity,
            power: s.power,
            angular_rates: s.angular_rates,
            limits: s.limits,
            weights: s.weights,
            normalization: s.normalization,
            dexterity: s.dexterity,
            length_scale: s.length_scale,
        }
    }
}

/// Prepares the set of the arms `arms` (scenario indices) of `scenario` on
/// `pool` and hands it to `then`. Polls `stop` and reports each step of
/// the preparation.
pub fn prepare<T>(
    pool: &Pool,
    scenario: &SpatialScenario,
    arms: &[usize],
    stop: &AtomicBool,
    progress: &(dyn Fn(Prepared) + Sync),
    then: impl FnOnce(SpatialSet<'_>) -> T,
) -> Result<T, Error> {
    let parts = Parts::new(scenario, arms);
    let slots = parts.slots();
    let set = pool.prepare_spatial(parts.spec(scenario, &slots), stop, progress)?;
    Ok(then(set))
}

/// The one-arm answer for arm `arm` of `scenario` (without warnings), with
/// the Pareto front when `pareto` is set. Polls `stop` and reports the
/// preparation's steps.
pub fn evaluate(
    pool: &Pool,
    scenario: &SpatialScenario,
    arm: usize,
    pareto: bool,
    stop: &AtomicBool,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<SpatialEvaluateResponse, Error> {
    let steps = |p| progress(Progress::Preparing(p));
    prepare(pool, scenario, &[arm], stop, &steps, |set| {
        SpatialEvaluateResponse::new(scenario, arm, &evaluation(&set), pareto)
    })
}

/// The ranking of the cooperation of the arms `arms` (scenario indices) of
/// `scenario` (without warnings), with the Pareto front when `pareto` is
/// set. `keep` says how many rows to keep, or refuses, from the set's count
/// of configurations: known once the IK has run, before the sweep. Polls
/// `stop` (per (arm, candidate), then per chunk) and reports progress.
pub fn rank<E: From<Error>>(
    pool: &Pool,
    scenario: &SpatialScenario,
    arms: &[usize],
    pareto: bool,
    keep: impl FnOnce(u64) -> Result<usize, E>,
    stop: &AtomicBool,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<SpatialRankingResponse, E> {
    let steps = |p| progress(Progress::Preparing(p));
    prepare(pool, scenario, arms, stop, &steps, |set| {
        let sweep = SpatialSweep::new(set)?;
        let total = sweep.evaluated();
        let top = keep(total)?;
        let empty = if pareto {
            Partial::with_pareto(top)
        } else {
            Partial::new(top)
        };
        let swept = |done| progress(Progress::Sweeping { done, total });
        let partial = pool.sweep_into(&sweep, &empty, stop, &swept)?;
        let counts = (partial.evaluated, partial.feasible);
        let (rows, front) = partial.into_ranking_and_front();
        Ok(SpatialRankingResponse::new(
            scenario,
            arms,
            &sweep,
            counts,
            &rows,
            front.as_deref(),
        ))
    })?
}

/// Why a spatial evaluation gave no answer.
#[derive(Debug, Clone, PartialEq)]
pub enum Unanswered {
    /// The engine's refusal (cancelled).
    Engine(Error),
    /// A requested `series` names a solution the candidate does not list,
    /// which is known once the IK has run: each at its pointer.
    Invalid(Vec<FieldError>),
}

impl SpatialEvaluateWork {
    /// The answer to this validated request: the body of `POST
    /// /v1/evaluate` for a spatial scenario, which `graspmap evaluate`
    /// prints too (with its time series when asked for). Polls `stop` and
    /// reports the preparation's steps.
    pub fn answer(
        &self,
        pool: &Pool,
        stop: &AtomicBool,
        progress: &(dyn Fn(Progress) + Sync),
    ) -> Result<SpatialEvaluateResponse, Unanswered> {
        let steps = |p| progress(Progress::Preparing(p));
        prepare(pool, &self.scenario, &[self.arm], stop, &steps, |set| {
            let series = self.series(&set, "/series")?;
            let ev = evaluation(&set);
            let mut answer =
                SpatialEvaluateResponse::new(&self.scenario, self.arm, &ev, self.pareto);
            answer.series = (!self.series.is_empty()).then_some(series);
            Ok(answer.warned(&self.warnings, ""))
        })
        .map_err(Unanswered::Engine)?
        .map_err(Unanswered::Invalid)
    }

    /// The requested series of the prepared one-arm `set`, or, at
    /// `{pointer}/i/solution`, each that names a solution its candidate
    /// does not list (with the numbers it lists, or why it lists none).
    fn series(
        &self,
        set: &SpatialSet<'_>,
        pointer: &str,
    ) -> Result<Vec<SpatialSeriesOut>, Vec<FieldError>> {
        let arm = &self.scenario.arms[self.arm];
        let limits = SeriesLimitsOut::new(arm, self.scenario.settings.limits);
        let mut out = Vec::with_capacity(self.series.len());
        let mut errors = vec![];
        for (i, &(cand, number)) in self.series.iter().enumerate() {
            let id = &self.scenario.candidates[cand].id;
            let listed = set.listed(0, cand);
            match listed.iter().position(|c| c.number == number) {
                Some(p) => out.push(SpatialSeriesOut::new(
                    id,
                    &listed[p],
                    set.series(cand, p),
                    limits.clone(),
                )),
                None => errors.push(FieldError {
                    pointer: format!("{pointer}/{i}/solution"),
                    detail: unlisted(id, number, listed, set.unlisted(0, cand)),
                }),
            }
        }
        if errors.is_empty() {
            Ok(out)
        } else {
            Err(errors)
        }
    }
}

/// Why candidate `id` has no listed solution `number`, naming what it has.
fn unlisted(id: &str, number: usize, listed: &[Configuration], none: Option<Infeasible>) -> String {
    let what = match none {
        Some(why) => format!(
            "it has no solution at t0 ({})",
            WireReason::from(why.reason).as_str()
        ),
        None if listed.is_empty() => {
            "its solutions all lie on branches the arm's `branches` does not request".to_owned()
        }
        None => {
            let numbers: Vec<String> = listed.iter().map(|c| c.number.to_string()).collect();
            format!(
                "its listed solutions (on the requested branches) are {}",
                numbers.join(", ")
            )
        }
    };
    format!("names no solution listed for candidate {id:?} (got {number}): {what}")
}

impl SpatialPairsWork {
    /// The answer to this validated request: the body of `POST /v1/pairs`
    /// for a spatial scenario, which `graspmap pairs` prints too. Polls
    /// `stop` (per (arm, candidate), then per chunk) and reports progress.
    pub fn answer(
        &self,
        pool: &Pool,
        stop: &AtomicBool,
        progress: &(dyn Fn(Progress) + Sync),
    ) -> Result<SpatialRankingResponse, Error> {
        let keep = |_| Ok::<_, Error>(self.top);
        rank(
            pool,
            &self.scenario,
            &self.arms,
            self.pareto,
            keep,
            stop,
            progress,
        )
        .map(|answer| answer.warned(&self.warnings, ""))
    }
}

impl Cost {
    /// The cost of a set of `slots` arms over the spatial `scenario` before
    /// its IK has run: each arm counted with [`MAX_SOLUTIONS`] (16, the
    /// most a 6-DOF arm has) solutions at each candidate. `None` when it
    /// does not fit in 64 bits.
    pub fn of_spatial(scenario: &SpatialScenario, slots: usize) -> Option<Self> {
        let k = scenario.candidates.len() as u64;
        let most = MAX_SOLUTIONS as u64;
        let t = scenario.trajectory.samples as u64;
        let samples = (slots as u64)
            .checked_mul(k)?
            .checked_mul(most)?
            .checked_mul(t)?;
        let assignments = assignment::count(k as usize, slots)?;
        let configurations = assignments.checked_mul(most.checked_pow(slots as u32)?)?;
        Some(Self {
            samples,
            configurations,
            form: Form::Spatial,
        })
    }
}
