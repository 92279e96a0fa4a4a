//! The workers and the reaper.
//!
//! A worker is a plain thread (it blocks on the CPU pool, never on the
//! async runtime's threads) that reaches the store through the runtime's
//! handle. It takes the oldest job with a pending chunk that no other local
//! worker holds, prepares it once (follows its arm configurations and
//! settles which take part, the progress shown in the job's view), then
//! claims, computes and completes its chunks one after another, each swept
//! on the whole CPU pool. A watcher on the runtime polls the job's status
//! meanwhile and renews the lease of the chunk held; a cancelled or deleted
//! job, a lost lease or a shutdown raises the stop flag that the
//! preparation and the sweep poll (per arm configuration, per engine chunk).
//! The worker that completes the last chunk merges the chunks' results and
//! stores the answer.
//!
//! The store may fail (a database restarting): a worker then backs off and
//! looks again, and a computed chunk's result, a release or a job's end is
//! retried until the store answers, so nothing accepted is lost. Other
//! replicas' announcements (PostgreSQL's `NOTIFY`) wake idle workers and
//! event streams here; the idle poll remains as the fallback.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use tokio::runtime::Handle;
use tokio::sync::broadcast::error::RecvError;
use uuid::Uuid;

use super::answer::Answer;
use super::store::{
    Claim, Completed, Failure, JobRecord, Lease, Outcome, Reaping, Signal, Store, StoreError,
    StoreFuture,
};
use super::{codec, count_time, now_ms, Jobs};
use crate::service::answer::RankingResponse;
use crate::service::job::{JobKind, JobRequest, JobTask, JobWork, SpatialJobWork};
use crate::service::scenario::{parse_json, Limits, SpatialEvaluateWork};
use crate::service::spatial::answer::SpatialRankingResponse;
use crate::service::spatial::work::{Parts, Progress};
use crate::service::work;
use graspmap_engine as engine;
use graspmap_engine::compute::Pool;
use graspmap_engine::cooperate::{Chunked, Partial, Sweep};
use graspmap_engine::spatial::sweep::SpatialSweep;
use graspmap_engine::Error as EngineError;

/// How often an idle worker looks for work without being woken (another
/// replica's jobs, leases returned by the reaper).
const IDLE_POLL: Duration = Duration::from_millis(500);

/// How often a running chunk's watcher polls its job's status: a cancelled
/// sweep stops within this and one engine chunk (milliseconds).
const STATUS_POLL: Duration = Duration::from_millis(200);

/// How often a preparation wakes the job's event streams with its progress.
const PREPARATION_EVENTS: Duration = Duration::from_millis(200);

/// The first and the longest wait before a failed store call is tried again.
const RETRY_FIRST: Duration = Duration::from_millis(100);
const RETRY_MAX: Duration = Duration::from_secs(2);

/// The running workers and reaper.
#[derive(Debug)]
pub struct Workers {
    threads: Vec<JoinHandle<()>>,
    reaper: tokio::task::JoinHandle<()>,
    signals: Option<tokio::task::JoinHandle<()>>,
    jobs: Arc<Jobs>,
}

/// Starts `jobs.settings().workers` workers on `pool`, and the reaper, on
/// the runtime of `handle`. `limits` are the scenario limits the requests
/// were accepted under.
pub fn start(jobs: Arc<Jobs>, pool: Arc<Pool>, limits: Limits, handle: Handle) -> Workers {
    let busy: Arc<Mutex<Vec<Uuid>>> = Arc::default();
    let threads = (0..jobs.settings().workers.max(1))
        .map(|i| {
            let worker = Worker {
                jobs: Arc::clone(&jobs),
                pool: Arc::clone(&pool),
                limits,
                handle: handle.clone(),
                busy: Arc::clone(&busy),
            };
            std::thread::Builder::new()
                .name(format!("graspmap-job-{i}"))
                .spawn(move || worker.run())
                .expect("a job worker thread starts")
        })
        .collect();
    let reaper = handle.spawn(reap(Arc::clone(&jobs)));
    let signals = jobs
        .store()
        .signals()
        .map(|receiver| handle.spawn(forward(Arc::clone(&jobs), receiver)));
    Workers {
        threads,
        reaper,
        signals,
        jobs,
    }
}

impl Workers {
    /// Stops the workers (their chunks go back to the queue) and the reaper,
    /// and waits for the threads.
    pub async fn stop(self) {
        self.jobs.stop();
        self.reaper.abort();
        if let Some(signals) = &self.signals {
            signals.abort();
        }
        let threads = self.threads;
        let joined = tokio::task::spawn_blocking(move || {
            for thread in threads {
                // A worker that panicked has nothing left to stop.
                let _ = thread.join();
            }
        })
        .await;
        if joined.is_err() {
            tracing::error!("a job worker did not stop cleanly");
        }
    }
}

/// Other processes' announcements: work wakes the idle workers, any change
/// the event streams.
async fn forward(jobs: Arc<Jobs>, mut signals: tokio::sync::broadcast::Receiver<Signal>) {
    loop {
        match signals.recv().await {
            // Missed some: there may be work.
            Ok(Signal::Work) | Err(RecvError::Lagged(_)) => {
                jobs.wake.notify_waiters();
                jobs.touch();
            }
            Ok(Signal::Change) => jobs.touch(),
            Err(RecvError::Closed) => break,
        }
    }
}

/// Reaper passes between two checks of the store ([`Jobs::check`]) while
/// it passes them: every four leases (a minute by default), as SQLite's
/// check reads the whole file; while it fails, every pass.
const CHECK_EVERY: u32 = 8;

/// Returns expired leases and removes old jobs, every half lease; checks
/// the store at start and every [`CHECK_EVERY`] passes.
async fn reap(jobs: Arc<Jobs>) {
    let every = (jobs.settings().lease / 2).max(Duration::from_millis(100));
    let mut tick = tokio::time::interval(every);
    let mut passes: u32 = 0;
    loop {
        tick.tick().await;
        if passes.is_multiple_of(CHECK_EVERY) || jobs.damage().is_some() {
            if let Err(error) = jobs.check().await {
                tracing::warn!(%error, "the job store's check failed");
            }
        }
        passes = passes.wrapping_add(1);
        let now = now_ms();
        let keep = i64::try_from(jobs.settings().retention.as_millis()).unwrap_or(i64::MAX);
        let pass = Reaping {
            now,
            max_attempts: jobs.settings().max_attempts,
            purge_before: now.saturating_sub(keep),
            retained: jobs.settings().retained,
        };
        match jobs.store().reap(pass).await {
            Ok(reaped) if reaped != Default::default() => {
                tracing::info!(?reaped, "reaper");
                jobs.touch();
            }
            Ok(_) => {}
            Err(error) => {
                jobs.note(&error);
                tracing::warn!(%error, "the reaper could not reach the job store");
            }
        }
    }
}

struct Worker {
    jobs: Arc<Jobs>,
    pool: Arc<Pool>,
    limits: Limits,
    handle: Handle,
    busy: Arc<Mutex<Vec<Uuid>>>,
}

/// Marks job `id` as held by the calling worker, unless another local
/// worker holds it: the check and the mark under one lock, so that two
/// workers that both read `busy` before either took the job do not both
/// prepare and run it. True when the caller now holds it (also when the
/// lock is poisoned: the store's leases still keep chunks apart).
fn hold(busy: &Mutex<Vec<Uuid>>, id: Uuid) -> bool {
    match busy.lock() {
        Ok(held) if held.contains(&id) => false,
        Ok(mut held) => {
            held.push(id);
            true
        }
        Err(_) => true,
    }
}

/// A job's whole answer from its stop flag: its text and the
/// configurations it scored, or `None` when the flag was raised.
type Whole<'a> = dyn Fn(&AtomicBool) -> Option<serde_json::Result<(String, u64)>> + Sync + 'a;

/// How a job's preparation ended.
enum Preparation<S> {
    /// Ready to sweep.
    Ready(S),
    /// Stopped by its flag: the job was cancelled or deleted, or the service
    /// is stopping.
    Stopped,
    /// It failed, and so did the job (already stored).
    Ended,
}

/// Why a job's run ended early.
enum Stop {
    /// The store failed: leave the job to the next attempt.
    Store(StoreError),
}

impl From<StoreError> for Stop {
    fn from(error: StoreError) -> Self {
        Stop::Store(error)
    }
}

impl Worker {
    fn run(self) {
        let mut wait = RETRY_FIRST;
        while !self.jobs.is_stopping() {
            let skip = self.busy.lock().map(|b| b.clone()).unwrap_or_default();
            match self.handle.block_on(self.jobs.store().next_job(skip)) {
                Ok(Some(job)) => {
                    let id = job.id;
                    if !hold(&self.busy, id) {
                        // Another worker here took it since `skip` was read:
                        // look again, past it.
                        continue;
                    }
                    let ran = self.run_job(&job);
                    if let Ok(mut busy) = self.busy.lock() {
                        busy.retain(|b| *b != id);
                    }
                    match ran {
                        Ok(()) => wait = RETRY_FIRST,
                        Err(Stop::Store(error)) => {
                            self.jobs.note(&error);
                            tracing::warn!(job = %id, %error, "the job store failed; the job waits");
                            wait = self.back_off(wait);
                        }
                    }
                }
                Ok(None) => {
                    wait = RETRY_FIRST;
                    self.idle();
                }
                Err(error) => {
                    self.jobs.note(&error);
                    tracing::warn!(%error, "the job store failed; retrying");
                    wait = self.back_off(wait);
                }
            }
        }
    }

    /// Sleeps `wait` after a store failure; the next wait.
    fn back_off(&self, wait: Duration) -> Duration {
        self.jobs.stats.store_errors.fetch_add(1, Ordering::Relaxed);
        std::thread::sleep(wait);
        (wait * 2).min(RETRY_MAX)
    }

    /// Calls the store until it answers, backing off while it fails: a
    /// computed result, a release or a job's end is not given up for an
    /// outage. Gives up only when the service stops.
    fn persist<'s, T>(
        &'s self,
        call: impl Fn(&'s dyn Store) -> StoreFuture<'s, T>,
    ) -> Result<T, StoreError> {
        let mut wait = RETRY_FIRST;
        loop {
            match self.handle.block_on(call(self.jobs.store())) {
                Ok(answer) => return Ok(answer),
                Err(error) if self.jobs.is_stopping() => return Err(error),
                Err(error) => {
                    self.jobs.note(&error);
                    tracing::warn!(%error, ?wait, "the job store failed; retrying");
                    wait = self.back_off(wait);
                }
            }
        }
    }

    /// Waits for a wake-up or the idle poll.
    fn idle(&self) {
        self.handle.block_on(async {
            let _ = tokio::time::timeout(IDLE_POLL, self.jobs.wake.notified()).await;
        });
    }

    fn lease_until(&self) -> i64 {
        let lease = i64::try_from(self.jobs.settings().lease.as_millis()).unwrap_or(i64::MAX);
        now_ms().saturating_add(lease)
    }

    fn claim(&self, job: Uuid) -> Result<Option<Lease>, StoreError> {
        if self.jobs.is_stopping() {
            return Ok(None);
        }
        let until = self.lease_until();
        let start = Instant::now();
        let claim = Claim {
            owner: self.jobs.owner.clone(),
            now: now_ms(),
            until,
        };
        let lease = self.handle.block_on(self.jobs.store().claim(job, claim));
        let stats = &self.jobs.stats;
        count_time(&stats.claims, &stats.claim_micros, start);
        lease
    }

    fn finish(&self, job: Uuid, outcome: Outcome) -> Result<(), StoreError> {
        let failed = matches!(outcome, Outcome::Failed(_));
        let ended = self.persist(|store| store.finish(job, outcome.clone(), now_ms()))?;
        if ended {
            let counter = if failed {
                &self.jobs.stats.failed
            } else {
                &self.jobs.stats.succeeded
            };
            counter.fetch_add(1, Ordering::Relaxed);
        }
        self.jobs.touch();
        Ok(())
    }

    fn run_job(&self, job: &JobRecord) -> Result<(), Stop> {
        let Some(request) = self.handle.block_on(self.jobs.store().request(job.id))? else {
            // Removed meanwhile.
            return Ok(());
        };
        let max_top = self.jobs.settings().max_top;
        let work = parse_json::<JobRequest>(request.as_bytes())
            .map_err(|e| format!("{e:?}"))
            .and_then(|r| {
                r.validate_task(&self.limits, max_top)
                    .map_err(|e| format!("{e:?}"))
            });
        let task = match work {
            Ok(task) => task,
            Err(error) => {
                // Accepted under other limits or by another version.
                let reason = format!("the stored request is no longer valid here: {error}");
                return Ok(self.finish(job.id, Outcome::Failed(reason))?);
            }
        };
        match (task.kind(), task) {
            (JobKind::Evaluate, JobTask::Planar(work)) => self.run_evaluate(job, &work),
            (JobKind::Evaluate, JobTask::Spatial(work)) => self.run_spatial_evaluate(job, &work),
            (_, JobTask::Planar(work)) => self.run_sweep(job, &work),
            (_, JobTask::Spatial(work)) => self.run_spatial_sweep(job, &work),
        }
    }

    fn run_evaluate(&self, job: &JobRecord, work: &JobWork) -> Result<(), Stop> {
        let extras = work::Extras {
            pareto: work.pareto,
            series: vec![],
        };
        self.run_whole(job, &|stop| {
            // Its only error: the stop flag was raised.
            work::evaluate_until(&self.pool, &work.scenario, work.arms[0], &extras, stop)
                .ok()
                .map(|answer| {
                    let answer = answer.warned(&work.warnings, "/scenario");
                    serde_json::to_string(&answer).map(|text| (text, job.total))
                })
        })
    }

    /// A spatial `evaluate` job: the IK's progress shown as the job's
    /// preparation, and the actual count of solutions stored before the
    /// answer.
    fn run_spatial_evaluate(&self, job: &JobRecord, work: &SpatialJobWork) -> Result<(), Stop> {
        // The scenario's warnings are added below, under `/scenario`.
        let evaluate = SpatialEvaluateWork {
            scenario: work.scenario.clone(),
            arm: work.arms[0],
            pareto: work.pareto,
            series: vec![],
            warnings: vec![],
        };
        let steps = self.preparation(job.id);
        let progress = |p: Progress| {
            if let Progress::Preparing(step) = p {
                steps(step);
            }
        };
        let done = self.run_whole(job, &|stop| {
            let answer = evaluate.answer(&self.pool, stop, &progress).ok()?;
            let answer = answer.warned(&work.warnings, "/scenario");
            Some(serde_json::to_string(&answer).map(|text| (text, answer.solutions())))
        });
        self.jobs.set_preparation(job.id, None);
        self.jobs.touch();
        done
    }

    /// A job of one chunk whose answer is stored whole: `compute` gives
    /// the answer's text and its configurations, or `None` when its stop
    /// flag was raised.
    fn run_whole(&self, job: &JobRecord, compute: &Whole<'_>) -> Result<(), Stop> {
        while let Some(lease) = self.claim(job.id)? {
            let (stop, watcher) = self.watch(job.id, Some(&lease));
            let answer = catch_unwind(AssertUnwindSafe(|| compute(&stop)));
            watcher.abort();
            match answer {
                // Cancelled, deleted, the lease lost or shutting down: the
                // chunk goes back to the queue, not an attempt.
                Ok(None) => {
                    self.release(lease, None)?;
                    break;
                }
                Ok(Some(Ok((text, evaluated)))) => {
                    if evaluated != job.total {
                        self.persist(|store| store.set_total(job.id, evaluated))?;
                    }
                    if let Completed::Accepted { remaining: 0 } =
                        self.complete(lease, evaluated, text.clone())?
                    {
                        self.finish(job.id, Outcome::Succeeded(Answer::Whole(text)))?;
                    }
                }
                Ok(Some(Err(error))) => self.release(lease, Some(error.to_string()))?,
                Err(panic) => self.release(lease, Some(panic_message(&*panic)))?,
            }
        }
        // Every chunk done, the answer not stored (its worker died between).
        if let Some(texts) = self.settled(job)? {
            if let Some(text) = texts.into_iter().next() {
                self.finish(job.id, Outcome::Succeeded(Answer::Whole(text)))?;
            }
        }
        Ok(())
    }

    /// The chunks' results when every chunk of the still unfinished `job`
    /// is done and the service is not stopping.
    fn settled(&self, job: &JobRecord) -> Result<Option<Vec<String>>, Stop> {
        if self.jobs.is_stopping() {
            return Ok(None);
        }
        let store = self.jobs.store();
        match self.handle.block_on(store.status(job.id))? {
            Some(status) if !status.is_final() => {}
            _ => return Ok(None),
        }
        let texts = self.handle.block_on(store.results(job.id))?;
        Ok((texts.len() as u64 == job.chunk_count).then_some(texts))
    }

    /// A fresh stop flag, raised by a [`watch`] on job `job` (and `lease`).
    fn watch(
        &self,
        job: Uuid,
        lease: Option<&Lease>,
    ) -> (Arc<AtomicBool>, tokio::task::JoinHandle<()>) {
        let stop = Arc::new(AtomicBool::new(false));
        let watcher = self.handle.spawn(watch(
            Arc::clone(&self.jobs),
            job,
            lease.cloned(),
            Arc::clone(&stop),
        ));
        (stop, watcher)
    }

    /// Records each step of job `job`'s preparation in its view, waking
    /// its event streams a few times a second.
    fn preparation(&self, job: Uuid) -> impl Fn(engine::compute::Prepared) + Sync + '_ {
        let touched = Mutex::new(Instant::now());
        move |step| {
            self.jobs.set_preparation(job, Some(step));
            // Event streams are woken a few times a second, not every step.
            if let Ok(mut last) = touched.try_lock() {
                if last.elapsed() >= PREPARATION_EVENTS {
                    *last = Instant::now();
                    self.jobs.touch();
                }
            }
        }
    }

    /// Prepares the job's sweep with `run` (the engine's preparation: for
    /// a spatial job every IK solution too), shown in the job's view while
    /// it runs; `run` polls the stop flag.
    fn prepare<S>(
        &self,
        job: &JobRecord,
        run: impl FnOnce(&(dyn Fn(engine::compute::Prepared) + Sync)) -> Result<S, EngineError>,
    ) -> Result<Preparation<S>, Stop> {
        let start = Instant::now();
        let jobs = &self.jobs;
        let progress = self.preparation(job.id);
        let set = catch_unwind(AssertUnwindSafe(|| run(&progress)));
        jobs.set_preparation(job.id, None);
        jobs.touch();
        let spent = u64::try_from(start.elapsed().as_micros()).unwrap_or(u64::MAX);
        jobs.stats
            .prepare_micros
            .fetch_add(spent, Ordering::Relaxed);
        let failed = match set {
            Ok(Ok(sweep)) => return Ok(Preparation::Ready(sweep)),
            // Cancelled, deleted, the lease lost or shutting down.
            Ok(Err(EngineError::Cancelled)) => return Ok(Preparation::Stopped),
            Ok(Err(error)) => error.to_string(),
            Err(panic) => panic_message(&*panic),
        };
        self.finish(job.id, Outcome::Failed(failed))?;
        Ok(Preparation::Ended)
    }

    fn run_sweep(&self, job: &JobRecord, work: &JobWork) -> Result<(), Stop> {
        // Cancelling or deleting the job stops the preparation too.
        let (stop, watcher) = self.watch(job.id, None);
        let prepared = self.prepare(job, |progress| {
            self.pool
                .prepare_with(&work.scenario, &work.arms, &stop, progress)
                .and_then(Sweep::new)
        });
        watcher.abort();
        let sweep = match prepared? {
            Preparation::Ready(sweep) => sweep,
            // The job waits for the next start, or has ended.
            Preparation::Stopped | Preparation::Ended => return Ok(()),
        };
        let answer = |merged: Partial| {
            let (evaluated, feasible) = (merged.evaluated, merged.feasible);
            let (rows, front) = merged.into_ranking_and_front();
            let answer = RankingResponse::new(&sweep, &work.arms, evaluated, feasible, &rows)
                .warned(&work.warnings, "/scenario");
            let answer = match front {
                Some(front) => answer.with_pareto(&sweep, &front),
                None => answer,
            };
            serde_json::to_string(&answer)
        };
        self.sweep_chunks(job, &sweep, work.top, work.pareto, &answer)
    }

    /// A spatial `pairs` or `cooperate` job: prepared (every IK solution,
    /// followed) once per worker, its actual count stored, then swept.
    fn run_spatial_sweep(&self, job: &JobRecord, work: &SpatialJobWork) -> Result<(), Stop> {
        let parts = Parts::new(&work.scenario, &work.arms);
        let slots = parts.slots();
        let (stop, watcher) = self.watch(job.id, None);
        let prepared = self.prepare(job, |progress| {
            self.pool
                .prepare_spatial(parts.spec(&work.scenario, &slots), &stop, progress)
                .and_then(SpatialSweep::new)
        });
        watcher.abort();
        let sweep = match prepared? {
            Preparation::Ready(sweep) => sweep,
            Preparation::Stopped | Preparation::Ended => return Ok(()),
        };
        // The actual count, now that the IK has run (the same for every
        // worker that prepares the job).
        if sweep.evaluated() != job.total {
            self.persist(|store| store.set_total(job.id, sweep.evaluated()))?;
            self.jobs.touch();
        }
        let answer = |merged: Partial| {
            let counts = (merged.evaluated, merged.feasible);
            let (rows, front) = merged.into_ranking_and_front();
            let answer = SpatialRankingResponse::new(
                &work.scenario,
                &work.arms,
                &sweep,
                counts,
                &rows,
                front.as_deref(),
            )
            .warned(&work.warnings, "/scenario");
            serde_json::to_string(&answer)
        };
        self.sweep_chunks(job, &sweep, work.top, work.pareto, &answer)
    }

    /// Claims, sweeps and completes the job's chunks one after another,
    /// and stores the answer (`answer` of the merged chunks) after the last.
    fn sweep_chunks<S: Chunked>(
        &self,
        job: &JobRecord,
        sweep: &S,
        top: usize,
        pareto: bool,
        answer: &dyn Fn(Partial) -> serde_json::Result<String>,
    ) -> Result<(), Stop> {
        let empty = if pareto {
            Partial::with_pareto(top)
        } else {
            Partial::new(top)
        };
        while let Some(lease) = self.claim(job.id)? {
            let (stop, watcher) = self.watch(job.id, Some(&lease));
            let start = Instant::now();
            let part = catch_unwind(AssertUnwindSafe(|| {
                self.pool
                    .sweep_range_into(sweep, lease.range.clone(), &empty, &stop)
            }));
            let spent = u64::try_from(start.elapsed().as_micros()).unwrap_or(u64::MAX);
            self.jobs
                .stats
                .engine_micros
                .fetch_add(spent, Ordering::Relaxed);
            watcher.abort();
            match part {
                Ok(Ok(part)) => {
                    let evaluated = part.evaluated;
                    let text = codec::encode(part).map_err(|e| {
                        StoreError::Corrupt(format!("cannot encode a chunk result: {e}"))
                    })?;
                    if let Completed::Accepted { remaining: 0 } =
                        self.complete(lease, evaluated, text)?
                    {
                        self.finalise(job, &empty, answer)?;
                    }
                }
                // Cancelled, lease lost or shutting down: not an attempt.
                Ok(Err(_)) => {
                    self.release(lease, None)?;
                    break;
                }
                Err(panic) => self.release(lease, Some(panic_message(&*panic)))?,
            }
        }
        if self.settled(job)?.is_some() {
            self.finalise(job, &empty, answer)?;
        }
        Ok(())
    }

    fn complete(&self, lease: Lease, evaluated: u64, text: String) -> Result<Completed, Stop> {
        let start = Instant::now();
        let done = self.persist(|store| store.complete(lease.clone(), evaluated, text.clone()))?;
        let stats = &self.jobs.stats;
        count_time(&stats.completions, &stats.complete_micros, start);
        match done {
            Completed::Accepted { .. } => {
                stats.chunks_completed.fetch_add(1, Ordering::Relaxed);
                stats.configurations.fetch_add(evaluated, Ordering::Relaxed);
            }
            Completed::Stale => {
                stats.chunks_stale.fetch_add(1, Ordering::Relaxed);
            }
        }
        self.jobs.touch();
        Ok(done)
    }

    fn release(&self, lease: Lease, error: Option<String>) -> Result<(), Stop> {
        if let Some(error) = &error {
            tracing::warn!(job = %lease.job, chunk = lease.seq, %error, "a chunk failed");
        }
        let failure = error.map(|error| Failure {
            error,
            max_attempts: self.jobs.settings().max_attempts,
        });
        self.persist(|store| store.release(lease.clone(), failure.clone(), now_ms()))?;
        self.jobs.touch();
        Ok(())
    }

    /// Merges the chunks' results (into a copy of `empty`) into the answer
    /// and ends the job.
    fn finalise(
        &self,
        job: &JobRecord,
        empty: &Partial,
        answer: &dyn Fn(Partial) -> serde_json::Result<String>,
    ) -> Result<(), Stop> {
        let texts = self.handle.block_on(self.jobs.store().results(job.id))?;
        let mut merged = empty.empty_like();
        for text in &texts {
            let part = codec::decode(text)
                .map_err(|e| StoreError::Corrupt(format!("a chunk result: {e}")))?;
            merged = merged.merge(part);
        }
        let outcome = match answer(merged) {
            // Cut around its rows here, once, off the runtime.
            Ok(text) => Outcome::Succeeded(Answer::ranking(text)),
            Err(error) => Outcome::Failed(format!("cannot serialise the answer: {error}")),
        };
        Ok(self.finish(job.id, outcome)?)
    }
}

/// While a job is prepared or a chunk runs: polls the job's status,
/// renews the chunk's lease (if one is held) every third of the lease, and
/// raises `stop` when the job ended or was deleted, the lease was lost or
/// the service stops.
async fn watch(jobs: Arc<Jobs>, job: Uuid, lease: Option<Lease>, stop: Arc<AtomicBool>) {
    let renew_every = jobs.settings().lease / 3;
    let mut last_renewal = tokio::time::Instant::now();
    let mut tick = tokio::time::interval(STATUS_POLL);
    loop {
        tick.tick().await;
        if jobs.is_stopping() {
            break;
        }
        match jobs.store().status(job).await {
            Ok(Some(status)) if !status.is_final() => {}
            Ok(_) => break,
            Err(error) => tracing::warn!(%error, "cannot poll a job's status"),
        }
        let Some(lease) = &lease else {
            continue;
        };
        if last_renewal.elapsed() >= renew_every {
            let lease_ms = i64::try_from(jobs.settings().lease.as_millis()).unwrap_or(i64::MAX);
            let start = Instant::now();
            let renewed = jobs
                .store()
                .renew(lease.clone(), now_ms().saturating_add(lease_ms))
                .await;
            count_time(&jobs.stats.renewals, &jobs.stats.renew_micros, start);
            match renewed {
                Ok(true) => last_renewal = tokio::time::Instant::now(),
                Ok(false) => break,
                Err(error) => tracing::warn!(%error, "cannot renew a lease"),
            }
        }
    }
    stop.store(true, Ordering::Relaxed);
}

fn panic_message(panic: &(dyn std::any::Any + Send)) -> String {
    panic
        .downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a non-string panic".to_owned())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_job_is_held_by_one_local_worker_at_a_time() {
        let busy = Mutex::default();
        let (a, b) = (Uuid::new_v4(), Uuid::new_v4());
        assert!(hold(&busy, a));
        assert!(!hold(&busy, a), "a second worker took a held job");
        assert!(hold(&busy, b));
        busy.lock().unwrap().retain(|held| *held != a);
        assert!(hold(&busy, a), "a released job could not be taken again");
    }

    #[test]
    fn workers_that_all_found_the_same_job_take_it_once() {
        // Every idle worker wakes on a submission and may be answered the
        // same oldest job; exactly one of them may run it.
        for _ in 0..50 {
            let busy = Mutex::default();
            let id = Uuid::new_v4();
            let start = std::sync::Barrier::new(8);
            let taken: usize = std::thread::scope(|scope| {
                let takers: Vec<_> = (0..8)
                    .map(|_| {
                        scope.spawn(|| {
                            start.wait();
                            hold(&busy, id)
                        })
                    })
                    .collect();
                takers
                    .into_iter()
                    .map(|t| usize::from(t.join().unwrap()))
                    .sum()
            });
            assert_eq!(taken, 1);
        }
    }
}
