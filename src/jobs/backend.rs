//! The SQL job store, written once for SQLite and PostgreSQL: [`SqlStore`]
//! runs the shared statements of [`super::sql`] (each write in one
//! transaction) and implements [`Store`]; its [`Dialect`] holds the few
//! things the two databases do differently: how a writing transaction
//! begins, the claim's row lock, what serialises submissions and the reaper
//! across processes, and how other processes hear of a change.

use std::fmt::Debug;
use std::future::Future;

use sqlx::{
    ColumnIndex, Database, Decode, Encode, Executor, FromRow, IntoArguments, Pool, Transaction,
    Type,
};
use tokio::sync::broadcast;
use uuid::Uuid;

use super::answer::{Answer, Page, Ranking};
use super::sql;
use super::store::{
    Claim, Completed, Failure, JobRecord, Kind, Lease, NewJob, Outcome, Reaped, Reaping, Signal,
    Status, Store, StoreError, StoreFuture, Submitted, Window,
};

/// What a [`Dialect`] serialises across processes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Serialised {
    /// A submission: its idempotency and queue-size checks, then its insert.
    Submission,
    /// A reaper's pass (another process's pass at the same time is skipped).
    Reaper,
}

/// What one database does its own way; the rest of the store is shared.
pub trait Dialect: Debug + Send + Sync + 'static {
    /// The sqlx driver.
    type Db: Database;

    /// The row lock of the claim's sub-select (`""` when the transaction
    /// already excludes every other writer).
    const CLAIM_LOCK: &'static str;

    /// A transaction that will write.
    fn begin_write(
        pool: &Pool<Self::Db>,
    ) -> impl Future<Output = sqlx::Result<Transaction<'static, Self::Db>>> + Send;

    /// Takes the lock that makes `what` exclusive across processes; false
    /// when another process holds it and `what` is to be skipped.
    fn serialise(
        tx: &mut Transaction<'_, Self::Db>,
        what: Serialised,
    ) -> impl Future<Output = sqlx::Result<bool>> + Send;

    /// Tells other processes about the change to job `job` at commit.
    fn announce(
        &self,
        tx: &mut Transaction<'_, Self::Db>,
        signal: Signal,
        job: &str,
    ) -> impl Future<Output = sqlx::Result<()>> + Send;

    /// The changes other processes announce; `None` when only this process
    /// writes.
    fn signals(&self) -> Option<broadcast::Receiver<Signal>>;

    /// The rows a statement changed.
    fn rows_affected(result: &<Self::Db as Database>::QueryResult) -> u64;

    /// The database's own check of its pages, where it has one that reads
    /// them from the disk (SQLite); the shared statements of
    /// [`Store::check`] read the tables besides.
    fn integrity(pool: &Pool<Self::Db>) -> impl Future<Output = Result<(), StoreError>> + Send;
}

/// The job store over a database of dialect `D`.
#[derive(Debug, Clone)]
pub struct SqlStore<D: Dialect> {
    pool: Pool<D::Db>,
    dialect: D,
    /// [`sql::CLAIM`] with the dialect's row lock.
    claim: String,
}

impl<D: Dialect> SqlStore<D> {
    /// The store over `pool`, whose schema is up to date.
    pub(crate) fn new(pool: Pool<D::Db>, dialect: D) -> Self {
        Self {
            pool,
            dialect,
            claim: sql::claim(D::CLAIM_LOCK),
        }
    }

    /// The connection pool (for tests that look at the tables).
    pub fn pool(&self) -> &Pool<D::Db> {
        &self.pool
    }
}

fn to_i64(n: u64) -> i64 {
    i64::try_from(n).unwrap_or(i64::MAX)
}

/// A count or position read back: never negative in a store this version
/// wrote.
fn count(what: &str, n: i64) -> Result<u64, StoreError> {
    u64::try_from(n).map_err(|_| StoreError::Corrupt(format!("{what} {n} is negative")))
}

fn job_id(text: &str) -> Result<Uuid, StoreError> {
    Uuid::parse_str(text).map_err(|e| StoreError::Corrupt(format!("job id {text:?}: {e}")))
}

fn status(name: &str) -> Result<Status, StoreError> {
    Status::parse(name).ok_or_else(|| StoreError::Corrupt(format!("job status {name:?}")))
}

/// A job's summary row (the columns of [`sql::JOB`]).
#[derive(FromRow)]
struct JobRow {
    id: String,
    kind: String,
    status: String,
    total: i64,
    done: i64,
    chunk_count: i64,
    error: Option<String>,
    created_at: i64,
    started_at: Option<i64>,
    finished_at: Option<i64>,
}

/// A succeeded job's answer row (the columns of [`sql::ANSWER`]).
#[derive(FromRow)]
struct AnswerRow {
    kind: String,
    result: Option<String>,
    result_head: Option<String>,
    result_tail: Option<String>,
    result_rows: Option<i64>,
}

impl TryFrom<JobRow> for JobRecord {
    type Error = StoreError;

    fn try_from(row: JobRow) -> Result<Self, StoreError> {
        Ok(JobRecord {
            id: job_id(&row.id)?,
            kind: Kind::parse(&row.kind)
                .ok_or_else(|| StoreError::Corrupt(format!("job kind {:?}", row.kind)))?,
            status: status(&row.status)?,
            total: count("total", row.total)?,
            done: count("done", row.done)?,
            chunk_count: count("chunk_count", row.chunk_count)?,
            error: row.error,
            created_at: row.created_at,
            started_at: row.started_at,
            finished_at: row.finished_at,
        })
    }
}

/// The store over any database whose driver converts what it stores.
impl<D: Dialect> Store for SqlStore<D>
where
    for<'c> &'c mut <D::Db as Database>::Connection: Executor<'c, Database = D::Db>,
    <D::Db as Database>::Arguments: IntoArguments<D::Db>,
    for<'r> JobRow: FromRow<'r, <D::Db as Database>::Row>,
    for<'r> AnswerRow: FromRow<'r, <D::Db as Database>::Row>,
    for<'r> String: Encode<'r, D::Db> + Decode<'r, D::Db> + Type<D::Db>,
    for<'r> Option<String>: Encode<'r, D::Db>,
    for<'r> Option<&'r str>: Encode<'r, D::Db>,
    for<'r> Option<i64>: Encode<'r, D::Db>,
    for<'r> &'r str: Encode<'r, D::Db> + Type<D::Db>,
    for<'r> i64: Encode<'r, D::Db> + Decode<'r, D::Db> + Type<D::Db>,
    usize: ColumnIndex<<D::Db as Database>::Row>,
{
    fn submit(&self, job: NewJob, max_active: u64) -> StoreFuture<'_, Submitted> {
        Box::pin(async move {
            let mut tx = D::begin_write(&self.pool).await?;
            D::serialise(&mut tx, Serialised::Submission).await?;
            if let Some(key) = &job.idempotency_key {
                let keyed: Option<(String, String)> = sqlx::query_as(sql::REQUEST_BY_KEY)
                    .bind(key)
                    .fetch_optional(&mut *tx)
                    .await?;
                if let Some((id, request)) = keyed {
                    if request != job.request {
                        return Ok(Submitted::KeyReused);
                    }
                    let row: JobRow = sqlx::query_as(sql::JOB)
                        .bind(id)
                        .fetch_one(&mut *tx)
                        .await?;
                    return Ok(Submitted::Existing(JobRecord::try_from(row)?));
                }
            }
            let active: i64 = sqlx::query_scalar(sql::ACTIVE).fetch_one(&mut *tx).await?;
            let active = count("a count of active jobs", active)?;
            if active >= max_active {
                return Ok(Submitted::Full { active });
            }
            let id = job.id.to_string();
            sqlx::query(sql::INSERT_JOB)
                .bind(&id)
                .bind(job.kind.as_str())
                .bind(&job.request)
                .bind(&job.idempotency_key)
                .bind(to_i64(job.total))
                .bind(to_i64(job.chunks.len() as u64))
                .bind(job.created_at)
                .execute(&mut *tx)
                .await?;
            let numbered: Vec<(i64, i64, i64)> = job
                .chunks
                .iter()
                .enumerate()
                .map(|(seq, r)| (to_i64(seq as u64), to_i64(r.start), to_i64(r.end)))
                .collect();
            for batch in numbered.chunks(sql::CHUNKS_PER_INSERT) {
                let mut insert = sqlx::QueryBuilder::new(sql::INSERT_CHUNKS);
                insert.push_values(batch, |mut row, &(seq, start, end)| {
                    row.push_bind(id.clone())
                        .push_bind(seq)
                        .push_bind(start)
                        .push_bind(end)
                        .push("'pending'");
                });
                insert.build().execute(&mut *tx).await?;
            }
            let row: JobRow = sqlx::query_as(sql::JOB)
                .bind(&id)
                .fetch_one(&mut *tx)
                .await?;
            let created = JobRecord::try_from(row)?;
            self.dialect.announce(&mut tx, Signal::Work, &id).await?;
            tx.commit().await?;
            Ok(Submitted::Created(created))
        })
    }

    fn job(&self, id: Uuid) -> StoreFuture<'_, Option<JobRecord>> {
        Box::pin(async move {
            let row: Option<JobRow> = sqlx::query_as(sql::JOB)
                .bind(id.to_string())
                .fetch_optional(&self.pool)
                .await?;
            row.map(JobRecord::try_from).transpose()
        })
    }

    fn request(&self, id: Uuid) -> StoreFuture<'_, Option<String>> {
        Box::pin(async move {
            let request: Option<String> = sqlx::query_scalar(sql::REQUEST)
                .bind(id.to_string())
                .fetch_optional(&self.pool)
                .await?;
            Ok(request)
        })
    }

    fn answer(&self, id: Uuid, window: Window) -> StoreFuture<'_, Option<Page>> {
        Box::pin(async move {
            let text = id.to_string();
            let row: Option<AnswerRow> = sqlx::query_as(sql::ANSWER)
                .bind(&text)
                .fetch_optional(&self.pool)
                .await?;
            let Some(row) = row else {
                return Ok(None);
            };
            let missing = || StoreError::Corrupt(format!("job {id} succeeded without an answer"));
            let (Some(head), Some(tail), Some(total)) =
                (row.result_head, row.result_tail, row.result_rows)
            else {
                let whole = row.result.ok_or_else(missing)?;
                return Ok(Some(match Kind::parse(&row.kind) {
                    Some(Kind::Evaluate) => Page::Whole(whole),
                    _ => Page::Unsplit(whole),
                }));
            };
            let total = count("result_rows", total)?;
            let rows: Vec<String> = sqlx::query_scalar(sql::ANSWER_ROWS)
                .bind(&text)
                .bind(to_i64(window.offset))
                .bind(to_i64(window.limit))
                .fetch_all(&self.pool)
                .await?;
            // Fewer rows than the count says: the job was removed meanwhile.
            if rows.len() as u64 != total.saturating_sub(window.offset).min(window.limit) {
                return Ok(None);
            }
            let ranking = Ranking { head, rows, tail };
            Ok(Some(Page::Rows { ranking, total }))
        })
    }

    fn status(&self, id: Uuid) -> StoreFuture<'_, Option<Status>> {
        Box::pin(async move {
            let name: Option<String> = sqlx::query_scalar(sql::STATUS)
                .bind(id.to_string())
                .fetch_optional(&self.pool)
                .await?;
            name.as_deref().map(status).transpose()
        })
    }

    fn list(
        &self,
        status: Option<Status>,
        window: Window,
    ) -> StoreFuture<'_, (Vec<JobRecord>, u64)> {
        Box::pin(async move {
            let (rows, counted) = match status {
                None => (
                    sqlx::query_as(sql::LIST_ALL),
                    sqlx::query_scalar(sql::COUNT_ALL),
                ),
                Some(status) => (
                    sqlx::query_as(sql::LIST_WITH_STATUS),
                    sqlx::query_scalar(sql::COUNT_WITH_STATUS).bind(status.as_str()),
                ),
            };
            let mut rows = rows.bind(to_i64(window.limit)).bind(to_i64(window.offset));
            if let Some(status) = status {
                rows = rows.bind(status.as_str());
            }
            let rows: Vec<JobRow> = rows.fetch_all(&self.pool).await?;
            let total: i64 = counted.fetch_one(&self.pool).await?;
            let jobs = rows.into_iter().map(JobRecord::try_from);
            Ok((
                jobs.collect::<Result<_, _>>()?,
                count("a count of jobs", total)?,
            ))
        })
    }

    fn cancel(&self, id: Uuid, now: i64) -> StoreFuture<'_, Option<JobRecord>> {
        Box::pin(async move {
            let text = id.to_string();
            let mut tx = D::begin_write(&self.pool).await?;
            let cancelled = sqlx::query(sql::CANCEL)
                .bind(&text)
                .bind(now)
                .execute(&mut *tx)
                .await?;
            if D::rows_affected(&cancelled) == 1 {
                self.dialect
                    .announce(&mut tx, Signal::Change, &text)
                    .await?;
            }
            tx.commit().await?;
            self.job(id).await
        })
    }

    fn remove(&self, id: Uuid) -> StoreFuture<'_, bool> {
        Box::pin(async move {
            let text = id.to_string();
            let mut tx = D::begin_write(&self.pool).await?;
            for statement in [sql::REMOVE_ANSWER_ROWS, sql::REMOVE_CHUNKS] {
                sqlx::query(statement).bind(&text).execute(&mut *tx).await?;
            }
            let removed = sqlx::query(sql::REMOVE_JOB)
                .bind(&text)
                .execute(&mut *tx)
                .await?;
            let removed = D::rows_affected(&removed) == 1;
            if removed {
                self.dialect
                    .announce(&mut tx, Signal::Change, &text)
                    .await?;
            }
            tx.commit().await?;
            Ok(removed)
        })
    }

    fn active(&self) -> StoreFuture<'_, u64> {
        Box::pin(async move {
            let active: i64 = sqlx::query_scalar(sql::ACTIVE)
                .fetch_one(&self.pool)
                .await?;
            count("a count of active jobs", active)
        })
    }

    fn next_job(&self, skip: Vec<Uuid>) -> StoreFuture<'_, Option<JobRecord>> {
        Box::pin(async move {
            let ids: Vec<String> = sqlx::query_scalar(sql::NEXT_JOBS)
                .bind(to_i64(skip.len() as u64 + 1))
                .fetch_all(&self.pool)
                .await?;
            let skipped: Vec<String> = skip.iter().map(Uuid::to_string).collect();
            match ids.into_iter().find(|id| !skipped.contains(id)) {
                Some(id) => self.job(job_id(&id)?).await,
                None => Ok(None),
            }
        })
    }

    fn claim(&self, job: Uuid, claim: Claim) -> StoreFuture<'_, Option<Lease>> {
        Box::pin(async move {
            let token = Uuid::new_v4().to_string();
            let id = job.to_string();
            let mut tx = D::begin_write(&self.pool).await?;
            let leased: Option<(i64, i64, i64, i64)> =
                sqlx::query_as(sqlx::AssertSqlSafe(self.claim.as_str()))
                    .bind(&token)
                    .bind(&claim.owner)
                    .bind(claim.until)
                    .bind(&id)
                    .fetch_optional(&mut *tx)
                    .await?;
            let Some((seq, start, end, attempts)) = leased else {
                return Ok(None);
            };
            let started = sqlx::query(sql::START_JOB)
                .bind(&id)
                .bind(claim.now)
                .execute(&mut *tx)
                .await?;
            if D::rows_affected(&started) == 1 {
                self.dialect.announce(&mut tx, Signal::Change, &id).await?;
            }
            tx.commit().await?;
            Ok(Some(Lease {
                job,
                seq: count("seq", seq)?,
                range: count("range_start", start)?..count("range_end", end)?,
                token,
                attempts: count("attempts", attempts)?,
            }))
        })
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
            Ok(D::rows_affected(&renewed) == 1)
        })
    }

    fn set_total(&self, job: Uuid, total: u64) -> StoreFuture<'_, bool> {
        Box::pin(async move {
            let set = sqlx::query(sql::SET_TOTAL)
                .bind(job.to_string())
                .bind(to_i64(total))
                .execute(&self.pool)
                .await?;
            Ok(D::rows_affected(&set) == 1)
        })
    }

    fn complete(&self, lease: Lease, evaluated: u64, result: String) -> StoreFuture<'_, Completed> {
        Box::pin(async move {
            let id = lease.job.to_string();
            let mut tx = D::begin_write(&self.pool).await?;
            let stored = sqlx::query(sql::COMPLETE)
                .bind(&id)
                .bind(to_i64(lease.seq))
                .bind(&lease.token)
                .bind(to_i64(evaluated))
                .bind(result)
                .execute(&mut *tx)
                .await?;
            if D::rows_affected(&stored) != 1 {
                return Ok(Completed::Stale);
            }
            // The job's row lock (taken here) orders concurrent
            // completions, so that exactly one sees none remaining.
            sqlx::query(sql::ADD_DONE)
                .bind(&id)
                .bind(to_i64(evaluated))
                .execute(&mut *tx)
                .await?;
            let remaining: i64 = sqlx::query_scalar(sql::REMAINING)
                .bind(&id)
                .fetch_one(&mut *tx)
                .await?;
            self.dialect.announce(&mut tx, Signal::Change, &id).await?;
            tx.commit().await?;
            Ok(Completed::Accepted {
                remaining: count("a count of chunks", remaining)?,
            })
        })
    }

    fn release(&self, lease: Lease, failure: Option<Failure>, now: i64) -> StoreFuture<'_, ()> {
        Box::pin(async move {
            let id = lease.job.to_string();
            let mut tx = D::begin_write(&self.pool).await?;
            match failure {
                Some(failure) if lease.attempts >= failure.max_attempts => {
                    sqlx::query(sql::FAIL_CHUNK)
                        .bind(&id)
                        .bind(to_i64(lease.seq))
                        .bind(&lease.token)
                        .bind(&failure.error)
                        .execute(&mut *tx)
                        .await?;
                    let failed: Vec<String> = sqlx::query_scalar(sql::FAIL_JOB)
                        .bind(now)
                        .bind(&id)
                        .fetch_all(&mut *tx)
                        .await?;
                    for id in &failed {
                        self.dialect.announce(&mut tx, Signal::Change, id).await?;
                    }
                }
                failure => {
                    let released = sqlx::query(sql::RELEASE)
                        .bind(&id)
                        .bind(to_i64(lease.seq))
                        .bind(&lease.token)
                        .bind(i64::from(failure.is_some()))
                        .bind(failure.map(|f| f.error))
                        .execute(&mut *tx)
                        .await?;
                    if D::rows_affected(&released) == 1 {
                        self.dialect.announce(&mut tx, Signal::Work, &id).await?;
                    }
                }
            }
            tx.commit().await?;
            Ok(())
        })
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
        Box::pin(async move {
            let (status, whole, ranking, error) = match outcome {
                Outcome::Succeeded(Answer::Whole(text)) => {
                    (Status::Succeeded, Some(text), None, None)
                }
                Outcome::Succeeded(Answer::Ranking(r)) => (Status::Succeeded, None, Some(r), None),
                Outcome::Failed(error) => (Status::Failed, None, None, Some(error)),
            };
            let id = job.to_string();
            let mut tx = D::begin_write(&self.pool).await?;
            let done = sqlx::query(sql::FINISH)
                .bind(&id)
                .bind(status.as_str())
                .bind(whole)
                .bind(error)
                .bind(now)
                .bind(ranking.as_ref().map(|r| r.head.as_str()))
                .bind(ranking.as_ref().map(|r| r.tail.as_str()))
                .bind(ranking.as_ref().map(|r| to_i64(r.rows.len() as u64)))
                .execute(&mut *tx)
                .await?;
            let ended = D::rows_affected(&done) == 1;
            if ended {
                let rows = ranking.map(|r| r.rows).unwrap_or_default();
                let numbered: Vec<(i64, String)> = (0..).zip(rows).collect();
                for batch in numbered.chunks(sql::ANSWER_ROWS_PER_INSERT) {
                    let mut insert = sqlx::QueryBuilder::new(sql::INSERT_ANSWER_ROWS);
                    insert.push_values(batch, |mut row, (seq, body)| {
                        row.push_bind(id.clone())
                            .push_bind(*seq)
                            .push_bind(body.clone());
                    });
                    insert.build().execute(&mut *tx).await?;
                }
                self.dialect.announce(&mut tx, Signal::Change, &id).await?;
            }
            tx.commit().await?;
            Ok(ended)
        })
    }

    fn reap(&self, pass: Reaping) -> StoreFuture<'_, Reaped> {
        Box::pin(async move {
            let mut tx = D::begin_write(&self.pool).await?;
            if !D::serialise(&mut tx, Serialised::Reaper).await? {
                return Ok(Reaped::default());
            }
            let returned = sqlx::query(sql::RETURN_EXPIRED)
                .bind(pass.now)
                .bind(to_i64(pass.max_attempts))
                .execute(&mut *tx)
                .await?;
            let returned = D::rows_affected(&returned);
            sqlx::query(sql::FAIL_EXPIRED)
                .bind(pass.now)
                .bind(to_i64(pass.max_attempts))
                .execute(&mut *tx)
                .await?;
            let failed: Vec<String> = sqlx::query_scalar(sql::FAIL_JOBS)
                .bind(pass.now)
                .fetch_all(&mut *tx)
                .await?;
            for id in &failed {
                self.dialect.announce(&mut tx, Signal::Change, id).await?;
            }
            for statement in [sql::PURGE_ANSWER_ROWS, sql::PURGE_CHUNKS] {
                sqlx::query(statement)
                    .bind(pass.purge_before)
                    .bind(to_i64(pass.retained))
                    .execute(&mut *tx)
                    .await?;
            }
            let purged = sqlx::query(sql::PURGE_JOBS)
                .bind(pass.purge_before)
                .bind(to_i64(pass.retained))
                .execute(&mut *tx)
                .await?;
            let purged = D::rows_affected(&purged);
            if returned > 0 {
                self.dialect.announce(&mut tx, Signal::Work, "").await?;
            }
            tx.commit().await?;
            Ok(Reaped {
                returned,
                failed: failed.len() as u64,
                purged,
            })
        })
    }

    fn ping(&self) -> StoreFuture<'_, ()> {
        Box::pin(async move {
            sqlx::query(sql::PING).execute(&self.pool).await?;
            Ok(())
        })
    }

    fn check(&self) -> StoreFuture<'_, ()> {
        Box::pin(async move {
            // Every table and column the service reads, for a job that is
            // not there (the nil id) and the list's first row.
            let none = Uuid::nil().to_string();
            for statement in [
                sql::JOB,
                sql::REQUEST,
                sql::ANSWER,
                sql::RESULTS,
                sql::STATUS,
            ] {
                sqlx::query(statement)
                    .bind(&none)
                    .fetch_optional(&self.pool)
                    .await?;
            }
            sqlx::query(sql::ANSWER_ROWS)
                .bind(&none)
                .bind(0_i64)
                .bind(1_i64)
                .fetch_optional(&self.pool)
                .await?;
            let first: Option<JobRow> = sqlx::query_as(sql::LIST_ALL)
                .bind(1_i64)
                .bind(0_i64)
                .fetch_optional(&self.pool)
                .await?;
            first.map(JobRecord::try_from).transpose()?;
            let active: i64 = sqlx::query_scalar(sql::ACTIVE)
                .fetch_one(&self.pool)
                .await?;
            count("a count of active jobs", active)?;
            D::integrity(&self.pool).await
        })
    }

    fn signals(&self) -> Option<broadcast::Receiver<Signal>> {
        self.dialect.signals()
    }
}
