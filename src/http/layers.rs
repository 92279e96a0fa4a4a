//! The middleware stack, outermost first: request id (accepted or made,
//! echoed as `x-request-id`), a tracing span per request with its latency
//! and status, CORS (closed unless origins are configured; it answers the
//! preflights), metrics, the API key check (when keys are configured), gzip
//! (on blocking threads, [`compress`]),
//! problem+json for every bare error a layer answers, catch-panic as the
//! last resort, the request timeout and the body limit. The evaluate/pairs
//! routes add admission: a concurrency limit that sheds with 503 and
//! `Retry-After` when full.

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
    HeaderName, HeaderValue, AUTHORIZATION, CONNECTION, CONTENT_TYPE, RETRY_AFTER, WWW_AUTHENTICATE,
};
use axum::http::{Method, StatusCode};
use axum::middleware::{from_fn_with_state, map_response_with_state, Next};
use axum::response::{IntoResponse, Response};
use axum::{BoxError, Router};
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
        .layer(SetRequestIdLayer::new(REQUEST_ID, MakeRequestUuid))
        .layer(trace)
        .layer(PropagateRequestIdLayer::new(REQUEST_ID))
        .layer(cors(&settings.cors_origins))
        .layer(from_fn_with_state(state.clone(), track))
        .layer(from_fn_with_state(state.clone(), auth::require_key))
        .layer(from_fn_with_state(state.clone(), compress::gzip))
        .layer(map_response_with_state(state.clone(), problemify))
        .layer(CatchPanicLayer::custom(panic_problem))
        .layer(TimeoutLayer::with_status_code(
            StatusCode::SERVICE_UNAVAILABLE,
            settings.request_timeout,
        ))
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
