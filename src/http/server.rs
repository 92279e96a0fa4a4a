//! Start-up: [`build`] makes the CPU pool, the state and the router and
//! binds the listener (port 0 picks a free one, so tests start the real
//! app); [`Application::run`] serves until SIGTERM or SIGINT, each
//! connection under the edge's deadlines and cap
//! ([`super::connections`]), then stops taking connections, closes those
//! that wait for a request, answers `/readyz` with 503 and gives the
//! requests in flight the shutdown grace to finish; the job workers leave
//! their chunks to the queue, so running jobs resume on the next start.

use std::future::Future;
use std::io;
use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;

use axum::http::HeaderValue;
use axum::Router;
use tokio::net::TcpListener;
use tokio::sync::watch;
use tokio::task::JoinSet;

use super::connection::Timeouts;
use super::connections::{ConnectionSettings, Edge};
use super::limits::table;
use crate::http::{router, AppState, HttpSettings};
use crate::jobs::worker::{self, Workers};
use crate::jobs::{JobSettings, Jobs};
use graspmap_engine::compute::Pool;

/// The job store's connections at most, by default: the workers (two, each
/// with a lease watcher), the reaper, PostgreSQL's listener and the
/// handlers.
pub const DEFAULT_DB_CONNECTIONS: u32 = 10;

/// How long the accept loop waits after a failed accept (out of open
/// files, most likely) before it tries again.
const ACCEPT_BACKOFF: Duration = Duration::from_millis(100);

/// Open files the process needs besides its connections: the listener, the
/// job store's files and connections, the runtime's and the logs'.
const FILES_BESIDES_CONNECTIONS: u64 = 64;

impl Default for ConnectionSettings {
    fn default() -> Self {
        Self {
            timeouts: Timeouts {
                header: Duration::from_secs(table::HEADER_TIMEOUT.default),
                idle: Duration::from_secs(table::IDLE_TIMEOUT.default),
                write: Duration::from_secs(table::WRITE_TIMEOUT.default),
            },
            max_connections: table::MAX_CONNECTIONS.default_as(),
            max_head_bytes: table::HEAD_BYTES.default_as(),
            shutdown_grace: Duration::from_secs(table::SHUTDOWN_GRACE.default),
        }
    }
}

/// Everything `graspmap serve` is configured with.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Config {
    /// The address to listen on (port 0: any free port).
    pub addr: SocketAddr,
    /// CPU threads for the engine (0: one per core).
    pub threads: usize,
    /// The router's settings and limits.
    pub http: HttpSettings,
    /// The job store: a SQLite file's path, or a `postgres://` URL.
    pub db: String,
    /// The job store's connections at most.
    pub db_connections: u32,
    /// The job workers, queue and limits.
    pub jobs: JobSettings,
    /// The connections' deadlines, cap and shutdown grace.
    pub connections: ConnectionSettings,
}

impl Default for Config {
    fn default() -> Self {
        Self {
            addr: SocketAddr::from(([127, 0, 0, 1], 8080)),
            threads: 0,
            http: HttpSettings::default(),
            db: "graspmap.db".to_owned(),
            db_connections: DEFAULT_DB_CONNECTIONS,
            jobs: JobSettings::default(),
            connections: ConnectionSettings::default(),
        }
    }
}

/// A bound, not yet serving, application.
#[derive(Debug)]
pub struct Application {
    listener: TcpListener,
    router: Router,
    state: AppState,
    workers: Workers,
    connections: ConnectionSettings,
}

/// Checks `config`, starts the CPU pool and binds the listener.
pub async fn build(config: Config) -> io::Result<Application> {
    for origin in &config.http.cors_origins {
        if origin != "*" && HeaderValue::from_str(origin).is_err() {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("not a CORS origin: {origin:?}"),
            ));
        }
    }
    let sqlite = !crate::jobs::is_postgres(&config.db);
    let created = sqlite && !std::path::Path::new(&config.db).exists();
    let store = crate::jobs::open(&config.db, config.db_connections)
        .await
        .map_err(|e| {
            // A URL may hold a password: name the kind of store only.
            let db = if crate::jobs::is_postgres(&config.db) {
                "PostgreSQL"
            } else {
                config.db.as_str()
            };
            io::Error::other(format!("cannot open the job database {db:?}: {e}"))
        })?;
    if sqlite {
        log_sqlite_file(&config.db, created);
    }
    let pool = Pool::new(config.threads).map_err(io::Error::other)?;
    let jobs = Arc::new(Jobs::new(store, config.jobs));
    let limits = config.http.limits.scenario;
    let state = AppState::new(pool, config.http).with_jobs(Arc::clone(&jobs));
    let listener = TcpListener::bind(config.addr).await?;
    log_access(&state.settings);
    check_open_files(config.connections.max_connections);
    let workers = worker::start(
        jobs,
        Arc::clone(state.compute.pool()),
        limits,
        tokio::runtime::Handle::current(),
    );
    Ok(Application {
        listener,
        router: router(state.clone()),
        state,
        workers,
        connections: config.connections,
    })
}

/// Warns at start-up when the connection cap is more than the process may
/// open files for (`ulimit -n`): accepting would then fail before the cap
/// is reached.
fn check_open_files(max_connections: usize) {
    let Some(limit) = open_file_limit() else {
        return;
    };
    let needed = max_connections as u64 + FILES_BESIDES_CONNECTIONS;
    if needed > limit {
        tracing::warn!(
            max_connections,
            open_file_limit = limit,
            "--max-connections is more than the open-file limit allows (with about {} files for \
             the rest): raise the limit (ulimit -n) or lower the cap",
            FILES_BESIDES_CONNECTIONS
        );
    }
}

/// The soft limit on open files, where the system says it (Linux).
fn open_file_limit() -> Option<u64> {
    let limits = std::fs::read_to_string("/proc/self/limits").ok()?;
    let line = limits.lines().find(|l| l.starts_with("Max open files"))?;
    line["Max open files".len()..]
        .split_whitespace()
        .next()?
        .parse()
        .ok()
}

/// Says at start-up which SQLite file holds the jobs, by its full path, and
/// whether it was created now (the default `graspmap.db` lands in the
/// working directory).
fn log_sqlite_file(db: &str, created: bool) {
    let path = std::path::absolute(db).unwrap_or_else(|_| db.into());
    let path = path.display();
    if created {
        tracing::info!(%path, "job store: created the SQLite file {path}");
    } else {
        tracing::info!(%path, "job store: the SQLite file {path}");
    }
}

/// Says at start-up whether requests need an API key, and which routes do not.
fn log_access(settings: &HttpSettings) {
    if settings.api_keys.is_empty() {
        tracing::warn!(
            "authentication is off: no API keys configured (--api-keys, --api-keys-file); every route is open"
        );
    } else {
        tracing::info!(
            keys = settings.api_keys.len(),
            open_routes = %settings.open_routes.names(),
            "authentication is on: every route but the open ones needs Authorization: Bearer <key>"
        );
    }
}

impl Application {
    /// The address the listener is bound to.
    pub fn local_addr(&self) -> io::Result<SocketAddr> {
        self.listener.local_addr()
    }

    /// The application's state (the tests look at its pool and lifecycle).
    pub fn state(&self) -> &AppState {
        &self.state
    }

    /// Serves until SIGTERM or SIGINT, then shuts down gracefully.
    pub async fn run(self) -> io::Result<()> {
        self.run_until(shutdown_signal()).await
    }

    /// Serves until `shutdown` completes, then stops accepting connections,
    /// closes those that wait for a request, and gives the requests in
    /// flight the shutdown grace to finish before their connections are
    /// dropped.
    pub async fn run_until(
        self,
        shutdown: impl Future<Output = ()> + Send + 'static,
    ) -> io::Result<()> {
        let Self {
            listener,
            router,
            state,
            workers,
            connections: settings,
        } = self;
        let (stop, stopped) = watch::channel(false);
        let mut edge = Edge::new(settings, router, Arc::clone(&state.connections), stopped);
        let mut tasks = JoinSet::new();
        tokio::pin!(shutdown);
        loop {
            let accepted = tokio::select! {
                () = &mut shutdown => break,
                Some(_) = tasks.join_next(), if !tasks.is_empty() => continue,
                accepted = listener.accept() => accepted,
            };
            match accepted {
                Ok((stream, _)) => {
                    if let Some(connection) = edge.admit(stream) {
                        tasks.spawn(connection);
                    }
                }
                Err(error) => {
                    // Out of open files, most likely: the connections that
                    // close make room, so wait a moment rather than spin.
                    tracing::error!(%error, "cannot accept a connection");
                    tokio::time::sleep(ACCEPT_BACKOFF).await;
                }
            }
        }
        drop(listener);
        tracing::info!("shutting down: finishing the requests in flight");
        state.lifecycle.begin_shutdown();
        // Event streams and running chunks end now; the jobs resume on the next start.
        if let Some(jobs) = &state.jobs {
            jobs.stop();
        }
        let _ = stop.send(true);
        let drained = tokio::time::timeout(settings.shutdown_grace, async {
            while tasks.join_next().await.is_some() {}
        })
        .await;
        if drained.is_err() {
            tracing::warn!(
                connections = tasks.len(),
                grace_s = settings.shutdown_grace.as_secs_f64(),
                "shutdown grace over: dropping the connections still open"
            );
            tasks.abort_all();
            while tasks.join_next().await.is_some() {}
        }
        workers.stop().await;
        Ok(())
    }
}

/// Completes on SIGTERM or SIGINT (Ctrl-C).
async fn shutdown_signal() {
    let interrupt = async {
        if let Err(e) = tokio::signal::ctrl_c().await {
            tracing::error!(error = %e, "cannot listen for SIGINT");
            std::future::pending::<()>().await;
        }
    };
    #[cfg(unix)]
    let terminate = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut signal) => {
                signal.recv().await;
            }
            Err(e) => {
                tracing::error!(error = %e, "cannot listen for SIGTERM");
                std::future::pending::<()>().await;
            }
        }
    };
    #[cfg(not(unix))]
    let terminate = std::future::pending::<()>();
    tokio::select! {
        () = interrupt => {},
        () = terminate => {},
    }
}
