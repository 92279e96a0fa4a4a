//! The problem answers that several operations share, as utoipa
//! `IntoResponses` types for their `responses(...)` lists: each written
//! once here, so the operations cannot drift apart in the OpenAPI document.

use utoipa::IntoResponses;

use super::problem::Problem;

/// 400 of the synchronous endpoints.
#[derive(IntoResponses)]
#[response(
    status = 400,
    description = "The body is not valid JSON.",
    content_type = "application/problem+json"
)]
pub struct MalformedJson(pub Problem);

/// 413 and 415 of every operation that reads a JSON body.
#[derive(IntoResponses)]
pub enum BodyProblems {
    /// The body is larger than the body limit.
    #[response(
        status = 413,
        description = "The body is larger than the body limit.",
        content_type = "application/problem+json"
    )]
    TooLarge(Problem),
    /// The body is not declared as JSON.
    #[response(
        status = 415,
        description = "The body is not declared as application/json.",
        content_type = "application/problem+json"
    )]
    NotJson(Problem),
}

/// 503 of the synchronous endpoints.
#[derive(IntoResponses)]
#[response(status = 503,
    description = "Overloaded, or the request timed out; retry after Retry-After seconds.",
    content_type = "application/problem+json",
    headers(("Retry-After" = u64, description = "Seconds to wait before retrying.")))]
pub struct SyncUnavailable(pub Problem);

/// 400 of the job reads.
#[derive(IntoResponses)]
#[response(
    status = 400,
    description = "The query string is not acceptable.",
    content_type = "application/problem+json"
)]
pub struct BadQuery(pub Problem);

/// 404 of a job's URLs.
#[derive(IntoResponses)]
#[response(
    status = 404,
    description = "No such job.",
    content_type = "application/problem+json"
)]
pub struct NoSuchJob(pub Problem);

/// 503 of the job URLs that only read or change the store.
#[derive(IntoResponses)]
#[response(
    status = 503,
    description = "The job store is unavailable.",
    content_type = "application/problem+json"
)]
pub struct StoreUnavailable(pub Problem);
