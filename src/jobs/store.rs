//! The job store: one small trait over the durable state of jobs and their
//! chunks, so that the embedded SQLite file ([`super::sqlite`]) and, for
//! several replicas, PostgreSQL serve the same workers and the same API.
//!
//! A job is split into chunks (ranges of its sweep's assignments). A worker
//! *claims* a pending chunk under a lease (a fresh token, a holder and an
//! expiry), renews it while it computes, and *completes* it with the chunk's
//! serialised result. Completion is idempotent: only the current lease's
//! token is accepted, once, so a late result from a lease that expired and
//! was claimed again changes nothing. The *reaper* returns expired leases to
//! the queue (a chunk that exhausted its attempts fails, and its job) and
//! removes finished jobs past their retention. Times are milliseconds since
//! the Unix epoch.

use std::fmt::Debug;
use std::future::Future;
use std::ops::Range;
use std::pin::Pin;

use uuid::Uuid;

use super::answer::{Answer, Page};

/// A job's state. `queued` until a worker claims its first chunk, `running`
/// until it ends: `succeeded`, `failed` or `cancelled`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Status {
    Queued,
    Running,
    Succeeded,
    Failed,
    Cancelled,
}

impl Status {
    /// Every status, in the order of a job's life.
    pub const ALL: [Status; 5] = [
        Status::Queued,
        Status::Running,
        Status::Succeeded,
        Status::Failed,
        Status::Cancelled,
    ];

    /// The name stored and shown.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Queued => "queued",
            Status::Running => "running",
            Status::Succeeded => "succeeded",
            Status::Failed => "failed",
            Status::Cancelled => "cancelled",
        }
    }

    /// The status named `name`.
    pub fn parse(name: &str) -> Option<Status> {
        Status::ALL.into_iter().find(|s| s.as_str() == name)
    }

    /// Whether the job has ended.
    pub fn is_final(self) -> bool {
        matches!(self, Status::Succeeded | Status::Failed | Status::Cancelled)
    }
}

/// What a job computes (docs/scenario.md: `evaluate`, `pairs`, `cooperate`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Kind {
    /// One arm: every candidate × branch.
    Evaluate,
    /// Two cooperating arms: the ranking.
    Pairs,
    /// Two or more cooperating arms: the ranking.
    Cooperate,
}

impl Kind {
    /// The name stored and shown.
    pub fn as_str(self) -> &'static str {
        match self {
            Kind::Evaluate => "evaluate",
            Kind::Pairs => "pairs",
            Kind::Cooperate => "cooperate",
        }
    }

    /// The kind named `name`.
    pub fn parse(name: &str) -> Option<Kind> {
        [Kind::Evaluate, Kind::Pairs, Kind::Cooperate]
            .into_iter()
            .find(|k| k.as_str() == name)
    }
}

/// A job to insert.
#[derive(Debug, Clone, PartialEq)]
pub struct NewJob {
    pub id: Uuid,
    pub kind: Kind,
    /// The request as accepted (JSON text).
    pub request: String,
    pub idempotency_key: Option<String>,
    /// Configurations to score.
    pub total: u64,
    /// The chunks: ranges of the sweep's assignments, in order.
    pub chunks: Vec<Range<u64>>,
    pub created_at: i64,
}

/// A job as stored, without its request and its answer (read on their
/// own: [`Store::request`], [`Store::answer`]).
#[derive(Debug, Clone, PartialEq)]
pub struct JobRecord {
    pub id: Uuid,
    pub kind: Kind,
    pub status: Status,
    /// Configurations to score, and those scored by completed chunks.
    pub total: u64,
    pub done: u64,
    pub chunk_count: u64,
    /// The reason when failed.
    pub error: Option<String>,
    pub created_at: i64,
    pub started_at: Option<i64>,
    pub finished_at: Option<i64>,
}

/// The outcome of [`Store::submit`].
#[derive(Debug, Clone, PartialEq)]
pub enum Submitted {
    /// A new job.
    Created(JobRecord),
    /// The job already accepted for this idempotency key and request.
    Existing(JobRecord),
    /// The idempotency key belongs to a job with another request.
    KeyReused,
    /// As many jobs as allowed are queued or running.
    Full { active: u64 },
}

/// A worker's claim of a chunk: who takes it, when, and until when the
/// lease lasts (ms).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Claim {
    pub owner: String,
    pub now: i64,
    pub until: i64,
}

/// Why a chunk is given back with an error: counted as an attempt, and
/// after `max_attempts` the chunk and its job fail with it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Failure {
    pub error: String,
    pub max_attempts: u64,
}

/// One pass of the reaper: expired leases by `now` go back to the queue
/// (failing the chunks that ran out of `max_attempts`, and their jobs);
/// jobs that finished before `purge_before` are removed, and the oldest
/// finished jobs beyond the newest `retained`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Reaping {
    pub now: i64,
    pub max_attempts: u64,
    pub purge_before: i64,
    pub retained: u64,
}

/// A window of a list: so many rows skipped, at most so many shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Window {
    pub offset: u64,
    pub limit: u64,
}

/// A worker's hold on one chunk.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Lease {
    pub job: Uuid,
    pub seq: u64,
    /// The chunk's assignments.
    pub range: Range<u64>,
    /// The lease's token: completion is accepted for it only.
    pub token: String,
    /// Claims of this chunk so far, this one included.
    pub attempts: u64,
}

/// The outcome of [`Store::complete`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Completed {
    /// The result was stored; so many chunks of the job are not done yet.
    Accepted { remaining: u64 },
    /// The lease was lost (expired and claimed again, or released): the
    /// result was discarded.
    Stale,
}

/// How a job ends.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    Succeeded(Answer),
    Failed(String),
}

/// What one pass of the reaper did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Reaped {
    /// Expired leases returned to the queue.
    pub returned: u64,
    /// Jobs failed because a chunk ran out of attempts.
    pub failed: u64,
    /// Finished jobs removed after their retention, or beyond the count kept.
    pub purged: u64,
}

/// What another replica's change means here (PostgreSQL's `NOTIFY`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Signal {
    /// There may be work to claim: a job was submitted, or chunks went back
    /// to the queue. Wakes idle workers (and event streams).
    Work,
    /// A job changed (progress, start, end, cancellation): wakes event streams.
    Change,
}

/// Why the store could not answer.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    /// The database failed (unreachable, full, corrupt).
    #[error("the job database failed: {0}")]
    Database(#[from] sqlx::Error),
    /// The database's schema could not be brought up to date.
    #[error("the job database's schema could not be migrated: {0}")]
    Migrate(#[from] sqlx::migrate::MigrateError),
    /// A stored value is not what this version writes.
    #[error("the job database holds an unreadable value: {0}")]
    Corrupt(String),
    /// The database file cannot be used at all (opening it): why, in one line.
    #[error("{0}")]
    Unusable(String),
}

impl StoreError {
    /// Whether the store cannot serve until it is repaired, rather than
    /// being away for a while: a damaged page or value, a table or column
    /// missing, a schema that cannot be brought up to date.
    pub fn is_unusable(&self) -> bool {
        match self {
            StoreError::Corrupt(_) | StoreError::Unusable(_) | StoreError::Migrate(_) => true,
            StoreError::Database(sqlx::Error::Database(e)) => {
                e.code().is_some_and(|code| unusable_code(&code))
                    // SQLite says a missing table or column with its
                    // generic code (1), in these words.
                    || ["no such table", "no such column"]
                        .iter()
                        .any(|words| e.message().starts_with(words))
            }
            StoreError::Database(
                sqlx::Error::ColumnNotFound(_) | sqlx::Error::ColumnDecode { .. },
            ) => true,
            StoreError::Database(_) => false,
        }
    }
}

/// Whether a database's error code says that it is damaged or lacks the
/// schema: SQLite's `SQLITE_CORRUPT` (11) and `SQLITE_NOTADB` (26), also as
/// extended codes (their low byte); PostgreSQL's SQLSTATEs for damaged data
/// or indexes (`XX001`, `XX002`) and for a table or column that does not
/// exist (`42P01`, `42703`).
fn unusable_code(code: &str) -> bool {
    match code.parse::<u32>() {
        Ok(sqlite) => matches!(sqlite & 0xff, 11 | 26),
        Err(_) => matches!(code, "XX001" | "XX002" | "42P01" | "42703"),
    }
}

/// A store's answer, boxed so that the trait serves as `dyn Store`.
pub type StoreFuture<'a, T> = Pin<Box<dyn Future<Output = Result<T, StoreError>> + Send + 'a>>;

/// The durable state of jobs and chunks.
pub trait Store: Send + Sync + Debug {
    /// Inserts `job` and its chunks, unless its idempotency key is taken
    /// (the same request: that job; another: [`Submitted::KeyReused`]) or
    /// `max_active` jobs are queued or running.
    fn submit(&self, job: NewJob, max_active: u64) -> StoreFuture<'_, Submitted>;

    /// The job `id`.
    fn job(&self, id: Uuid) -> StoreFuture<'_, Option<JobRecord>>;

    /// The request stored for the job `id` (JSON text).
    fn request(&self, id: Uuid) -> StoreFuture<'_, Option<String>>;

    /// The rows in `window` of the succeeded job `id`'s answer (all of an
    /// answer that is not a ranking); `None` when it has not succeeded or
    /// is gone.
    fn answer(&self, id: Uuid, window: Window) -> StoreFuture<'_, Option<Page>>;

    /// The job `id`'s status only (a cheap poll for running workers).
    fn status(&self, id: Uuid) -> StoreFuture<'_, Option<Status>>;

    /// Jobs with `status` (any when `None`), newest first, without their
    /// results; and how many there are in all.
    fn list(
        &self,
        status: Option<Status>,
        window: Window,
    ) -> StoreFuture<'_, (Vec<JobRecord>, u64)>;

    /// Cancels the job `id` if it is queued or running; the job as it is
    /// afterwards.
    fn cancel(&self, id: Uuid, now: i64) -> StoreFuture<'_, Option<JobRecord>>;

    /// Removes the job `id` with its chunks and its result, whatever its
    /// status (a worker on one of its chunks sees it gone and lets go);
    /// whether there was such a job.
    fn remove(&self, id: Uuid) -> StoreFuture<'_, bool>;

    /// Jobs queued or running.
    fn active(&self) -> StoreFuture<'_, u64>;

    /// The oldest queued or running job with a pending chunk, other than
    /// those in `skip`.
    fn next_job(&self, skip: Vec<Uuid>) -> StoreFuture<'_, Option<JobRecord>>;

    /// Leases the first pending chunk of job `job` as `claim` says (the job
    /// becomes `running`); `None` when none is pending or the job has ended.
    fn claim(&self, job: Uuid, claim: Claim) -> StoreFuture<'_, Option<Lease>>;

    /// Extends `lease` to `until`; false when it was lost.
    fn renew(&self, lease: Lease, until: i64) -> StoreFuture<'_, bool>;

    /// Sets the configurations job `job` scores to `total` while it is
    /// queued or running (a spatial job's actual count, once a worker has
    /// run its IK, in place of the bound it was accepted with); whether it
    /// was set.
    fn set_total(&self, job: Uuid, total: u64) -> StoreFuture<'_, bool>;

    /// Stores the chunk's result once, for the current lease only, and adds
    /// `evaluated` to the job's progress.
    fn complete(&self, lease: Lease, evaluated: u64, result: String) -> StoreFuture<'_, Completed>;

    /// Gives `lease` up at `now`: back to the queue, not counted as an
    /// attempt without a `failure` (shutdown, cancellation); with one,
    /// counted, and after its `max_attempts` the chunk and its job fail.
    fn release(&self, lease: Lease, failure: Option<Failure>, now: i64) -> StoreFuture<'_, ()>;

    /// The results of the job's completed chunks, in chunk order.
    fn results(&self, job: Uuid) -> StoreFuture<'_, Vec<String>>;

    /// Ends a queued or running job; false when it had already ended.
    fn finish(&self, job: Uuid, outcome: Outcome, now: i64) -> StoreFuture<'_, bool>;

    /// One pass of the reaper (see [`Reaping`]).
    fn reap(&self, pass: Reaping) -> StoreFuture<'_, Reaped>;

    /// A cheap round trip to the database: fails while it is unreachable.
    fn ping(&self) -> StoreFuture<'_, ()>;

    /// Reads the store as it serves: every statement that reads a job, its
    /// request, its answer, its chunks and the list, and the database's own
    /// check of its pages where it has one (SQLite's `quick_check`, which
    /// reads the whole file). Fails with an error that
    /// [`StoreError::is_unusable`] when a page, a value or a table is
    /// damaged or missing.
    fn check(&self) -> StoreFuture<'_, ()>;

    /// The changes other processes make, as they are announced; `None` for
    /// a store that only this process writes (SQLite).
    fn signals(&self) -> Option<tokio::sync::broadcast::Receiver<Signal>>;
}
