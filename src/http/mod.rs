//! The HTTP service (docs/http-api.md): the router, its handlers and middleware.
//!
//! Reading order: [`state`] (the shared [`AppState`]), [`problem`] (every
//! error as problem+json), [`limits`] (the synchronous cost check),
//! [`auth`] (optional API keys), [`offload`] (async handlers to the CPU pool), [`handlers`] (evaluate,
//! pairs), [`map`] (the grasp map), [`ops`] (health, readiness, metrics, the document), [`layers`]
//! (the middleware stack), [`metrics`], [`openapi`]; below the router, [`connection`] (one
//! client's deadlines and hyper's own errors as problems), [`connections`] (the cap) and
//! [`server`] (start-up and shutdown).

pub mod auth;
pub mod compress;
pub mod connection;
pub mod connections;
pub mod handlers;
pub mod jobs;
pub mod layers;
pub mod limits;
pub mod map;
pub mod metrics;
pub mod offload;
pub mod openapi;
pub mod ops;
pub mod problem;
pub mod server;
pub mod state;
pub mod web;

use axum::routing::{get, post};
use axum::Router;

pub use auth::{ApiKeys, OpenRoutes, RouteGroup};
pub use limits::ServiceLimits;
pub use problem::Problem;
pub use state::{AppState, HttpSettings};

/// The whole service: every route, its layers, and `state`.
pub fn router(state: AppState) -> Router {
    let work = Router::new()
        .route("/v1/evaluate", post(handlers::evaluate))
        .route("/v1/pairs", post(handlers::pairs))
        .route("/v1/map", post(map::map))
        .route("/map", post(map::map))
        // The current version's short twins (README, Endpoints).
        .route("/evaluate", post(handlers::evaluate))
        .route("/pairs", post(handlers::pairs));
    let jobs = Router::new()
        .route("/v1/jobs", post(jobs::submit).get(jobs::list))
        .route("/v1/jobs/{id}", get(jobs::get).delete(jobs::delete))
        .route("/v1/jobs/{id}/cancel", post(jobs::cancel))
        .route("/v1/jobs/{id}/events", get(jobs::events))
        .route("/jobs", post(jobs::submit).get(jobs::list))
        .route("/jobs/{id}", get(jobs::get).delete(jobs::delete))
        .route("/jobs/{id}/cancel", post(jobs::cancel))
        .route("/jobs/{id}/events", get(jobs::events));
    let operations = Router::new()
        .route("/healthz", get(ops::healthz))
        .route("/readyz", get(ops::readyz))
        .route("/metrics", get(ops::metrics))
        .route("/openapi.json", get(ops::openapi_json));
    let app = Router::new()
        .merge(layers::admission(work, &state))
        .merge(jobs)
        .merge(operations)
        .merge(openapi::docs())
        .merge(web::routes())
        .fallback(ops::not_found);
    layers::apply(app, &state).with_state(state)
}
