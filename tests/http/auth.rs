//! Access control over a real socket: API keys as `Authorization: Bearer`,
//! the 401 problem and its challenge, the open route groups, CORS in both
//! states; and through the real binary: keys from the environment and from
//! a file, start-up refusals, and logs that never show a key.

use std::path::Path;
use std::process::Command;

use axum::http::{HeaderMap, Method, StatusCode};
use graspmap::http::{ApiKeys, HttpSettings, OpenRoutes};
use serde_json::Value;

use crate::common::{Scratch, Server, BIN};
use crate::support::{over_socket_with, Running, PAPER};

const KEY_A: &str = "alpha-4f1c9e27d8b3a6c0";
const KEY_B: &str = "bravo-0d9e8c7b6a5f4e3d2c1b";
const KEY_C: &str = "charlie!#$%&()*+-./:;<=>?@[]^_`{|}~";

fn keyed(keys: &[&str], open: OpenRoutes) -> HttpSettings {
    let keys = keys.iter().map(|k| ("in a test".to_owned(), *k));
    HttpSettings {
        api_keys: ApiKeys::new(keys).expect("valid test keys"),
        open_routes: open,
        ..HttpSettings::default()
    }
}

fn bearer(key: &str) -> String {
    format!("Bearer {key}")
}

/// The answer is the 401 problem with `challenge`, and shows no key.
fn assert_refused(status: StatusCode, headers: &HeaderMap, body: &[u8], challenge: &str) {
    let text = String::from_utf8_lossy(body);
    assert_eq!(status, 401, "{text}");
    assert_eq!(headers["content-type"], "application/problem+json");
    assert_eq!(headers["www-authenticate"], challenge);
    let p: Value = serde_json::from_slice(body).expect("a JSON problem");
    assert_eq!(p["type"], "urn:graspmap:problem:unauthorized");
    assert_eq!(
        (p["status"].as_u64(), p["title"].as_str()),
        (Some(401), Some("Unauthorized"))
    );
    assert!(p["detail"].as_str().is_some_and(|d| !d.is_empty()), "{p}");
    assert_eq!(p["errors"], serde_json::json!([]));
    for key in [KEY_A, KEY_B, KEY_C, "alpha-4f1c9e27d8b3a6c"] {
        assert!(!text.contains(key), "the answer shows a key: {text}");
    }
}

const NO_CREDENTIALS: &str = r#"Bearer realm="graspmap""#;
const INVALID_TOKEN: &str = r#"Bearer realm="graspmap", error="invalid_token""#;

#[tokio::test]
async fn without_a_key_every_protected_route_is_a_401_problem() {
    let server = Running::start(keyed(&[KEY_A], OpenRoutes::default())).await;
    for (method, path, body) in [
        (Method::POST, "/v1/evaluate", PAPER),
        (Method::POST, "/pairs", PAPER),
        (Method::POST, "/v1/map", PAPER),
        (Method::POST, "/v1/jobs", PAPER),
        (Method::GET, "/v1/jobs", ""),
        (
            Method::GET,
            "/v1/jobs/00000000-0000-0000-0000-000000000000/events",
            "",
        ),
        (
            Method::DELETE,
            "/v1/jobs/00000000-0000-0000-0000-000000000000",
            "",
        ),
        (Method::GET, "/metrics", ""),
        // An unknown route tells nothing either until the key is right.
        (Method::GET, "/nowhere", ""),
    ] {
        let (status, headers, body) = server.call(method.clone(), path, &[], body).await;
        assert_refused(status, &headers, &body, NO_CREDENTIALS);
        assert!(headers.contains_key("x-request-id"), "{method} {path}");
    }
    server.stop().await;
}

#[tokio::test]
async fn a_malformed_authorization_header_is_refused() {
    let server = Running::start(keyed(&[KEY_A], OpenRoutes::default())).await;
    let basic = "Basic YWxwaGE6c2VjcmV0";
    for (value, challenge) in [
        (basic, NO_CREDENTIALS),
        (KEY_A, NO_CREDENTIALS),
        ("Bearer", INVALID_TOKEN),
        ("Bearer    ", INVALID_TOKEN),
        ("Bearer alpha-4f1c9e27 d8b3a6c0", INVALID_TOKEN),
        ("Token alpha-4f1c9e27d8b3a6c0", NO_CREDENTIALS),
    ] {
        let headers = [("authorization", value)];
        let (status, h, body) = server.call(Method::GET, "/v1/jobs", &headers, "").await;
        assert_refused(status, &h, &body, challenge);
    }
    // Two Authorization headers, one of them right: refused, not guessed.
    let right = bearer(KEY_A);
    let two = [
        ("authorization", right.as_str()),
        ("authorization", "Bearer x"),
    ];
    let (status, h, body) = server.call(Method::GET, "/v1/jobs", &two, "").await;
    assert_refused(status, &h, &body, INVALID_TOKEN);
    server.stop().await;
}

#[tokio::test]
async fn a_wrong_key_is_refused_however_close_it_is() {
    let server = Running::start(keyed(&[KEY_A, KEY_B], OpenRoutes::default())).await;
    let last_char = format!("{}1", &KEY_A[..KEY_A.len() - 1]);
    let shorter = KEY_A[..KEY_A.len() - 1].to_owned();
    let longer = format!("{KEY_A}0");
    let both = format!("{KEY_A}{KEY_B}");
    for wrong in [
        last_char.as_str(),
        &shorter,
        &longer,
        &both,
        &KEY_A.to_uppercase(),
        "x",
    ] {
        let value = bearer(wrong);
        let headers = [("authorization", value.as_str())];
        let (status, h, body) = server
            .call(Method::POST, "/v1/evaluate", &headers, PAPER)
            .await;
        assert_refused(status, &h, &body, INVALID_TOKEN);
    }
    server.stop().await;
}

#[tokio::test]
async fn each_configured_key_is_accepted() {
    let server = Running::start(keyed(&[KEY_A, KEY_B, KEY_C], OpenRoutes::default())).await;
    for key in [KEY_A, KEY_B, KEY_C] {
        let value = bearer(key);
        let headers = [("authorization", value.as_str())];
        let (status, _, body) = server
            .call(Method::POST, "/v1/evaluate", &headers, PAPER)
            .await;
        assert_eq!(status, 200, "{key}: {}", String::from_utf8_lossy(&body));
        let answer: Value = serde_json::from_slice(&body).expect("JSON");
        assert_eq!(answer["best"]["id"], "6");
        // The scheme's case does not matter (RFC 9110 §11.1).
        let lower = format!("bearer {key}");
        let headers = [("authorization", lower.as_str())];
        let (status, _, _) = server.call(Method::GET, "/metrics", &headers, "").await;
        assert_eq!(status, 200, "{key}");
    }
    server.stop().await;
}

/// The status of `GET path` without a key.
async fn status_without_key(server: &Running, path: &str) -> u16 {
    server.call(Method::GET, path, &[], "").await.0.as_u16()
}

#[tokio::test]
async fn the_open_routes_are_open_and_configurable() {
    let defaults = Running::start(keyed(&[KEY_A], OpenRoutes::default())).await;
    for path in [
        "/healthz",
        "/readyz",
        "/openapi.json",
        "/docs/",
        "/",
        "/app.js",
        "/examples/paper.json",
    ] {
        assert_eq!(status_without_key(&defaults, path).await, 200, "{path}");
    }
    assert_eq!(status_without_key(&defaults, "/metrics").await, 401);
    defaults.stop().await;

    let metrics_only = OpenRoutes::parse(&["metrics"]).expect("a group");
    let server = Running::start(keyed(&[KEY_A], metrics_only)).await;
    assert_eq!(status_without_key(&server, "/metrics").await, 200);
    for path in [
        "/healthz",
        "/readyz",
        "/openapi.json",
        "/docs/",
        "/",
        "/app.js",
    ] {
        assert_eq!(status_without_key(&server, path).await, 401, "{path}");
    }
    server.stop().await;

    let none = OpenRoutes::parse(&["none"]).expect("none");
    let server = Running::start(keyed(&[KEY_A], none)).await;
    for path in ["/healthz", "/readyz", "/metrics", "/openapi.json", "/"] {
        assert_eq!(status_without_key(&server, path).await, 401, "{path}");
    }
    let value = bearer(KEY_A);
    let (status, _, _) = server
        .call(Method::GET, "/healthz", &[("authorization", &value)], "")
        .await;
    assert_eq!(status, 200);
    server.stop().await;
}

#[tokio::test]
async fn without_keys_every_route_is_open() {
    let server = Running::start(HttpSettings::default()).await;
    for path in ["/metrics", "/v1/jobs", "/healthz"] {
        let (status, headers, _) = server.call(Method::GET, path, &[], "").await;
        assert_eq!(status, 200, "{path}");
        assert!(!headers.contains_key("www-authenticate"), "{path}");
    }
    // A stray Authorization header changes nothing.
    let (status, _, _) = server
        .call(
            Method::POST,
            "/v1/evaluate",
            &[("authorization", "Bearer whatever")],
            PAPER,
        )
        .await;
    assert_eq!(status, 200);
    server.stop().await;
}

const ORIGIN: &str = "https://app.example";

fn preflight() -> [(&'static str, &'static str); 3] {
    [
        ("origin", ORIGIN),
        ("access-control-request-method", "POST"),
        (
            "access-control-request-headers",
            "authorization,content-type",
        ),
    ]
}

#[tokio::test]
async fn cors_is_closed_by_default_even_for_a_preflight() {
    let server = Running::start(keyed(&[KEY_A], OpenRoutes::default())).await;
    let (status, headers, _) = server
        .call(Method::OPTIONS, "/v1/evaluate", &preflight(), "")
        .await;
    assert_ne!(status, 401, "a preflight needs no key");
    assert!(
        !headers.contains_key("access-control-allow-origin"),
        "{headers:?}"
    );
    let value = bearer(KEY_A);
    let request = [("origin", ORIGIN), ("authorization", value.as_str())];
    let (status, headers, _) = server
        .call(Method::POST, "/v1/evaluate", &request, PAPER)
        .await;
    assert_eq!(status, 200);
    assert!(
        !headers.contains_key("access-control-allow-origin"),
        "{headers:?}"
    );
    server.stop().await;
}

#[tokio::test]
async fn cors_opens_to_configured_origins_with_the_authorization_header() {
    let settings = HttpSettings {
        cors_origins: vec![ORIGIN.to_owned()],
        ..keyed(&[KEY_A], OpenRoutes::default())
    };
    let server = Running::start(settings).await;
    let (status, headers, _) = server
        .call(Method::OPTIONS, "/v1/evaluate", &preflight(), "")
        .await;
    assert_eq!(status, 200, "a preflight needs no key");
    assert_eq!(headers["access-control-allow-origin"], ORIGIN);
    let allowed = headers["access-control-allow-headers"]
        .to_str()
        .expect("ASCII");
    assert!(
        allowed.split(',').any(|h| h.trim() == "authorization"),
        "{allowed}"
    );
    // The browser may read a 401 and its challenge.
    let (status, headers, _) = server
        .call(Method::GET, "/v1/jobs", &[("origin", ORIGIN)], "")
        .await;
    assert_eq!(status, 401);
    assert_eq!(headers["access-control-allow-origin"], ORIGIN);
    let exposed = headers["access-control-expose-headers"]
        .to_str()
        .expect("ASCII");
    assert!(exposed.contains("www-authenticate"), "{exposed}");
    // Another origin stays closed.
    let mut other = preflight();
    other[0].1 = "https://evil.example";
    let (_, headers, _) = server
        .call(Method::OPTIONS, "/v1/evaluate", &other, "")
        .await;
    assert!(
        !headers.contains_key("access-control-allow-origin"),
        "{headers:?}"
    );
    server.stop().await;
}

// ---- the real binary ----------------------------------------------------

/// `graspmap serve` on a loopback port 0 in `dir` with `env`, one pool
/// thread and every log level (JSON).
fn serve_command(dir: &Path, env: &[(&str, &str)]) -> Command {
    let mut command = crate::common::serve_command(&dir.join("jobs.db"), &["--threads", "1"]);
    command.env("RUST_LOG", "trace").envs(env.iter().copied());
    command
}

/// The real binary serving from its scratch directory (removed after the
/// server has gone).
struct Binary {
    server: Server,
    _scratch: Scratch,
}

impl Binary {
    fn start(scratch: Scratch, env: &[(&str, &str)]) -> Self {
        let server = Server::started(serve_command(scratch.dir(), env), scratch.path("stderr"));
        Self {
            server,
            _scratch: scratch,
        }
    }

    async fn status(&self, method: Method, path: &str, key: Option<&str>, body: &str) -> u16 {
        let value = key.map(bearer);
        let headers: Vec<(&str, &str)> = value
            .iter()
            .map(|v| ("authorization", v.as_str()))
            .collect();
        over_socket_with(self.server.addr(), method, path, &headers, body)
            .await
            .0
            .as_u16()
    }

    /// Every log line, after a SIGTERM and the process's exit.
    fn stop(self) -> String {
        self.server.stop().1
    }
}

#[tokio::test]
async fn keys_come_from_the_environment_and_a_file_and_never_reach_the_log() {
    let scratch = Scratch::new("auth");
    let file = scratch.path("keys");
    std::fs::write(
        &file,
        format!("# the keys of the test\n\n  {KEY_C}  \n#{KEY_A}x\r\ndelta-77aa88bb99cc00dd\n"),
    )
    .expect("a keys file");
    let env_keys = format!("{KEY_A}, {KEY_B}");
    let file_name = file.to_string_lossy().into_owned();
    let server = Binary::start(
        scratch,
        &[
            ("GRASPMAP_API_KEYS", &env_keys),
            ("GRASPMAP_API_KEYS_FILE", &file_name),
        ],
    );
    let wrong = format!("{}1", &KEY_A[..KEY_A.len() - 1]);
    for key in [KEY_A, KEY_B, KEY_C, "delta-77aa88bb99cc00dd"] {
        assert_eq!(
            server
                .status(Method::POST, "/v1/evaluate", Some(key), PAPER)
                .await,
            200,
            "{key}"
        );
    }
    for key in [wrong.as_str(), &format!("{KEY_A}x")] {
        assert_eq!(
            server
                .status(Method::POST, "/v1/evaluate", Some(key), PAPER)
                .await,
            401,
            "{key}"
        );
    }
    assert_eq!(server.status(Method::GET, "/v1/jobs", None, "").await, 401);
    assert_eq!(server.status(Method::GET, "/healthz", None, "").await, 200);
    let log = server.stop();
    for secret in [
        KEY_A,
        KEY_B,
        KEY_C,
        "delta-77aa88bb99cc00dd",
        &wrong,
        "4f1c9e27",
        "77aa88bb",
    ] {
        assert!(!log.contains(secret), "the log shows {secret:?}");
    }
    let lines: Vec<Value> = log
        .lines()
        .filter_map(|l| serde_json::from_str(l).ok())
        .collect();
    let started = lines.iter().find(|l| {
        l["fields"]["message"]
            .as_str()
            .is_some_and(|m| m.starts_with("authentication is on"))
    });
    let started = started.unwrap_or_else(|| panic!("no start-up line on authentication:\n{log}"));
    assert_eq!(started["fields"]["keys"], 4);
    assert_eq!(
        started["fields"]["open_routes"],
        "health,readiness,docs,web"
    );
    let refused = lines
        .iter()
        .filter(|l| l["fields"]["message"] == "refused: no valid API key")
        .count();
    assert_eq!(refused, 3, "each 401 is logged with its reason:\n{log}");
    let answered_401 = lines
        .iter()
        .filter(|l| {
            l["fields"]["message"] == "finished processing request" && l["fields"]["status"] == 401
        })
        .count();
    assert_eq!(answered_401, 3, "each 401 is in the request log:\n{log}");
}

#[tokio::test]
async fn without_keys_the_start_up_log_says_authentication_is_off() {
    let server = Binary::start(Scratch::new("auth"), &[]);
    assert_eq!(server.status(Method::GET, "/metrics", None, "").await, 200);
    let log = server.stop();
    assert!(log.contains("authentication is off"), "{log}");
}

/// `graspmap serve` with `args` and `env`: it must refuse to start with a
/// message containing each of `says`.
fn refuses_to_start(args: &[&str], env: &[(&str, &str)], says: &[&str]) {
    let scratch = Scratch::new("auth");
    let out = serve_command(scratch.dir(), env)
        .args(args)
        .env("RUST_LOG", "off")
        .output()
        .expect("the binary runs");
    let started = scratch.path("jobs.db").exists();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{args:?} {env:?}: {stderr}");
    for text in says {
        assert!(stderr.contains(text), "{args:?} {env:?}: {stderr}");
    }
    assert!(!started, "the job store was opened before the refusal");
}

#[test]
fn an_unknown_open_route_group_stops_start_up() {
    let groups = "the groups are health, readiness, metrics, docs, web, or `none`";
    refuses_to_start(
        &["--open-routes", "health,probes"],
        &[],
        &["\"probes\"", groups],
    );
    refuses_to_start(
        &[],
        &[("GRASPMAP_OPEN_ROUTES", "Health")],
        &["GRASPMAP_OPEN_ROUTES", "\"Health\""],
    );
}

#[test]
fn a_bad_keys_file_or_key_stops_start_up_without_showing_the_key() {
    let scratch = Scratch::new("auth");
    let missing = scratch.path("missing");
    let empty = scratch.path("empty");
    std::fs::write(&empty, "# no key yet\n\n").expect("a file");
    let short = scratch.path("short");
    std::fs::write(&short, format!("{KEY_A}\nshort-secret\n")).expect("a file");
    let path = |p: &std::path::Path| p.to_string_lossy().into_owned();
    refuses_to_start(
        &["--api-keys-file", &path(&missing)],
        &[],
        &["cannot read the API keys file", "missing"],
    );
    refuses_to_start(&["--api-keys-file", &path(&empty)], &[], &["holds no key"]);
    refuses_to_start(
        &[],
        &[("GRASPMAP_API_KEYS_FILE", &path(&short))],
        &["on line 2 of", "too short"],
    );
    refuses_to_start(
        &["--api-keys", &format!("{KEY_A},,{KEY_B}")],
        &[],
        &["number 2 of --api-keys", "is empty"],
    );
    refuses_to_start(
        &[],
        &[("GRASPMAP_API_KEYS", "has space in it yes")],
        &["not visible ASCII"],
    );
    for (args, env) in [
        (vec!["--api-keys-file".to_owned(), path(&short)], vec![]),
        (vec![], vec![("GRASPMAP_API_KEYS", "short-secret")]),
    ] {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let out = serve_command(scratch.dir(), &env)
            .args(&args)
            .output()
            .expect("runs");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success());
        assert!(
            !stderr.contains("short-secret") && !stderr.contains(KEY_A),
            "{stderr}"
        );
    }
}

#[test]
fn the_help_does_not_show_the_keys_of_the_environment() {
    let out = Command::new(BIN)
        .args(["serve", "--help"])
        .env("GRASPMAP_API_KEYS", KEY_A)
        .output()
        .expect("runs");
    let help = String::from_utf8_lossy(&out.stdout);
    assert!(
        help.contains("--api-keys") && help.contains("GRASPMAP_API_KEYS"),
        "{help}"
    );
    assert!(!help.contains(KEY_A), "{help}");
}
