//! The OpenAPI 3.1 document, generated from the handlers' and wire types'
//! annotations (utoipa), served at `/openapi.json`, committed as
//! `openapi/openapi.json`, and shown offline at `/docs` (Swagger UI,
//! vendored; no validator is called).

use axum::Router;
use utoipa::OpenApi;
use utoipa_swagger_ui::{Config, SwaggerUi};

use super::state::AppState;
use super::{handlers, jobs, map, ops};

/// The service's OpenAPI document.
#[derive(OpenApi)]
#[openapi(
    info(
        title = "graspmap",
        description = "Grasp planning with the Multiple Aspect Grasp (MAG) index: score where robot \
            arms should grasp an object, and rank the candidate points of cooperating arms. SI units \
            throughout (m, kg, s, rad). Errors are RFC 9457 `application/problem+json` with an \
            `errors` list of `{pointer, detail}`. The unversioned paths `POST /evaluate` and \
            `POST /pairs` answer exactly as their `/v1/` twins, and so do `POST /map` and `/jobs…`.",
        license(name = "MIT OR Apache-2.0", identifier = "MIT OR Apache-2.0"),
    ),
    paths(handlers::evaluate, handlers::pairs, map::map, jobs::submit, jobs::list, jobs::get, jobs::cancel,
        jobs::events, ops::healthz, ops::readyz, ops::metrics, ops::openapi_json),
    tags(
        (name = "grasps", description = "Evaluate grasp candidates and rank cooperative grasps."),
        (name = "jobs", description = "Heavy sweeps as durable jobs: submit, follow, fetch, cancel."),
        (name = "operations", description = "Health, readiness, metrics and this document."),
    )
)]
pub struct ApiDoc;

/// The document as pretty JSON with a final newline: the committed form.
pub fn to_json() -> String {
    let mut text = ApiDoc::openapi()
        .to_pretty_json()
        .expect("the OpenAPI document serialises");
    text.push('\n');
    text
}

/// `/docs`: Swagger UI over `/openapi.json`, its assets in the binary.
pub fn docs() -> Router<AppState> {
    SwaggerUi::new("/docs")
        .config(Config::new(["/openapi.json"]).validator_url("none"))
        .into()
}
