//! Health, readiness, metrics, the OpenAPI document and docs page, and the
//! cross-cutting layers: request id, gzip, CORS.

use axum::body::Body;
use axum::http::header::{ACCEPT_ENCODING, CONTENT_ENCODING, CONTENT_TYPE, ORIGIN};
use axum::http::{Method, Request};
use graspmap::http::{openapi, HttpSettings};

use crate::support::{TestApp, PAPER};

#[tokio::test]
async fn healthz_and_readyz_answer_ok_and_ready() {
    let app = TestApp::new();
    assert_eq!(app.get("/healthz").await.json()["status"], "ok");
    assert_eq!(app.get("/readyz").await.json()["status"], "ready");
}

#[tokio::test]
async fn readyz_is_503_once_shutting_down() {
    let app = TestApp::new();
    app.state.lifecycle.begin_shutdown();
    let reply = app.get("/readyz").await;
    assert_eq!(reply.status, 503);
    assert!(reply.problem()["detail"]
        .as_str()
        .is_some_and(|d| d.contains("shutting down")));
    assert_eq!(app.get("/healthz").await.status, 200);
}

#[tokio::test]
async fn metrics_count_requests_by_route_and_status_and_configurations() {
    let app = TestApp::new();
    assert_eq!(app.post_json("/v1/evaluate", PAPER).await.status, 200);
    assert_eq!(app.post_json("/v1/pairs", PAPER).await.status, 200);
    assert_eq!(app.get("/nowhere").await.status, 404);
    let reply = app.get("/metrics").await;
    assert_eq!(reply.status, 200);
    assert!(reply.headers[CONTENT_TYPE]
        .to_str()
        .is_ok_and(|t| t.starts_with("text/plain")));
    let text = String::from_utf8(reply.body.to_vec()).expect("UTF-8");
    for line in [
        r#"graspmap_http_requests_total{route="/v1/evaluate",method="POST",status="200"} 1"#,
        r#"graspmap_http_requests_total{route="unmatched",method="GET",status="404"} 1"#,
        // 16 candidates × 2 branches; 240 pairs × 4 branch combinations.
        r#"graspmap_configurations_evaluated_total{endpoint="evaluate"} 32"#,
        r#"graspmap_configurations_evaluated_total{endpoint="pairs"} 960"#,
        "graspmap_pool_queue_depth 0",
        "graspmap_pool_threads 2",
        r#"graspmap_http_request_duration_seconds_count{route="/v1/pairs",method="POST",status="200"} 1"#,
    ] {
        assert!(
            text.lines().any(|l| l == line),
            "no line {line:?} in\n{text}"
        );
    }
}

#[tokio::test]
async fn two_apps_keep_separate_metrics() {
    let (a, b) = (TestApp::new(), TestApp::new());
    a.get("/healthz").await;
    let text = String::from_utf8(b.get("/metrics").await.body.to_vec()).expect("UTF-8");
    assert!(!text.contains(r#"route="/healthz""#), "{text}");
}

#[tokio::test]
async fn the_served_openapi_document_is_the_committed_one() {
    let app = TestApp::new();
    let reply = app.get("/openapi.json").await;
    let served = reply.json();
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/openapi/openapi.json");
    let text = std::fs::read_to_string(path).unwrap_or_default();
    let committed: serde_json::Value = serde_json::from_str(&text).unwrap_or_default();
    assert_eq!(
        served, committed,
        "run UPDATE_OPENAPI=1 cargo test --release --test http openapi"
    );
    assert_eq!(served["openapi"], "3.1.0");
    assert!(served["info"]["license"]["name"].is_string());
    for path in [
        "/v1/evaluate",
        "/v1/pairs",
        "/healthz",
        "/readyz",
        "/metrics",
        "/openapi.json",
    ] {
        assert!(served["paths"].get(path).is_some(), "{path} not documented");
    }
}

/// Fails when `openapi/openapi.json` is stale; `UPDATE_OPENAPI=1` rewrites it.
#[test]
fn the_committed_openapi_document_is_current() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/openapi/openapi.json");
    let current = openapi::to_json();
    if std::env::var_os("UPDATE_OPENAPI").is_some() {
        std::fs::write(path, &current).expect("openapi/openapi.json is writable");
    }
    let committed = std::fs::read_to_string(path).unwrap_or_default();
    assert!(
        committed == current,
        "openapi/openapi.json is stale: run `UPDATE_OPENAPI=1 cargo test --release --test http openapi` \
         (or `graspmap openapi > openapi/openapi.json`) and commit it"
    );
}

#[tokio::test]
async fn every_documented_response_has_a_description() {
    let doc: serde_json::Value = serde_json::from_str(&openapi::to_json()).expect("JSON");
    for (path, item) in doc["paths"].as_object().into_iter().flatten() {
        for (method, op) in item.as_object().into_iter().flatten() {
            for (status, response) in op["responses"].as_object().into_iter().flatten() {
                let described = response["description"]
                    .as_str()
                    .is_some_and(|d| !d.is_empty());
                assert!(described, "{method} {path} {status} has no description");
            }
        }
    }
}

#[tokio::test]
async fn the_docs_page_is_served_offline() {
    let app = TestApp::new();
    let reply = app.get("/docs/").await;
    assert_eq!(reply.status, 200);
    assert!(reply.headers[CONTENT_TYPE]
        .to_str()
        .is_ok_and(|t| t.starts_with("text/html")));
    let config = app.get("/docs/swagger-initializer.js").await;
    assert_eq!(config.status, 200);
    let text = String::from_utf8_lossy(&config.body);
    assert!(
        text.contains("/openapi.json") && text.contains(r#""validatorUrl": "none""#),
        "{text}"
    );
}

#[tokio::test]
async fn a_request_id_is_echoed_or_made() {
    let app = TestApp::new();
    let request = Request::get("/healthz")
        .header("x-request-id", "trace-me-42")
        .body(Body::empty())
        .expect("a request");
    assert_eq!(
        app.send(request).await.headers["x-request-id"],
        "trace-me-42"
    );
    let made = app.get("/nowhere").await;
    let id = made.headers["x-request-id"].to_str().expect("ASCII");
    assert_eq!((id.len(), id.matches('-').count()), (36, 4), "a UUID: {id}");
}

#[tokio::test]
async fn answers_are_gzipped_when_asked() {
    let app = TestApp::new();
    let request = Request::builder()
        .method(Method::POST)
        .uri("/v1/evaluate")
        .header(CONTENT_TYPE, "application/json")
        .header(ACCEPT_ENCODING, "gzip")
        .body(Body::from(PAPER))
        .expect("a request");
    let reply = app.send(request).await;
    assert_eq!(reply.status, 200);
    assert_eq!(reply.headers[CONTENT_ENCODING], "gzip");
    assert_eq!(reply.headers["vary"], "accept-encoding");
    assert_eq!(&reply.body[..2], [0x1f, 0x8b], "the gzip magic");
    let mut unzipped = Vec::new();
    std::io::Read::read_to_end(
        &mut flate2::read::GzDecoder::new(&reply.body[..]),
        &mut unzipped,
    )
    .expect("gunzips");
    let plain = app.post_json("/v1/evaluate", PAPER).await;
    assert_eq!(unzipped, plain.body, "the same answer, compressed");
    assert!(!plain.headers.contains_key(CONTENT_ENCODING));
    // Refused by a zero q-value: sent as it is.
    let request = Request::builder()
        .method(Method::POST)
        .uri("/v1/evaluate")
        .header(CONTENT_TYPE, "application/json")
        .header(ACCEPT_ENCODING, "gzip;q=0, *")
        .body(Body::from(PAPER))
        .expect("a request");
    let refused = app.send(request).await;
    assert!(!refused.headers.contains_key(CONTENT_ENCODING));
    assert_eq!(refused.body, plain.body);
}

async fn allowed_origin(app: &TestApp, origin: &str) -> Option<String> {
    let request = Request::get("/healthz")
        .header(ORIGIN, origin)
        .body(Body::empty())
        .expect("a request");
    let reply = app.send(request).await;
    reply
        .headers
        .get("access-control-allow-origin")
        .map(|v| v.to_str().unwrap_or("").to_owned())
}

#[tokio::test]
async fn cors_is_closed_by_default_and_opens_to_configured_origins() {
    let closed = TestApp::new();
    assert_eq!(allowed_origin(&closed, "https://app.example").await, None);
    let settings = HttpSettings {
        cors_origins: vec!["https://app.example".to_owned()],
        ..HttpSettings::default()
    };
    let open = TestApp::with(settings, 1);
    assert_eq!(
        allowed_origin(&open, "https://app.example")
            .await
            .as_deref(),
        Some("https://app.example")
    );
    assert_eq!(allowed_origin(&open, "https://evil.example").await, None);
}

/// Every request body's example in the document is a request the service
/// answers with its documented success (contract tests start from them).
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_example_body_in_the_document_is_answered_with_success() {
    let app = TestApp::with_jobs(graspmap::jobs::JobSettings::default(), false).await;
    let document: serde_json::Value =
        serde_json::from_str(&openapi::to_json()).expect("the document is JSON");
    let mut tried = Vec::new();
    for (path, operations) in document["paths"].as_object().expect("paths") {
        for (method, operation) in operations.as_object().expect("operations") {
            let body = &operation["requestBody"]["content"]["application/json"];
            // One `example`, or named `examples` (a planar and a spatial one).
            let mut bodies: Vec<(String, &serde_json::Value)> = vec![];
            if let Some(example) = body.get("example") {
                bodies.push((path.clone(), example));
            }
            if let Some(named) = body.get("examples").and_then(|e| e.as_object()) {
                for (name, example) in named {
                    bodies.push((format!("{path} {name}"), &example["value"]));
                }
            }
            for (what, example) in bodies {
                assert_eq!(method, "post", "{path}");
                let reply = app.post_json(path, example.to_string()).await;
                let status = reply.status.as_str().to_owned();
                assert!(
                    operation["responses"][&status].is_object() && reply.status.is_success(),
                    "{what}: {status} {:?}",
                    reply.body
                );
                tried.push(what);
            }
        }
    }
    tried.sort();
    assert_eq!(
        tried,
        [
            "/v1/evaluate planar",
            "/v1/evaluate spatial",
            "/v1/jobs planar",
            "/v1/jobs spatial",
            "/v1/map",
            "/v1/pairs planar",
            "/v1/pairs spatial",
        ]
    );
}
