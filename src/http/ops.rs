//! Operations endpoints: liveness, readiness, Prometheus metrics, the
//! OpenAPI document, and the problem answers for unknown routes.

use axum::extract::{OriginalUri, State};
use axum::http::header::{HeaderValue, CONTENT_TYPE};
use axum::http::{Method, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use super::problem::Problem;
use super::state::AppState;

/// How long readiness waits for the job store (a probe's timeout is short).
const READY_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(2);

/// The Prometheus text exposition format's media type.
const PROMETHEUS_TEXT: &str = "text/plain; version=0.0.4; charset=utf-8";

/// The state of the service.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
pub struct Status {
    /// `ok` (alive) or `ready` (taking work).
    pub status: String,
}

/// Liveness: the process answers.
#[utoipa::path(get, path = "/healthz", tag = "operations", operation_id = "healthz",
    responses((status = 200, description = "The service is alive.", body = Status)))]
pub async fn healthz() -> Json<Status> {
    Json(Status {
        status: "ok".to_owned(),
    })
}

/// Readiness: the service takes evaluate/pairs requests now.
#[utoipa::path(get, path = "/readyz", tag = "operations", operation_id = "readyz",
    responses(
        (status = 200, description = "The service takes work.", body = Status),
        (status = 503, description = "Shutting down, every request slot is taken, the job queue is full (saturated), or the job store is unreachable, damaged or unusable (its last check or call found a damaged page or value, or a missing table).", body = Problem,
            content_type = "application/problem+json",
            headers(("Retry-After" = u64, description = "Seconds to wait before retrying."))),
    ))]
pub async fn readyz(State(state): State<AppState>) -> Response {
    let retry = state.settings.retry_after_secs;
    let not_ready = |detail: String| {
        let mut p = Problem::new(
            StatusCode::SERVICE_UNAVAILABLE,
            "not-ready",
            "Not ready",
            detail,
        );
        p.retry_after = Some(retry);
        p.into_response()
    };
    if state.lifecycle.is_shutting_down() {
        return not_ready("The service is shutting down.".to_owned());
    }
    if state.is_saturated() {
        let limit = state.settings.max_in_flight;
        return not_ready(format!("Every one of the {limit} request slots is taken."));
    }
    if let Some(jobs) = &state.jobs {
        if let Some(damage) = jobs.damage() {
            return not_ready(format!("The job store cannot serve: {damage}"));
        }
        let checked = tokio::time::timeout(READY_TIMEOUT, async {
            jobs.store().ping().await?;
            jobs.is_saturated().await
        })
        .await;
        let Ok(checked) = checked else {
            return not_ready("The job store does not answer.".to_owned());
        };
        match checked {
            Ok(false) => {}
            Ok(true) => {
                let limit = jobs.settings().max_active;
                return not_ready(format!(
                    "Saturated: the job queue is full ({limit} jobs queued or running)."
                ));
            }
            Err(error) => {
                jobs.note(&error);
                tracing::warn!(%error, "readiness: the job store");
                return not_ready("The job store cannot be reached.".to_owned());
            }
        }
    }
    Json(Status {
        status: "ready".to_owned(),
    })
    .into_response()
}

/// Prometheus metrics.
#[utoipa::path(get, path = "/metrics", tag = "operations", operation_id = "metrics",
    responses((status = 200, description = "Prometheus text exposition: requests by route and status, \
        latency histogram (s), configurations evaluated, pool queue depth, job chunks and jobs.",
        body = String, content_type = "text/plain")))]
pub async fn metrics(State(state): State<AppState>) -> Response {
    if let Some(jobs) = &state.jobs {
        state.metrics.jobs(jobs);
    }
    state.metrics.connections(&state.connections);
    let text = state.metrics.render(&state.compute);
    (
        [(CONTENT_TYPE, HeaderValue::from_static(PROMETHEUS_TEXT))],
        text,
    )
        .into_response()
}

/// This OpenAPI document.
#[utoipa::path(get, path = "/openapi.json", tag = "operations", operation_id = "openapi",
    responses((status = 200, description = "The OpenAPI 3.1 document of this service.",
        body = Object, content_type = "application/json")))]
pub async fn openapi_json(State(state): State<AppState>) -> Response {
    (
        [(CONTENT_TYPE, HeaderValue::from_static("application/json"))],
        state.openapi.to_string(),
    )
        .into_response()
}

/// 404 for every path no route matches.
pub async fn not_found(method: Method, OriginalUri(uri): OriginalUri) -> Problem {
    Problem::new(
        StatusCode::NOT_FOUND,
        "not-found",
        "Not found",
        format!(
            "No route answers {method} {}; the endpoints are listed at /openapi.json.",
            uri.path()
        ),
    )
}
