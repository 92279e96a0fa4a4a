//! The middleware stack, outermost first: request id (accepted or made,
//! echoed as `x-request-id`; a client's id that is not 1 to
//! `--max-request-id-length` visible ASCII characters is replaced by a made
//! one and the request answered 400), a tracing span per request with its latency
//! and status, CORS (closed unless origins are configured; it answers the
//! preflights), metrics, the API key check (when keys are configured), gzip
//! (on blocking threads, [`compress`]),
//! problem+json for every bare error a layer answers, catch-panic as the
//! last resort, the request timeout, the body budget and the body limit
//! (every request with a body holds its size from before it is read until
//! it is answered; one that does not fit is shed with 503). The
//! evaluate/pairs routes add admission: a concurrency limit that sheds with
//! 503 and `Retry-After` when full.

use std::any::Any;
use std::pin::Pin;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::task::{Context, Poll};
use std::time::Duration;

use axum::body::HttpBody;
use axum::error_handling::HandleErrorLayer;
use axum::extract::{DefaultBodyLimit, Request, State};
use axum::http::header::{
    HeaderName, HeaderValue, AUTHORIZATION, CONNECTION, CONTENT_LENGTH, CONTENT_TYPE, RETRY_AFTER,
    WWW_AUTHENTICATE,
};
use axum::http::{Method, StatusCode};
use axum::middleware::{from_fn_with_state, map_response_with_state, Next};
use axum::response::{IntoResponse, Response};
use axum::{BoxError, Router};
use tokio::sync::{Semaphore, SemaphorePermit};
use tower::limit::GlobalConcurrencyLimitLayer;
use tower::load_shed::error::Overloaded;
use tower::load_shed::LoadShedLayer;
use tower::ServiceBuilder;
use tower_http::catch_panic::CatchPanicLayer;
use tower_http::cors::{AllowOrigin, CorsLayer};
use tower_http::limit::RequestBodyLimitLayer;
use tower_http::request_id::{MakeRequestUuid, PropagateRequestIdLayer, SetRequestIdLayer};
use tower_http::timeout::TimeoutLayer;
use tower_http::trace::{DefaultOnFailure, DefaultOnResponse, TraceLayer};
use tower_http::LatencyUnit;
use tracing::Level;

use super::metrics::track;
use super::problem::{Problem, PROBLEM_JSON};
use super::state::AppState;
use super::{auth, compress};

/// The request id header, accepted from the client or made here.
pub const REQUEST_ID: HeaderName = HeaderName::from_static("x-request-id");

/// Wraps every route of `router` (and its fallback) in the stack.
pub fn apply(router: Router<AppState>, state: &AppState) -> Router<AppState> {
    let settings = &state.settings;
    let span = |request: &Request| {
        let id = request
            .headers()
            .get(&REQUEST_ID)
            .and_then(|v| v.to_str().ok())
            .unwrap_or("");
        tracing::info_span!("request", id, method = %request.method(), path = %request.uri().path())
    };
    let trace = TraceLayer::new_for_http()
        .make_span_with(span)
        .on_response(
            DefaultOnResponse::new()
                .level(Level::INFO)
                .latency_unit(LatencyUnit::Micros),
        )
        // 5xx are expected under load (shedding): debug only; a 500 is
        // logged as an error once, where it is made.
        .on_failure(
            DefaultOnFailure::new()
                .level(Level::DEBUG)
                .latency_unit(LatencyUnit::Micros),
        );
    let stack = ServiceBuilder::new()
        .layer(axum::middleware::from_fn(close_if_unread))
        .layer(from_fn_with_state(state.clone(), screen_request_id))
        .layer(SetRequestIdLayer::new(REQUEST_ID, MakeRequestUuid))
        .layer(trace)
        .layer(PropagateRequestIdLayer::new(REQUEST_ID))
        .layer(cors(&settings.cors_origins))
        .layer(from_fn_with_state(state.clone(), track))
        .layer(axum::middleware::from_fn(refuse_bad_request_id))
        .layer(from_fn_with_state(state.clone(), auth::require_key))
        .layer(from_fn_with_state(state.clone(), compress::gzip))
        .layer(map_response_with_state(state.clone(), problemify))
        .layer(CatchPanicLayer::custom(panic_problem))
        .layer(TimeoutLayer::with_status_code(
            StatusCode::SERVICE_UNAVAILABLE,
            settings.request_timeout,
        ))
        .layer(from_fn_with_state(state.clone(), admit_body))
        .layer(RequestBodyLimitLayer::new(settings.limits.max_body_bytes))
        .layer(DefaultBodyLimit::disable());
    router.layer(stack)
}

/// Admission for the evaluate/pairs routes: at most `max_in_flight` at
/// once (one shared semaphore), the next shed at once with 503.
pub fn admission(router: Router<AppState>, state: &AppState) -> Router<AppState> {
    let retry = state.settings.retry_after_secs;
    let shed = move |error: BoxError| async move {
        if error.is::<Overloaded>() {
            Problem::overloaded(retry)
        } else {
            Problem::internal(&error.to_string())
        }
    };
    router.route_layer(
        ServiceBuilder::new()
            .layer(HandleErrorLayer::new(shed))
            .layer(LoadShedLayer::new())
            .layer(GlobalConcurrencyLimitLayer::with_semaphore(
                state.admission.clone(),
            )),
    )
}

/// The mark of a request whose client sent a bad `X-Request-Id`: its
/// length in bytes and the limit.
#[derive(Debug, Clone, Copy)]
struct BadRequestId {
    length: usize,
    limit: usize,
}

/// Outside the request id layer: a client's `X-Request-Id` that is not 1
/// to `max_request_id_length` visible ASCII characters (or is sent twice)
/// is taken off the request, so the id made in its place is the one
/// logged and echoed, and the request is marked for
/// [`refuse_bad_request_id`].
async fn screen_request_id(
    State(state): State<AppState>,
    mut request: Request,
    next: Next,
) -> Response {
    let limit = state.settings.limits.max_request_id_length;
    let ids = request.headers().get_all(&REQUEST_ID);
    let length = ids.iter().map(|v| v.len()).max();
    let fits = |v: &HeaderValue| {
        (1..=limit).contains(&v.len()) && v.as_bytes().iter().all(u8::is_ascii_graphic)
    };
    let bad = ids.iter().count() > 1 || !ids.iter().all(fits);
    if let (true, Some(length)) = (bad, length) {
        request.headers_mut().remove(&REQUEST_ID);
        request
            .extensions_mut()
            .insert(BadRequestId { length, limit });
    }
    next.run(request).await
}

/// Inside the span and the metrics: 400 `bad-request-id` for a request
/// [`screen_request_id`] marked.
async fn refuse_bad_request_id(request: Request, next: Next) -> Response {
    match request.extensions().get::<BadRequestId>() {
        Some(bad) => Problem::new(
            StatusCode::BAD_REQUEST,
            "bad-request-id",
            "Bad request id",
            format!(
                "X-Request-Id must be sent once, as 1 to {} visible ASCII characters; this one \
                 has {} bytes. The answer's X-Request-Id is the one made for it instead.",
                bad.limit, bad.length
            ),
        )
        .into_response(),
        None => next.run(request).await,
    }
}

/// The bytes of request bodies the service holds at once, counted in
/// KiB (a semaphore's permits); see `admit_body`.
#[derive(Debug)]
pub struct BodyBudget {
    kib: Semaphore,
    bytes: u64,
}

/// The budget's unit: a body of `n` bytes takes `⌈n / KIB⌉` permits.
const KIB: u64 = 1024;

impl BodyBudget {
    /// A budget of `bytes` (rounded down to whole KiB, at least one).
    pub fn new(bytes: u64) -> Self {
        let kib = usize::try_from(bytes / KIB)
            .unwrap_or(usize::MAX)
            .clamp(1, Semaphore::MAX_PERMITS);
        Self {
            kib: Semaphore::new(kib),
            bytes,
        }
    }

    /// Room for a body of `bytes`, held until the permit is dropped, or
    /// `None` when the budget has not that much left now.
    fn try_take(&self, bytes: u64) -> Option<SemaphorePermit<'_>> {
        let kib = u32::try_from(bytes.div_ceil(KIB).max(1)).ok()?;
        self.kib.try_acquire_many(kib).ok()
    }
}

/// Admission of request bodies, on every route: a request with a body
/// takes its size from [`BodyBudget`] (its `Content-Length`, or the body
/// limit when it is sent in chunks) before any of it is read, and gives it
/// back when it is answered, so the bodies held at once — being read,
/// parsed or queued for the pool — are bounded whatever the route. One
/// that does not fit is shed at once, unread, with 503 and `Retry-After`
/// (the connection is then closed: see [`close_if_unread`]).
async fn admit_body(State(state): State<AppState>, request: Request, next: Next) -> Response {
    if request.body().is_end_stream() {
        return next.run(request).await;
    }
    let limit = state.settings.limits.max_body_bytes as u64;
    let declared = request
        .headers()
        .get(CONTENT_LENGTH)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.parse::<u64>().ok());
    // A longer declared length is refused with 413 by the body limit, unread.
    if declared.is_some_and(|n| n > limit) {
        return next.run(request).await;
    }
    let bytes = declared.unwrap_or(limit);
    let Some(_held) = state.bodies.try_take(bytes) else {
        tracing::debug!(bytes, "request body shed: the body budget is spent");
        return Problem::bodies_overloaded(state.bodies.bytes, state.settings.retry_after_secs)
            .into_response();
    };
    next.run(request).await
}

/// CORS: the configured origins (`*`: any), GET, POST and DELETE, the
/// `Authorization` header among those allowed; no origin by default.
fn cors(origins: &[String]) -> CorsLayer {
    let layer = CorsLayer::new()
        .allow_methods([Method::GET, Method::POST, Method::DELETE])
        .allow_headers([
            CONTENT_TYPE,
            AUTHORIZATION,
            REQUEST_ID,
            HeaderName::from_static(super::jobs::IDEMPOTENCY_KEY),
        ])
        .expose_headers([
            REQUEST_ID,
            RETRY_AFTER,
            WWW_AUTHENTICATE,
            axum::http::header::LOCATION,
        ])
        .max_age(Duration::from_secs(600));
    if origins.iter().any(|o| o == "*") {
        layer.allow_origin(AllowOrigin::any())
    } else {
        // The origins were checked when the service was configured.
        layer.allow_origin(AllowOrigin::list(
            origins.iter().filter_map(|o| HeaderValue::from_str(o).ok()),
        ))
    }
}

/// Turns an error response that some layer answered without a problem
/// body (405, 413 by length, the timeout's 503, 406) into problem+json.
async fn problemify<B>(State(state): State<AppState>, response: axum::http::Response<B>) -> Response
where
    B: axum::body::HttpBody<Data = axum::body::Bytes> + Send + 'static,
    B::Error: Into<BoxError>,
{
    let response = response.map(axum::body::Body::new);
    let status = response.status();
    let is_problem = response
        .headers()
        .get(CONTENT_TYPE)
        .is_some_and(|v| v.as_bytes() == PROBLEM_JSON.as_bytes());
    if status.as_u16() < 400 || is_problem {
        return response;
    }
    let settings = &state.settings;
    let problem = match status {
        StatusCode::PAYLOAD_TOO_LARGE => Problem::body_too_large(settings.limits.max_body_bytes),
        StatusCode::SERVICE_UNAVAILABLE => {
            let mut p = Problem::new(
                status,
                "timeout",
                "Request timeout",
                format!(
                    "The request did not finish within {} s; submit long work as a job with POST /v1/jobs.",
                    settings.request_timeout.as_secs_f64()
                ),
            );
            p.retry_after = Some(settings.retry_after_secs);
            p
        }
        // The method router adds `Allow` after this layer has run.
        StatusCode::METHOD_NOT_ALLOWED => Problem::new(
            status,
            "method-not-allowed",
            "Method not allowed",
            "This route does not answer this method; the Allow header lists those it does.",
        ),
        _ if status.is_server_error() => {
            Problem::internal(&format!("a layer answered {status} without a body"))
        }
        _ => Problem::for_status(status),
    };
    let (mut parts, _) = response.into_parts();
    let mut answer = problem.into_response();
    parts.headers.remove(axum::http::header::CONTENT_LENGTH);
    for (name, value) in answer
        .headers_mut()
        .drain()
        .filter_map(|(k, v)| k.map(|k| (k, v)))
    {
        parts.headers.insert(name, value);
    }
    let (_, body) = answer.into_parts();
    Response::from_parts(parts, body)
}

/// The last resort: a handler's panic becomes a logged 500 problem.
fn panic_problem(panic: Box<dyn Any + Send + 'static>) -> Response {
    let message = panic
        .downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a non-string panic".to_owned());
    Problem::internal(&format!("a handler panicked: {message}")).into_response()
}

/// A request body that raises `read` once it has been read to its end.
struct Tracked {
    inner: axum::body::Body,
    read: Arc<AtomicBool>,
}

impl HttpBody for Tracked {
    type Data = axum::body::Bytes;
    type Error = axum::Error;

    fn poll_frame(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
    ) -> Poll<Option<Result<http_body::Frame<Self::Data>, Self::Error>>> {
        let polled = Pin::new(&mut self.inner).poll_frame(cx);
        if matches!(polled, Poll::Ready(None)) || self.inner.is_end_stream() {
            self.read.store(true, Ordering::Relaxed);
        }
        polled
    }

    fn is_end_stream(&self) -> bool {
        self.inner.is_end_stream()
    }

    fn size_hint(&self) -> http_body::SizeHint {
        self.inner.size_hint()
    }
}

/// Outermost: an answer given before the request body was read (404, 405,
/// 413 by length, 415, the shedding 503, …) says `Connection: close`. The
/// server then closes the connection (it cannot find the next request
/// behind an unread body), and without the header a keep-alive client
/// would send its next request into the closed socket.
async fn close_if_unread(request: Request, next: Next) -> Response {
    if request.body().is_end_stream() {
        return next.run(request).await;
    }
    let read = Arc::new(AtomicBool::new(false));
    let request = request.map(|inner| {
        axum::body::Body::new(Tracked {
            inner,
            read: Arc::clone(&read),
        })
    });
    let mut response = next.run(request).await;
    if !read.load(Ordering::Relaxed) {
        response
            .headers_mut()
            .insert(CONNECTION, HeaderValue::from_static("close"));
    }
    response
}
