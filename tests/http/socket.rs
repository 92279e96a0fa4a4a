//! Over a real socket on a loopback port 0: the served answer, and a
//! graceful shutdown that finishes the request in flight.

use axum::http::Method;

use crate::support::{bound, occupy_pool, over_socket, until, TestApp, PAPER};

#[tokio::test]
async fn a_real_server_answers_evaluate_with_the_routers_bytes() {
    let app = bound(2).await;
    let addr = app.local_addr().expect("bound");
    let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
    let server = tokio::spawn(app.run_until(async move {
        let _ = stopped.await;
    }));
    let (status, headers, body) = over_socket(addr, Method::POST, "/v1/evaluate", PAPER).await;
    assert_eq!(status, 200);
    assert!(headers.contains_key("x-request-id"));
    let in_process = TestApp::new().post_json("/v1/evaluate", PAPER).await;
    assert_eq!(body, in_process.body);
    let (status, _, _) = over_socket(addr, Method::GET, "/healthz", "").await;
    assert_eq!(status, 200);
    let _ = stop.send(());
    server
        .await
        .expect("the server task")
        .expect("a clean shutdown");
}

#[tokio::test]
async fn shutdown_finishes_the_request_in_flight() {
    let app = bound(1).await;
    let addr = app.local_addr().expect("bound");
    let state = app.state().clone();
    let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
    let server = tokio::spawn(app.run_until(async move {
        let _ = stopped.await;
    }));
    // Hold the only pool thread so that the request waits in the queue.
    let release = occupy_pool(&state).await;
    let client = tokio::spawn(over_socket(addr, Method::POST, "/v1/pairs", PAPER));
    until(|| state.compute.waiting() == 1).await;
    let _ = stop.send(());
    until(|| state.lifecycle.is_shutting_down()).await;
    assert!(
        !server.is_finished(),
        "the server waits for the request in flight"
    );
    drop(release);
    let (status, _, body) = client.await.expect("the client task");
    assert_eq!(status, 200);
    let answer: serde_json::Value = serde_json::from_slice(&body).expect("JSON");
    assert_eq!(answer["evaluated"], 960);
    server
        .await
        .expect("the server task")
        .expect("a clean shutdown");
    assert!(
        tokio::net::TcpStream::connect(addr).await.is_err(),
        "no longer listening"
    );
}
