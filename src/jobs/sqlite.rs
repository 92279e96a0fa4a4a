//! The embedded job store: one SQLite file (WAL journal), through sqlx, with
//! the migrations of `migrations/` and the shared statements of
//! [`super::sql`].
//!
//! One process owns the file: on opening, the leases a killed process left
//! behind go straight back to the queue, so its running jobs resume at once
//! from their last completed chunk (several replicas share work through
//! PostgreSQL instead).

use std::path::Path;
use std::str::FromStr;
use std::time::Duration;

use sqlx::migrate::MigrateError;
use sqlx::sqlite::{
    SqliteConnectOptions, SqliteJournalMode, SqlitePool, SqlitePoolOptions, SqliteRow,
    SqliteSynchronous,
};
use sqlx::{AssertSqlSafe, Row};
use uuid::Uuid;

use super::sql;
use super::store::{
    Completed, JobRecord, Kind, Lease, NewJob, Outcome, Reaped, Status, Store, StoreError,
    StoreFuture, Submitted,
};

/// How long a statement waits for the file's write lock.
const BUSY_TIMEOUT: Duration = Duration::from_secs(10);

/// The embedded store.
#[derive(Debug, Clone)]
pub struct SqliteStore {
    pool: SqlitePool,
}

impl SqliteStore {
    /// Opens (creating it if missing) the database file at `path`, brings
    /// its schema up to date and returns the leases of a previous process
    /// to the queue. Fails at once on an unwritable or corrupt file, with
    /// [`StoreError::Unusable`] saying what is wrong in one line.
    pub async fn open(path: &str) -> Result<Self, StoreError> {
        Self::open_file(path)
            .await
            .map_err(|e| StoreError::Unusable(unusable(Path::new(path), &e)))
    }

    async fn open_file(path: &str) -> Result<Self, StoreError> {
        let options = SqliteConnectOptions::new()
            .filename(path)
            .create_if_missing(true)
            .journal_mode(SqliteJournalMode::Wal)
            .synchronous(SqliteSynchronous::Normal)
            .busy_timeout(BUSY_TIMEOUT)
            .foreign_keys(true);
        let pool = SqlitePoolOptions::new()
            .max_connections(4)
            .connect_with(options)
            .await?;
        Self::prepare(pool).await
    }

    /// A private in-memory database (for tests): one connection, kept open.
    pub async fn memory() -> Result<Self, StoreError> {
        let options = SqliteConnectOptions::from_str("sqlite::memory:")?.foreign_keys(true);
        let pool = SqlitePoolOptions::new()
            .max_connections(1)
            .min_connections(1)
            .idle_timeout(None)
            .max_lifetime(None)
            .connect_with(options)
            .await?;
        Self::prepare(pool).await
    }

    async fn prepare(pool: SqlitePool) -> Result<Self, StoreError> {
        // A file that is not a database fails here, before the migrations.
        let check: String = sqlx::query_scalar("PRAGMA quick_check")
            .fetch_one(&pool)
            .await?;
        if check != "ok" {
            return Err(StoreError::Corrupt(format!("integrity check: {check}")));
        }
        sqlx::migrate!("./migrations").run(&pool).await?;
        sqlx::query(
            "UPDATE chunks SET status = 'pending', lease = NULL, owner = NULL, \
             lease_until = NULL, attempts = attempts - 1 WHERE status = 'leased'",
        )
        .execute(&pool)
        .await?;
        Ok(Self { pool })
    }

    /// The connection pool (for tests that look at the tables).
    pub fn pool(&self) -> &SqlitePool {
        &self.pool
    }
}

/// Why the file at `path` cannot hold the job store, in one line: what the
/// file system says first (SQLite calls each of these "unable to open
/// database file"), else SQLite's verdict, with its own words after it.
fn unusable(path: &Path, error: &StoreError) -> String {
    if path.is_dir() {
        return "is a directory, not a database file".to_owned();
    }
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    match std::fs::metadata(dir) {
        Ok(meta) if !meta.is_dir() => {
            return format!("cannot be created: {} is not a directory", dir.display());
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return format!(
                "cannot be created: the directory {} does not exist",
                dir.display()
            );
        }
        Err(e) => return format!("cannot be created in {}: {e}", dir.display()),
        Ok(_) => {}
    }
    let said = one_line(&error.to_string());
    let code = match error {
        StoreError::Database(sqlx::Error::Database(e))
        | StoreError::Migrate(
            MigrateError::Execute(sqlx::Error::Database(e))
            | MigrateError::ExecuteMigration(sqlx::Error::Database(e), _),
        ) => e.code().and_then(|c| c.parse::<i32>().ok()),
        _ => None,
    };
    // SQLite's primary result codes (the low byte of the extended ones).
    match code.map(|c| c & 0xff) {
        Some(8) => format!("is read-only: the service must write to it ({said})"),
        Some(11) => format!("is damaged ({said})"),
        Some(26) => {
            format!("is not a SQLite database: another kind of file, or a damaged header ({said})")
        }
        Some(14) => match std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .open(path)
        {
            Err(e) if path.exists() => format!("cannot be opened for writing: {e} ({said})"),
            _ => format!("cannot be opened or created ({said})"),
        },
        _ => match error {
            StoreError::Corrupt(detail) => format!("is damaged: {}", one_line(detail)),
            _ => said,
        },
    }
}

/// `text` on one line: its first three lines, joined, and how many more.
fn one_line(text: &str) -> String {
    let lines: Vec<&str> = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect();
    let mut shown = lines.iter().take(3).copied().collect::<Vec<_>>().join("; ");
    if lines.len() > 3 {
        shown.push_str(&format!("; and {} more lines", lines.len() - 3));
    }
    shown
}

fn to_i64(n: u64) -> i64 {
    i64::try_from(n).unwrap_or(i64::MAX)
}

fn to_u64(n: i64) -> u64 {
    u64::try_from(n).unwrap_or(0)
}

fn job_from(row: &SqliteRow) -> Result<JobRecord, StoreError> {
    let id: String = row.try_get("id")?;
    let kind: String = row.try_get("kind")?;
    let status: String = row.try_get("status")?;
    Ok(JobRecord {
        id: Uuid::parse_str(&id).map_err(|e| StoreError::Corrupt(format!("job id {id:?}: {e}")))?,
        kind: Kind::parse(&kind)
            .ok_or_else(|| StoreError::Corrupt(format!("job kind {kind:?}")))?,
        status: Status::parse(&status)
            .ok_or_else(|| StoreError::Corrupt(format!("job status {status:?}")))?,
        request: row.try_get("request")?,
        total: to_u64(row.try_get("total")?),
        done: to_u64(row.try_get("done")?),
        chunk_count: to_u64(row.try_get("chunk_count")?),
        result: row.try_get("result")?,
        error: row.try_get("error")?,
        created_at: row.try_get("created_at")?,
        started_at: row.try_get("started_at")?,
        finished_at: row.try_get("finished_at")?,
    })
}

impl SqliteStore {
    async fn job_now(&self, id: Uuid) -> Result<Option<JobRecord>, StoreError> {
        let row = sqlx::query(sql::JOB)
            .bind(id.to_string())
            .fetch_optional(&self.pool)
            .await?;
        row.as_ref().map(job_from).transpose()
    }

    async fn submit_now(&self, job: NewJob, max_active: u64) -> Result<Submitted, StoreError> {
        let mut tx = self.pool.begin_with("BEGIN IMMEDIATE").await?;
        if let Some(key) = &job.idempotency_key {
            let row = sqlx::query(sql::JOB_BY_KEY)
                .bind(key)
                .fetch_optional(&mut *tx)
                .await?;
            if let Some(row) = row {
                let existing = job_from(&row)?;
                return Ok(if existing.request == job.request {
                    Submitted::Existing(existing)
                } else {
                    Submitted::KeyReused
                });
            }
        }
        let active: i64 = sqlx::query_scalar(sql::ACTIVE).fetch_one(&mut *tx).await?;
        if to_u64(active) >= max_active {
            return Ok(Submitted::Full {
                active: to_u64(active),
            });
        }
        let id = job.id.to_string();
        sqlx::query(sql::INSERT_JOB)
            .bind(&id)
            .bind(job.kind.as_str())
            .bind(&job.request)
            .bind(&job.idempotency_key)
            .bind(to_i64(job.total))
            .bind(job.chunks.len() as i64)
            .bind(job.created_at)
            .execute(&mut *tx)
            .await?;
        for (seq, range) in job.chunks.iter().enumerate() {
            sqlx::query(sql::INSERT_CHUNK)
                .bind(&id)
                .bind(seq as i64)
                .bind(to_i64(range.start))
                .bind(to_i64(range.end))
                .execute(&mut *tx)
                .await?;
        }
        let row = sqlx::query(sql::JOB).bind(&id).fetch_one(&mut *tx).await?;
        let created = job_from(&row)?;
        tx.commit().await?;
        Ok(Submitted::Created(created))
    }

    async fn list_now(
        &self,
        status: Option<Status>,
        offset: u64,
        limit: u64,
    ) -> Result<(Vec<JobRecord>, u64), StoreError> {
        let (rows, total): (Vec<SqliteRow>, i64) = match status {
            None => (
                sqlx::query(sql::LIST_ALL)
                    .bind(to_i64(limit))
                    .bind(to_i64(offset))
                    .fetch_all(&self.pool)
                    .await?,
                sqlx::query_scalar(sql::COUNT_ALL)
                    .fetch_one(&self.pool)
                    .await?,
            ),
            Some(status) => (
                sqlx::query(sql::LIST_WITH_STATUS)
                    .bind(to_i64(limit))
                    .bind(to_i64(offset))
                    .bind(status.as_str())
                    .fetch_all(&self.pool)
                    .await?,
                sqlx::query_scalar(sql::COUNT_WITH_STATUS)
                    .bind(status.as_str())
                    .fetch_one(&self.pool)
                    .await?,
            ),
        };
        let jobs = rows.iter().map(job_from).collect::<Result<_, _>>()?;
        Ok((jobs, to_u64(total)))
    }

    async fn claim_now(
        &self,
        job: Uuid,
        owner: String,
        now: i64,
        until: i64,
    ) -> Result<Option<Lease>, StoreError> {
        let token = Uuid::new_v4().to_string();
        let id = job.to_string();
        let mut tx = self.pool.begin_with("BEGIN IMMEDIATE").await?;
        let row = sqlx::query(AssertSqlSafe(sql::claim("")))
            .bind(&token)
            .bind(&owner)
            .bind(until)
            .bind(&id)
            .fetch_optional(&mut *tx)
            .await?;
        let Some(row) = row else {
            return Ok(None);
        };
        sqlx::query(sql::START_JOB)
            .bind(&id)
            .bind(now)
            .execute(&mut *tx)
            .await?;
        tx.commit().await?;
        Ok(Some(Lease {
            job,
            seq: to_u64(row.try_get("seq")?),
            range: to_u64(row.try_get("range_start")?)..to_u64(row.try_get("range_end")?),
            token,
            attempts: to_u64(row.try_get("attempts")?),
        }))
    }

    async fn complete_now(
        &self,
        lease: Lease,
        evaluated: u64,
        result: String,
    ) -> Result<Completed, StoreError> {
        let id = lease.job.to_string();
        let mut tx = self.pool.begin_with("BEGIN IMMEDIATE").await?;
        let stored = sqlx::query(sql::COMPLETE)
            .bind(&id)
            .bind(to_i64(lease.seq))
            .bind(&lease.token)
            .bind(to_i64(evaluated))
            .bind(result)
            .execute(&mut *tx)
            .await?;
        if stored.rows_affected() != 1 {
            return Ok(Completed::Stale);
        }
        sqlx::query(sql::ADD_DONE)
            .bind(&id)
            .bind(to_i64(evaluated))
            .execute(&mut *tx)
            .await?;
        let remaining: i64 = sqlx::query_scalar(sql::REMAINING)
            .bind(&id)
            .fetch_one(&mut *tx)
            .await?;
        tx.commit().await?;
        Ok(Completed::Accepted {
            remaining: to_u64(remaining),
        })
    }

    async fn release_now(
        &self,
        lease: Lease,
        error: Option<String>,
        max_attempts: u64,
        now: i64,
    ) -> Result<(), StoreError> {
        let id = lease.job.to_string();
        let mut tx = self.pool.begin_with("BEGIN IMMEDIATE").await?;
        match error {
            Some(error) if lease.attempts >= max_attempts => {
                let failed = sqlx::query(sql::FAIL_CHUNK)
                    .bind(&id)
                    .bind(to_i64(lease.seq))
                    .bind(&lease.token)
                    .bind(&error)
                    .execute(&mut *tx)
                    .await?;
                if failed.rows_affected() == 1 {
                    let reason = format!(
                        "chunk {} failed on each of {} attempts: {error}",
                        lease.seq, lease.attempts
                    );
                    sqlx::query(sql::FINISH)
                        .bind(&id)
                        .bind(Status::Failed.as_str())
                        .bind(None::<String>)
                        .bind(reason)
                        .bind(now)
                        .execute(&mut *tx)
                        .await?;
                }
            }
            error => {
                sqlx::query(sql::RELEASE)
                    .bind(&id)
                    .bind(to_i64(lease.seq))
                    .bind(&lease.token)
                    .bind(i64::from(error.is_some()))
                    .bind(error)
                    .execute(&mut *tx)
                    .await?;
            }
        }
        tx.commit().await?;
        Ok(())
    }

    async fn finish_now(&self, job: Uuid, outcome: Outcome, now: i64) -> Result<bool, StoreError> {
        let (status, result, error) = match outcome {
            Outcome::Succeeded(result) => (Status::Succeeded, Some(result), None),
            Outcome::Failed(error) => (Status::Failed, None, Some(error)),
        };
        let done = sqlx::query(sql::FINISH)
            .bind(job.to_string())
            .bind(status.as_str())
            .bind(result)
            .bind(error)
            .bind(now)
            .execute(&self.pool)
            .await?;
        Ok(done.rows_affected() == 1)
    }

    async fn reap_now(
        &self,
        now: i64,
        max_attempts: u64,
        purge_before: i64,
    ) -> Result<Reaped, StoreError> {
        let mut tx = self.pool.begin_with("BEGIN IMMEDIATE").await?;
        let returned = sqlx::query(sql::RETURN_EXPIRED)
            .bind(now)
            .bind(to_i64(max_attempts))
            .execute(&mut *tx)
            .await?
            .rows_affected();
        sqlx::query(sql::FAIL_EXPIRED)
            .bind(now)
            .bind(to_i64(max_attempts))
            .execute(&mut *tx)
            .await?;
        let failed_chunks = sqlx::query(sql::FAILED_CHUNKS).fetch_all(&mut *tx).await?;
        let mut failed = 0;
        for row in &failed_chunks {
            let id: String = row.try_get("job_id")?;
            let seq: i64 = row.try_get("seq")?;
            let attempts: i64 = row.try_get("attempts")?;
            let error: Option<String> = row.try_get("error")?;
            let reason = format!(
                "chunk {seq} failed on each of {attempts} attempts: {}",
                error.as_deref().unwrap_or("no reason recorded")
            );
            failed += sqlx::query(sql::FINISH)
                .bind(&id)
                .bind(Status::Failed.as_str())
                .bind(None::<String>)
                .bind(reason)
                .bind(now)
                .execute(&mut *tx)
                .await?
                .rows_affected();
        }
        sqlx::query(sql::PURGE_CHUNKS)
            .bind(purge_before)
            .execute(&mut *tx)
            .await?;
        let purged = sqlx::query(sql::PURGE_JOBS)
            .bind(purge_before)
            .execute(&mut *tx)
            .await?
            .rows_affected();
        tx.commit().await?;
        Ok(Reaped {
            returned,
            failed,
            purged,
        })
    }
}

impl Store for SqliteStore {
    fn submit(&self, job: NewJob, max_active: u64) -> StoreFuture<'_, Submitted> {
        Box::pin(self.submit_now(job, max_active))
    }

    fn job(&self, id: Uuid) -> StoreFuture<'_, Option<JobRecord>> {
        Box::pin(self.job_now(id))
    }

    fn status(&self, id: Uuid) -> StoreFuture<'_, Option<Status>> {
        Box::pin(async move {
            let status: Option<String> = sqlx::query_scalar(sql::STATUS)
                .bind(id.to_string())
                .fetch_optional(&self.pool)
                .await?;
            status
                .map(|s| Status::parse(&s).ok_or(StoreError::Corrupt(format!("job status {s:?}"))))
                .transpose()
        })
    }

    fn list(
        &self,
        status: Option<Status>,
        offset: u64,
        limit: u64,
    ) -> StoreFuture<'_, (Vec<JobRecord>, u64)> {
        Box::pin(self.list_now(status, offset, limit))
    }

    fn cancel(&self, id: Uuid, now: i64) -> StoreFuture<'_, Option<JobRecord>> {
        Box::pin(async move {
            sqlx::query(sql::CANCEL)
                .bind(id.to_string())
                .bind(now)
                .execute(&self.pool)
                .await?;
            self.job_now(id).await
        })
    }

    fn active(&self) -> StoreFuture<'_, u64> {
        Box::pin(async move {
            let n: i64 = sqlx::query_scalar(sql::ACTIVE)
                .fetch_one(&self.pool)
                .await?;
            Ok(to_u64(n))
        })
    }

    fn next_job(&self, skip: Vec<Uuid>) -> StoreFuture<'_, Option<JobRecord>> {
        Box::pin(async move {
            let ids: Vec<String> = sqlx::query_scalar(sql::NEXT_JOBS)
                .bind(skip.len() as i64 + 1)
                .fetch_all(&self.pool)
                .await?;
            let skipped: Vec<String> = skip.iter().map(Uuid::to_string).collect();
            let Some(id) = ids.into_iter().find(|id| !skipped.contains(id)) else {
                return Ok(None);
            };
            let id = Uuid::parse_str(&id)
                .map_err(|e| StoreError::Corrupt(format!("job id {id:?}: {e}")))?;
            self.job_now(id).await
        })
    }

    fn claim(
        &self,
        job: Uuid,
        owner: String,
        now: i64,
        until: i64,
    ) -> StoreFuture<'_, Option<Lease>> {
        Box::pin(self.claim_now(job, owner, now, until))
    }

    fn renew(&self, lease: Lease, until: i64) -> StoreFuture<'_, bool> {
        Box::pin(async move {
            let renewed = sqlx::query(sql::RENEW)
                .bind(lease.job.to_string())
                .bind(to_i64(lease.seq))
                .bind(&lease.token)
                .bind(until)
                .execute(&self.pool)
                .await?;
            Ok(renewed.rows_affected() == 1)
        })
    }

    fn complete(&self, lease: Lease, evaluated: u64, result: String) -> StoreFuture<'_, Completed> {
        Box::pin(self.complete_now(lease, evaluated, result))
    }

    fn release(
        &self,
        lease: Lease,
        error: Option<String>,
        max_attempts: u64,
        now: i64,
    ) -> StoreFuture<'_, ()> {
        Box::pin(self.release_now(lease, error, max_attempts, now))
    }

    fn results(&self, job: Uuid) -> StoreFuture<'_, Vec<String>> {
        Box::pin(async move {
            let results: Vec<String> = sqlx::query_scalar(sql::RESULTS)
                .bind(job.to_string())
                .fetch_all(&self.pool)
                .await?;
            Ok(results)
        })
    }

    fn finish(&self, job: Uuid, outcome: Outcome, now: i64) -> StoreFuture<'_, bool> {
        Box::pin(self.finish_now(job, outcome, now))
    }

    fn reap(&self, now: i64, max_attempts: u64, purge_before: i64) -> StoreFuture<'_, Reaped> {
        Box::pin(self.reap_now(now, max_attempts, purge_before))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn new_job(key: Option<&str>, request: &str, chunks: u64) -> NewJob {
        NewJob {
            id: Uuid::new_v4(),
            kind: Kind::Pairs,
            request: request.to_owned(),
            idempotency_key: key.map(str::to_owned),
            total: chunks * 10,
            chunks: (0..chunks).map(|i| i * 5..(i + 1) * 5).collect(),
            created_at: 1_000,
        }
    }

    async fn created(store: &SqliteStore, job: NewJob) -> JobRecord {
        match store.submit(job, 10).await.expect("submits") {
            Submitted::Created(job) => job,
            other => panic!("not created: {other:?}"),
        }
    }

    async fn claim(store: &SqliteStore, job: Uuid, now: i64) -> Option<Lease> {
        store
            .claim(job, "w".to_owned(), now, now + 100)
            .await
            .expect("claims")
    }

    #[tokio::test]
    async fn chunks_are_claimed_in_order_completed_once_and_the_job_ends() {
        let store = SqliteStore::memory().await.expect("a store");
        let job = created(&store, new_job(None, "{}", 2)).await;
        assert_eq!((job.status, job.chunk_count), (Status::Queued, 2));
        let first = claim(&store, job.id, 2_000).await.expect("a chunk");
        assert_eq!(
            (first.seq, first.range.clone(), first.attempts),
            (0, 0..5, 1)
        );
        let running = store.job(job.id).await.expect("reads").expect("a job");
        assert_eq!(
            (running.status, running.started_at),
            (Status::Running, Some(2_000))
        );
        let second = claim(&store, job.id, 2_000).await.expect("a chunk");
        assert_eq!(second.seq, 1);
        assert_eq!(claim(&store, job.id, 2_000).await, None, "none left");
        let done = store.complete(first.clone(), 10, "a".to_owned()).await;
        assert_eq!(
            done.expect("completes"),
            Completed::Accepted { remaining: 1 }
        );
        // The same result again changes nothing.
        let again = store.complete(first, 10, "b".to_owned()).await;
        assert_eq!(again.expect("answers"), Completed::Stale);
        let done = store.complete(second, 10, "c".to_owned()).await;
        assert_eq!(
            done.expect("completes"),
            Completed::Accepted { remaining: 0 }
        );
        assert_eq!(store.results(job.id).await.expect("reads"), ["a", "c"]);
        let outcome = Outcome::Succeeded("answer".to_owned());
        assert!(store
            .finish(job.id, outcome.clone(), 3_000)
            .await
            .expect("ends"));
        assert!(!store.finish(job.id, outcome, 3_000).await.expect("answers"));
        let ended = store.job(job.id).await.expect("reads").expect("a job");
        assert_eq!(ended.status, Status::Succeeded);
        assert_eq!((ended.done, ended.result.as_deref()), (20, Some("answer")));
    }

    #[tokio::test]
    async fn an_expired_lease_is_reclaimed_and_the_late_result_changes_nothing() {
        let store = SqliteStore::memory().await.expect("a store");
        let job = created(&store, new_job(None, "{}", 1)).await;
        let lost = claim(&store, job.id, 0).await.expect("a chunk");
        // Not expired yet: nothing to reap.
        let reaped = store.reap(50, 3, 0).await.expect("reaps");
        assert_eq!(reaped.returned, 0);
        let reaped = store.reap(101, 3, 0).await.expect("reaps");
        assert_eq!(reaped.returned, 1);
        let taken = claim(&store, job.id, 200).await.expect("claimed again");
        assert_eq!((taken.seq, taken.attempts), (0, 2));
        assert!(!store.renew(lost.clone(), 999).await.expect("answers"));
        let late = store.complete(lost, 10, "late".to_owned()).await;
        assert_eq!(late.expect("answers"), Completed::Stale);
        let done = store.complete(taken, 10, "fresh".to_owned()).await;
        assert_eq!(
            done.expect("completes"),
            Completed::Accepted { remaining: 0 }
        );
        assert_eq!(store.results(job.id).await.expect("reads"), ["fresh"]);
        let job = store.job(job.id).await.expect("reads").expect("a job");
        assert_eq!(job.done, 10, "counted once");
    }

    #[tokio::test]
    async fn a_chunk_that_fails_on_every_attempt_fails_its_job() {
        let store = SqliteStore::memory().await.expect("a store");
        let job = created(&store, new_job(None, "{}", 1)).await;
        for attempt in 1..=2 {
            let lease = claim(&store, job.id, 0).await.expect("a chunk");
            assert_eq!(lease.attempts, attempt);
            let error = Some("boom".to_owned());
            store.release(lease, error, 3, 0).await.expect("releases");
        }
        // Expiry counts as an attempt too.
        claim(&store, job.id, 0).await.expect("a chunk");
        let reaped = store.reap(1_000, 3, 0).await.expect("reaps");
        assert_eq!(reaped.failed, 1);
        let failed = store.job(job.id).await.expect("reads").expect("a job");
        assert_eq!(failed.status, Status::Failed);
        assert!(failed.error.expect("a reason").contains("3 attempts"));
        assert_eq!(claim(&store, job.id, 2_000).await, None);
    }

    #[tokio::test]
    async fn a_release_without_error_is_not_an_attempt() {
        let store = SqliteStore::memory().await.expect("a store");
        let job = created(&store, new_job(None, "{}", 1)).await;
        let lease = claim(&store, job.id, 0).await.expect("a chunk");
        store.release(lease, None, 1, 0).await.expect("releases");
        let lease = claim(&store, job.id, 0).await.expect("claimed again");
        assert_eq!(lease.attempts, 1);
    }

    #[tokio::test]
    async fn cancelling_stops_claims_while_queued_and_while_running() {
        let store = SqliteStore::memory().await.expect("a store");
        let queued = created(&store, new_job(None, "{}", 2)).await;
        let job = store
            .cancel(queued.id, 5)
            .await
            .expect("cancels")
            .expect("a job");
        assert_eq!((job.status, job.finished_at), (Status::Cancelled, Some(5)));
        assert_eq!(claim(&store, queued.id, 6).await, None);
        let running = created(&store, new_job(None, "{}", 2)).await;
        let lease = claim(&store, running.id, 0).await.expect("a chunk");
        store.cancel(running.id, 5).await.expect("cancels");
        assert_eq!(claim(&store, running.id, 6).await, None);
        assert_eq!(
            store.status(running.id).await.expect("reads"),
            Some(Status::Cancelled)
        );
        assert!(!store
            .finish(running.id, Outcome::Succeeded("x".to_owned()), 7)
            .await
            .expect("answers"));
        store.release(lease, None, 3, 7).await.expect("releases");
        assert_eq!(store.next_job(vec![]).await.expect("reads"), None);
    }

    #[tokio::test]
    async fn submission_is_idempotent_by_key_and_bounded() {
        let store = SqliteStore::memory().await.expect("a store");
        let first = created(&store, new_job(Some("k"), "{\"a\":1}", 1)).await;
        let same = store.submit(new_job(Some("k"), "{\"a\":1}", 1), 10).await;
        assert_eq!(same.expect("answers"), Submitted::Existing(first.clone()));
        let other = store.submit(new_job(Some("k"), "{\"a\":2}", 1), 10).await;
        assert_eq!(other.expect("answers"), Submitted::KeyReused);
        let full = store.submit(new_job(None, "{}", 1), 1).await;
        assert_eq!(full.expect("answers"), Submitted::Full { active: 1 });
        assert_eq!(store.active().await.expect("counts"), 1);
    }

    #[tokio::test]
    async fn finished_jobs_are_removed_after_their_retention() {
        let store = SqliteStore::memory().await.expect("a store");
        let job = created(&store, new_job(None, "{}", 1)).await;
        store.cancel(job.id, 10).await.expect("cancels");
        assert_eq!(store.reap(20, 3, 10).await.expect("reaps").purged, 0);
        assert_eq!(store.reap(20, 3, 11).await.expect("reaps").purged, 1);
        assert_eq!(store.job(job.id).await.expect("reads"), None);
    }

    #[tokio::test]
    async fn a_corrupt_file_fails_at_opening() {
        let path = std::env::temp_dir().join(format!("graspmap-corrupt-{}.db", Uuid::new_v4()));
        std::fs::write(&path, vec![0x5a; 8192]).expect("writes");
        let opened = SqliteStore::open(&path.to_string_lossy()).await;
        let _ = std::fs::remove_file(&path);
        assert!(opened.is_err(), "opened a corrupt file");
    }
}
