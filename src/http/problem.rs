//! RFC 9457 problem details: every error the service answers, as
//! `application/problem+json` with an `errors` list of `{pointer, detail}`.
//!
//! Hand-written on purpose (STACK.md): the type is small, and it carries the
//! `errors` extension and the `Retry-After` header that the crates do not.
//! A 5xx says "internal error" and is logged once, here, inside the
//! request's span; 4xx say exactly what is wrong.

use axum::http::header::{HeaderValue, CONTENT_TYPE, RETRY_AFTER};
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use serde::Serialize;
use utoipa::ToSchema;

use crate::service::scenario::FieldError;

/// The media type of every error body.
pub const PROBLEM_JSON: &str = "application/problem+json";

/// An error answer (RFC 9457 problem details).
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct Problem {
    /// A URI naming the kind of problem, e.g. `urn:graspmap:problem:invalid-request`.
    #[serde(rename = "type")]
    pub kind: String,
    /// A short summary of the kind of problem (the same for every problem of a type).
    pub title: String,
    /// The HTTP status code, repeated.
    #[schema(minimum = 400, maximum = 599)]
    pub status: u16,
    /// What went wrong with this request, in a sentence or two.
    pub detail: String,
    /// Every problem found, each at a JSON pointer into the request body
    /// (empty pointer: the body as a whole). Empty when the problem is not
    /// about the body (an unknown route, overload).
    pub errors: Vec<FieldError>,
    /// Seconds to wait before retrying (also sent as `Retry-After`); 503 only.
    #[serde(skip)]
    pub retry_after: Option<u64>,
}

impl Problem {
    /// A problem of kind `slug` (the end of its `type` URI).
    pub fn new(status: StatusCode, slug: &str, title: &str, detail: impl Into<String>) -> Self {
        Self {
            kind: format!("urn:graspmap:problem:{slug}"),
            title: title.to_owned(),
            status: status.as_u16(),
            detail: detail.into(),
            errors: Vec::new(),
            retry_after: None,
        }
    }

    /// Adds the problems found in the body.
    pub fn with_errors(mut self, errors: Vec<FieldError>) -> Self {
        self.errors = errors;
        self
    }

    /// 400: the body is not JSON.
    pub fn malformed_json(detail: &str) -> Self {
        Self::new(
            StatusCode::BAD_REQUEST,
            "malformed-json",
            "Malformed JSON",
            "The body is not valid JSON.",
        )
        .with_errors(vec![FieldError {
            pointer: String::new(),
            detail: detail.to_owned(),
        }])
    }

    /// 422: JSON of the wrong shape, or values that break the documented rules.
    pub fn invalid(errors: Vec<FieldError>) -> Self {
        let n = errors.len();
        let detail = match n {
            1 => "The request has 1 problem; see errors.".to_owned(),
            _ => format!("The request has {n} problems; see errors."),
        };
        Self::new(
            StatusCode::UNPROCESSABLE_ENTITY,
            "invalid-request",
            "Invalid request",
            detail,
        )
        .with_errors(errors)
    }

    /// 415: the body is not declared as JSON.
    pub fn unsupported_media_type(got: Option<&str>) -> Self {
        let got = got.map_or_else(
            || "no Content-Type".to_owned(),
            |t| format!("Content-Type {t:?}"),
        );
        Self::new(
            StatusCode::UNSUPPORTED_MEDIA_TYPE,
            "unsupported-media-type",
            "Unsupported media type",
            format!("The body must be sent as Content-Type: application/json (got {got})."),
        )
    }

    /// 413: the body is longer than the service accepts.
    pub fn body_too_large(limit: usize) -> Self {
        Self::new(
            StatusCode::PAYLOAD_TOO_LARGE,
            "body-too-large",
            "Body too large",
            format!("The body is larger than the limit of {limit} bytes."),
        )
        .with_errors(vec![FieldError {
            pointer: String::new(),
            detail: format!("is longer than {limit} bytes, the service's limit"),
        }])
    }

    /// 401: the route needs an API key and the request has no valid one.
    pub fn unauthorized(detail: &str) -> Self {
        Self::new(
            StatusCode::UNAUTHORIZED,
            "unauthorized",
            "Unauthorized",
            detail,
        )
    }

    /// 503: too much work in flight; retry after `seconds`.
    pub fn overloaded(seconds: u64) -> Self {
        let mut p = Self::new(
            StatusCode::SERVICE_UNAVAILABLE,
            "overloaded",
            "Overloaded",
            format!("The service is at its limit of requests in flight; retry in {seconds} s."),
        );
        p.retry_after = Some(seconds);
        p
    }

    /// 503: the request bodies held at once already fill `budget` bytes;
    /// retry after `seconds`.
    pub fn bodies_overloaded(budget: u64, seconds: u64) -> Self {
        let mut p = Self::new(
            StatusCode::SERVICE_UNAVAILABLE,
            "overloaded",
            "Overloaded",
            format!(
                "The service holds as many request bodies as it takes at once ({budget} bytes \
                 together); retry in {seconds} s."
            ),
        );
        p.retry_after = Some(seconds);
        p
    }

    /// 500: a broken invariant. Logged here, once; the answer says no more.
    pub fn internal(cause: &str) -> Self {
        tracing::error!(cause, "internal error");
        Self::new(
            StatusCode::INTERNAL_SERVER_ERROR,
            "internal",
            "Internal error",
            "internal error",
        )
    }

    /// A problem for a status that some layer answered without a body.
    pub fn for_status(status: StatusCode) -> Self {
        let title = status.canonical_reason().unwrap_or("Error");
        let slug = title.to_ascii_lowercase().replace([' ', '\''], "-");
        Self::new(status, &slug, title, format!("{title}."))
    }

    /// The status code.
    pub fn status(&self) -> StatusCode {
        StatusCode::from_u16(self.status).unwrap_or(StatusCode::INTERNAL_SERVER_ERROR)
    }
}

impl Problem {
    /// The problem's JSON body.
    pub fn to_json(&self) -> Vec<u8> {
        match serde_json::to_vec(self) {
            Ok(body) => body,
            // A struct of strings and numbers always serialises; this arm only
            // keeps the request path free of unwrap.
            Err(_) => br#"{"type":"urn:graspmap:problem:internal","title":"Internal error","status":500,"detail":"internal error","errors":[]}"#.to_vec(),
        }
    }
}

impl IntoResponse for Problem {
    fn into_response(self) -> Response {
        let status = self.status();
        let body = self.to_json();
        let mut response = (status, body).into_response();
        let headers = response.headers_mut();
        headers.insert(CONTENT_TYPE, HeaderValue::from_static(PROBLEM_JSON));
        if let Some(seconds) = self.retry_after {
            headers.insert(RETRY_AFTER, HeaderValue::from(seconds));
        }
        response
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_problem_renders_as_problem_json_with_its_status_and_retry_after() {
        let response = Problem::overloaded(2).into_response();
        assert_eq!(response.status(), StatusCode::SERVICE_UNAVAILABLE);
        assert_eq!(response.headers()[CONTENT_TYPE], PROBLEM_JSON);
        assert_eq!(response.headers()[RETRY_AFTER], "2");
    }

    #[test]
    fn a_bare_status_gets_its_reason_as_title_and_a_slug_type() {
        let p = Problem::for_status(StatusCode::METHOD_NOT_ALLOWED);
        assert_eq!(p.title, "Method Not Allowed");
        assert_eq!(p.kind, "urn:graspmap:problem:method-not-allowed");
        assert_eq!(p.status, 405);
    }

    #[test]
    fn invalid_counts_its_problems() {
        let e = |p: &str| FieldError {
            pointer: p.to_owned(),
            detail: "x".to_owned(),
        };
        let p = Problem::invalid(vec![e("/a"), e("/b")]);
        assert_eq!(p.detail, "The request has 2 problems; see errors.");
        assert_eq!(p.errors.len(), 2);
    }
}
