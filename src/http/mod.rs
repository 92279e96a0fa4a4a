//! The HTTP service (docs/http-api.md): the router, its handlers and middleware.
//!
//! Reading order: [`state`] (the shared [`AppState`]), [`problem`] (every
//! error as problem+json), [`limits`] (the synchronous cost check),
//! [`auth`] (optional API keys), [`offload`] (async handlers to the CPU pool), [`handlers`] (evaluate,
//! pairs), [`map`] (the grasp map), [`ops`] (health, readiness, metrics, the document), [`layers`]
//! (the middleware stack), [`metrics`], [`openapi`] (with [`forms`]: the planar and
//! spatial shapes); below the router, [`connection`] (one
//! client's deadlines and hyper's own errors as problems), [`connections`] (the cap) and
//! [`server`] (start-up and shutdown).

pub mod auth;
pub mod compress;
pub mod connection;
pub mod connections;
pub mod forms;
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
pub mod responses;
pub mod server;
pub mod state;
pub mod web;

use axum::routing::{get, post, MethodRouter};
use axum::Router;

pub use auth::{ApiKeys, OpenRoutes, RouteGroup};
pub use limits::ServiceLimits;
pub use problem::Problem;
pub use state::{AppState, HttpSettings};

/// `routes` of the current version, each at `/v1{path}` and at its
/// unversioned twin `{path}`, which answers exactly as it does.
fn versioned<const N: usize>(routes: [(&str, MethodRouter<AppState>); N]) -> Router<AppState> {
    routes
        .into_iter()
        .fold(Router::new(), |router, (path, methods)| {
            router
                .route(&format!("/v1{path}"), methods.clone())
                .route(path, methods)
        })
}

/// The whole service: every route, its layers, and `state`.
pub fn router(state: AppState) -> Router {
    let work = versioned([
        ("/evaluate", post(handlers::evaluate)),
        ("/pairs", post(handlers::pairs)),
        ("/map", post(map::map)),
    ]);
    let jobs = versioned([
        ("/jobs", post(jobs::submit).get(jobs::list)),
        ("/jobs/{id}", get(jobs::get).delete(jobs::delete)),
        ("/jobs/{id}/cancel", post(jobs::cancel)),
        ("/jobs/{id}/events", get(jobs::events)),
    ]);
    let operations = Router::new()
        .route("/healthz", get(ops::healthz))
        .route("/readyz", get(ops::readyz))
        .route("/metrics", get(ops::metrics))
        .route("/openapi.json", get(ops::openapi_json));
    let app = Router::new()
        .merge(layers::admission(work, &state))
        .merge(jobs)
        .merge(operations)
        .merge(openapi::docs(&state.settings))
        .merge(web::routes())
        .fallback(ops::not_found);
    layers::apply(app, &state).with_state(state)
}
