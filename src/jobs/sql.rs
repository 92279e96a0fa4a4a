//! The store's statements, written once in the SQL that SQLite and
//! PostgreSQL share (numbered `$n` parameters, `RETURNING`, portable types),
//! for every backend of [`super::store::Store`]. The one place the backends
//! differ is the row lock in [`CLAIM`]: PostgreSQL adds `FOR UPDATE SKIP
//! LOCKED` to its sub-select (SQLite has one writer at a time and no row
//! locks), through [`claim`].

/// The summary columns of a job: neither its request nor its answer, which
/// are read on their own ([`REQUEST`], [`ANSWER`]).
macro_rules! job_columns {
    () => {
        "id, kind, status, total, done, chunk_count, error, created_at, started_at, finished_at"
    };
}

pub const JOB: &str = concat!("SELECT ", job_columns!(), " FROM jobs WHERE id = $1");

/// The job and the request stored for an idempotency key.
pub const REQUEST_BY_KEY: &str = "SELECT id, request FROM jobs WHERE idempotency_key = $1";

/// The request stored for a job.
pub const REQUEST: &str = "SELECT request FROM jobs WHERE id = $1";

/// A succeeded job's answer: whole (`result`), or a ranking's text around
/// its rows and how many rows it has (the rows in [`ANSWER_ROWS`]).
pub const ANSWER: &str = "SELECT kind, result, result_head, result_tail, result_rows \
     FROM jobs WHERE id = $1 AND status = 'succeeded'";

/// The rows of a ranking answer from `$2` on, at most `$3` of them.
pub const ANSWER_ROWS: &str =
    "SELECT body FROM result_rows WHERE job_id = $1 AND seq >= $2 ORDER BY seq LIMIT $3";

/// The head of a multi-row insert of a ranking's rows; the backend's query
/// builder appends `VALUES (job_id, seq, body), …`.
pub const INSERT_ANSWER_ROWS: &str = "INSERT INTO result_rows (job_id, seq, body) ";

/// A ranking's rows inserted by one statement (3 parameters each).
pub const ANSWER_ROWS_PER_INSERT: usize = 1_000;

/// Newest first, from the index on `(created_at, id)`: no job's request or
/// answer is read.
pub const LIST_ALL: &str = concat!(
    "SELECT ",
    job_columns!(),
    " FROM jobs ORDER BY created_at DESC, id DESC LIMIT $1 OFFSET $2"
);

pub const LIST_WITH_STATUS: &str = concat!(
    "SELECT ",
    job_columns!(),
    " FROM jobs WHERE status = $3 ORDER BY created_at DESC, id DESC LIMIT $1 OFFSET $2"
);

pub const INSERT_JOB: &str = "INSERT INTO jobs (id, kind, request, idempotency_key, status, \
     total, done, chunk_count, created_at) VALUES ($1, $2, $3, $4, 'queued', $5, 0, $6, $7)";

/// The head of a multi-row insert of chunks; the backend's query builder
/// appends `VALUES (job_id, seq, range_start, range_end, 'pending'), …`.
pub const INSERT_CHUNKS: &str = "INSERT INTO chunks (job_id, seq, range_start, range_end, status) ";

/// Chunks inserted by one statement (4 parameters each: far below both
/// backends' limits on parameters).
pub const CHUNKS_PER_INSERT: usize = 1_000;

/// A round trip that touches no table (readiness).
pub const PING: &str = "SELECT 1";

pub const ACTIVE: &str = "SELECT COUNT(*) FROM jobs WHERE status IN ('queued', 'running')";

pub const STATUS: &str = "SELECT status FROM jobs WHERE id = $1";

pub const COUNT_ALL: &str = "SELECT COUNT(*) FROM jobs";

pub const COUNT_WITH_STATUS: &str = "SELECT COUNT(*) FROM jobs WHERE status = $1";

pub const CANCEL: &str = "UPDATE jobs SET status = 'cancelled', finished_at = $2 \
     WHERE id = $1 AND status IN ('queued', 'running')";

/// One job's answer rows, chunks and the job itself (`DELETE /v1/jobs/{id}`).
pub const REMOVE_ANSWER_ROWS: &str = "DELETE FROM result_rows WHERE job_id = $1";
pub const REMOVE_CHUNKS: &str = "DELETE FROM chunks WHERE job_id = $1";
pub const REMOVE_JOB: &str = "DELETE FROM jobs WHERE id = $1";

/// Queued or running jobs with a pending chunk, or with every chunk done
/// but no answer yet (the process that completed the last one died before
/// it stored the answer), oldest first.
pub const NEXT_JOBS: &str = "SELECT id FROM jobs WHERE status IN ('queued', 'running') \
     AND (EXISTS (SELECT 1 FROM chunks WHERE chunks.job_id = jobs.id AND chunks.status = 'pending') \
       OR NOT EXISTS (SELECT 1 FROM chunks WHERE chunks.job_id = jobs.id AND chunks.status <> 'done')) \
     ORDER BY created_at, id LIMIT $1";

/// Leases the first pending chunk of a live job ($4); `{lock}` is the
/// backend's row lock for the sub-select.
pub const CLAIM: &str = "UPDATE chunks SET status = 'leased', lease = $1, owner = $2, \
     lease_until = $3, attempts = attempts + 1 \
     WHERE job_id = $4 AND status = 'pending' AND seq = (SELECT seq FROM chunks \
       WHERE job_id = $4 AND status = 'pending' \
       AND EXISTS (SELECT 1 FROM jobs WHERE jobs.id = $4 AND jobs.status IN ('queued', 'running')) \
       ORDER BY seq LIMIT 1{lock}) \
     RETURNING seq, range_start, range_end, attempts";

/// [`CLAIM`] with the backend's row lock (`""` or `" FOR UPDATE SKIP LOCKED"`).
pub fn claim(lock: &str) -> String {
    CLAIM.replace("{lock}", lock)
}

pub const START_JOB: &str = "UPDATE jobs SET status = 'running', started_at = $2 \
     WHERE id = $1 AND status = 'queued'";

pub const RENEW: &str = "UPDATE chunks SET lease_until = $4 \
     WHERE job_id = $1 AND seq = $2 AND lease = $3 AND status = 'leased'";

pub const COMPLETE: &str = "UPDATE chunks SET status = 'done', evaluated = $4, result = $5, \
     lease = NULL, owner = NULL, lease_until = NULL, error = NULL \
     WHERE job_id = $1 AND seq = $2 AND lease = $3 AND status = 'leased'";

/// A live job's count of configurations (a spatial job's, once known).
pub const SET_TOTAL: &str = "UPDATE jobs SET total = $2 \
     WHERE id = $1 AND status IN ('queued', 'running')";

pub const ADD_DONE: &str = "UPDATE jobs SET done = done + $2 WHERE id = $1";

pub const REMAINING: &str = "SELECT COUNT(*) FROM chunks WHERE job_id = $1 AND status <> 'done'";

/// Back to the queue; `$4` is 1 when the attempt counts, 0 when not.
pub const RELEASE: &str = "UPDATE chunks SET status = 'pending', lease = NULL, owner = NULL, \
     lease_until = NULL, attempts = attempts - 1 + $4, error = $5 \
     WHERE job_id = $1 AND seq = $2 AND lease = $3 AND status = 'leased'";

/// A chunk that failed for the last time.
pub const FAIL_CHUNK: &str = "UPDATE chunks SET status = 'failed', lease = NULL, owner = NULL, \
     lease_until = NULL, error = $4 \
     WHERE job_id = $1 AND seq = $2 AND lease = $3 AND status = 'leased'";

pub const RESULTS: &str = "SELECT result FROM chunks WHERE job_id = $1 AND status = 'done' \
     ORDER BY seq";

/// Ends a live job: its status, its answer (whole in `result`, or a
/// ranking's head, tail and row count, its rows inserted apart) or reason.
pub const FINISH: &str = "UPDATE jobs SET status = $2, result = $3, error = $4, finished_at = $5, \
     result_head = $6, result_tail = $7, result_rows = $8 \
     WHERE id = $1 AND status IN ('queued', 'running')";

/// Expired leases with attempts left go back to the queue.
pub const RETURN_EXPIRED: &str =
    "UPDATE chunks SET status = 'pending', lease = NULL, owner = NULL, \
     lease_until = NULL, error = 'the lease expired' \
     WHERE status = 'leased' AND lease_until < $1 AND attempts < $2";

/// Expired leases without attempts left fail.
pub const FAIL_EXPIRED: &str = "UPDATE chunks SET status = 'failed', lease = NULL, owner = NULL, \
     lease_until = NULL, error = 'the lease expired on every attempt' \
     WHERE status = 'leased' AND lease_until < $1 AND attempts >= $2";

/// The one failure path: live jobs with a failed chunk fail at `$1` with
/// that chunk's reason (the first failed chunk's, if several); their ids.
macro_rules! fail_jobs {
    () => {
        "UPDATE jobs SET status = 'failed', finished_at = $1, error = (\
           SELECT 'chunk ' || chunks.seq || ' failed on each of ' || chunks.attempts \
             || ' attempts: ' || COALESCE(chunks.error, 'no reason recorded') \
           FROM chunks WHERE chunks.job_id = jobs.id AND chunks.status = 'failed' \
           ORDER BY chunks.seq LIMIT 1) \
         WHERE status IN ('queued', 'running') \
         AND EXISTS (SELECT 1 FROM chunks WHERE chunks.job_id = jobs.id \
           AND chunks.status = 'failed')"
    };
}

/// Every live job with a failed chunk fails (the reaper).
pub const FAIL_JOBS: &str = concat!(fail_jobs!(), " RETURNING id");

/// The job `$2` fails if one of its chunks failed (a release).
pub const FAIL_JOB: &str = concat!(fail_jobs!(), " AND jobs.id = $2 RETURNING id");

/// The finished jobs to remove: finished before `$1`, or older than the
/// newest `$2` finished jobs.
macro_rules! purged_jobs {
    () => {
        "SELECT id FROM jobs WHERE finished_at IS NOT NULL AND (finished_at < $1 \
         OR id NOT IN (SELECT id FROM jobs WHERE finished_at IS NOT NULL \
           ORDER BY finished_at DESC, id DESC LIMIT $2))"
    };
}

pub const PURGE_ANSWER_ROWS: &str = concat!(
    "DELETE FROM result_rows WHERE job_id IN (",
    purged_jobs!(),
    ")"
);

pub const PURGE_CHUNKS: &str = concat!("DELETE FROM chunks WHERE job_id IN (", purged_jobs!(), ")");

pub const PURGE_JOBS: &str = concat!("DELETE FROM jobs WHERE id IN (", purged_jobs!(), ")");
