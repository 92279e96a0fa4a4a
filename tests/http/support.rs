//! The `TestApp` helper: the real router with its real state, called
//! through `tower::ServiceExt::oneshot`, typed calls for the endpoints, and
//! a real server on port 0 for the socket tests.

use std::net::SocketAddr;
use std::sync::Arc;

use axum::body::{Body, Bytes};
use axum::http::header::CONTENT_TYPE;
use axum::http::{HeaderMap, Method, Request, StatusCode};
use axum::Router;
use graspmap::http::server::{self, Application, Config};
use graspmap::http::{router, AppState, HttpSettings};
use graspmap::jobs::sqlite::SqliteStore;
use graspmap::jobs::worker::{self, Workers};
use graspmap::jobs::{JobSettings, Jobs};
use graspmap_engine::compute::Pool;
use http_body_util::{BodyExt, Full};
use hyper_util::rt::TokioIo;
use serde_json::Value;
use tower::ServiceExt;

/// The paper's scenario, a valid body for `/v1/evaluate` and `/v1/pairs`.
pub const PAPER: &str = include_str!("../../examples/paper.json");

/// The paper's scenario as JSON, to be edited by a test.
pub fn paper() -> Value {
    serde_json::from_str(PAPER).expect("examples/paper.json is JSON")
}

/// An answer: status, headers, body.
pub struct Reply {
    pub status: StatusCode,
    pub headers: HeaderMap,
    pub body: Bytes,
}

impl Reply {
    /// The body as JSON, checking it is declared `application/json`.
    pub fn json(&self) -> Value {
        assert_eq!(
            self.headers[CONTENT_TYPE], "application/json",
            "body: {:?}",
            self.body
        );
        serde_json::from_slice(&self.body).expect("a JSON body")
    }

    /// The body as a problem, checking its media type, status and shape.
    pub fn problem(&self) -> Value {
        assert_eq!(
            self.headers[CONTENT_TYPE], "application/problem+json",
            "body: {:?}",
            self.body
        );
        let p: Value = serde_json::from_slice(&self.body).expect("a JSON problem");
        assert_eq!(p["status"], self.status.as_u16(), "problem: {p}");
        for field in ["type", "title", "detail"] {
            assert!(p[field].is_string(), "problem without {field}: {p}");
        }
        assert!(p["errors"].is_array(), "problem without errors: {p}");
        p
    }

    /// The pointers of the problem's errors, in order.
    pub fn pointers(&self) -> Vec<String> {
        let p = self.problem();
        p["errors"]
            .as_array()
            .into_iter()
            .flatten()
            .map(|e| e["pointer"].as_str().unwrap_or("?").to_owned())
            .collect()
    }
}

/// The application with its state, without a socket.
pub struct TestApp {
    pub router: Router,
    pub state: AppState,
    /// The job workers, when started (stopped when the app is dropped).
    pub workers: Option<Workers>,
}

impl Drop for TestApp {
    fn drop(&mut self) {
        if self.workers.is_some() {
            self.jobs().stop();
        }
    }
}

impl TestApp {
    /// Default settings, two CPU threads.
    pub fn new() -> Self {
        Self::with(HttpSettings::default(), 2)
    }

    /// Given settings and CPU threads.
    pub fn with(settings: HttpSettings, threads: usize) -> Self {
        let state = AppState::new(Pool::new(threads).expect("a test pool"), settings);
        Self {
            router: router(state.clone()),
            state,
            workers: None,
        }
    }

    /// Default HTTP settings, two CPU threads, a scratch job store file
    /// with `jobs` settings; the workers started when `run` is set.
    pub async fn with_jobs(jobs: JobSettings, run: bool) -> Self {
        let db = std::env::temp_dir().join(format!("graspmap-test-{}.db", uuid_like()));
        let store = SqliteStore::open(&db.to_string_lossy(), 4)
            .await
            .expect("a scratch job store");
        let jobs = Arc::new(Jobs::new(Arc::new(store), jobs));
        let settings = HttpSettings::default();
        let limits = settings.limits.scenario;
        let state = AppState::new(Pool::new(2).expect("a test pool"), settings)
            .with_jobs(Arc::clone(&jobs));
        let workers = run.then(|| {
            worker::start(
                jobs,
                Arc::clone(state.compute.pool()),
                limits,
                tokio::runtime::Handle::current(),
            )
        });
        Self {
            router: router(state.clone()),
            state,
            workers,
        }
    }

    /// The job service.
    pub fn jobs(&self) -> &Arc<Jobs> {
        self.state.jobs.as_ref().expect("an app with jobs")
    }

    /// `POST /v1/jobs` with `body` and, optionally, an idempotency key.
    pub async fn submit(&self, body: &Value, key: Option<&str>) -> Reply {
        let mut request = Request::builder()
            .method(Method::POST)
            .uri("/v1/jobs")
            .header(CONTENT_TYPE, "application/json");
        if let Some(key) = key {
            request = request.header("idempotency-key", key);
        }
        self.send(
            request
                .body(Body::from(body.to_string()))
                .expect("a request"),
        )
        .await
    }

    /// Polls `GET /v1/jobs/{id}` until the job has ended (a bounded number
    /// of polls, yielding between them); every view seen, in order.
    pub async fn until_ended(&self, id: &str) -> Vec<Value> {
        let mut seen = Vec::new();
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs(120);
        loop {
            let job = self.get(&format!("/v1/jobs/{id}")).await.json();
            let status = job["status"].as_str().unwrap_or("?").to_owned();
            seen.push(job);
            if ["succeeded", "failed", "cancelled"].contains(&status.as_str()) {
                return seen;
            }
            assert!(
                std::time::Instant::now() < deadline,
                "job {id} did not end: {seen:?}"
            );
            // Let the workers' store calls run (no sleep: a bounded poll).
            tokio::task::yield_now().await;
            let _ = tokio::time::timeout(
                std::time::Duration::from_millis(20),
                self.jobs().subscribe().changed(),
            )
            .await;
        }
    }

    /// Sends one request through the whole router.
    pub async fn send(&self, request: Request<Body>) -> Reply {
        let response = self
            .router
            .clone()
            .oneshot(request)
            .await
            .expect("the router is infallible");
        let (parts, body) = response.into_parts();
        let body = body.collect().await.expect("a readable body").to_bytes();
        Reply {
            status: parts.status,
            headers: parts.headers,
            body,
        }
    }

    /// `GET path`.
    pub async fn get(&self, path: &str) -> Reply {
        self.send(Request::get(path).body(Body::empty()).expect("a request"))
            .await
    }

    /// `POST path` with `body` as `application/json`.
    pub async fn post_json(&self, path: &str, body: impl Into<Body>) -> Reply {
        let request = Request::builder()
            .method(Method::POST)
            .uri(path)
            .header(CONTENT_TYPE, "application/json")
            .body(body.into())
            .expect("a request");
        self.send(request).await
    }

    /// `POST /v1/evaluate`.
    pub async fn evaluate(&self, body: &Value) -> Reply {
        self.post_json("/v1/evaluate", body.to_string()).await
    }

    /// `POST /v1/pairs`.
    pub async fn pairs(&self, body: &Value) -> Reply {
        self.post_json("/v1/pairs", body.to_string()).await
    }
}

/// Occupies every thread of a one-thread pool until the sender is dropped.
pub async fn occupy_pool(state: &AppState) -> std::sync::mpsc::Sender<()> {
    let (release, hold) = std::sync::mpsc::channel::<()>();
    let (started, running) = tokio::sync::oneshot::channel();
    let compute = state.compute.clone();
    tokio::spawn(async move {
        compute
            .run(move |_, _| {
                let _ = started.send(());
                let _ = hold.recv();
            })
            .await
    });
    running.await.expect("the blocking job started");
    release
}

/// Yields until `ready` holds (no sleeping: the runtime runs the others).
pub async fn until(ready: impl Fn() -> bool) {
    while !ready() {
        tokio::task::yield_now().await;
    }
}

/// A real server on a loopback port 0, not yet running.
pub async fn bound(threads: usize) -> Application {
    let config = Config {
        addr: SocketAddr::from(([127, 0, 0, 1], 0)),
        threads,
        db: std::env::temp_dir()
            .join(format!("graspmap-test-{}.db", uuid_like()))
            .to_string_lossy()
            .into_owned(),
        ..Config::default()
    };
    server::build(config).await.expect("the server binds")
}

/// A name unique to this process and call, for scratch files.
fn uuid_like() -> String {
    use std::sync::atomic::{AtomicU64, Ordering};
    static N: AtomicU64 = AtomicU64::new(0);
    format!(
        "{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    )
}

/// A real server on a loopback port 0 with `http` settings, serving until
/// [`Running::stop`] (or until dropped).
pub struct Running {
    pub addr: SocketAddr,
    stop: Option<tokio::sync::oneshot::Sender<()>>,
    task: Option<tokio::task::JoinHandle<std::io::Result<()>>>,
}

impl Running {
    /// Starts the server.
    pub async fn start(http: HttpSettings) -> Self {
        let config = Config {
            addr: SocketAddr::from(([127, 0, 0, 1], 0)),
            threads: 1,
            http,
            db: std::env::temp_dir()
                .join(format!("graspmap-test-{}.db", uuid_like()))
                .to_string_lossy()
                .into_owned(),
            ..Config::default()
        };
        let app = server::build(config).await.expect("the server binds");
        let addr = app.local_addr().expect("bound");
        let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
        let task = tokio::spawn(app.run_until(async move {
            let _ = stopped.await;
        }));
        Self {
            addr,
            stop: Some(stop),
            task: Some(task),
        }
    }

    /// `method path` with `headers` (and `body` as JSON when not empty).
    pub async fn call(
        &self,
        method: Method,
        path: &str,
        headers: &[(&str, &str)],
        body: &str,
    ) -> (StatusCode, HeaderMap, Bytes) {
        over_socket_with(self.addr, method, path, headers, body).await
    }

    /// Stops taking connections and waits for a clean shutdown.
    pub async fn stop(mut self) {
        if let Some(stop) = self.stop.take() {
            let _ = stop.send(());
        }
        if let Some(task) = self.task.take() {
            task.await
                .expect("the server task")
                .expect("a clean shutdown");
        }
    }
}

impl Drop for Running {
    fn drop(&mut self) {
        if let Some(stop) = self.stop.take() {
            let _ = stop.send(());
        }
    }
}

/// One HTTP/1.1 request over a new connection to `addr`.
pub async fn over_socket(
    addr: SocketAddr,
    method: Method,
    path: &str,
    body: &str,
) -> (StatusCode, HeaderMap, Bytes) {
    over_socket_with(addr, method, path, &[], body).await
}

/// One HTTP/1.1 request with extra `headers` over a new connection to
/// `addr`; a non-empty `body` is sent as `application/json`.
pub async fn over_socket_with(
    addr: SocketAddr,
    method: Method,
    path: &str,
    headers: &[(&str, &str)],
    body: &str,
) -> (StatusCode, HeaderMap, Bytes) {
    let stream = tokio::net::TcpStream::connect(addr)
        .await
        .expect("connects");
    let (mut sender, connection) = hyper::client::conn::http1::handshake(TokioIo::new(stream))
        .await
        .expect("an HTTP/1.1 handshake");
    tokio::spawn(connection);
    let mut request = Request::builder()
        .method(method)
        .uri(path)
        .header("host", addr.to_string());
    if !body.is_empty() {
        request = request.header(CONTENT_TYPE, "application/json");
    }
    for &(name, value) in headers {
        request = request.header(name, value);
    }
    let request = request
        .body(Full::new(Bytes::from(body.to_owned())))
        .expect("a request");
    let response = sender.send_request(request).await.expect("an answer");
    let (parts, body) = response.into_parts();
    (
        parts.status,
        parts.headers,
        body.collect().await.expect("a body").to_bytes(),
    )
}

/// A real server on a loopback port 0 with a whole [`Config`], serving
/// until dropped or stopped (as [`Running`], which it is).
pub struct Served(Running);

impl std::ops::Deref for Served {
    type Target = Running;
    fn deref(&self) -> &Running {
        &self.0
    }
}

impl Served {
    /// Starts the real application with the default configuration as
    /// changed by `configure` (loopback port 0, a scratch job store).
    pub async fn start(configure: impl FnOnce(&mut Config)) -> Self {
        let mut config = Config {
            addr: SocketAddr::from(([127, 0, 0, 1], 0)),
            threads: 1,
            db: std::env::temp_dir()
                .join(format!("graspmap-test-{}.db", uuid_like()))
                .to_string_lossy()
                .into_owned(),
            ..Config::default()
        };
        configure(&mut config);
        let app = server::build(config).await.expect("the server binds");
        let addr = app.local_addr().expect("bound");
        let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
        let task = tokio::spawn(app.run_until(async move {
            let _ = stopped.await;
        }));
        Self(Running {
            addr,
            stop: Some(stop),
            task: Some(task),
        })
    }

    /// `method path` with `body` as JSON over a new connection.
    pub async fn send(&self, method: Method, path: &str, body: &str) -> Reply {
        let (status, headers, body) = over_socket(self.addr, method, path, body).await;
        Reply {
            status,
            headers,
            body,
        }
    }

    /// `POST path` with `body` as JSON.
    pub async fn post(&self, path: &str, body: &Value) -> Reply {
        self.send(Method::POST, path, &body.to_string()).await
    }

    /// Stops the server and waits for its graceful shutdown.
    pub async fn stop(self) {
        self.0.stop().await;
    }
}
