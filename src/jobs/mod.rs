//! Jobs: heavy sweeps accepted at once, computed by a bounded pool of
//! workers, observable while they run, cancellable, and durable.
//!
//! Reading order: [`store`] (the trait over the durable state: jobs,
//! chunks under leases, idempotent chunk results, the reaper), [`sql`] (its
//! statements, shared by the backends), [`backend`] (the store written once
//! over a SQL [`Dialect`](backend::Dialect)), [`sqlite`] (the embedded
//! backend), [`postgres`] (the backend that several replicas share),
//! [`answer`] (a job's answer as stored: a ranking row by row, so that a
//! page of it is served without parsing the rest), [`codec`] (a chunk's
//! [`Partial`](graspmap_engine::cooperate::Partial) as stored), [`plan`] (a valid request into its chunks), [`worker`] (the
//! workers and the reaper). This layer knows the engine and the wire
//! request, not axum.

pub mod answer;
pub mod backend;
pub mod codec;
pub mod plan;
pub mod postgres;
pub mod sql;
pub mod sqlite;
pub mod store;
pub mod worker;

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use tokio::sync::{watch, Notify};
use uuid::Uuid;

use graspmap_engine::compute::Prepared;

use crate::service::job::JobTask;
use store::{JobRecord, Kind, NewJob, Store, StoreError, Submitted};

/// The job settings (defaults in [`JobSettings::default`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct JobSettings {
    /// Jobs computed at once by this process (each on the whole CPU pool).
    pub workers: usize,
    /// Jobs queued or running at most; one more is answered 503.
    pub max_active: u64,
    /// How long a finished job and its result are kept.
    pub retention: Duration,
    /// Finished jobs kept at most: the reaper removes the oldest beyond.
    pub retained: u64,
    /// How long a chunk's lease lasts without renewal (renewed every third).
    pub lease: Duration,
    /// Claims of a chunk before it, and its job, fail.
    pub max_attempts: u64,
    /// Configurations per chunk (about: whole assignments per chunk).
    pub chunk_configurations: u64,
    /// Arm-configuration samples a job may need.
    pub max_samples: u64,
    /// Configurations a job may need.
    pub max_configurations: u64,
    /// The largest `top` of a job.
    pub max_top: usize,
}

impl JobSettings {
    /// The defaults (the HTTP layer's limits table reads them from here).
    pub const DEFAULT: Self = Self {
        workers: 2,
        max_active: 64,
        retention: Duration::from_secs(7 * 24 * 3600),
        retained: 10_000,
        lease: Duration::from_secs(15),
        max_attempts: 3,
        chunk_configurations: 1 << 20,
        max_samples: 20_000_000,
        max_configurations: 10_000_000_000,
        max_top: 100_000,
    };
}

impl Default for JobSettings {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Counters of this process's job work, for `/metrics`.
#[derive(Debug, Default)]
pub struct JobStats {
    /// Chunks whose results this process stored.
    pub chunks_completed: AtomicU64,
    /// Chunk results this process computed but the store refused (lease lost).
    pub chunks_stale: AtomicU64,
    /// Configurations scored by the chunks this process completed.
    pub configurations: AtomicU64,
    /// Jobs this process finished, by outcome.
    pub succeeded: AtomicU64,
    pub failed: AtomicU64,
    /// Time (µs) this process's job chunks spent in the engine, and
    /// following a job's arm configurations before its first chunk here.
    pub engine_micros: AtomicU64,
    pub prepare_micros: AtomicU64,
    /// Calls to the store on the chunks' path and the time (µs) they took:
    /// claims, lease renewals, completions (the result stored).
    pub claims: AtomicU64,
    pub claim_micros: AtomicU64,
    pub renewals: AtomicU64,
    pub renew_micros: AtomicU64,
    pub completions: AtomicU64,
    pub complete_micros: AtomicU64,
    /// Store calls that failed and were retried.
    pub store_errors: AtomicU64,
}

/// Adds the time since `start` to `micros`, and one to `calls`.
pub(crate) fn count_time(calls: &AtomicU64, micros: &AtomicU64, start: std::time::Instant) {
    calls.fetch_add(1, Ordering::Relaxed);
    let spent = u64::try_from(start.elapsed().as_micros()).unwrap_or(u64::MAX);
    micros.fetch_add(spent, Ordering::Relaxed);
}

/// Opens the job store `db`: a `postgres://` or `postgresql://` URL for
/// PostgreSQL (several replicas), otherwise the path of a SQLite file;
/// with at most `connections` database connections.
pub async fn open(db: &str, connections: u32) -> Result<Arc<dyn Store>, StoreError> {
    if is_postgres(db) {
        Ok(Arc::new(postgres::PgStore::open(db, connections).await?))
    } else {
        Ok(Arc::new(sqlite::SqliteStore::open(db, connections).await?))
    }
}

/// Whether `db` names a PostgreSQL database.
pub fn is_postgres(db: &str) -> bool {
    db.starts_with("postgres://") || db.starts_with("postgresql://")
}

/// The job service: the store, the settings, and the signals between the
/// handlers and the workers. Shared as an `Arc`.
#[derive(Debug)]
pub struct Jobs {
    store: Arc<dyn Store>,
    settings: JobSettings,
    /// This process's name in the chunks' leases.
    owner: String,
    /// Wakes an idle worker when a job arrives.
    wake: Notify,
    /// Bumped whenever a job changes here (progress, end): wakes event streams.
    changed: watch::Sender<u64>,
    stopping: AtomicBool,
    stats: JobStats,
    /// The jobs this process is preparing, with their progress.
    preparing: Mutex<HashMap<Uuid, Prepared>>,
    /// Why the store cannot serve, as the last check or store call found
    /// (a damaged page or value, a missing table); cleared by a check that
    /// passes. While it is set the service is not ready and takes no job.
    damage: Mutex<Option<String>>,
}

/// The outcome of [`Jobs::submit`].
#[derive(Debug, Clone, PartialEq)]
pub enum Submission {
    /// A new job (202).
    Created(JobRecord),
    /// The job already accepted for the same key and request (202, the same job).
    Existing(JobRecord),
    /// The key was used with another request (422).
    KeyReused,
    /// The queue is full (503).
    Full { active: u64 },
}

/// Milliseconds since the Unix epoch, now.
pub fn now_ms() -> i64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| i64::try_from(d.as_millis()).unwrap_or(i64::MAX))
}

impl Jobs {
    /// The service over `store`.
    pub fn new(store: Arc<dyn Store>, settings: JobSettings) -> Self {
        Self {
            store,
            settings,
            owner: format!("graspmap-{}", Uuid::new_v4()),
            wake: Notify::new(),
            changed: watch::channel(0).0,
            stopping: AtomicBool::new(false),
            stats: JobStats::default(),
            preparing: Mutex::default(),
            damage: Mutex::default(),
        }
    }

    /// Why the store cannot serve, when a check or a store call found it
    /// damaged or unusable.
    pub fn damage(&self) -> Option<String> {
        self.damage.lock().ok()?.clone()
    }

    /// Notes a store call's failure: one that says the store is damaged or
    /// unusable ([`StoreError::is_unusable`]) makes the service unready
    /// until a check passes.
    pub fn note(&self, error: &StoreError) {
        if error.is_unusable() {
            if let Ok(mut damage) = self.damage.lock() {
                if damage.is_none() {
                    tracing::error!(%error, "the job store is damaged or unusable: not ready");
                }
                *damage = Some(error.to_string());
            }
        }
    }

    /// Runs the store's [`check`](Store::check): a pass clears the damage
    /// noted before, a failure that says the store is unusable notes it.
    pub async fn check(&self) -> Result<(), StoreError> {
        let checked = self.store.check().await;
        match &checked {
            Ok(()) => {
                if let Ok(mut damage) = self.damage.lock() {
                    if damage.take().is_some() {
                        tracing::info!("the job store passes its check again: ready");
                    }
                }
            }
            Err(error) => self.note(error),
        }
        checked
    }

    /// The store.
    pub fn store(&self) -> &dyn Store {
        self.store.as_ref()
    }

    /// The settings.
    pub fn settings(&self) -> &JobSettings {
        &self.settings
    }

    /// This process's name in the chunks' leases (the `owner` column).
    pub fn owner(&self) -> &str {
        &self.owner
    }

    /// This process's counters.
    pub fn stats(&self) -> &JobStats {
        &self.stats
    }

    /// Accepts `work` (validated from `request`, the JSON text stored).
    pub async fn submit(
        &self,
        work: &JobTask,
        request: String,
        idempotency_key: Option<String>,
    ) -> Result<Submission, StoreError> {
        let (total, chunks) = plan::chunks(work, self.settings.chunk_configurations);
        let job = NewJob {
            id: Uuid::new_v4(),
            kind: plan::kind(work.kind()),
            request,
            idempotency_key,
            total,
            chunks,
            created_at: now_ms(),
        };
        let outcome = self.store.submit(job, self.settings.max_active).await?;
        Ok(match outcome {
            Submitted::Created(job) => {
                self.wake.notify_one();
                self.touch();
                Submission::Created(job)
            }
            Submitted::Existing(job) => Submission::Existing(job),
            Submitted::KeyReused => Submission::KeyReused,
            Submitted::Full { active } => Submission::Full { active },
        })
    }

    /// Cancels job `id` (a running sweep stops between engine chunks).
    pub async fn cancel(&self, id: Uuid) -> Result<Option<JobRecord>, StoreError> {
        let job = self.store.cancel(id, now_ms()).await?;
        self.touch();
        Ok(job)
    }

    /// Removes job `id` and its result (a running sweep stops between engine
    /// chunks, as when cancelled); whether there was such a job.
    pub async fn remove(&self, id: Uuid) -> Result<bool, StoreError> {
        let removed = self.store.remove(id).await?;
        self.touch();
        Ok(removed)
    }

    /// Whether as many jobs as allowed are queued or running.
    pub async fn is_saturated(&self) -> Result<bool, StoreError> {
        Ok(self.store.active().await? >= self.settings.max_active)
    }

    /// A receiver that sees every local change of any job.
    pub fn subscribe(&self) -> watch::Receiver<u64> {
        self.changed.subscribe()
    }

    /// Tells the event streams that a job changed.
    fn touch(&self) {
        self.changed.send_modify(|n| *n = n.wrapping_add(1));
    }

    /// From now on the workers take no new chunk and leave the running ones
    /// (their leases go back to the queue: the jobs resume on the next start).
    pub fn stop(&self) {
        self.stopping.store(true, Ordering::Relaxed);
        self.wake.notify_waiters();
        self.touch();
    }

    /// How far this process is in preparing job `id`, while it is.
    pub fn preparation(&self, id: Uuid) -> Option<Prepared> {
        self.preparing.lock().ok()?.get(&id).copied()
    }

    /// Records (or, with `None`, ends) the preparation of job `id` here.
    fn set_preparation(&self, id: Uuid, step: Option<Prepared>) {
        if let Ok(mut preparing) = self.preparing.lock() {
            match step {
                Some(step) => preparing.insert(id, step),
                None => preparing.remove(&id),
            };
        }
    }

    /// Whether [`Jobs::stop`] was called.
    pub fn is_stopping(&self) -> bool {
        self.stopping.load(Ordering::Relaxed)
    }
}

/// Whether a stored kind and the wire kind agree (for views).
pub fn wire_kind(kind: Kind) -> crate::service::job::JobKind {
    match kind {
        Kind::Evaluate => crate::service::job::JobKind::Evaluate,
        Kind::Pairs => crate::service::job::JobKind::Pairs,
        Kind::Cooperate => crate::service::job::JobKind::Cooperate,
    }
}
