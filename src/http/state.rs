//! The one application state every handler shares: the CPU pool, the
//! limits, the metrics registry, the admission semaphore and the
//! lifecycle, and the OpenAPI document. Cheap to clone (every field is an `Arc`).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

use tokio::sync::Semaphore;

use super::auth::{ApiKeys, OpenRoutes};
use super::compress::Compressor;
use super::connection::ConnectionStats;
use super::layers::BodyBudget;
use super::limits::{table, ServiceLimits};
use super::metrics::Metrics;
use super::offload::Compute;
use crate::jobs::Jobs;
use graspmap_engine::compute::Pool;

/// Settings of the HTTP service that the router needs.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct HttpSettings {
    /// The documented limits.
    pub limits: ServiceLimits,
    /// Evaluate/pairs requests admitted at once (running or queued for the
    /// pool); one more is shed with 503 and `Retry-After`.
    pub max_in_flight: usize,
    /// A request that has not answered by then gets 503.
    pub request_timeout: Duration,
    /// Seconds a shed client is told to wait (`Retry-After`).
    pub retry_after_secs: u64,
    /// Origins allowed to call from a browser (CORS); empty: none; `*`: any.
    pub cors_origins: Vec<String>,
    /// The API keys; none: every route is open.
    pub api_keys: ApiKeys,
    /// The routes that need no key when keys are configured.
    pub open_routes: OpenRoutes,
}

impl Default for HttpSettings {
    fn default() -> Self {
        Self {
            limits: ServiceLimits::default(),
            max_in_flight: table::IN_FLIGHT.default_as(),
            request_timeout: Duration::from_secs(table::REQUEST_TIMEOUT.default),
            retry_after_secs: 1,
            cors_origins: Vec::new(),
            api_keys: ApiKeys::default(),
            open_routes: OpenRoutes::default(),
        }
    }
}

/// Whether the service is shutting down.
#[derive(Debug, Default)]
pub struct Lifecycle {
    shutting_down: AtomicBool,
}

impl Lifecycle {
    /// From now on, `/readyz` answers 503.
    pub fn begin_shutdown(&self) {
        self.shutting_down.store(true, Ordering::Relaxed);
    }

    /// Whether [`Lifecycle::begin_shutdown`] was called.
    pub fn is_shutting_down(&self) -> bool {
        self.shutting_down.load(Ordering::Relaxed)
    }
}

/// The application state, passed to the router with `with_state`.
#[derive(Debug, Clone)]
pub struct AppState {
    /// The CPU pool and its queue.
    pub compute: Arc<Compute>,
    /// The router's settings.
    pub settings: Arc<HttpSettings>,
    /// The metrics registry.
    pub metrics: Arc<Metrics>,
    /// One permit per evaluate/pairs request in flight (the concurrency
    /// limit); none left: saturated.
    pub admission: Arc<Semaphore>,
    /// Shutting down or not.
    pub lifecycle: Arc<Lifecycle>,
    /// The OpenAPI document, rendered once.
    pub openapi: Arc<str>,
    /// The job service, when the service has a job store.
    pub jobs: Option<Arc<Jobs>>,
    /// What the connection edge did (served by `/metrics`).
    pub connections: Arc<ConnectionStats>,
    /// gzip, on blocking threads.
    pub compressor: Arc<Compressor>,
    /// The bytes of request bodies that may be held at once.
    pub bodies: Arc<BodyBudget>,
}

impl AppState {
    /// The state for `pool` and `settings`.
    pub fn new(pool: Pool, settings: HttpSettings) -> Self {
        let admission = Arc::new(Semaphore::new(settings.max_in_flight.max(1)));
        let bodies = Arc::new(BodyBudget::new(settings.limits.max_body_bytes_in_flight));
        Self {
            compute: Arc::new(Compute::new(pool)),
            settings: Arc::new(settings),
            metrics: Arc::new(Metrics::new()),
            admission,
            lifecycle: Arc::new(Lifecycle::default()),
            openapi: super::openapi::to_json().into(),
            jobs: None,
            connections: Arc::default(),
            compressor: Arc::default(),
            bodies,
        }
    }

    /// The same state with the job service `jobs`.
    pub fn with_jobs(mut self, jobs: Arc<Jobs>) -> Self {
        self.jobs = Some(jobs);
        self
    }

    /// No evaluate/pairs request can be admitted now.
    pub fn is_saturated(&self) -> bool {
        self.admission.available_permits() == 0
    }
}
