//! The body of a SQL backend of [`super::store::Store`], written once for
//! SQLite and PostgreSQL: `sql_store!` expands, in a backend's module, to
//! the row decoding, the statements' sequences (each write in one
//! transaction) and the `Store` impl, all over the shared SQL of
//! [`super::sql`].
//!
//! The backend type provides the few things that differ, as inherent items:
//! - `const CLAIM_LOCK: &str`, the row lock of the claim's sub-select;
//! - `async fn begin_write(&self) -> sqlx::Result<Transaction<'static, DB>>`,
//!   a transaction that will write;
//! - `async fn serialise(tx: &mut Transaction<'_, DB>, what: Serialised) -> sqlx::Result<bool>`,
//!   taking the lock that makes submissions (check then insert) or the
//!   reaper exclusive across processes; false when another process reaps;
//! - `async fn announce(&self, tx: &mut Transaction<'_, DB>, signal: Signal, job: &str) -> sqlx::Result<()>`,
//!   telling other processes about the change at commit;
//! - `fn subscribe(&self) -> Option<broadcast::Receiver<Signal>>`, the
//!   announcements of the others.

/// What `sql_store!`'s backends serialise across processes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Serialised {
    /// A submission: its idempotency and queue-size checks, then its insert.
    Submission,
    /// A reaper's pass (another process's pass at the same time is skipped).
    Reaper,
}

/// Expands to the shared body of a SQL backend: `sql_store!(Type, RowType)`.
macro_rules! sql_store {
    ($store:ty, $row:ty) => {
        use sqlx::Row as _;
        use $crate::jobs::backend::Serialised;
        use $crate::jobs::sql;
        use $crate::jobs::store::{
            Completed, JobRecord, Kind, Lease, NewJob, Outcome, Reaped, Signal, Status, Store,
            StoreError, StoreFuture, Submitted,
        };

        fn to_i64(n: u64) -> i64 {
            i64::try_from(n).unwrap_or(i64::MAX)
        }

        fn to_u64(n: i64) -> u64 {
            u64::try_from(n).unwrap_or(0)
        }

        fn job_from(row: &$row) -> Result<JobRecord, StoreError> {
            let id: String = row.try_get("id")?;
            let kind: String = row.try_get("kind")?;
            let status: String = row.try_get("status")?;
            Ok(JobRecord {
                id: uuid::Uuid::parse_str(&id)
                    .map_err(|e| StoreError::Corrupt(format!("job id {id:?}: {e}")))?,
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

        impl $store {
            async fn job_now(&self, id: uuid::Uuid) -> Result<Option<JobRecord>, StoreError> {
                let row = sqlx::query(sql::JOB)
                    .bind(id.to_string())
                    .fetch_optional(&self.pool)
                    .await?;
                row.as_ref().map(job_from).transpose()
            }

            async fn submit_now(
                &self,
                job: NewJob,
                max_active: u64,
            ) -> Result<Submitted, StoreError> {
                let mut tx = self.begin_write().await?;
                Self::serialise(&mut tx, Serialised::Submission).await?;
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
                let numbered: Vec<(i64, i64, i64)> = job
                    .chunks
                    .iter()
                    .enumerate()
                    .map(|(seq, r)| (seq as i64, to_i64(r.start), to_i64(r.end)))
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
                let row = sqlx::query(sql::JOB).bind(&id).fetch_one(&mut *tx).await?;
                let created = job_from(&row)?;
                self.announce(&mut tx, Signal::Work, &id).await?;
                tx.commit().await?;
                Ok(Submitted::Created(created))
            }

            async fn list_now(
                &self,
                status: Option<Status>,
                offset: u64,
                limit: u64,
            ) -> Result<(Vec<JobRecord>, u64), StoreError> {
                let (rows, total): (Vec<$row>, i64) = match status {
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

            async fn cancel_now(
                &self,
                id: uuid::Uuid,
                now: i64,
            ) -> Result<Option<JobRecord>, StoreError> {
                let text = id.to_string();
                let mut tx = self.begin_write().await?;
                let cancelled = sqlx::query(sql::CANCEL)
                    .bind(&text)
                    .bind(now)
                    .execute(&mut *tx)
                    .await?;
                if cancelled.rows_affected() == 1 {
                    self.announce(&mut tx, Signal::Change, &text).await?;
                }
                tx.commit().await?;
                self.job_now(id).await
            }

            async fn remove_now(&self, id: uuid::Uuid) -> Result<bool, StoreError> {
                let text = id.to_string();
                let mut tx = self.begin_write().await?;
                sqlx::query(sql::REMOVE_CHUNKS)
                    .bind(&text)
                    .execute(&mut *tx)
                    .await?;
                let removed = sqlx::query(sql::REMOVE_JOB)
                    .bind(&text)
                    .execute(&mut *tx)
                    .await?;
                if removed.rows_affected() == 1 {
                    self.announce(&mut tx, Signal::Change, &text).await?;
                }
                tx.commit().await?;
                Ok(removed.rows_affected() == 1)
            }

            async fn next_job_now(
                &self,
                skip: Vec<uuid::Uuid>,
            ) -> Result<Option<JobRecord>, StoreError> {
                let ids: Vec<String> = sqlx::query_scalar(sql::NEXT_JOBS)
                    .bind(skip.len() as i64 + 1)
                    .fetch_all(&self.pool)
                    .await?;
                let skipped: Vec<String> = skip.iter().map(uuid::Uuid::to_string).collect();
                let Some(id) = ids.into_iter().find(|id| !skipped.contains(id)) else {
                    return Ok(None);
                };
                let id = uuid::Uuid::parse_str(&id)
                    .map_err(|e| StoreError::Corrupt(format!("job id {id:?}: {e}")))?;
                self.job_now(id).await
            }

            async fn claim_now(
                &self,
                job: uuid::Uuid,
                owner: String,
                now: i64,
                until: i64,
            ) -> Result<Option<Lease>, StoreError> {
                let token = uuid::Uuid::new_v4().to_string();
                let id = job.to_string();
                let mut tx = self.begin_write().await?;
                let row = sqlx::query(sqlx::AssertSqlSafe(sql::claim(Self::CLAIM_LOCK)))
                    .bind(&token)
                    .bind(&owner)
                    .bind(until)
                    .bind(&id)
                    .fetch_optional(&mut *tx)
                    .await?;
                let Some(row) = row else {
                    return Ok(None);
                };
                let started = sqlx::query(sql::START_JOB)
                    .bind(&id)
                    .bind(now)
                    .execute(&mut *tx)
                    .await?;
                if started.rows_affected() == 1 {
                    self.announce(&mut tx, Signal::Change, &id).await?;
                }
                tx.commit().await?;
                Ok(Some(Lease {
                    job,
                    seq: to_u64(row.try_get("seq")?),
                    range: to_u64(row.try_get("range_start")?)..to_u64(row.try_get("range_end")?),
                    token,
                    attempts: to_u64(row.try_get("attempts")?),
                }))
            }

            async fn renew_now(&self, lease: Lease, until: i64) -> Result<bool, StoreError> {
                let renewed = sqlx::query(sql::RENEW)
                    .bind(lease.job.to_string())
                    .bind(to_i64(lease.seq))
                    .bind(&lease.token)
                    .bind(until)
                    .execute(&self.pool)
                    .await?;
                Ok(renewed.rows_affected() == 1)
            }

            async fn complete_now(
                &self,
                lease: Lease,
                evaluated: u64,
                result: String,
            ) -> Result<Completed, StoreError> {
                let id = lease.job.to_string();
                let mut tx = self.begin_write().await?;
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
                self.announce(&mut tx, Signal::Change, &id).await?;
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
                let mut tx = self.begin_write().await?;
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
                            self.announce(&mut tx, Signal::Change, &id).await?;
                        }
                    }
                    error => {
                        let released = sqlx::query(sql::RELEASE)
                            .bind(&id)
                            .bind(to_i64(lease.seq))
                            .bind(&lease.token)
                            .bind(i64::from(error.is_some()))
                            .bind(error)
                            .execute(&mut *tx)
                            .await?;
                        if released.rows_affected() == 1 {
                            self.announce(&mut tx, Signal::Work, &id).await?;
                        }
                    }
                }
                tx.commit().await?;
                Ok(())
            }

            async fn results_now(&self, job: uuid::Uuid) -> Result<Vec<String>, StoreError> {
                let results: Vec<String> = sqlx::query_scalar(sql::RESULTS)
                    .bind(job.to_string())
                    .fetch_all(&self.pool)
                    .await?;
                Ok(results)
            }

            async fn finish_now(
                &self,
                job: uuid::Uuid,
                outcome: Outcome,
                now: i64,
            ) -> Result<bool, StoreError> {
                let (status, result, error) = match outcome {
                    Outcome::Succeeded(result) => (Status::Succeeded, Some(result), None),
                    Outcome::Failed(error) => (Status::Failed, None, Some(error)),
                };
                let id = job.to_string();
                let mut tx = self.begin_write().await?;
                let done = sqlx::query(sql::FINISH)
                    .bind(&id)
                    .bind(status.as_str())
                    .bind(result)
                    .bind(error)
                    .bind(now)
                    .execute(&mut *tx)
                    .await?;
                let ended = done.rows_affected() == 1;
                if ended {
                    self.announce(&mut tx, Signal::Change, &id).await?;
                }
                tx.commit().await?;
                Ok(ended)
            }

            async fn reap_now(
                &self,
                now: i64,
                max_attempts: u64,
                purge_before: i64,
                retained: u64,
            ) -> Result<Reaped, StoreError> {
                let mut tx = self.begin_write().await?;
                if !Self::serialise(&mut tx, Serialised::Reaper).await? {
                    return Ok(Reaped::default());
                }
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
                    let ended = sqlx::query(sql::FINISH)
                        .bind(&id)
                        .bind(Status::Failed.as_str())
                        .bind(None::<String>)
                        .bind(reason)
                        .bind(now)
                        .execute(&mut *tx)
                        .await?
                        .rows_affected();
                    if ended == 1 {
                        self.announce(&mut tx, Signal::Change, &id).await?;
                    }
                    failed += ended;
                }
                sqlx::query(sql::PURGE_CHUNKS)
                    .bind(purge_before)
                    .bind(to_i64(retained))
                    .execute(&mut *tx)
                    .await?;
                let purged = sqlx::query(sql::PURGE_JOBS)
                    .bind(purge_before)
                    .bind(to_i64(retained))
                    .execute(&mut *tx)
                    .await?
                    .rows_affected();
                if returned > 0 {
                    self.announce(&mut tx, Signal::Work, "").await?;
                }
                tx.commit().await?;
                Ok(Reaped {
                    returned,
                    failed,
                    purged,
                })
            }

            async fn status_now(&self, id: uuid::Uuid) -> Result<Option<Status>, StoreError> {
                let status: Option<String> = sqlx::query_scalar(sql::STATUS)
                    .bind(id.to_string())
                    .fetch_optional(&self.pool)
                    .await?;
                status
                    .map(|s| {
                        Status::parse(&s).ok_or(StoreError::Corrupt(format!("job status {s:?}")))
                    })
                    .transpose()
            }

            async fn active_now(&self) -> Result<u64, StoreError> {
                let n: i64 = sqlx::query_scalar(sql::ACTIVE)
                    .fetch_one(&self.pool)
                    .await?;
                Ok(to_u64(n))
            }

            async fn ping_now(&self) -> Result<(), StoreError> {
                sqlx::query(sql::PING).execute(&self.pool).await?;
                Ok(())
            }
        }

        impl Store for $store {
            fn submit(&self, job: NewJob, max_active: u64) -> StoreFuture<'_, Submitted> {
                Box::pin(self.submit_now(job, max_active))
            }

            fn job(&self, id: uuid::Uuid) -> StoreFuture<'_, Option<JobRecord>> {
                Box::pin(self.job_now(id))
            }

            fn status(&self, id: uuid::Uuid) -> StoreFuture<'_, Option<Status>> {
                Box::pin(self.status_now(id))
            }

            fn list(
                &self,
                status: Option<Status>,
                offset: u64,
                limit: u64,
            ) -> StoreFuture<'_, (Vec<JobRecord>, u64)> {
                Box::pin(self.list_now(status, offset, limit))
            }

            fn cancel(&self, id: uuid::Uuid, now: i64) -> StoreFuture<'_, Option<JobRecord>> {
                Box::pin(self.cancel_now(id, now))
            }

            fn remove(&self, id: uuid::Uuid) -> StoreFuture<'_, bool> {
                Box::pin(self.remove_now(id))
            }

            fn active(&self) -> StoreFuture<'_, u64> {
                Box::pin(self.active_now())
            }

            fn next_job(&self, skip: Vec<uuid::Uuid>) -> StoreFuture<'_, Option<JobRecord>> {
                Box::pin(self.next_job_now(skip))
            }

            fn claim(
                &self,
                job: uuid::Uuid,
                owner: String,
                now: i64,
                until: i64,
            ) -> StoreFuture<'_, Option<Lease>> {
                Box::pin(self.claim_now(job, owner, now, until))
            }

            fn renew(&self, lease: Lease, until: i64) -> StoreFuture<'_, bool> {
                Box::pin(self.renew_now(lease, until))
            }

            fn complete(
                &self,
                lease: Lease,
                evaluated: u64,
                result: String,
            ) -> StoreFuture<'_, Completed> {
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

            fn results(&self, job: uuid::Uuid) -> StoreFuture<'_, Vec<String>> {
                Box::pin(self.results_now(job))
            }

            fn finish(&self, job: uuid::Uuid, outcome: Outcome, now: i64) -> StoreFuture<'_, bool> {
                Box::pin(self.finish_now(job, outcome, now))
            }

            fn reap(
                &self,
                now: i64,
                max_attempts: u64,
                purge_before: i64,
                retained: u64,
            ) -> StoreFuture<'_, Reaped> {
                Box::pin(self.reap_now(now, max_attempts, purge_before, retained))
            }

            fn ping(&self) -> StoreFuture<'_, ()> {
                Box::pin(self.ping_now())
            }

            fn signals(&self) -> Option<tokio::sync::broadcast::Receiver<Signal>> {
                self.subscribe()
            }
        }
    };
}

pub(crate) use sql_store;
