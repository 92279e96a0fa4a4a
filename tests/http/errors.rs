//! Every error class: its status, `application/problem+json`, and pointers.

use axum::body::Body;
use axum::http::header::{ALLOW, CONTENT_LENGTH, CONTENT_TYPE, RETRY_AFTER};
use axum::http::{Method, Request};
use graspmap::http::{HttpSettings, ServiceLimits};
use serde_json::json;

use crate::support::{occupy_pool, paper, until, TestApp, PAPER};

#[tokio::test]
async fn malformed_json_is_400_at_the_whole_body() {
    let app = TestApp::new();
    let reply = app.post_json("/v1/evaluate", r#"{"object": "#).await;
    assert_eq!(reply.status, 400);
    assert_eq!(
        reply.problem()["type"],
        "urn:graspmap:problem:malformed-json"
    );
    assert_eq!(reply.pointers(), [""]);
}

#[tokio::test]
async fn a_body_not_declared_as_json_is_415() {
    let app = TestApp::new();
    for content_type in [Some("text/plain"), None] {
        let mut request = Request::builder().method(Method::POST).uri("/v1/pairs");
        if let Some(t) = content_type {
            request = request.header(CONTENT_TYPE, t);
        }
        let reply = app
            .send(request.body(Body::from(PAPER)).expect("a request"))
            .await;
        assert_eq!(reply.status, 415, "{content_type:?}");
        assert!(reply.problem()["detail"]
            .as_str()
            .is_some_and(|d| d.contains("application/json")));
    }
}

fn small_body_limit() -> TestApp {
    let limits = ServiceLimits {
        max_body_bytes: 1000,
        ..ServiceLimits::default()
    };
    TestApp::with(
        HttpSettings {
            limits,
            ..HttpSettings::default()
        },
        1,
    )
}

#[tokio::test]
async fn a_body_over_the_limit_is_413_with_or_without_a_length() {
    let app = small_body_limit();
    // Declared: the Content-Length alone trips the limit.
    let request = Request::builder()
        .method(Method::POST)
        .uri("/v1/evaluate")
        .header(CONTENT_TYPE, "application/json")
        .header(CONTENT_LENGTH, PAPER.len())
        .body(Body::from(PAPER))
        .expect("a request");
    let declared = app.send(request).await;
    assert_eq!(declared.status, 413);
    assert!(declared.problem()["detail"]
        .as_str()
        .is_some_and(|d| d.contains("1000 bytes")));
    // Undeclared (no Content-Length): the limit trips while reading.
    let streamed = app.post_json("/v1/evaluate", PAPER).await;
    assert_eq!(streamed.status, 413);
    assert_eq!(
        streamed.problem()["type"],
        "urn:graspmap:problem:body-too-large"
    );
}

#[tokio::test]
async fn an_unknown_route_is_404() {
    let app = TestApp::new();
    for path in ["/nowhere", "/v1/nowhere", "/v2/evaluate"] {
        let reply = app.get(path).await;
        assert_eq!(reply.status, 404, "{path}");
        assert!(reply.problem()["detail"]
            .as_str()
            .is_some_and(|d| d.contains(path)));
    }
}

#[tokio::test]
async fn a_wrong_method_is_405_with_allow() {
    let app = TestApp::new();
    let reply = app.get("/v1/evaluate").await;
    assert_eq!(reply.status, 405);
    assert_eq!(reply.headers[ALLOW], "POST");
    assert_eq!(
        reply.problem()["type"],
        "urn:graspmap:problem:method-not-allowed"
    );
    let reply = app.post_json("/healthz", "{}").await;
    assert_eq!(reply.status, 405);
    reply.problem();
}

#[tokio::test]
async fn semantic_errors_are_422_and_list_every_problem_at_once() {
    let app = TestApp::new();
    let mut body = paper();
    body["object"]["mass"] = json!(-5.0);
    body["trajectory"]["samples"] = json!(1);
    body["weights"] = json!({"c": 0.5, "d": 0.5, "r": 0.5});
    body["manipulator"] = json!("Z");
    let reply = app.evaluate(&body).await;
    assert_eq!(reply.status, 422);
    let pointers = reply.pointers();
    for expected in ["/object/mass", "/trajectory/samples", "/manipulator"] {
        assert!(
            pointers.iter().any(|p| p == expected),
            "{expected} not in {pointers:?}"
        );
    }
    assert!(
        pointers.iter().any(|p| p.starts_with("/weights")),
        "no weights error in {pointers:?}"
    );
}

#[tokio::test]
async fn an_unknown_field_is_422_at_its_pointer() {
    let app = TestApp::new();
    let mut body = paper();
    body["trajectory"]["speed"] = json!(1.0);
    let reply = app.pairs(&body).await;
    assert_eq!(reply.status, 422);
    assert_eq!(reply.pointers(), ["/trajectory/speed"]);
}

#[tokio::test]
async fn a_full_service_sheds_with_503_and_retry_after() {
    let app = TestApp::with(
        HttpSettings {
            max_in_flight: 2,
            retry_after_secs: 3,
            ..HttpSettings::default()
        },
        1,
    );
    let held = app
        .state
        .admission
        .clone()
        .acquire_many_owned(2)
        .await
        .expect("the permits");
    let reply = app.post_json("/v1/evaluate", PAPER).await;
    assert_eq!(reply.status, 503);
    assert_eq!(reply.headers[RETRY_AFTER], "3");
    assert_eq!(reply.problem()["type"], "urn:graspmap:problem:overloaded");
    assert_eq!(app.get("/readyz").await.status, 503);
    assert_eq!(
        app.get("/healthz").await.status,
        200,
        "liveness is never shed"
    );
    drop(held);
    assert_eq!(app.post_json("/v1/evaluate", PAPER).await.status, 200);
}

#[tokio::test]
async fn a_request_past_the_timeout_is_503_with_retry_after() {
    let settings = HttpSettings {
        request_timeout: std::time::Duration::from_millis(1),
        ..HttpSettings::default()
    };
    let app = TestApp::with(settings, 1);
    let release = occupy_pool(&app.state).await;
    let reply = app.post_json("/v1/evaluate", PAPER).await;
    assert_eq!(reply.status, 503);
    assert!(reply.headers.contains_key(RETRY_AFTER));
    assert_eq!(reply.problem()["type"], "urn:graspmap:problem:timeout");
    // The timed-out request left the queue and never ran.
    until(|| app.state.compute.waiting() == 0).await;
    drop(release);
}

#[tokio::test]
async fn a_panicking_handler_is_a_500_problem_not_a_dropped_connection() {
    let app = TestApp::new();
    async fn boom() -> &'static str {
        panic!("broken invariant")
    }
    let boom = axum::Router::new().route("/boom", axum::routing::get(boom));
    let router = graspmap::http::layers::apply(boom, &app.state).with_state(app.state.clone());
    let panicking = TestApp {
        router,
        state: app.state.clone(),
        workers: None,
    };
    let reply = panicking.get("/boom").await;
    assert_eq!(reply.status, 500);
    assert_eq!(reply.problem()["detail"], "internal error");
}
