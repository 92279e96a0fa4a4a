//! The job endpoints (docs/http-api.md): `POST /v1/jobs`, `GET /v1/jobs`,
//! `GET /v1/jobs/{id}`, `GET /v1/jobs/{id}/events` (server-sent events),
//! `POST /v1/jobs/{id}/cancel`, `DELETE /v1/jobs/{id}`, and their
//! unversioned twins. The work itself is
//! done by [`crate::jobs`]; parsing, validation and the cost check of a
//! submission run on the CPU pool, as for the synchronous endpoints.

pub mod view;

use std::convert::Infallible;
use std::time::Duration;

use axum::extract::{Path, Query, State};
use axum::http::header::{HeaderMap, HeaderValue, CONTENT_TYPE, LOCATION};
use axum::http::StatusCode;
use axum::response::sse::{Event, KeepAlive, Sse};
use axum::response::{IntoResponse, Response};
use axum::Json;
use futures_util::stream::{self, Stream};
use serde::Deserialize;
use utoipa::{IntoParams, ToSchema};
use uuid::Uuid;

use super::handlers::{rejected, JsonBody};
use super::problem::Problem;
use super::responses::{BadQuery, BodyProblems, NoSuchJob, StoreUnavailable};
use super::state::AppState;
use crate::jobs::answer::{Page as AnswerPage, Ranking};
use crate::jobs::store::{JobRecord, Status, StoreError, Window};
use crate::jobs::{now_ms, JobSettings, Jobs, Submission};
use crate::service::job::{JobRequest, JobTask};
use crate::service::scenario::{parse_json, FieldError, ParseError};
use crate::service::work::Cost;
use graspmap_engine::compute::Prepared;
use view::{JobList, JobStatus, JobView, Page};

/// The header that makes a submission idempotent.
pub const IDEMPOTENCY_KEY: &str = "idempotency-key";

/// The longest idempotency key accepted.
const MAX_KEY_LEN: usize = 255;

/// Ranking rows a job answer shows when `limit` is absent, and at most.
const DEFAULT_PAGE: u64 = 1_000;
const MAX_PAGE: u64 = 10_000;

/// Jobs a list shows when `limit` is absent, and at most.
const DEFAULT_LIST: u64 = 50;
const MAX_LIST: u64 = 500;

/// How long an event stream waits for a local change before it looks at
/// the store again (another replica may be running the job).
const EVENT_POLL: Duration = Duration::from_secs(1);

fn jobs(state: &AppState) -> Result<&std::sync::Arc<Jobs>, Problem> {
    state.jobs.as_ref().ok_or_else(|| {
        Problem::new(
            StatusCode::SERVICE_UNAVAILABLE,
            "jobs-unavailable",
            "Jobs unavailable",
            "This service runs without a job store.",
        )
    })
}

/// The 503 for a store call that failed (noted: a damaged or unusable
/// store makes the service unready).
fn store_problem(jobs: &Jobs, error: &StoreError) -> Problem {
    tracing::error!(%error, "job store");
    jobs.note(error);
    unavailable("The job store cannot be reached now; retry later.")
}

fn unavailable(detail: &str) -> Problem {
    let mut p = Problem::new(
        StatusCode::SERVICE_UNAVAILABLE,
        "store-unavailable",
        "Job store unavailable",
        detail,
    );
    p.retry_after = Some(1);
    p
}

/// A job's id in the path: the one spelling the service gives out.
#[derive(Debug, Deserialize, IntoParams)]
#[into_params(parameter_in = Path)]
pub struct JobId {
    /// The job's id: a UUID in lower-case hyphenated form, exactly as the
    /// service gives it (`id`, `Location`). Any other spelling of a UUID
    /// (upper case, braces, `urn:uuid:`, no hyphens) names no job: 404.
    #[param(value_type = Uuid, pattern = r"^[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}$")]
    pub id: String,
}

impl JobId {
    /// The job's UUID, when the id is written in its one canonical form.
    fn parse(&self) -> Result<Uuid, Problem> {
        Uuid::try_parse(&self.id)
            .ok()
            .filter(|uuid| uuid.hyphenated().to_string() == self.id)
            .ok_or_else(|| not_found(&self.id))
    }
}

fn not_found(id: &str) -> Problem {
    Problem::new(
        StatusCode::NOT_FOUND,
        "job-not-found",
        "Job not found",
        format!("There is no job {id:?} (finished jobs are removed after their retention)."),
    )
}

fn retention_ms(settings: &JobSettings) -> i64 {
    i64::try_from(settings.retention.as_millis()).unwrap_or(i64::MAX)
}

/// The job's cost against the job limits (a spatial job counted with 16
/// solutions per arm and candidate); every limit exceeded is one error.
fn check(task: &JobTask, settings: &JobSettings) -> Result<Cost, Problem> {
    let too_large = |errors: Vec<FieldError>| {
        Problem::new(
            StatusCode::UNPROCESSABLE_ENTITY,
            "too-large-for-job",
            "Too large for a job",
            "The job is larger than the service's documented job limits.",
        )
        .with_errors(errors)
    };
    let error = |detail: String| FieldError {
        pointer: String::new(),
        detail,
    };
    let cost = match task {
        JobTask::Planar(work) => Cost::of(&work.scenario, work.arms.len()),
        JobTask::Spatial(work) => Cost::of_spatial(&work.scenario, work.arms.len()),
    };
    let Some(cost) = cost else {
        return Err(too_large(vec![error(
            "needs more configurations than can be counted in 64 bits".to_owned(),
        )]));
    };
    let mut errors = Vec::new();
    if cost.samples > settings.max_samples {
        errors.push(error(format!(
            "needs {} arm-configuration samples ({}), more than the job limit of {}",
            cost.samples,
            cost.samples_counted(),
            settings.max_samples
        )));
    }
    if cost.configurations > settings.max_configurations {
        errors.push(error(format!(
            "needs {} configurations ({}), more than the job limit of {}",
            cost.configurations,
            cost.configurations_counted(),
            settings.max_configurations
        )));
    }
    if errors.is_empty() {
        Ok(cost)
    } else {
        Err(too_large(errors))
    }
}

/// The job with `Location`, as `status`.
fn accepted(job: &JobRecord, settings: &JobSettings, replayed: bool) -> Response {
    let view = JobView::new(job, now_ms(), retention_ms(settings));
    let location = format!("/v1/jobs/{}", job.id);
    let mut response = (StatusCode::ACCEPTED, Json(view)).into_response();
    if let Ok(value) = HeaderValue::from_str(&location) {
        response.headers_mut().insert(LOCATION, value);
    }
    if replayed {
        response
            .headers_mut()
            .insert("idempotent-replayed", HeaderValue::from_static("true"));
    }
    response
}

/// Submits a job: the same work as the synchronous endpoints, and larger.
#[utoipa::path(
    post,
    path = "/v1/jobs",
    tag = "jobs",
    operation_id = "submit_job",
    request_body(content = JobRequest, content_type = "application/json",
        description = "The kind of work, the scenario (docs/scenario.md) and the kind's own fields.",
        // Last: utoipa reads the comma after an example itself.
        example = crate::http::openapi::job_example),
    params(("Idempotency-Key" = Option<String>, Header, min_length = 1, max_length = 255, pattern = r"^[!-~]+$",
        description = "Makes the submission idempotent: the same key and body return the same job; the same key with another body is a 422. 1 to 255 visible ASCII characters; anything else is a 400.")),
    responses(
        (status = 202, description = "Accepted: the job, at the URL in Location.", body = JobView,
            headers(("Location" = String, description = "The job's URL.")),
            links(
                ("GetJob" = (operation_id = "get_job", parameters(("id" = "$response.body#/id")),
                    description = "The job just accepted: its status, then its answer.")),
                ("JobEvents" = (operation_id = "job_events", parameters(("id" = "$response.body#/id")),
                    description = "The job's progress as server-sent events.")),
                ("CancelJob" = (operation_id = "cancel_job", parameters(("id" = "$response.body#/id")),
                    description = "Cancels the job; it stays, cancelled.")),
                ("DeleteJob" = (operation_id = "delete_job", parameters(("id" = "$response.body#/id")),
                    description = "Deletes the job and its result.")),
            )),
        (status = 400, description = "The body is not valid JSON, or the idempotency key is not acceptable.", body = Problem, content_type = "application/problem+json"),
        BodyProblems,
        (status = 422, description = "The request breaks a documented rule, exceeds the job limits, or reuses an idempotency key with another body.", body = Problem, content_type = "application/problem+json"),
        (status = 503, description = "The job queue is full, the service holds as many request bodies as it takes at once, or the job store is unavailable; retry after Retry-After seconds.", body = Problem, content_type = "application/problem+json",
            headers(("Retry-After" = u64, description = "Seconds to wait before retrying."))),
    )
)]
pub async fn submit(
    State(state): State<AppState>,
    headers: HeaderMap,
    JsonBody(body): JsonBody,
) -> Result<Response, Problem> {
    let jobs = jobs(&state)?.clone();
    if jobs.damage().is_some() {
        return Err(unavailable(
            "The job store is damaged or unusable: no job is taken until it passes its check \
             again.",
        ));
    }
    let key = match headers.get(IDEMPOTENCY_KEY) {
        None => None,
        Some(value) => {
            let key = value
                .to_str()
                .ok()
                .filter(|k| !k.is_empty() && k.len() <= MAX_KEY_LEN)
                .filter(|k| k.bytes().all(|b| b.is_ascii_graphic()));
            Some(key.map(str::to_owned).ok_or_else(|| {
                Problem::new(
                    StatusCode::BAD_REQUEST,
                    "bad-idempotency-key",
                    "Bad idempotency key",
                    "Idempotency-Key must be 1 to 255 visible ASCII characters.",
                )
            })?)
        }
    };
    let settings = *jobs.settings();
    let limits = state.settings.limits.scenario;
    let checked = state
        .compute
        .run(move |_, stop| -> Result<(JobTask, String), Problem> {
            let request: JobRequest = parse_json(&body).map_err(|error| match error {
                ParseError::Syntax { detail } => Problem::malformed_json(&detail),
                ParseError::Data(errors) => Problem::invalid(errors),
            })?;
            let work = request
                .validate_task_until(&limits, settings.max_top, stop)
                .map_err(rejected)?;
            check(&work, &settings)?;
            let text = serde_json::to_string(&request)
                .map_err(|e| Problem::internal(&format!("cannot store the request: {e}")))?;
            Ok((work, text))
        })
        .await
        .map_err(|e| Problem::internal(&e.to_string()))?;
    let (work, text) = checked?;
    match jobs.submit(&work, text, key).await {
        Ok(Submission::Created(job)) => Ok(accepted(&job, &settings, false)),
        Ok(Submission::Existing(job)) => Ok(accepted(&job, &settings, true)),
        Ok(Submission::KeyReused) => Err(Problem::new(
            StatusCode::UNPROCESSABLE_ENTITY,
            "idempotency-key-reused",
            "Idempotency key reused",
            "This Idempotency-Key was used with another request body; use a new key.",
        )),
        Ok(Submission::Full { active }) => {
            let retry = state.settings.retry_after_secs;
            let mut p = Problem::new(
                StatusCode::SERVICE_UNAVAILABLE,
                "queue-full",
                "Job queue full",
                format!(
                    "{active} jobs are queued or running, the service's limit; retry in {retry} s."
                ),
            );
            p.retry_after = Some(retry);
            Err(p)
        }
        Err(error) => Err(store_problem(&jobs, &error)),
    }
}

/// The list's query.
#[derive(Debug, Deserialize, IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct ListQuery {
    /// Only jobs with this status.
    pub status: Option<JobStatus>,
    /// Jobs to skip (newest first), 0 to 2^63 - 1. Absent: 0.
    #[param(minimum = 0, maximum = 9_223_372_036_854_775_807_u64)]
    pub offset: Option<u64>,
    /// Jobs to show, 1 to 500. Absent: 50.
    #[param(minimum = 1, maximum = 500)]
    pub limit: Option<u64>,
}

/// A job's query: the page of a ranking answer.
#[derive(Debug, Deserialize, IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct PageQuery {
    /// Ranking rows to skip, 0 to 2^63 - 1. Absent: 0.
    #[param(minimum = 0, maximum = 9_223_372_036_854_775_807_u64)]
    pub offset: Option<u64>,
    /// Ranking rows to show, 1 to 10000. Absent: 1000.
    #[param(minimum = 1, maximum = 10_000)]
    pub limit: Option<u64>,
}

fn bad_query(detail: String) -> Problem {
    Problem::new(
        StatusCode::BAD_REQUEST,
        "bad-query",
        "Bad query",
        format!("The query string is not acceptable: {detail}"),
    )
}

fn limit(given: Option<u64>, default: u64, max: u64) -> Result<u64, Problem> {
    match given {
        None => Ok(default),
        Some(n) if (1..=max).contains(&n) => Ok(n),
        Some(n) => Err(bad_query(format!(
            "limit must be from 1 to {max} (got {n})"
        ))),
    }
}

/// The rows or jobs to skip: the store counts in `i64`, and the document
/// says so (`maximum`) rather than quietly clamping.
fn offset(given: Option<u64>) -> Result<u64, Problem> {
    match given {
        None => Ok(0),
        Some(n) if i64::try_from(n).is_ok() => Ok(n),
        Some(n) => Err(bad_query(format!(
            "offset must be from 0 to {} (got {n})",
            i64::MAX
        ))),
    }
}

/// The jobs, newest first, filtered by status and paged.
#[utoipa::path(
    get,
    path = "/v1/jobs",
    tag = "jobs",
    operation_id = "list_jobs",
    params(ListQuery),
    responses(
        (status = 200, description = "A page of the jobs, without their results.", body = JobList),
        BadQuery,
        StoreUnavailable,
    )
)]
pub async fn list(
    State(state): State<AppState>,
    query: Result<Query<ListQuery>, axum::extract::rejection::QueryRejection>,
) -> Result<Json<JobList>, Problem> {
    let Query(query) = query.map_err(|e| bad_query(e.body_text()))?;
    let jobs = jobs(&state)?;
    let limit = limit(query.limit, DEFAULT_LIST, MAX_LIST)?;
    let offset = offset(query.offset)?;
    let status = query.status.map(|s| match s {
        JobStatus::Queued => Status::Queued,
        JobStatus::Running => Status::Running,
        JobStatus::Succeeded => Status::Succeeded,
        JobStatus::Failed => Status::Failed,
        JobStatus::Cancelled => Status::Cancelled,
    });
    let (records, total) = jobs
        .store()
        .list(status, Window { offset, limit })
        .await
        .map_err(|e| store_problem(jobs, &e))?;
    let (now, keep) = (now_ms(), retention_ms(jobs.settings()));
    Ok(Json(JobList {
        jobs: records.iter().map(|j| JobView::new(j, now, keep)).collect(),
        total,
        offset,
        limit,
    }))
}

async fn record(jobs: &Jobs, id: &JobId) -> Result<JobRecord, Problem> {
    jobs.store()
        .job(id.parse()?)
        .await
        .map_err(|e| store_problem(jobs, &e))?
        .ok_or_else(|| not_found(&id.id))
}

/// A job: status, progress, timestamps and, when done, the answer.
#[utoipa::path(
    get,
    path = "/v1/jobs/{id}",
    tag = "jobs",
    operation_id = "get_job",
    params(JobId, PageQuery),
    responses(
        (status = 200, description = "The job; with its answer once succeeded (a ranking paged by offset and limit).", body = JobView),
        BadQuery,
        NoSuchJob,
        StoreUnavailable,
    )
)]
pub async fn get(
    State(state): State<AppState>,
    Path(id): Path<JobId>,
    query: Result<Query<PageQuery>, axum::extract::rejection::QueryRejection>,
) -> Result<Response, Problem> {
    let Query(query) = query.map_err(|e| bad_query(e.body_text()))?;
    let jobs = jobs(&state)?;
    let limit = limit(query.limit, DEFAULT_PAGE, MAX_PAGE)?;
    let window = Window {
        offset: offset(query.offset)?,
        limit,
    };
    let job = record(jobs, &id).await?;
    let view = JobView::new(&job, now_ms(), retention_ms(jobs.settings()))
        .with_preparation(jobs.preparation(job.id));
    if job.status != Status::Succeeded {
        return Ok(Json(view).into_response());
    }
    let answer = jobs
        .store()
        .answer(job.id, window)
        .await
        .map_err(|e| store_problem(jobs, &e))?
        // Removed since it was read.
        .ok_or_else(|| not_found(&id.id))?;
    let (text, page) = match answer {
        AnswerPage::Whole(text) => (text, None),
        AnswerPage::Rows { ranking, total } => (ranking.join(), Some(total)),
        // Stored whole by an earlier version: cut off the runtime.
        AnswerPage::Unsplit(text) => {
            tokio::task::spawn_blocking(move || match Ranking::split(&text) {
                Ok(ranking) => {
                    let (shown, total) = ranking.window(window);
                    (shown.join(), Some(total))
                }
                Err(_) => (text, None),
            })
            .await
            .map_err(|e| Problem::internal(&format!("cutting a stored answer: {e}")))?
        }
    };
    let page = page.map(|rows| Page {
        offset: window.offset,
        limit: window.limit,
        rows,
    });
    let body = view
        .to_body(&text, page.as_ref())
        .map_err(|e| Problem::internal(&format!("writing a job's view: {e}")))?;
    Ok((
        [(CONTENT_TYPE, HeaderValue::from_static("application/json"))],
        body,
    )
        .into_response())
}

/// Cancels a job: a queued one never runs, a running sweep stops within a
/// second; the job stays, `cancelled`, until its retention ends.
#[utoipa::path(
    post,
    path = "/v1/jobs/{id}/cancel",
    tag = "jobs",
    operation_id = "cancel_job",
    params(JobId),
    responses(
        (status = 200, description = "The job, cancelled (also when it already was).", body = JobView),
        NoSuchJob,
        (status = 409, description = "The job already succeeded or failed.", body = Problem, content_type = "application/problem+json"),
        StoreUnavailable,
    )
)]
pub async fn cancel(
    State(state): State<AppState>,
    Path(id): Path<JobId>,
) -> Result<Json<JobView>, Problem> {
    let jobs = jobs(&state)?;
    let uuid = id.parse()?;
    let job = jobs
        .cancel(uuid)
        .await
        .map_err(|e| store_problem(jobs, &e))?
        .ok_or_else(|| not_found(&id.id))?;
    if job.status != Status::Cancelled {
        return Err(Problem::new(
            StatusCode::CONFLICT,
            "job-finished",
            "Job already finished",
            format!("The job has already {}.", job.status.as_str()),
        ));
    }
    Ok(Json(JobView::new(
        &job,
        now_ms(),
        retention_ms(jobs.settings()),
    )))
}

/// Deletes a job and its result, whatever its status: a queued one never
/// runs, a running sweep stops within a second. Afterwards the job's URLs
/// answer 404.
#[utoipa::path(
    delete,
    path = "/v1/jobs/{id}",
    tag = "jobs",
    operation_id = "delete_job",
    params(JobId),
    responses(
        (status = 204, description = "The job and its result are gone."),
        (status = 404, description = "No such job (also when it was already deleted).", body = Problem, content_type = "application/problem+json"),
        StoreUnavailable,
    )
)]
pub async fn delete(
    State(state): State<AppState>,
    Path(id): Path<JobId>,
) -> Result<StatusCode, Problem> {
    let jobs = jobs(&state)?;
    let uuid = id.parse()?;
    if jobs
        .remove(uuid)
        .await
        .map_err(|e| store_problem(jobs, &e))?
    {
        Ok(StatusCode::NO_CONTENT)
    } else {
        Err(not_found(&id.id))
    }
}

/// The name of a job stream's event.
#[derive(Debug, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum JobEventName {
    /// The job changed; more events follow.
    Progress,
    /// The job ended (succeeded, failed or cancelled): the last event.
    End,
}

/// One server-sent event of a job's stream, as OpenAPI 3.1 describes an
/// event of `text/event-stream`: its name and its data (no `id`, no `retry`).
#[derive(Debug, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct JobEvent {
    pub event: JobEventName,
    /// The job without its result (a `JobView`), as one line of JSON.
    #[schema(content_media_type = "application/json")]
    pub data: String,
}

/// The job's progress as server-sent events until it ends: a `progress`
/// event (the job without its result) whenever it changes, then one `end`
/// event (the same, final); for a job that already ended, the `end` event only.
#[utoipa::path(
    get,
    path = "/v1/jobs/{id}/events",
    tag = "jobs",
    operation_id = "job_events",
    params(JobId),
    responses(
        (status = 200, description = "text/event-stream: `progress` events then one `end` event, each with the job (without its result) as JSON data.",
            body = JobEvent, content_type = "text/event-stream"),
        NoSuchJob,
        StoreUnavailable,
    )
)]
pub async fn events(
    State(state): State<AppState>,
    Path(id): Path<JobId>,
) -> Result<Sse<impl Stream<Item = Result<Event, Infallible>>>, Problem> {
    let jobs = jobs(&state)?.clone();
    let first = record(&jobs, &id).await?;
    let changes = jobs.subscribe();
    let keep = retention_ms(jobs.settings());
    let uuid = first.id;
    // (the job to show next, what was last shown, whether the end was sent)
    let start = (
        Some(first),
        None::<(Status, u64, Option<Prepared>)>,
        false,
        changes,
    );
    let stream = stream::unfold(start, move |(next, shown, ended, mut changes)| {
        let jobs = jobs.clone();
        async move {
            if ended || jobs.is_stopping() {
                return None;
            }
            let mut job = next;
            loop {
                let current = match job.take() {
                    Some(j) => j,
                    None => {
                        // Wait for a local change, or look again after a while.
                        let _ = tokio::time::timeout(EVENT_POLL, changes.changed()).await;
                        if jobs.is_stopping() {
                            return None;
                        }
                        match jobs.store().job(uuid).await {
                            Ok(Some(j)) => j,
                            // Removed after its retention: the stream ends.
                            Ok(None) => return None,
                            // The store is busy or away: look again later.
                            Err(error) => {
                                jobs.note(&error);
                                tracing::warn!(%error, "event stream: the job store");
                                continue;
                            }
                        }
                    }
                };
                let preparation = jobs.preparation(uuid);
                let seen = (current.status, current.done, preparation);
                if shown == Some(seen) && !current.status.is_final() {
                    continue;
                }
                let view = JobView::new(&current, now_ms(), keep).with_preparation(preparation);
                let data = serde_json::to_string(&view).unwrap_or_default();
                let name = if current.status.is_final() {
                    "end"
                } else {
                    "progress"
                };
                let event = Event::default().event(name).data(data);
                return Some((
                    Ok(event),
                    (None, Some(seen), current.status.is_final(), changes),
                ));
            }
        }
    });
    Ok(Sse::new(stream).keep_alive(KeepAlive::default()))
}
