//! `POST /v1/map` (and `POST /map`): the Object Grasping Map of an
//! evaluation, as SVG, or PNG when the client's `Accept` prefers
//! `image/png` (q-values honoured; 406 when it allows neither). Like
//! evaluate and pairs, everything that costs CPU runs on the pool.

use std::sync::atomic::AtomicBool;

use axum::extract::State;
use axum::http::header::{HeaderValue, ACCEPT, CONTENT_TYPE};
use axum::http::{HeaderMap, StatusCode};
use axum::response::{IntoResponse, Response};

use super::handlers::{engine_problem, parse, rejected, JsonBody};
use super::limits::ServiceLimits;
use super::problem::Problem;
use super::responses::{BodyProblems, SyncUnavailable};
use super::state::AppState;
use crate::map::work::{draw, Format, MapFailure};
use crate::map::MapError;
use crate::service::scenario::{FieldError, MapRequest, MapTask};
use crate::service::work::Cost;
use graspmap_engine::compute::Pool;

/// The media types a map is drawn in, the preferred one first (it wins a tie).
const MAP_MEDIA: [&str; 2] = [Format::Svg.media(), Format::Png.media()];

/// A media range's weight (RFC 9110 §12.4.2): `0` to `1` with at most three
/// decimals; `None` when it is not one.
fn q_value(text: &str) -> Option<f64> {
    let (whole, fraction) = text.split_once('.').unwrap_or((text, ""));
    let digits = fraction.len() <= 3 && fraction.bytes().all(|b| b.is_ascii_digit());
    match whole {
        "0" if digits => text.parse().ok(),
        "1" if digits && fraction.bytes().all(|b| b == b'0') => Some(1.0),
        _ => None,
    }
}

/// The media type `Accept` prefers among [`MAP_MEDIA`] (RFC 9110 §12.5.1):
/// each type takes the weight of the most specific range that matches it
/// (`type/subtype`, then `type/*`, then `*/*`; other parameters ignored),
/// weight 0 refuses it, the greater weight wins and SVG wins a tie. No
/// `Accept` (or an empty one): SVG. A 406 when neither is acceptable, a 400
/// when a weight is not a number from 0 to 1.
fn negotiate(headers: &HeaderMap) -> Result<&'static str, Problem> {
    let mut given = Vec::new();
    // (specificity, weight) of the best-matching range so far, per type.
    let mut matched: [Option<(u8, f64)>; 2] = [None; 2];
    for value in headers.get_all(ACCEPT) {
        let Ok(value) = value.to_str() else {
            return Err(bad_accept("is not visible ASCII"));
        };
        for range in value.split(',').map(str::trim).filter(|r| !r.is_empty()) {
            given.push(range);
            let mut parts = range.split(';');
            let media = parts.next().unwrap_or("").trim().to_ascii_lowercase();
            let mut weight = 1.0;
            for parameter in parts {
                let (name, value) = parameter.split_once('=').unwrap_or((parameter, ""));
                if name.trim().eq_ignore_ascii_case("q") {
                    weight = q_value(value.trim()).ok_or_else(|| {
                        bad_accept(&format!(
                            "gives {range:?}, whose q must be a number from 0 to 1 with at most \
                             three decimals"
                        ))
                    })?;
                }
            }
            for (slot, offered) in matched.iter_mut().zip(MAP_MEDIA) {
                let kind = offered.split('/').next().unwrap_or("");
                let specificity = if media == offered {
                    3
                } else if media == format!("{kind}/*") {
                    2
                } else if media == "*/*" {
                    1
                } else {
                    continue;
                };
                if slot.is_none_or(|(s, _)| specificity > s) {
                    *slot = Some((specificity, weight));
                }
            }
        }
    }
    if given.is_empty() {
        return Ok(MAP_MEDIA[0]);
    }
    let mut best: Option<(&'static str, f64)> = None;
    for (slot, offered) in matched.iter().zip(MAP_MEDIA) {
        if let Some((_, weight)) = *slot {
            if weight > 0.0 && best.is_none_or(|(_, b)| weight > b) {
                best = Some((offered, weight));
            }
        }
    }
    best.map(|(media, _)| media).ok_or_else(|| {
        Problem::new(
            StatusCode::NOT_ACCEPTABLE,
            "not-acceptable",
            "Not acceptable",
            format!(
                "The map is drawn as {} or {}; Accept: {} allows neither.",
                MAP_MEDIA[0],
                MAP_MEDIA[1],
                given.join(", ")
            ),
        )
    })
}

/// 400: an `Accept` header that cannot be read.
fn bad_accept(what: &str) -> Problem {
    Problem::new(
        StatusCode::BAD_REQUEST,
        "malformed-accept",
        "Malformed Accept header",
        format!("The Accept header {what}."),
    )
}

/// The map's refusals: a 422 for what the request asked, a 500 for a
/// broken invariant, the engine's as for every endpoint.
fn map_problem(failure: MapFailure) -> Problem {
    let error = match failure {
        MapFailure::Engine(error) => return engine_problem(error),
        MapFailure::TooManyConfigurations {
            configurations,
            max,
        } => return Problem::invalid(vec![MapFailure::too_many(configurations, max)]),
        MapFailure::Map(error) => error,
    };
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

/// The image bytes and their media type: the request validated, its cost
/// checked against the synchronous limits (a spatial one counted with 16
/// solutions per arm and candidate), then [`draw`]n.
fn map_job(
    body: &[u8],
    limits: &ServiceLimits,
    pool: &Pool,
    stop: &AtomicBool,
    format: Format,
) -> Result<Vec<u8>, Problem> {
    let request: MapRequest = parse(body)?;
    let task = request
        .validate_task_until(&limits.scenario, stop)
        .map_err(rejected)?;
    match &task {
        MapTask::Planar(w) => limits.check(&w.scenario, w.arms.len())?,
        MapTask::Spatial(w) => limits.check_cost(Cost::of_spatial(&w.scenario, w.arms.len()))?,
    };
    let max = limits.max_map_configurations;
    draw(&task, format, max, pool, stop, &|_| {}).map_err(map_problem)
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
        (status = 200, description = "The map: SVG, or PNG when Accept prefers image/png (q-values honoured: the type of the greater q, SVG on a tie; q=0 refuses a type).",
            content((String = "image/svg+xml"), (Vec<u8> = "image/png"))),
        (status = 400, description = "The body is not valid JSON, or an Accept range has a q that is not a number from 0 to 1.", body = Problem, content_type = "application/problem+json"),
        (status = 406, description = "Accept allows neither image/svg+xml nor image/png.", body = Problem, content_type = "application/problem+json"),
        BodyProblems,
        (status = 422, description = "The request breaks a documented rule, has too few feasible candidates to draw a planar map's field, would keep more configurations than a cooperative map may, or is too large to answer synchronously; every problem is listed with its JSON pointer.", body = Problem, content_type = "application/problem+json"),
        SyncUnavailable,
    )
)]
pub async fn map(
    State(state): State<AppState>,
    headers: HeaderMap,
    JsonBody(body): JsonBody,
) -> Response {
    let format = match negotiate(&headers) {
        Ok("image/png") => Format::Png,
        Ok(_) => Format::Svg,
        Err(problem) => return problem.into_response(),
    };
    let limits = state.settings.limits;
    let outcome = state
        .compute
        .run(move |pool, stop| map_job(&body, &limits, pool, stop, format))
        .await;
    match outcome {
        Ok(Ok(bytes)) => (
            StatusCode::OK,
            [(CONTENT_TYPE, HeaderValue::from_static(format.media()))],
            bytes,
        )
            .into_response(),
        Ok(Err(problem)) => problem.into_response(),
        Err(error) => Problem::internal(&error.to_string()).into_response(),
    }
}
