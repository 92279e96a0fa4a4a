//! The shared job store for several replicas: PostgreSQL, through sqlx,
//! with the same migrations (`migrations/`) and the same statements
//! ([`super::backend`]) as the SQLite file.
//!
//! Every replica claims chunks of any job: the claim's sub-select takes
//! the chunk's row with `FOR UPDATE SKIP LOCKED`, so concurrent claimers
//! never wait for one another nor take the same chunk; submissions (check
//! the idempotency key and the queue's size, then insert) take a
//! transaction-scoped advisory lock, and so does the reaper, whose pass is
//! skipped while another replica's runs. Unlike the SQLite file, opening
//! leaves other replicas' leases alone: a dead replica's leases return to
//! the queue when they expire. Each write announces itself on the
//! [`CHANNEL`] (`NOTIFY`, sent at commit), which a listener (one connection
//! of the pool) turns into [`Signal`]s: new work wakes idle replicas at
//! once, a job's changes wake the event streams; workers still poll, so a
//! lost notification only delays.

use std::str::FromStr;
use std::sync::Arc;
use std::time::Duration;

use sqlx::postgres::{PgConnectOptions, PgListener, PgPool, PgPoolOptions, PgRow};
use sqlx::{Postgres, Transaction};
use tokio::sync::broadcast;
use tokio::task::JoinHandle;

/// The notification channel of the job store in the `public` schema; in
/// another schema (a `search_path` option), this and the schema's name, so
/// that stores in different schemas of one database do not wake each other.
pub const CHANNEL: &str = "graspmap_jobs";

/// The longest channel name (PostgreSQL's identifiers: 63 bytes).
const MAX_CHANNEL: usize = 63;

/// How long a statement waits for a connection (and so how long a call
/// takes to fail while the database is unreachable).
const ACQUIRE_TIMEOUT: Duration = Duration::from_secs(3);

/// How long the listener waits before connecting again after a failure.
const LISTEN_RETRY: Duration = Duration::from_secs(1);

/// The advisory lock keys (any two fixed numbers, `graspmap` in ASCII and
/// one more).
const SUBMISSION_LOCK: i64 = 0x6772_6173_706d_6170;
const REAPER_LOCK: i64 = SUBMISSION_LOCK + 1;

/// Connections the listener holds (one) plus the fewest the workers need.
pub const MIN_CONNECTIONS: u32 = 2;

/// The shared store.
#[derive(Debug, Clone)]
pub struct PgStore {
    pool: PgPool,
    /// The notification channel of the store's schema.
    channel: String,
    signals: broadcast::Sender<Signal>,
    listener: Arc<Listener>,
}

/// The listener task, ended with the last clone of its store.
#[derive(Debug)]
struct Listener(JoinHandle<()>);

impl Drop for Listener {
    fn drop(&mut self) {
        self.0.abort();
    }
}

impl PgStore {
    /// Connects to the database at `url` (a `postgres://` URL) with at most
    /// `connections` connections (at least [`MIN_CONNECTIONS`]), brings its
    /// schema up to date (the migrations take a lock: replicas starting
    /// together migrate once) and starts listening on [`CHANNEL`].
    pub async fn open(url: &str, connections: u32) -> Result<Self, StoreError> {
        Self::open_with(PgConnectOptions::from_str(url)?, connections).await
    }

    /// [`PgStore::open`] with parsed options (tests set a `search_path`).
    pub async fn open_with(
        options: PgConnectOptions,
        connections: u32,
    ) -> Result<Self, StoreError> {
        let pool = PgPoolOptions::new()
            .max_connections(connections.max(MIN_CONNECTIONS))
            .acquire_timeout(ACQUIRE_TIMEOUT)
            .connect_with(options)
            .await?;
        sqlx::migrate!("./migrations").run(&pool).await?;
        let schema: String = sqlx::query_scalar("SELECT current_schema()")
            .fetch_one(&pool)
            .await?;
        let mut channel = if schema == "public" {
            CHANNEL.to_owned()
        } else {
            format!("{CHANNEL}.{schema}")
        };
        while channel.len() > MAX_CHANNEL {
            channel.pop();
        }
        let (signals, _) = broadcast::channel(256);
        let task = tokio::spawn(listen(pool.clone(), channel.clone(), signals.clone()));
        Ok(Self {
            pool,
            channel,
            signals,
            listener: Arc::new(Listener(task)),
        })
    }

    /// The connection pool (for tests that look at the tables).
    pub fn pool(&self) -> &PgPool {
        &self.pool
    }

    /// The claim's sub-select skips the chunks other claimers hold.
    const CLAIM_LOCK: &'static str = " FOR UPDATE SKIP LOCKED";

    async fn begin_write(&self) -> sqlx::Result<Transaction<'static, Postgres>> {
        self.pool.begin().await
    }

    async fn serialise(tx: &mut Transaction<'_, Postgres>, what: Serialised) -> sqlx::Result<bool> {
        match what {
            Serialised::Submission => {
                sqlx::query("SELECT pg_advisory_xact_lock($1)")
                    .bind(SUBMISSION_LOCK)
                    .execute(&mut **tx)
                    .await?;
                Ok(true)
            }
            Serialised::Reaper => {
                sqlx::query_scalar("SELECT pg_try_advisory_xact_lock($1)")
                    .bind(REAPER_LOCK)
                    .fetch_one(&mut **tx)
                    .await
            }
        }
    }

    async fn announce(
        &self,
        tx: &mut Transaction<'_, Postgres>,
        signal: Signal,
        job: &str,
    ) -> sqlx::Result<()> {
        let kind = match signal {
            Signal::Work => "work",
            Signal::Change => "change",
        };
        sqlx::query("SELECT pg_notify($1, $2)")
            .bind(&self.channel)
            .bind(format!("{kind} {job}"))
            .execute(&mut **tx)
            .await?;
        Ok(())
    }

    fn subscribe(&self) -> Option<broadcast::Receiver<Signal>> {
        // The listener lives as long as this store.
        let _ = &self.listener;
        Some(self.signals.subscribe())
    }
}

/// Turns the [`CHANNEL`]'s notifications into [`Signal`]s, reconnecting
/// after a failure; a reconnection is announced as work (notifications may
/// have been lost meanwhile).
async fn listen(pool: PgPool, channel: String, signals: broadcast::Sender<Signal>) {
    loop {
        let mut listener = match PgListener::connect_with(&pool).await {
            Ok(listener) => listener,
            Err(error) => {
                tracing::warn!(%error, "cannot listen for job notifications; retrying");
                tokio::time::sleep(LISTEN_RETRY).await;
                continue;
            }
        };
        if let Err(error) = listener.listen(&channel).await {
            tracing::warn!(%error, "cannot listen for job notifications; retrying");
            tokio::time::sleep(LISTEN_RETRY).await;
            continue;
        }
        let _ = signals.send(Signal::Work);
        loop {
            match listener.try_recv().await {
                Ok(Some(notification)) => {
                    let signal = if notification.payload().starts_with("work") {
                        Signal::Work
                    } else {
                        Signal::Change
                    };
                    // No receiver yet is not an error.
                    let _ = signals.send(signal);
                }
                // Reconnected: something may have been missed.
                Ok(None) => {
                    let _ = signals.send(Signal::Work);
                }
                Err(error) => {
                    tracing::warn!(%error, "lost the job notifications; reconnecting");
                    tokio::time::sleep(LISTEN_RETRY).await;
                    break;
                }
            }
        }
    }
}

super::backend::sql_store!(PgStore, PgRow);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::jobs::conformance::{self, on_postgres};

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn opening_leaves_other_replicas_leases_alone() {
        on_postgres(
            "opening_leaves_other_replicas_leases_alone",
            |store, options| async move {
                let job =
                    conformance::created(store.as_ref(), conformance::new_job(None, "{}", 2)).await;
                let held = conformance::claim(store.as_ref(), job.id, 0)
                    .await
                    .expect("a chunk");
                let other = PgStore::open_with(options, 2)
                    .await
                    .expect("a second replica");
                let next = conformance::claim(&other, job.id, 0)
                    .await
                    .expect("a chunk");
                assert_eq!((held.seq, next.seq), (0, 1), "the held chunk stayed leased");
                assert_eq!(conformance::claim(&other, job.id, 0).await, None);
                let done = store
                    .complete(held, 10, "r".to_owned())
                    .await
                    .expect("completes");
                assert_eq!(done, Completed::Accepted { remaining: 1 });
            },
        )
        .await;
    }

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn another_replica_hears_of_new_work_and_changes() {
        on_postgres(
            "another_replica_hears_of_new_work_and_changes",
            |store, options| async move {
                let other = PgStore::open_with(options, 2)
                    .await
                    .expect("a second replica");
                let mut signals = other.signals().expect("PostgreSQL announces changes");
                // The listener's first signal says it is listening.
                let first = tokio::time::timeout(Duration::from_secs(10), signals.recv()).await;
                assert_eq!(first.expect("listens").expect("a signal"), Signal::Work);
                let job =
                    conformance::created(store.as_ref(), conformance::new_job(None, "{}", 1)).await;
                let heard = tokio::time::timeout(Duration::from_secs(10), signals.recv()).await;
                assert_eq!(heard.expect("in time").expect("a signal"), Signal::Work);
                store.cancel(job.id, 5).await.expect("cancels");
                let heard = tokio::time::timeout(Duration::from_secs(10), signals.recv()).await;
                assert_eq!(heard.expect("in time").expect("a signal"), Signal::Change);
            },
        )
        .await;
    }

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn two_replicas_reaping_at_once_return_each_lease_once() {
        on_postgres(
            "two_replicas_reaping_at_once_return_each_lease_once",
            |store, options| async move {
                let other: Arc<dyn Store> =
                    Arc::new(PgStore::open_with(options, 4).await.expect("a replica"));
                let job =
                    conformance::created(store.as_ref(), conformance::new_job(None, "{}", 8)).await;
                while conformance::claim(store.as_ref(), job.id, 0)
                    .await
                    .is_some()
                {}
                let passes: Vec<_> = [Arc::clone(&store), Arc::clone(&other), store, other]
                    .into_iter()
                    .map(|s| {
                        tokio::spawn(async move { s.reap(1_000, 3, 0, 100).await.expect("reaps") })
                    })
                    .collect();
                let mut returned = 0;
                for pass in passes {
                    returned += pass.await.expect("a reaper").returned;
                }
                assert_eq!(returned, 8);
            },
        )
        .await;
    }
}
