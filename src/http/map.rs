//! `POST /v1/map` (and `POST /map`): the Object Grasping Map of an
//! evaluation, as SVG, or PNG when the client's `Accept` asks for
//! `image/png` (issue 5). Like evaluate and pairs, everything that costs CPU
//! runs on the pool.

use std::sync::atomic::AtomicBool;

use axum::extract::State;
use axum::http::header::{HeaderValue, ACCEPT, CONTENT_TYPE};
use axum::http::{HeaderMap, StatusCode};
use axum::response::{IntoResponse, Response};

use super::handlers::{engine_problem, parse, rejected, JsonBody};
use super::limits::ServiceLimits;
use super::problem::Problem;
use super::state::AppState;
use crate::map::{render_png, render_svg, MapError, MapInput};
use crate::service::scenario::{FieldError, MapRequest};
use crate::service::work;
use graspmap_engine::compute::Pool;

/// Whether the client's `Accept` lists `image/png` (any parameters).
fn wants_png(headers: &HeaderMap) -> bool {
    headers
        .get_all(ACCEPT)
        .iter()
        .filter_map(|v| v.to_str().ok())
        .flat_map(|v| v.split(','))
        .any(|m| {
            m.split(';')
                .next()
                .unwrap_or("")
                .trim()
                .eq_ignore_ascii_case("image/png")
        })
}

/// The renderer's refusals: a 422 for what the request asked, a 500 for a
/// broken invariant.
fn map_problem(error: MapError) -> Problem {
    match error {
        MapError::TooFewCandidates { .. }
        | MapError::BadSize { .. }
        | MapError::BadBands { .. } => Problem::invalid(vec![FieldError {
            pointer: "/candidates".to_owned(),
            detail: error.to_string(),
        }]),
        MapError::NotFinite { .. }
        | MapError::NoSuchPoint { .. }
        | MapError::UnknownCandidate { .. }
        | MapError::Render(_) => Problem::internal(&error.to_string()),
    }
}

/// The image bytes and their media type.
fn map_job(
    body: &[u8],
    limits: &ServiceLimits,
    pool: &Pool,
    stop: &AtomicBool,
    png: bool,
) -> Result<(Vec<u8>, &'static str), Problem> {
    let request: MapRequest = parse(body)?;
    let valid = request
        .validate_until(&limits.scenario, stop)
        .map_err(rejected)?;
    let cost = limits.check(&valid.scenario, valid.arms.len())?;
    let input = if valid.arms.len() == 1 {
        let extras = work::Extras::default();
        let answer = work::evaluate_until(pool, &valid.scenario, valid.arms[0], &extras, stop)
            .map_err(engine_problem)?;
        MapInput::from_evaluation(&valid.scenario, &answer, valid.term, valid.branch)
    } else {
        // It keeps every configuration, so it has a tighter limit than pairs.
        let max = limits.max_map_configurations;
        if cost.configurations > max {
            return Err(Problem::invalid(vec![FieldError {
                pointer: "/candidates".to_owned(),
                detail: format!(
                    "a cooperative map scores every configuration: this one has {}, the limit is \
                     {max}; use fewer candidates or a one-arm map",
                    cost.configurations
                ),
            }]));
        }
        let all = usize::try_from(cost.configurations).unwrap_or(usize::MAX);
        let ranking = work::rank(pool, &valid.scenario, &valid.arms, all, stop, &|_| {})
            .map_err(engine_problem)?;
        MapInput::from_ranking(&valid.scenario, &ranking, valid.term, valid.top)
            .map_err(map_problem)?
    };
    if png {
        Ok((
            render_png(&input, &valid.options).map_err(map_problem)?,
            "image/png",
        ))
    } else {
        let svg = render_svg(&input, &valid.options).map_err(map_problem)?;
        Ok((svg.into_bytes(), "image/svg+xml"))
    }
}

/// The Object Grasping Map (paper Fig. 5) of a one-arm evaluation or of a
/// cooperation.
#[utoipa::path(
    post,
    path = "/v1/map",
    tag = "grasps",
    operation_id = "map",
    request_body(content = MapRequest, content_type = "application/json",
        description = "A scenario (docs/scenario.md), what to show, and the image's size.",
        // Last: utoipa reads the comma after an example itself.
        example = crate::http::openapi::scenario_example),
    responses(
        (status = 200, description = "The map: SVG, or PNG when Accept asks for image/png.",
            content((String = "image/svg+xml"), (Vec<u8> = "image/png"))),
        (status = 400, description = "The body is not valid JSON.", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "The body is larger than the body limit.", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "The body is not declared as application/json.", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "The request breaks a documented rule, has too few feasible candidates to draw a field, or is too large to answer synchronously; every problem is listed with its JSON pointer.", body = Problem, content_type = "application/problem+json"),
        (status = 503, description = "Overloaded, or the request timed out; retry after Retry-After seconds.", body = Problem, content_type = "application/problem+json",
            headers(("Retry-After" = u64, description = "Seconds to wait before retrying."))),
    )
)]
pub async fn map(
    State(state): State<AppState>,
    headers: HeaderMap,
    JsonBody(body): JsonBody,
) -> Response {
    let png = wants_png(&headers);
    let limits = state.settings.limits;
    let outcome = state
        .compute
        .run(move |pool, stop| map_job(&body, &limits, pool, stop, png))
        .await;
    match outcome {
        Ok(Ok((bytes, media))) => (
            StatusCode::OK,
            [(CONTENT_TYPE, HeaderValue::from_static(media))],
            bytes,
        )
            .into_response(),
        Ok(Err(problem)) => problem.into_response(),
        Err(error) => Problem::internal(&error.to_string()).into_response(),
    }
}
