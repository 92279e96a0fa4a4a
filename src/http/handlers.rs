//! `POST /v1/evaluate` and `POST /v1/pairs` (and their unversioned twins).
//!
//! The handler only checks the media type and reads the body; everything
//! that costs CPU — parsing, validation, the cost check, the evaluation and
//! the serialisation of the answer — runs as one job on the pool, through
//! [`crate::service::work`], the path the command line takes too, so the bytes
//! are the same.

use std::sync::atomic::AtomicBool;

use axum::body::Bytes;
use axum::extract::{FromRequest, Request, State};
use axum::http::header::{HeaderValue, CONTENT_TYPE};
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use serde::de::DeserializeOwned;
use serde::Serialize;

use super::forms::{EvaluateAnswer, RankingAnswer};
use super::limits::{series_numbers, ServiceLimits, PLANAR_SAMPLE_NUMBERS};
use super::problem::Problem;
use super::responses::{BodyProblems, MalformedJson, SyncUnavailable};
use super::state::AppState;
use crate::service::scenario::{
    parse_json, EvaluateRequest, EvaluateTask, PairsRequest, PairsTask, ParseError, Rejected,
};
use crate::service::spatial::work::Unanswered;
use crate::service::work::Cost;
use graspmap_engine as engine;
use graspmap_engine::compute::Pool;

/// A request body declared as JSON (`application/json` or `application/*+json`),
/// read whole within the body limit; 415 and 413 otherwise.
pub struct JsonBody(pub Bytes);

impl FromRequest<AppState> for JsonBody {
    type Rejection = Problem;

    async fn from_request(request: Request, state: &AppState) -> Result<Self, Problem> {
        let declared = request.headers().get(CONTENT_TYPE).cloned();
        if !declared.as_ref().is_some_and(is_json) {
            let shown = declared
                .as_ref()
                .map(|v| String::from_utf8_lossy(v.as_bytes()).into_owned());
            return Err(Problem::unsupported_media_type(shown.as_deref()));
        }
        match Bytes::from_request(request, state).await {
            Ok(bytes) => Ok(Self(bytes)),
            Err(rejection) if rejection.status() == StatusCode::PAYLOAD_TOO_LARGE => Err(
                Problem::body_too_large(state.settings.limits.max_body_bytes),
            ),
            Err(rejection) => Err(Problem::new(
                StatusCode::BAD_REQUEST,
                "unreadable-body",
                "Unreadable body",
                format!("The body could not be read: {}", rejection.body_text()),
            )),
        }
    }
}

/// `application/json`, or a JSON-based `application/*+json`, any parameters.
fn is_json(value: &HeaderValue) -> bool {
    let Ok(text) = value.to_str() else {
        return false;
    };
    let essence = text
        .split(';')
        .next()
        .unwrap_or("")
        .trim()
        .to_ascii_lowercase();
    essence == "application/json"
        || (essence.starts_with("application/") && essence.ends_with("+json"))
}

/// A job's answer: the JSON body and the configurations it scored.
struct Answer {
    body: Vec<u8>,
    configurations: u64,
}

/// Runs `job` on the pool with the body and the limits, and answers.
async fn answer(
    state: &AppState,
    endpoint: &'static str,
    body: Bytes,
    job: fn(&[u8], &ServiceLimits, &Pool, &AtomicBool) -> Result<Answer, Problem>,
) -> Response {
    let limits = state.settings.limits;
    let outcome = state
        .compute
        .run(move |pool, stop| job(&body, &limits, pool, stop))
        .await;
    match outcome {
        Ok(Ok(answer)) => {
            state
                .metrics
                .configurations(endpoint, answer.configurations);
            (
                [(CONTENT_TYPE, HeaderValue::from_static("application/json"))],
                answer.body,
            )
                .into_response()
        }
        Ok(Err(problem)) => problem.into_response(),
        Err(error) => Problem::internal(&error.to_string()).into_response(),
    }
}

/// Parses the body: 400 when it is not JSON, 422 when it has the wrong shape.
pub(super) fn parse<T: DeserializeOwned>(body: &[u8]) -> Result<T, Problem> {
    parse_json(body).map_err(|error| match error {
        ParseError::Syntax { detail } => Problem::malformed_json(&detail),
        ParseError::Data(errors) => Problem::invalid(errors),
    })
}

/// The answer's JSON bytes, as the command line would print them compactly.
fn to_json(answer: &impl Serialize) -> Result<Vec<u8>, Problem> {
    serde_json::to_vec(answer)
        .map_err(|e| Problem::internal(&format!("cannot serialise the answer: {e}")))
}

/// A request that gave no work: 422 with its errors, or cancelled (the
/// caller has gone) like the engine's work.
pub(super) fn rejected(rejection: Rejected) -> Problem {
    match rejection {
        Rejected::Invalid(errors) => Problem::invalid(errors),
        Rejected::Cancelled => engine_problem(engine::Error::Cancelled),
    }
}

/// The engine's refusals, each mapped on its own.
pub(super) fn engine_problem(error: engine::Error) -> Problem {
    match error {
        engine::Error::Cancelled => Problem::new(
            StatusCode::SERVICE_UNAVAILABLE,
            "cancelled",
            "Cancelled",
            "The request was cancelled before it finished.",
        ),
        engine::Error::TooLarge => Problem::new(
            StatusCode::UNPROCESSABLE_ENTITY,
            "too-large-for-sync",
            "Too large to answer synchronously",
            "The set of configurations is too large to count; submit it as a job with POST /v1/jobs.",
        ),
    }
}

fn evaluate_job(
    body: &[u8],
    limits: &ServiceLimits,
    pool: &Pool,
    stop: &AtomicBool,
) -> Result<Answer, Problem> {
    let request: EvaluateRequest = parse(body)?;
    let task = request
        .validate_task_until(&limits.scenario, stop)
        .map_err(rejected)?;
    let (body, configurations) = match task {
        EvaluateTask::Planar(valid) => {
            let cost = limits.check(&valid.scenario, 1)?;
            let samples = valid.scenario.trajectory().samples();
            limits.check_series(valid.series.len(), samples, PLANAR_SAMPLE_NUMBERS)?;
            let answer = valid.answer(pool, stop).map_err(engine_problem)?;
            (to_json(&answer)?, cost.configurations)
        }
        EvaluateTask::Spatial(valid) => {
            limits.check_cost(Cost::of_spatial(&valid.scenario, 1))?;
            let joints = valid.scenario.arms[valid.arm].joints.len();
            let samples = valid.scenario.trajectory.samples;
            limits.check_series(valid.series.len(), samples, series_numbers(joints))?;
            let answer = valid.answer(pool, stop, &|_| {}).map_err(|e| match e {
                Unanswered::Engine(e) => engine_problem(e),
                Unanswered::Invalid(errors) => Problem::invalid(errors),
            })?;
            (to_json(&answer)?, answer.solutions())
        }
    };
    Ok(Answer {
        body,
        configurations,
    })
}

fn pairs_job(
    body: &[u8],
    limits: &ServiceLimits,
    pool: &Pool,
    stop: &AtomicBool,
) -> Result<Answer, Problem> {
    let request: PairsRequest = parse(body)?;
    let task = request
        .validate_task_until(&limits.scenario, limits.max_top, stop)
        .map_err(rejected)?;
    let (body, configurations) = match task {
        PairsTask::Planar(valid) => {
            let cost = limits.check(&valid.scenario, valid.arms.len())?;
            let answer = valid.answer(pool, stop, &|_| {}).map_err(engine_problem)?;
            (to_json(&answer)?, cost.configurations)
        }
        PairsTask::Spatial(valid) => {
            limits.check_cost(Cost::of_spatial(&valid.scenario, valid.arms.len()))?;
            let answer = valid.answer(pool, stop, &|_| {}).map_err(engine_problem)?;
            // The configurations the IK found, not the bound checked before it.
            (to_json(&answer)?, answer.evaluated)
        }
    };
    Ok(Answer {
        body,
        configurations,
    })
}

/// One arm: every candidate × branch (docs/scenario.md).
#[utoipa::path(
    post,
    path = "/v1/evaluate",
    tag = "grasps",
    operation_id = "evaluate",
    request_body(content = EvaluateRequest, content_type = "application/json",
        description = "A scenario (docs/scenario.md) and, optionally, the manipulator to evaluate.",
        // Last: utoipa reads the comma after an example itself.
        example = crate::http::openapi::scenario_example),
    responses(
        (status = 200, description = "Every candidate's scores on every requested branch (planar) or IK solution (spatial), the best one and the recommended branch.", body = EvaluateAnswer),
        MalformedJson,
        BodyProblems,
        (status = 422, description = "The request breaks a documented rule, or is too large to answer synchronously (use POST /v1/jobs); every problem is listed with its JSON pointer.", body = Problem, content_type = "application/problem+json"),
        SyncUnavailable,
    )
)]
pub async fn evaluate(State(state): State<AppState>, JsonBody(body): JsonBody) -> Response {
    answer(&state, "evaluate", body, evaluate_job).await
}

/// Cooperating arms: the ranking of candidate pairs (docs/scenario.md).
#[utoipa::path(
    post,
    path = "/v1/pairs",
    tag = "grasps",
    operation_id = "pairs",
    request_body(content = PairsRequest, content_type = "application/json",
        description = "A scenario (docs/scenario.md) and, optionally, the cooperating arms and the length of the ranking.",
        // Last: utoipa reads the comma after an example itself.
        example = crate::http::openapi::scenario_example),
    responses(
        (status = 200, description = "The best `top` configurations, ranked, and every infeasible arm configuration (planar or spatial, as the scenario).", body = RankingAnswer),
        MalformedJson,
        BodyProblems,
        (status = 422, description = "The request breaks a documented rule, or is too large to answer synchronously (use POST /v1/jobs); every problem is listed with its JSON pointer.", body = Problem, content_type = "application/problem+json"),
        SyncUnavailable,
    )
)]
pub async fn pairs(State(state): State<AppState>, JsonBody(body): JsonBody) -> Response {
    answer(&state, "pairs", body, pairs_job).await
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_media_types_are_recognised_with_parameters_and_suffixes() {
        let ok = |t: &str| is_json(&HeaderValue::from_str(t).expect("a header"));
        assert!(ok("application/json"));
        assert!(ok("Application/JSON; charset=utf-8"));
        assert!(ok("application/merge+json"));
        assert!(!ok("text/plain"));
        assert!(!ok("application/jsonx"));
        assert!(!ok("text/json+json"));
    }
}
