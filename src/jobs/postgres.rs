//! The shared job store for several replicas: PostgreSQL, through sqlx,
//! with the same migrations (`migrations/`) and the same store
//! ([`super::backend`]) as the SQLite file, in PostgreSQL's [`Dialect`].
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

use sqlx::postgres::{PgConnectOptions, PgListener, PgPool, PgPoolOptions, PgQueryResult};
use sqlx::{Postgres, Transaction};
use tokio::sync::broadcast;
use tokio::task::JoinHandle;

use super::backend::{Dialect, Serialised, SqlStore};
use super::store::{Signal, StoreError};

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
pub type PgStore = SqlStore<PgDialect>;

/// PostgreSQL's ways: row locks, advisory locks, `LISTEN`/`NOTIFY`.
#[derive(Debug, Clone)]
pub struct PgDialect {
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
        let dialect = PgDialect {
            channel,
            signals,
            listener: Arc::new(Listener(task)),
        };
        Ok(Self::new(pool, dialect))
    }
}

impl Dialect for PgDialect {
    type Db = Postgres;

    /// The claim's sub-select skips the chunks other claimers hold.
    const CLAIM_LOCK: &'static str = " FOR UPDATE SKIP LOCKED";

    async fn begin_write(pool: &PgPool) -> sqlx::Result<Transaction<'static, Postgres>> {
        pool.begin().await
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

    fn signals(&self) -> Option<broadcast::Receiver<Signal>> {
        // The listener lives as long as this store.
        let _ = &self.listener;
        Some(self.signals.subscribe())
    }

    fn rows_affected(result: &PgQueryResult) -> u64 {
        result.rows_affected()
    }

    /// Nothing more than the shared statements: PostgreSQL checks each page
    /// as it reads it (with data checksums on), and reading every page of a
    /// database that replicas share on each check would cost them all.
    async fn integrity(_pool: &PgPool) -> Result<(), StoreError> {
        Ok(())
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
