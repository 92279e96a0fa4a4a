//! The bounded CPU pool that runs the engine's work in parallel: following
//! the arm configurations of a set (planar, or spatial with its IK), and the
//! chunks of a sweep (either kind, [`Chunked`]). Callers on an async runtime
//! bridge to it with a oneshot channel; nothing here blocks a runtime
//! thread.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use rayon::prelude::*;

use crate::cooperate::{Chunked, Partial};
use crate::mag::{ConfigSet, Plan};
use crate::model::Scenario;
use crate::participation::{Gram, Participation, Space};
use crate::spatial::plan::{self as spatial_plan, SetSpec};
use crate::spatial::set::SpatialSet;
use crate::Error;

/// Assignments per chunk are chosen so that a chunk holds about this many
/// configurations: large enough to amortise the scheduling, small enough to
/// cancel within milliseconds and to spread over the threads.
pub const CHUNK_CONFIGS: u64 = 1 << 15;

/// How far a preparation is ([`Pool::prepare_with`],
/// [`Pool::prepare_spatial`]): steps done of the steps to do, arm
/// configurations followed (planar) or (slot, candidate) pairs solved and
/// followed (spatial), and then (slot, candidate) pairs settled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Prepared {
    /// Steps done.
    pub done: u64,
    /// Steps in all.
    pub total: u64,
}

/// A fixed-size pool of CPU threads.
#[derive(Debug)]
pub struct Pool {
    pool: rayon::ThreadPool,
}

impl Pool {
    /// A pool of `threads` threads (0: one per core).
    pub fn new(threads: usize) -> Result<Self, rayon::ThreadPoolBuildError> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|i| format!("graspmap-cpu-{i}"))
            .build()?;
        Ok(Self { pool })
    }

    /// The number of threads.
    pub fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    /// Runs `job` on one of the pool's threads and returns at once. The job's
    /// own parallel work (`prepare`, `sweep_into`) then stays on this pool. A
    /// panic in `job` aborts the process (rayon's rule): catch it inside.
    pub fn spawn(&self, job: impl FnOnce() + Send + 'static) {
        self.pool.spawn(job);
    }

    /// Follows every arm configuration of the set in parallel and normalises.
    pub fn prepare<'s>(&self, scenario: &'s Scenario, arms: &[usize]) -> ConfigSet<'s> {
        let never = AtomicBool::new(false);
        self.prepare_until(scenario, arms, &never)
            .expect("a stop flag that is never raised does not stop")
    }

    /// As [`Pool::prepare`], polling `stop` before each arm configuration
    /// and each (slot, candidate) of the participation pass: a caller that
    /// has gone leaves the pool within one configuration's pass over the
    /// samples.
    pub fn prepare_until<'s>(
        &self,
        scenario: &'s Scenario,
        arms: &[usize],
        stop: &AtomicBool,
    ) -> Result<ConfigSet<'s>, Error> {
        self.prepare_with(scenario, arms, stop, &|_| {})
    }

    /// As [`Pool::prepare_until`], calling `progress` (from any pool thread)
    /// after each step: each arm configuration followed, then each (slot,
    /// candidate) whose participation is settled ([`crate::participation`]).
    pub fn prepare_with<'s>(
        &self,
        scenario: &'s Scenario,
        arms: &[usize],
        stop: &AtomicBool,
        progress: &(dyn Fn(Prepared) + Sync),
    ) -> Result<ConfigSet<'s>, Error> {
        let plan = Plan::new(scenario, arms);
        let pairs = plan.slots() * scenario.candidates().len();
        let total = (plan.len() + pairs) as u64;
        let done = AtomicU64::new(0);
        let step = || {
            let done = done.fetch_add(1, Ordering::Relaxed) + 1;
            progress(Prepared { done, total });
        };
        let tracks = self.pool.install(|| {
            (0..plan.len())
                .into_par_iter()
                .map(|i| {
                    if stop.load(Ordering::Relaxed) {
                        return Err(Error::Cancelled);
                    }
                    let track = plan.follow(i);
                    step();
                    Ok(track)
                })
                .collect::<Result<Vec<_>, _>>()
        })?;
        let part = plan.participation(&tracks);
        let factors = self.factors(&part, scenario.candidates().len(), stop, &step)?;
        Ok(ConfigSet::from_parts(plan, tracks, factors))
    }

    /// Every (slot, candidate) pair's participation factor in parallel,
    /// calling `step` after each.
    fn factors<const D: usize>(
        &self,
        part: &Participation<D>,
        k: usize,
        stop: &AtomicBool,
        step: &(dyn Fn() + Sync),
    ) -> Result<Vec<Option<f64>>, Error>
    where
        Space<D>: Gram<D>,
    {
        self.pool.install(|| {
            (0..part.len())
                .into_par_iter()
                .map(|i| {
                    let factor = part.factor(i / k, i % k, stop);
                    step();
                    factor
                })
                .collect::<Result<Vec<_>, _>>()
        })
    }

    /// Prepares the spatial set `spec` in parallel: every IK solution at t0
    /// of each (slot, candidate), each followed along the task, then the
    /// participation pass; and normalises. Polls `stop` before each (slot,
    /// candidate) of both passes (the IK search polls it within) and calls
    /// `progress` (from any pool thread) after each: `2 n k` steps.
    pub fn prepare_spatial<'a>(
        &self,
        spec: SetSpec<'a>,
        stop: &AtomicBool,
        progress: &(dyn Fn(Prepared) + Sync),
    ) -> Result<SpatialSet<'a>, Error> {
        let k = spec.candidates.len();
        let pairs = spec.arms.len() * k;
        let total = 2 * pairs as u64;
        let done = AtomicU64::new(0);
        let step = || {
            let done = done.fetch_add(1, Ordering::Relaxed) + 1;
            progress(Prepared { done, total });
        };
        let cells = self
            .pool
            .install(|| spatial_plan::prepare(&spec, stop, &step))?;
        let part = SpatialSet::participation(&spec, &cells);
        let factors = self.factors(&part, k, stop, &step)?;
        Ok(SpatialSet::from_parts(spec, cells, factors))
    }

    /// The number of assignments per chunk for `sweep`.
    pub fn chunk_len<S: Chunked>(sweep: &S) -> u64 {
        (CHUNK_CONFIGS / sweep.configurations_per_assignment().max(1)).max(1)
    }

    /// The whole sweep, chunks in parallel, each chunk filling a copy of
    /// `empty` (which says what to keep: the top rows, and the Pareto front
    /// when asked for). Polls `stop` before each chunk and calls `progress`
    /// with the configurations done so far (from any pool thread).
    pub fn sweep_into<S: Chunked>(
        &self,
        sweep: &S,
        empty: &Partial,
        stop: &AtomicBool,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<Partial, Error> {
        let done = AtomicU64::new(0);
        let len = Self::chunk_len(sweep);
        let ranges: Vec<_> = crate::assignment::ranges(sweep.assignments(), len).collect();
        let merged = self.pool.install(|| {
            ranges
                .into_par_iter()
                .map(|range| {
                    if stop.load(Ordering::Relaxed) {
                        return Err(Error::Cancelled);
                    }
                    let part = sweep.fill(range, empty.empty_like());
                    progress(done.fetch_add(part.evaluated, Ordering::Relaxed) + part.evaluated);
                    Ok(part)
                })
                .try_reduce(|| empty.empty_like(), |a, b| Ok(a.merge(b)))
        })?;
        Ok(merged)
    }

    /// The assignments in `range` of `sweep` (a job's chunk), in engine
    /// chunks in parallel, each filling a copy of `empty`; polls `stop`
    /// before each engine chunk, so a cancelled job leaves within
    /// milliseconds.
    pub fn sweep_range_into<S: Chunked>(
        &self,
        sweep: &S,
        range: std::ops::Range<u64>,
        empty: &Partial,
        stop: &AtomicBool,
    ) -> Result<Partial, Error> {
        let len = Self::chunk_len(sweep);
        let ranges: Vec<_> = (range.start..range.end)
            .step_by(usize::try_from(len).unwrap_or(usize::MAX))
            .map(|start| start..(start + len).min(range.end))
            .collect();
        self.pool.install(|| {
            ranges
                .into_par_iter()
                .map(|r| {
                    if stop.load(Ordering::Relaxed) {
                        return Err(Error::Cancelled);
                    }
                    Ok(sweep.fill(r, empty.empty_like()))
                })
                .try_reduce(|| empty.empty_like(), |a, b| Ok(a.merge(b)))
        })
    }
}
