//! The embedded job store: one SQLite file (WAL journal), through sqlx, with
//! the migrations of `migrations/` and the shared store of
//! [`super::backend`] in SQLite's [`Dialect`].
//!
//! One process owns the file: on opening, the leases a killed process left
//! behind go straight back to the queue, so its running jobs resume at once
//! from their last completed chunk (several replicas share work through
//! PostgreSQL instead, [`super::postgres`]). SQLite has one writer at a
//! time: a writing transaction starts `IMMEDIATE`, which serialises
//! submissions and the reaper without row locks.

use std::path::Path;
use std::str::FromStr;
use std::time::Duration;

use sqlx::migrate::MigrateError;
use sqlx::sqlite::{
    SqliteConnectOptions, SqliteJournalMode, SqlitePool, SqlitePoolOptions, SqliteQueryResult,
    SqliteSynchronous,
};
use sqlx::{ConnectOptions, Connection, Sqlite, Transaction};
use tokio::sync::broadcast;

use super::backend::{Dialect, Serialised, SqlStore};
use super::store::{Signal, StoreError};

/// How long a statement waits for the file's write lock.
const BUSY_TIMEOUT: Duration = Duration::from_secs(10);

/// How long a statement waits for a free connection of the pool.
const ACQUIRE_TIMEOUT: Duration = Duration::from_secs(10);

/// The embedded store.
pub type SqliteStore = SqlStore<SqliteDialect>;

/// SQLite's ways: one writer at a time, and only this process writes.
#[derive(Debug, Clone, Copy)]
pub struct SqliteDialect;

impl SqliteStore {
    /// Opens (creating it if missing) the database file at `path` with at
    /// most `connections` connections, brings its schema up to date and
    /// returns the leases of a previous process to the queue. Fails at once
    /// on an unwritable or corrupt file, with [`StoreError::Unusable`]
    /// saying what is wrong in one line.
    pub async fn open(path: &str, connections: u32) -> Result<Self, StoreError> {
        Self::open_file(path, connections)
            .await
            .map_err(|e| StoreError::Unusable(unusable(Path::new(path), &e)))
    }

    async fn open_file(path: &str, connections: u32) -> Result<Self, StoreError> {
        let options = SqliteConnectOptions::new()
            .filename(path)
            .create_if_missing(true)
            .journal_mode(SqliteJournalMode::Wal)
            .synchronous(SqliteSynchronous::Normal)
            .busy_timeout(BUSY_TIMEOUT)
            .foreign_keys(true);
        let pool = SqlitePoolOptions::new()
            .max_connections(connections.max(1))
            .acquire_timeout(ACQUIRE_TIMEOUT)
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
        Ok(Self::new(pool, SqliteDialect))
    }
}

impl Dialect for SqliteDialect {
    type Db = Sqlite;

    /// No row lock: the `IMMEDIATE` transaction holds the file's write lock.
    const CLAIM_LOCK: &'static str = "";

    async fn begin_write(pool: &SqlitePool) -> sqlx::Result<Transaction<'static, Sqlite>> {
        pool.begin_with("BEGIN IMMEDIATE").await
    }

    /// The write lock already serialises every writer.
    async fn serialise(_tx: &mut Transaction<'_, Sqlite>, _what: Serialised) -> sqlx::Result<bool> {
        Ok(true)
    }

    /// Only this process writes the file: it knows its own changes.
    async fn announce(
        &self,
        _tx: &mut Transaction<'_, Sqlite>,
        _signal: Signal,
        _job: &str,
    ) -> sqlx::Result<()> {
        Ok(())
    }

    fn signals(&self) -> Option<broadcast::Receiver<Signal>> {
        None
    }

    fn rows_affected(result: &SqliteQueryResult) -> u64 {
        result.rows_affected()
    }

    /// `PRAGMA quick_check` on a connection of its own: the pool's
    /// connections keep pages in their caches while the file does not
    /// change through SQLite, so a page damaged under them would go unseen.
    async fn integrity(pool: &SqlitePool) -> Result<(), StoreError> {
        let options = (*pool.connect_options()).clone().create_if_missing(false);
        let mut connection = options.connect().await?;
        let found: Result<Vec<String>, _> = sqlx::query_scalar("PRAGMA quick_check")
            .fetch_all(&mut connection)
            .await;
        let _ = connection.close().await;
        match found?.as_slice() {
            [ok] if ok == "ok" => Ok(()),
            problems => Err(StoreError::Corrupt(format!(
                "integrity check: {}",
                one_line(&problems.join("\n"))
            ))),
        }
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
