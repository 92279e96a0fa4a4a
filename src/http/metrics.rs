//! Prometheus metrics: requests by route and status, their latency, the
//! configurations evaluated, and the pool's queue.
//!
//! The recorder belongs to the app state, not to the process: metrics are
//! recorded through [`metrics::with_local_recorder`], so several apps (the
//! tests') keep separate counts and no global is installed.

use std::time::Instant;

use axum::extract::{MatchedPath, Request, State};
use axum::middleware::Next;
use axum::response::Response;
use metrics_exporter_prometheus::{
    Matcher, PrometheusBuilder, PrometheusHandle, PrometheusRecorder,
};

use super::connection::ConnectionStats;
use super::offload::Compute;
use super::state::AppState;

/// Requests answered, by `route` (the matched path, or `unmatched`), `method` and `status`.
pub const REQUESTS: &str = "graspmap_http_requests_total";
/// Request latency in seconds, by `route`, `method` and `status`.
pub const LATENCY: &str = "graspmap_http_request_duration_seconds";
/// Configurations scored, by `endpoint` (`evaluate`, `pairs`).
pub const CONFIGURATIONS: &str = "graspmap_configurations_evaluated_total";
/// Jobs waiting for a pool thread.
pub const QUEUE_DEPTH: &str = "graspmap_pool_queue_depth";
/// Jobs running on the pool.
pub const RUNNING: &str = "graspmap_pool_running";
/// The pool's threads.
pub const THREADS: &str = "graspmap_pool_threads";
/// Job chunks whose results this process stored.
pub const JOB_CHUNKS: &str = "graspmap_job_chunks_completed_total";
/// Job chunk results this process computed after losing the lease (discarded).
pub const JOB_CHUNKS_STALE: &str = "graspmap_job_chunks_stale_total";
/// Configurations scored by this process's job chunks.
pub const JOB_CONFIGURATIONS: &str = "graspmap_job_configurations_total";
/// Jobs this process finished, by `outcome` (`succeeded`, `failed`).
pub const JOBS_FINISHED: &str = "graspmap_jobs_finished_total";
/// Always 1, labelled with this process's `owner` name in the chunks' leases.
pub const JOB_OWNER: &str = "graspmap_job_owner_info";
/// Seconds this process's job chunks spent in the engine.
pub const JOB_ENGINE_SECONDS: &str = "graspmap_job_engine_seconds";
/// Seconds this process spent following jobs' arm configurations (once per
/// job and process, before its first chunk).
pub const JOB_PREPARE_SECONDS: &str = "graspmap_job_prepare_seconds";
/// Store calls on the chunks' path, by `op` (`claim`, `renew`, `complete`).
pub const JOB_STORE_CALLS: &str = "graspmap_job_store_calls_total";
/// Seconds those calls took, by `op`.
pub const JOB_STORE_SECONDS: &str = "graspmap_job_store_seconds";
/// Store calls of the workers that failed (and were retried).
pub const JOB_STORE_ERRORS: &str = "graspmap_job_store_errors_total";

/// Connections open now.
pub const CONNECTIONS_OPEN: &str = "graspmap_http_connections_open";
/// Connections accepted.
pub const CONNECTIONS_ACCEPTED: &str = "graspmap_http_connections_accepted_total";
/// Connections closed by the edge, by `reason`: `header_timeout`,
/// `idle_timeout`, `write_timeout`, `evicted` (the oldest one without a
/// request, closed at the cap for a new one).
pub const CONNECTIONS_CLOSED: &str = "graspmap_http_connections_closed_total";
/// Connections refused at the cap (every open one had a request in flight).
pub const CONNECTIONS_REFUSED: &str = "graspmap_http_connections_refused_total";
/// Requests hyper could not parse (a bad request line, URI or header),
/// answered with a problem.
pub const UNPARSABLE_REQUESTS: &str = "graspmap_http_unparsable_requests_total";

/// The `# HELP` line of every metric, by name.
pub const HELP: [(&str, &str); 21] = [
    (
        REQUESTS,
        "Requests answered, by route template (or unmatched), method and status.",
    ),
    (
        LATENCY,
        "Request latency in seconds, by route template, method and status.",
    ),
    (
        CONFIGURATIONS,
        "Configurations scored by the synchronous endpoints, by endpoint.",
    ),
    (QUEUE_DEPTH, "Work waiting for a CPU pool thread."),
    (RUNNING, "Work running on the CPU pool."),
    (THREADS, "The CPU pool's threads."),
    (JOB_CHUNKS, "Job chunks whose results this process stored."),
    (
        JOB_CHUNKS_STALE,
        "Job chunk results this process computed after losing the lease (discarded).",
    ),
    (
        JOB_CONFIGURATIONS,
        "Configurations scored by this process's job chunks.",
    ),
    (
        JOBS_FINISHED,
        "Jobs this process finished, by outcome (succeeded, failed).",
    ),
    (
        JOB_OWNER,
        "Always 1, labelled with this process's owner name in the chunks' leases.",
    ),
    (
        JOB_ENGINE_SECONDS,
        "Seconds this process's job chunks spent in the engine.",
    ),
    (
        JOB_PREPARE_SECONDS,
        "Seconds this process spent following jobs' arm configurations.",
    ),
    (
        JOB_STORE_CALLS,
        "Store calls on the job chunks' path, by op (claim, renew, complete).",
    ),
    (
        JOB_STORE_SECONDS,
        "Seconds the job chunks' store calls took, by op.",
    ),
    (
        JOB_STORE_ERRORS,
        "Store calls of the job workers that failed (and were retried).",
    ),
    (CONNECTIONS_OPEN, "Connections open now."),
    (CONNECTIONS_ACCEPTED, "Connections accepted."),
    (
        CONNECTIONS_CLOSED,
        "Connections closed by the edge, by reason (header_timeout, idle_timeout, write_timeout, \
         evicted).",
    ),
    (
        CONNECTIONS_REFUSED,
        "Connections refused at the cap (every open one had a request in flight).",
    ),
    (
        UNPARSABLE_REQUESTS,
        "Requests hyper could not parse, answered with a problem.",
    ),
];

/// Latency buckets, s: from a health check to the longest synchronous request.
const LATENCY_BUCKETS: [f64; 14] = [
    0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 2.5, 5.0, 10.0,
];

/// The app's metrics registry.
#[derive(Debug)]
pub struct Metrics {
    recorder: PrometheusRecorder,
    handle: PrometheusHandle,
}

impl Metrics {
    /// An empty registry with the latency histogram's buckets.
    pub fn new() -> Self {
        let builder = PrometheusBuilder::new()
            .set_buckets_for_metric(Matcher::Full(LATENCY.to_owned()), &LATENCY_BUCKETS)
            .expect("the latency buckets are not empty");
        let recorder = builder.build_recorder();
        let handle = recorder.handle();
        metrics::with_local_recorder(&recorder, || {
            for (name, help) in HELP {
                // The exporter writes `# HELP` once per name, whatever its kind.
                metrics::describe_counter!(name, help);
            }
        });
        Self { recorder, handle }
    }

    /// Runs `record` with this registry as the metrics recorder.
    pub fn record<T>(&self, record: impl FnOnce() -> T) -> T {
        metrics::with_local_recorder(&self.recorder, record)
    }

    /// Counts `n` configurations scored by `endpoint`.
    pub fn configurations(&self, endpoint: &'static str, n: u64) {
        self.record(|| metrics::counter!(CONFIGURATIONS, "endpoint" => endpoint).increment(n));
    }

    /// Records the job counters of this process as they are now.
    pub fn jobs(&self, jobs: &crate::jobs::Jobs) {
        use std::sync::atomic::Ordering::Relaxed;
        let stats = jobs.stats();
        self.record(|| {
            metrics::gauge!(JOB_OWNER, "owner" => jobs.owner().to_owned()).set(1.0);
            metrics::counter!(JOB_CHUNKS).absolute(stats.chunks_completed.load(Relaxed));
            metrics::counter!(JOB_CHUNKS_STALE).absolute(stats.chunks_stale.load(Relaxed));
            metrics::counter!(JOB_CONFIGURATIONS).absolute(stats.configurations.load(Relaxed));
            metrics::counter!(JOBS_FINISHED, "outcome" => "succeeded")
                .absolute(stats.succeeded.load(Relaxed));
            metrics::counter!(JOBS_FINISHED, "outcome" => "failed")
                .absolute(stats.failed.load(Relaxed));
            let seconds = |micros: &std::sync::atomic::AtomicU64| micros.load(Relaxed) as f64 / 1e6;
            metrics::gauge!(JOB_ENGINE_SECONDS).set(seconds(&stats.engine_micros));
            metrics::gauge!(JOB_PREPARE_SECONDS).set(seconds(&stats.prepare_micros));
            for (op, calls, micros) in [
                ("claim", &stats.claims, &stats.claim_micros),
                ("renew", &stats.renewals, &stats.renew_micros),
                ("complete", &stats.completions, &stats.complete_micros),
            ] {
                metrics::counter!(JOB_STORE_CALLS, "op" => op).absolute(calls.load(Relaxed));
                metrics::gauge!(JOB_STORE_SECONDS, "op" => op).set(seconds(micros));
            }
            metrics::counter!(JOB_STORE_ERRORS).absolute(stats.store_errors.load(Relaxed));
        });
    }

    /// Records the connection edge's counters as they are now.
    pub fn connections(&self, stats: &ConnectionStats) {
        use std::sync::atomic::Ordering::Relaxed;
        self.record(|| {
            metrics::gauge!(CONNECTIONS_OPEN).set(stats.open.load(Relaxed) as f64);
            metrics::counter!(CONNECTIONS_ACCEPTED).absolute(stats.accepted.load(Relaxed));
            for (reason, count) in [
                ("header_timeout", &stats.header_timeouts),
                ("idle_timeout", &stats.idle_timeouts),
                ("write_timeout", &stats.write_timeouts),
                ("evicted", &stats.evicted),
            ] {
                metrics::counter!(CONNECTIONS_CLOSED, "reason" => reason)
                    .absolute(count.load(Relaxed));
            }
            metrics::counter!(CONNECTIONS_REFUSED).absolute(stats.refused.load(Relaxed));
            metrics::counter!(UNPARSABLE_REQUESTS).absolute(stats.unparsable.load(Relaxed));
        });
    }

    /// The Prometheus text exposition, with the pool's gauges read now.
    pub fn render(&self, compute: &Compute) -> String {
        self.record(|| {
            metrics::gauge!(QUEUE_DEPTH).set(compute.waiting() as f64);
            metrics::gauge!(RUNNING).set(compute.running() as f64);
            metrics::gauge!(THREADS).set(compute.threads() as f64);
        });
        self.handle.render()
    }
}

impl Default for Metrics {
    fn default() -> Self {
        Self::new()
    }
}

/// Middleware: counts every request and times it, labelled by its route
/// template (never the raw path, which a client controls).
pub async fn track(State(state): State<AppState>, request: Request, next: Next) -> Response {
    let start = Instant::now();
    let route = request
        .extensions()
        .get::<MatchedPath>()
        .map_or_else(|| "unmatched".to_owned(), |m| m.as_str().to_owned());
    let method = request.method().as_str().to_owned();
    let response = next.run(request).await;
    let status = response.status().as_u16().to_string();
    let seconds = start.elapsed().as_secs_f64();
    state.metrics.record(|| {
        let labels = [("route", route), ("method", method), ("status", status)];
        metrics::counter!(REQUESTS, &labels).increment(1);
        metrics::histogram!(LATENCY, &labels).record(seconds);
    });
    response
}
