//! The connection edge over a real socket, as an unfriendly client meets
//! it: heads that never finish, kept-alive connections that never ask
//! again, clients that never read, requests hyper cannot parse, more
//! connections than the cap, and a shutdown with connections still open.
//! Every wait is a poll with a generous deadline.

use std::time::Duration;

use graspmap::http::server::Config;
use serde_json::{json, Value};
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::TcpStream;

use crate::support::{paper, Served};

/// Long enough for anything these tests wait for on a loaded machine.
const DEADLINE: Duration = Duration::from_secs(60);

/// A server whose connection settings `configure` changes.
async fn served(configure: impl FnOnce(&mut Config)) -> Served {
    Served::start(configure).await
}

async fn connect(server: &Served) -> TcpStream {
    TcpStream::connect(server.addr).await.expect("connects")
}

/// Everything the server sends until it closes the connection, or `None`
/// when it is still open at `within`.
async fn until_closed(stream: &mut TcpStream, within: Duration) -> Option<Vec<u8>> {
    let mut got = Vec::new();
    match tokio::time::timeout(within, stream.read_to_end(&mut got)).await {
        Ok(Ok(_)) => Some(got),
        // A reset after the answer is a close too.
        Ok(Err(_)) => Some(got),
        Err(_) => None,
    }
}

/// The status and the problem of a whole HTTP/1.1 answer.
fn problem_of(answer: &[u8]) -> (u16, Value) {
    let text = String::from_utf8_lossy(answer);
    let (head, body) = text.split_once("\r\n\r\n").expect("a head and a body");
    let status = head.split(' ').nth(1).and_then(|s| s.parse().ok());
    assert!(
        head.to_ascii_lowercase()
            .contains("content-type: application/problem+json"),
        "{head}"
    );
    let problem: Value = serde_json::from_str(body).expect("a JSON problem");
    let status = status.expect("a status");
    assert_eq!(problem["status"], status, "{problem}");
    for field in ["type", "title", "detail"] {
        assert!(problem[field].is_string(), "{problem}");
    }
    (status, problem)
}

/// A gauge or counter of `/metrics` (with its labels, if any); 0 when it
/// is not there yet or the connection was refused (at the cap).
async fn metric(server: &Served, name: &str) -> f64 {
    let mut stream = connect(server).await;
    let asked = stream
        .write_all(b"GET /metrics HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n")
        .await;
    let answer = match asked {
        Ok(()) => until_closed(&mut stream, DEADLINE)
            .await
            .unwrap_or_default(),
        Err(_) => Vec::new(),
    };
    String::from_utf8_lossy(&answer)
        .lines()
        .find_map(|l| l.strip_prefix(name)?.strip_prefix(' ')?.parse().ok())
        .unwrap_or(0.0)
}

#[tokio::test]
async fn every_metric_on_metrics_has_a_help_line() {
    let server = served(|_| {}).await;
    let _ = server.send(axum::http::Method::GET, "/healthz", "").await;
    let reply = server.send(axum::http::Method::GET, "/metrics", "").await;
    assert_eq!(reply.status, 200);
    let text = String::from_utf8_lossy(&reply.body);
    let names: Vec<&str> = text
        .lines()
        .filter_map(|l| l.strip_prefix("# TYPE ")?.split(' ').next())
        .collect();
    assert!(names.len() >= 15, "{text}");
    for name in names {
        let help = text
            .lines()
            .find_map(|l| l.strip_prefix(&format!("# HELP {name} ")));
        assert!(
            help.is_some_and(|h| h.len() > 10),
            "no # HELP for {name}: {text}"
        );
    }
    server.stop().await;
}

/// Polls `metric` until it is at least `least`.
async fn metric_reaches(server: &Served, name: &str, least: f64) {
    let end = tokio::time::Instant::now() + DEADLINE;
    loop {
        let value = metric(server, name).await;
        if value >= least {
            return;
        }
        assert!(
            tokio::time::Instant::now() < end,
            "{name} is {value}, not {least}, after {DEADLINE:?}"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

#[tokio::test]
async fn a_head_not_finished_within_the_header_timeout_is_answered_408_and_closed() {
    let server = served(|c| c.connections.timeouts.header = Duration::from_secs(1)).await;
    // The start of a head, then nothing.
    let mut slow = connect(&server).await;
    slow.write_all(b"GET /healthz HTTP/1.1\r\nHost: x\r\n")
        .await
        .expect("sends");
    let answer = until_closed(&mut slow, DEADLINE)
        .await
        .expect("the server closed the connection");
    let (status, problem) = problem_of(&answer);
    assert_eq!(status, 408);
    assert_eq!(problem["type"], "urn:graspmap:problem:header-timeout");
    // A connection that sends nothing at all is closed without a word.
    let mut silent = connect(&server).await;
    let answer = until_closed(&mut silent, DEADLINE)
        .await
        .expect("the server closed the silent connection");
    assert!(answer.is_empty(), "{answer:?}");
    // A slow loris: a byte of header every 100 ms never finishes in time.
    let mut loris = connect(&server).await;
    loris
        .write_all(b"GET /healthz HTTP/1.1\r\n")
        .await
        .expect("sends");
    let end = tokio::time::Instant::now() + DEADLINE;
    let closed = loop {
        if loris.write_all(b"X").await.is_err() {
            break true;
        }
        // Anything from the server (its 408, the end, a reset) ends it.
        let mut byte = [0u8; 1];
        let peeked = tokio::time::timeout(Duration::from_millis(100), loris.peek(&mut byte)).await;
        if peeked.is_ok() {
            break true;
        }
        if tokio::time::Instant::now() > end {
            break false;
        }
    };
    assert!(
        closed,
        "the slow loris is still connected after {DEADLINE:?}"
    );
    metric_reaches(
        &server,
        "graspmap_http_connections_closed_total{reason=\"header_timeout\"}",
        3.0,
    )
    .await;
    server.stop().await;
}

#[tokio::test]
async fn a_kept_alive_connection_is_closed_after_the_idle_timeout_not_the_header_timeout() {
    let server = served(|c| {
        c.connections.timeouts.idle = Duration::from_secs(1);
        c.connections.timeouts.header = Duration::from_secs(600);
    })
    .await;
    let mut stream = connect(&server).await;
    stream
        .write_all(b"GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n")
        .await
        .expect("sends");
    let mut answer = vec![0u8; 4096];
    let n = tokio::time::timeout(DEADLINE, stream.read(&mut answer))
        .await
        .expect("an answer")
        .expect("reads");
    assert!(
        answer[..n].starts_with(b"HTTP/1.1 200"),
        "{:?}",
        &answer[..n]
    );
    // Kept alive and idle: closed well before the header timeout would.
    let rest = until_closed(&mut stream, Duration::from_secs(300))
        .await
        .expect("the idle connection was closed");
    assert!(rest.is_empty(), "{rest:?}");
    metric_reaches(
        &server,
        "graspmap_http_connections_closed_total{reason=\"idle_timeout\"}",
        1.0,
    )
    .await;
    server.stop().await;
}

#[tokio::test]
async fn requests_hyper_cannot_parse_are_answered_with_problems() {
    let server = served(|c| c.connections.max_head_bytes = 8_192).await;
    let long_header = format!(
        "GET /healthz HTTP/1.1\r\nHost: x\r\nX-Long: {}\r\n\r\n",
        "a".repeat(9_000)
    );
    let cases: [(&[u8], u16, &str); 5] = [
        (b"NOT A REQUEST LINE\r\n\r\n", 400, "unparsable-request"),
        (
            b"GET /a b c HTTP/1.1\r\nHost: x\r\n\r\n",
            400,
            "unparsable-request",
        ),
        (
            b"GET /\x7f HTTP/1.1\r\nHost: x\r\n\r\n",
            400,
            "unparsable-request",
        ),
        (
            b"GET /healthz HTTP/1.1\r\nHost: x\r\nX-Control: a\x01b\r\n\r\n",
            400,
            "unparsable-request",
        ),
        (long_header.as_bytes(), 431, "headers-too-large"),
    ];
    for (request, status, kind) in cases {
        let mut stream = connect(&server).await;
        stream.write_all(request).await.expect("sends");
        let answer = until_closed(&mut stream, DEADLINE)
            .await
            .expect("answered and closed");
        let (got, problem) = problem_of(&answer);
        assert_eq!(got, status, "{request:?}: {problem}");
        assert_eq!(
            problem["type"],
            format!("urn:graspmap:problem:{kind}"),
            "{request:?}"
        );
    }
    metric_reaches(&server, "graspmap_http_unparsable_requests_total", 5.0).await;
    server.stop().await;
}

/// An evaluation of the paper's first `candidates` candidates whose answer
/// holds `series` time series of `samples` samples each.
fn with_series(candidates: usize, series: usize, samples: u64) -> Value {
    let mut body = paper();
    let listed = body["candidates"].as_array().expect("candidates").clone();
    body["candidates"] = json!(listed[..candidates]);
    body["trajectory"]["samples"] = json!(samples);
    let asked: Vec<Value> = listed[..candidates]
        .iter()
        .flat_map(|c| {
            ["positive", "negative"].map(|branch| json!({ "id": c["id"], "branch": branch }))
        })
        .take(series)
        .collect();
    body["series"] = json!(asked);
    body
}

#[tokio::test]
async fn a_client_that_does_not_read_its_answer_is_closed_after_the_write_timeout() {
    let server = served(|c| c.connections.timeouts.write = Duration::from_secs(1)).await;
    // An answer of tens of megabytes: more than the sockets' buffers hold.
    let body = with_series(4, 4, 20_001).to_string();
    let mut stream = connect(&server).await;
    stream
        .write_all(
            format!(
                "POST /v1/evaluate HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n\
                 Content-Length: {}\r\n\r\n{body}",
                body.len()
            )
            .as_bytes(),
        )
        .await
        .expect("sends");
    // Never read: the server gives up on the write and closes.
    metric_reaches(
        &server,
        "graspmap_http_connections_closed_total{reason=\"write_timeout\"}",
        1.0,
    )
    .await;
    drop(stream);
    server.stop().await;
}

/// Sends the head of a `POST /v1/evaluate` whose body never comes: a
/// connection with a request in flight until its request timeout.
async fn uploading(server: &Served) -> TcpStream {
    let mut stream = connect(server).await;
    stream
        .write_all(
            b"POST /v1/evaluate HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n\
              Content-Length: 1000\r\n\r\n{",
        )
        .await
        .expect("sends");
    stream
}

#[tokio::test]
async fn at_the_cap_the_oldest_connection_without_a_request_makes_room_and_busy_ones_refuse() {
    let server = served(|c| c.connections.max_connections = 4).await;
    // Four connections that never finish a head fill the cap; each new
    // request closes the oldest of them and is answered.
    let mut slow = Vec::new();
    for _ in 0..4 {
        let mut stream = connect(&server).await;
        stream
            .write_all(b"GET /healthz HTTP/1.1\r\n")
            .await
            .expect("sends");
        slow.push(stream);
    }
    metric_reaches(
        &server,
        "graspmap_http_connections_closed_total{reason=\"evicted\"}",
        1.0,
    )
    .await;
    let reply = server.send(axum::http::Method::GET, "/healthz", "").await;
    assert_eq!(reply.status, 200);
    let first = until_closed(&mut slow[0], DEADLINE).await;
    assert_eq!(
        first,
        Some(Vec::new()),
        "the oldest slow connection was closed"
    );
    drop(slow);
    // Four connections with a request in flight: a fifth is refused with
    // a problem, at once.
    let mut busy = Vec::new();
    for _ in 0..4 {
        busy.push(uploading(&server).await);
    }
    let end = tokio::time::Instant::now() + DEADLINE;
    let refused = loop {
        let mut stream = connect(&server).await;
        let _ = stream
            .write_all(b"GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n")
            .await;
        let answer = until_closed(&mut stream, DEADLINE)
            .await
            .unwrap_or_default();
        if answer.starts_with(b"HTTP/1.1 503") {
            break answer;
        }
        // The slow connections may still be closing: try again.
        assert!(
            tokio::time::Instant::now() < end,
            "never refused: {answer:?}"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    };
    let (status, problem) = problem_of(&refused);
    assert_eq!(status, 503);
    assert_eq!(problem["type"], "urn:graspmap:problem:too-many-connections");
    assert!(String::from_utf8_lossy(&refused).contains("retry-after: 1"));
    // Once the uploads give up, there is room again.
    drop(busy);
    metric_reaches(&server, "graspmap_http_connections_refused_total", 1.0).await;
    server.stop().await;
}

#[tokio::test]
async fn shutdown_closes_waiting_connections_at_once_and_drops_busy_ones_after_the_grace() {
    let server = served(|c| {
        c.connections.shutdown_grace = Duration::from_secs(1);
        c.http.request_timeout = Duration::from_secs(3_600);
        c.connections.timeouts.header = Duration::from_secs(3_600);
    })
    .await;
    let mut waiting = Vec::new();
    for _ in 0..10 {
        let mut stream = connect(&server).await;
        stream
            .write_all(b"GET /healthz HTTP/1.1\r\n")
            .await
            .expect("sends");
        waiting.push(stream);
    }
    let mut busy = uploading(&server).await;
    metric_reaches(&server, "graspmap_http_connections_open", 11.0).await;
    // The shutdown ends: the waiting ones at once, the upload after the
    // grace, long before its hour-long request timeout.
    tokio::time::timeout(DEADLINE, server.stop())
        .await
        .expect("the server stopped within the deadline");
    for stream in &mut waiting {
        assert!(until_closed(stream, DEADLINE).await.is_some());
    }
    assert!(until_closed(&mut busy, DEADLINE).await.is_some());
}

/// Sends the head of `POST path` with a JSON body of `length` bytes, and
/// all of the body but its last byte: a body held until the request times out.
async fn body_stopping_short(server: &Served, path: &str, length: usize) -> TcpStream {
    let mut stream = connect(server).await;
    let head = format!(
        "POST {path} HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n\
         Content-Length: {length}\r\n\r\n"
    );
    stream.write_all(head.as_bytes()).await.expect("sends");
    stream
        .write_all(&vec![b' '; length - 1])
        .await
        .expect("sends the body but its last byte");
    stream
}

#[tokio::test]
async fn bodies_beyond_the_body_budget_are_shed_unread_on_every_route_that_reads_one() {
    const LIMIT: usize = 64 * 1024;
    let server = served(|c| {
        c.http.limits.max_body_bytes = LIMIT;
        c.http.limits.max_body_bytes_in_flight = 2 * LIMIT as u64;
    })
    .await;
    let job = json!({ "kind": "pairs", "scenario": paper() }).to_string();
    let submit = || server.send(axum::http::Method::POST, "/v1/jobs", &job);
    assert_eq!(submit().await.status, 202, "room for a job at first");
    // Two bodies of the largest size that stop one byte short (the attack
    // on POST /v1/jobs, scaled down) take the whole budget.
    let held = vec![
        body_stopping_short(&server, "/v1/jobs", LIMIT).await,
        body_stopping_short(&server, "/jobs", LIMIT).await,
    ];
    let end = tokio::time::Instant::now() + DEADLINE;
    while submit().await.status != 503 {
        assert!(
            tokio::time::Instant::now() < end,
            "the held bodies never filled the budget"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    // Now every route that reads a body sheds before reading it.
    let scenario = paper().to_string();
    for (path, body) in [
        ("/v1/jobs", &job),
        ("/jobs", &job),
        ("/v1/evaluate", &scenario),
        ("/evaluate", &scenario),
        ("/v1/pairs", &scenario),
        ("/pairs", &scenario),
        ("/v1/map", &scenario),
        ("/map", &scenario),
    ] {
        let reply = server.send(axum::http::Method::POST, path, body).await;
        assert_eq!(reply.status, 503, "{path}");
        let problem = reply.problem();
        assert_eq!(problem["type"], "urn:graspmap:problem:overloaded", "{path}");
        assert!(
            problem["detail"]
                .as_str()
                .is_some_and(|d| d.contains(&(2 * LIMIT).to_string())),
            "{problem}"
        );
        assert_eq!(reply.headers["retry-after"], "1", "{path}");
        assert_eq!(reply.headers["connection"], "close", "{path}");
    }
    // A request without a body is not held back.
    let health = server.send(axum::http::Method::GET, "/healthz", "").await;
    assert_eq!(health.status, 200);
    // When the held bodies' clients go away, their room is given back.
    drop(held);
    let end = tokio::time::Instant::now() + DEADLINE;
    while submit().await.status != 202 {
        assert!(
            tokio::time::Instant::now() < end,
            "the budget was not given back"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    server.stop().await;
}

/// `GET /healthz` with `X-Request-Id: id`.
async fn health_with_id(server: &Served, id: &str) -> crate::support::Reply {
    let (status, headers, body) = crate::support::over_socket_with(
        server.addr,
        axum::http::Method::GET,
        "/healthz",
        &[("x-request-id", id)],
        "",
    )
    .await;
    crate::support::Reply {
        status,
        headers,
        body,
    }
}

#[tokio::test]
async fn a_request_id_beyond_its_limit_is_refused_and_neither_echoed_nor_kept() {
    let server = served(|c| c.http.limits.max_request_id_length = 40).await;
    let at_limit = "a".repeat(40);
    let ok = health_with_id(&server, &at_limit).await;
    assert_eq!(ok.status, 200);
    assert_eq!(ok.headers["x-request-id"], at_limit.as_str(), "echoed");
    for bad in ["a".repeat(41), "a b".to_owned(), "a".repeat(60_000)] {
        let reply = health_with_id(&server, &bad).await;
        assert_eq!(reply.status, 400, "{} bytes", bad.len());
        let problem = reply.problem();
        assert_eq!(problem["type"], "urn:graspmap:problem:bad-request-id");
        let detail = problem["detail"].as_str().unwrap_or("");
        assert!(
            detail.contains("1 to 40") && detail.contains(&format!("{} bytes", bad.len())),
            "{detail}"
        );
        // The answer carries an id made here, a UUID, not the client's.
        let made = reply.headers["x-request-id"].to_str().expect("ASCII");
        assert!(uuid::Uuid::try_parse(made).is_ok(), "{made}");
        assert!(!String::from_utf8_lossy(&reply.body).contains(&bad));
    }
    server.stop().await;
}
