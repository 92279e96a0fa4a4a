//! Start-up: [`build`] makes the CPU pool, the state and the router and
//! binds the listener (port 0 picks a free one, so tests start the real
//! app); [`Application::run`] serves until SIGTERM or SIGINT, then stops
//! taking connections, answers `/readyz` with 503 and finishes the requests
//! in flight; the job workers leave their chunks to the queue, so running
//! jobs resume on the next start.

use std::future::Future;
use std::io;
use std::net::SocketAddr;
use std::sync::Arc;

use axum::http::HeaderValue;
use axum::Router;
use tokio::net::TcpListener;

use crate::http::{router, AppState, HttpSettings};
use crate::jobs::worker::{self, Workers};
use crate::jobs::{JobSettings, Jobs};
use graspmap_engine::compute::Pool;

/// The job store's connections at most, by default: the workers (two, each
/// with a lease watcher), the reaper, PostgreSQL's listener and the
/// handlers.
pub const DEFAULT_DB_CONNECTIONS: u32 = 10;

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
    let pool = Pool::new(config.threads).map_err(io::Error::other)?;
    let jobs = Arc::new(Jobs::new(store, config.jobs));
    let limits = config.http.limits.scenario;
    let state = AppState::new(pool, config.http).with_jobs(Arc::clone(&jobs));
    let listener = TcpListener::bind(config.addr).await?;
    log_access(&state.settings);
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
    })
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

    /// Serves until `shutdown` completes, then stops accepting connections
    /// and finishes the requests in flight.
    pub async fn run_until(
        self,
        shutdown: impl Future<Output = ()> + Send + 'static,
    ) -> io::Result<()> {
        let lifecycle = self.state.lifecycle.clone();
        let jobs = self.state.jobs.clone();
        let signal = async move {
            shutdown.await;
            tracing::info!("shutting down: finishing the requests in flight");
            lifecycle.begin_shutdown();
            // Event streams and running chunks end now; the jobs resume on the next start.
            if let Some(jobs) = jobs {
                jobs.stop();
            }
        };
        let served = axum::serve(self.listener, self.router)
            .with_graceful_shutdown(signal)
            .await;
        self.workers.stop().await;
        served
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
