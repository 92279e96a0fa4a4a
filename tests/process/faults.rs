//! Faults, through the real binary on loopback: a database file that cannot
//! be used stops start-up at once with one clear line; SIGTERM during a
//! sweep stops intake, answers the request in flight and leaves the job to
//! resume on the next start with the uninterrupted answer; a three-arm job
//! neither blocks the queue while it prepares nor runs on once cancelled; a
//! client that disconnects frees its pool thread; a store damaged or made
//! unusable while serving (a SQLite file's pages overwritten, a PostgreSQL
//! table gone) makes `/readyz` 503 and submissions 503.

use std::io::{Read, Write};
use std::net::TcpStream;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::value::RawValue;
use serde_json::{json, Value};

use crate::common::{exit_within, http, poll, send, Reply, Scratch, Server, BIN};

const PAPER: &str = include_str!("../../examples/paper.json");

/// The raw text of a job view's `result`: the stored bytes.
fn raw_result(body: &[u8]) -> String {
    #[derive(serde::Deserialize)]
    struct View<'a> {
        #[serde(borrow)]
        result: &'a RawValue,
    }
    let view: View = serde_json::from_slice(body).expect("a job with a result");
    view.result.get().to_owned()
}

/// The paper's scenario with candidates on a grid of `spacing` metres.
fn gridded(spacing: f64) -> Value {
    let mut scenario: Value = serde_json::from_str(PAPER).expect("JSON");
    scenario["candidates"] = json!({ "grid": { "spacing": spacing } });
    scenario
}

// --- start-up on a database file that cannot be used ---

/// Starts `serve` on `db`; it must exit non-zero within a bound, before
/// serving, with one stderr line naming the file and containing `problem`.
fn refuses(db: &Path, problem: &str) {
    let scratch = Scratch::new("refuses");
    let log = scratch.path("stderr");
    let started = Instant::now();
    let mut child = Command::new(BIN)
        .args(["serve", "--addr", "127.0.0.1:0", "--db"])
        .arg(db)
        // Start-up warnings (authentication off, …) are log lines; at
        // `error` only the failure itself is left.
        .env("RUST_LOG", "error")
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(&log).expect("a log file"))
        .spawn()
        .expect("the binary starts");
    let status = exit_within(&mut child, Duration::from_secs(20));
    let stderr = std::fs::read_to_string(&log).expect("stderr");
    let at = format!("{db:?} ({:.1} s)", started.elapsed().as_secs_f64());
    assert_eq!(status.code(), Some(1), "{at}: {stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{at}: not one line: {stderr}");
    let line = lines[0];
    assert!(line.starts_with("graspmap: cannot start: "), "{at}: {line}");
    assert!(
        line.contains(&format!("{:?}", db.to_string_lossy())),
        "{at}: the file is not named: {line}"
    );
    assert!(
        line.contains(problem),
        "{at}: expected {problem:?} in {line}"
    );
    assert!(!line.contains("serving"), "{at}: {line}");
}

/// Runs `statement` on the SQLite file `db` with a connection of its own
/// (not the service's start-up, which would return leases) and answers
/// the first column of the first row as an integer (0 when there is none).
fn sql(db: &Path, statement: &str) -> i64 {
    use sqlx::sqlite::SqliteConnectOptions;
    use sqlx::{ConnectOptions, Connection};
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .expect("a runtime");
    runtime.block_on(async {
        let mut conn = SqliteConnectOptions::new()
            .filename(db)
            .connect()
            .await
            .expect("opens the database");
        let n: Option<i64> = sqlx::query_scalar(sqlx::AssertSqlSafe(statement.to_owned()))
            .fetch_optional(&mut conn)
            .await
            .unwrap_or_else(|e| panic!("{statement}: {e}"));
        conn.close().await.expect("closes");
        n.unwrap_or(0)
    })
}

/// A valid job database of many pages (the service's own schema and rows),
/// whole in its main file.
fn a_real_database(path: &Path) {
    let mut server = Server::start(path, path.with_extension("log"), &[]);
    for _ in 0..40 {
        server.submit(&json!({ "kind": "evaluate", "scenario": gridded(0.05) }).to_string());
    }
    server.terminate();
    let status = exit_within(&mut server.child, Duration::from_secs(60));
    assert!(status.success(), "{status}");
    sql(path, "PRAGMA wal_checkpoint(TRUNCATE)");
}

/// `len` bytes of a fixed xorshift stream from `seed`.
fn noise(seed: u64, len: usize) -> Vec<u8> {
    let mut x = seed;
    (0..len)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x.to_le_bytes()[0]
        })
        .collect()
}

#[test]
fn a_database_that_cannot_be_used_stops_start_up_with_one_clear_line() {
    let scratch = Scratch::new("startup");
    // Random bytes (a fixed xorshift stream) where a database should be.
    let random = scratch.path("random.db");
    let bytes = noise(0x9e37_79b9_7f4a_7c15, 16_384);
    std::fs::write(&random, &bytes).expect("writes");
    refuses(&random, "is not a SQLite database");
    // The magic string and then nothing: a header cut short.
    let header = scratch.path("header.db");
    std::fs::write(&header, b"SQLite format 3\0\x10\x00").expect("writes");
    refuses(&header, "is not a SQLite database");
    // A real database cut in half, and one with pages overwritten.
    let real = scratch.path("real.db");
    a_real_database(&real);
    for side in ["real.db-wal", "real.db-shm"] {
        let _ = std::fs::remove_file(scratch.path(side));
    }
    let original = std::fs::read(&real).expect("reads");
    assert!(
        original.len() > 16 * 4096,
        "a database of many pages: {}",
        original.len()
    );
    let cut = scratch.path("cut.db");
    std::fs::write(&cut, &original[..original.len() / 2]).expect("writes");
    refuses(&cut, "is damaged");
    let mut damaged = original.clone();
    damaged[4096 * 2..4096 * 6].copy_from_slice(&bytes[..4096 * 4]);
    let overwritten = scratch.path("overwritten.db");
    std::fs::write(&overwritten, &damaged).expect("writes");
    refuses(&overwritten, "is damaged");
    // Paths that cannot hold a file, even for root.
    let file = scratch.path("file");
    std::fs::write(&file, b"").expect("writes");
    refuses(&file.join("jobs.db"), "is not a directory");
    refuses(&file.join("sub").join("jobs.db"), "Not a directory");
    refuses(&scratch.path("missing").join("jobs.db"), "does not exist");
    refuses(scratch.dir(), "is a directory");
    refuses(
        Path::new("/proc/graspmap-jobs.db"),
        "cannot be opened or created",
    );
    // A valid database that cannot be written: immutable (chattr +i stops
    // root too); where the file system has no such flag and we are not
    // root, its mode bits.
    let locked = scratch.path("locked.db");
    std::fs::copy(&real, &locked).expect("copies");
    let immutable = Command::new("chattr")
        .arg("+i")
        .arg(&locked)
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !immutable {
        let root = Command::new("id")
            .arg("-u")
            .output()
            .map(|o| o.stdout == b"0\n");
        assert_eq!(
            root.ok(),
            Some(false),
            "chattr +i is not available here and root ignores mode bits: no read-only file to test"
        );
        let mut mode = std::fs::metadata(&locked).expect("meta").permissions();
        mode.set_readonly(true);
        std::fs::set_permissions(&locked, mode).expect("chmod");
    }
    refuses(&locked, "is read-only");
    if immutable {
        let _ = Command::new("chattr").arg("-i").arg(&locked).status();
    }
    // The good file still opens: the refusals were about the files.
    let reopened = Server::start(&real, scratch.path("reopened.log"), &[]);
    assert_eq!(reopened.call("GET", "/healthz", None).status, 200);
}

// --- SIGTERM during a sweep ---

#[test]
fn sigterm_during_a_sweep_answers_the_request_in_flight_and_the_job_resumes_exactly() {
    let scratch = Scratch::new("sigterm");
    let db = scratch.path("jobs.db");
    // A pairs job of about 70 million configurations in chunks of 2 million.
    let job = json!({ "kind": "pairs", "scenario": gridded(0.007), "top": 20 }).to_string();
    let args = [
        "--threads",
        "2",
        "--job-workers",
        "1",
        "--job-chunk",
        "2000000",
    ];
    let mut first = Server::start(&db, scratch.path("first.log"), &args);
    let id = first.submit(&job);
    first.job_until(&id, |v| v["progress"]["done"].as_u64() > Some(0));
    // A synchronous ranking of about 18 million configurations, in flight.
    let mut sync = gridded(0.01);
    sync["top"] = json!(5);
    let sync_file = scratch.path("sync.json");
    std::fs::write(&sync_file, sync.to_string()).expect("writes");
    let port = first.port;
    let in_flight = std::thread::spawn(move || {
        http(port, "POST", "/v1/pairs", Some(&sync.to_string())).expect("an answer")
    });
    poll(Duration::from_secs(60), "the request running", || {
        assert!(
            !in_flight.is_finished(),
            "the request ended before it was seen running"
        );
        (first.metric("graspmap_pool_running") >= 1.0).then_some(())
    });
    first.terminate();
    // Intake stops while the request is still being answered.
    poll(
        Duration::from_secs(20),
        "intake stopping after SIGTERM",
        || {
            TcpStream::connect(("127.0.0.1", port))
                .is_err()
                .then_some(())
        },
    );
    assert!(
        !in_flight.is_finished(),
        "the request in flight ended before intake stopped"
    );
    let answer = in_flight.join().expect("the client thread");
    assert_eq!(answer.status, 200, "{}", answer.text());
    let status = exit_within(&mut first.child, Duration::from_secs(60));
    assert_eq!(status.code(), Some(0), "{status}");
    // The job is left unfinished, its lease returned.
    let quoted = format!("'{id}'");
    let chunks = sql(
        &db,
        &format!("SELECT chunk_count FROM jobs WHERE id = {quoted}"),
    );
    let done_before = sql(
        &db,
        &format!("SELECT COUNT(*) FROM chunks WHERE job_id = {quoted} AND status = 'done'"),
    );
    let status_of = sql(
        &db,
        &format!("SELECT status IN ('queued', 'running') FROM jobs WHERE id = {quoted}"),
    );
    let leased = sql(
        &db,
        &format!("SELECT COUNT(*) FROM chunks WHERE job_id = {quoted} AND status = 'leased'"),
    );
    assert!(chunks > 10, "{chunks} chunks");
    assert!(
        done_before > 0 && done_before < chunks,
        "{done_before} of {chunks} chunks done at SIGTERM; make the job larger"
    );
    assert_eq!(
        (status_of, leased),
        (1, 0),
        "the job is left to resume, with no lease held"
    );
    let counted = sql(
        &db,
        &format!("SELECT SUM(attempts) FROM chunks WHERE job_id = {quoted}"),
    );
    assert_eq!(
        counted, done_before,
        "only completed chunks count an attempt"
    );
    // The next start resumes it from its completed chunks.
    let mut second = Server::start(&db, scratch.path("second.log"), &args);
    let (view, resumed) =
        second.job_until(&id, |v| v["status"] != "queued" && v["status"] != "running");
    assert_eq!(view["status"], "succeeded", "{view}");
    let computed_again = second.metric("graspmap_job_chunks_completed_total");
    assert_eq!(
        computed_again as i64,
        chunks - done_before,
        "chunks computed after the restart"
    );
    assert_eq!(second.metric("graspmap_job_chunks_stale_total"), 0.0);
    let total = view["progress"]["total"].as_i64().expect("a total");
    let evaluated = sql(
        &db,
        &format!("SELECT SUM(evaluated) FROM chunks WHERE job_id = {quoted} AND status = 'done'"),
    );
    assert_eq!(evaluated, total, "every configuration scored exactly once");
    // The same job in one go answers the same bytes.
    let again = second.submit(&job);
    let (_, clean) = second.job_until(&again, |v| v["status"] == "succeeded");
    assert_eq!(
        raw_result(&resumed),
        raw_result(&clean),
        "the resumed job's answer differs"
    );
    second.terminate();
    assert_eq!(
        exit_within(&mut second.child, Duration::from_secs(60)).code(),
        Some(0)
    );
    // The answer in flight was the full ranking (the command line's).
    let cli = Command::new(BIN)
        .args(["pairs", "--threads", "2"])
        .arg(&sync_file)
        .output()
        .expect("the command line runs");
    assert!(cli.status.success());
    let expected: Value = serde_json::from_slice(&cli.stdout).expect("JSON");
    assert_eq!(
        answer.json(),
        expected,
        "the answer in flight is not the full ranking"
    );
}

#[test]
fn sigterm_while_a_job_follows_its_arm_configurations_exits_at_once() {
    let scratch = Scratch::new("prepare");
    let db = scratch.path("jobs.db");
    let mut server = Server::start(
        &db,
        scratch.path("server.log"),
        &["--threads", "1", "--max-job-samples", "1000000000"],
    );
    // About 170 million arm-configuration samples to follow before the
    // first chunk: a minute or more of the one pool thread.
    let mut scenario = gridded(0.01);
    scenario["trajectory"]["samples"] = json!(20_001);
    let id = server.submit(&json!({ "kind": "pairs", "scenario": scenario }).to_string());
    // A worker takes a new job at once: wait until it shows its preparation.
    server.job_until(&id, |v| v["progress"]["preparation"].is_object());
    server.terminate();
    let status = exit_within(&mut server.child, Duration::from_secs(20));
    assert_eq!(status.code(), Some(0), "{status}");
    let quoted = format!("'{id}'");
    let waiting = sql(
        &db,
        &format!("SELECT status = 'queued' FROM jobs WHERE id = {quoted}"),
    );
    let leased = sql(
        &db,
        &format!("SELECT COUNT(*) FROM chunks WHERE job_id = {quoted} AND status <> 'pending'"),
    );
    assert_eq!(
        (waiting, leased),
        (1, 0),
        "the job waits for the next start, untouched"
    );
}

// --- a three-arm job's preparation ---

/// The paper's scenario on a 2 cm grid (548 candidates) with a third arm
/// below the object: with `samples` samples, a three-arm job of about
/// 1.3 × 10⁹ configurations.
fn three_arms(samples: u64) -> String {
    let mut scenario = gridded(0.02);
    let mut third = scenario["manipulators"][0].clone();
    third["name"] = json!("C");
    third["base"] = json!([0.2, -0.4]);
    scenario["manipulators"]
        .as_array_mut()
        .expect("a list")
        .push(third);
    scenario["trajectory"]["samples"] = json!(samples);
    json!({ "kind": "cooperate", "arms": ["A", "B", "C"], "top": 5, "scenario": scenario })
        .to_string()
}

#[test]
fn a_three_arm_job_neither_blocks_the_queue_nor_outlives_its_cancellation() {
    let scratch = Scratch::new("three-arms");
    let server = Server::start(
        &scratch.path("jobs.db"),
        scratch.path("server.log"),
        &["--job-workers", "1"],
    );
    let small = json!({ "kind": "pairs", "scenario": serde_json::from_str::<Value>(PAPER)
        .expect("JSON") })
    .to_string();
    let succeeded = |v: &Value| v["status"] == "succeeded";
    let cancel = |id: &str| {
        let reply = server.call("POST", &format!("/v1/jobs/{id}/cancel"), None);
        assert_eq!(reply.status, 200, "{}", reply.text());
    };
    // The case: the three-arm job, then the paper's small one, on the
    // one worker. Its preparation (linear in arms × candidates × branches ×
    // samples) starts at once and shows; cancelled, the job lets the small
    // one through. Its enumeration of 1.6 × 10⁸ assignments kept the worker
    // for minutes and ignored the cancellation.
    let big = server.submit(&three_arms(101));
    let first = server.submit(&small);
    server.job_within(&big, Duration::from_secs(30), |v| {
        v["status"] == "running" || v["progress"]["preparation"].is_object()
    });
    cancel(&big);
    server.job_within(&first, Duration::from_secs(60), succeeded);
    // Cancelled while it prepares: 6,000 samples per arm configuration
    // (2 × 10⁷ in all) keep its preparation going for seconds, in view.
    let slow = server.submit(&three_arms(6000));
    let (view, _) = server.job_until(&slow, |v| v["progress"]["preparation"].is_object());
    let (done, total) = (
        view["progress"]["preparation"]["done"]
            .as_u64()
            .expect("done"),
        view["progress"]["preparation"]["total"]
            .as_u64()
            .expect("total"),
    );
    assert_eq!(view["status"], "queued", "{view}");
    // A step per arm × candidate × branch followed, then per arm × candidate.
    assert!(done <= total && total % (3 * 3) == 0, "{view}");
    cancel(&slow);
    // Its thread stops: the one worker and the pool take the next job.
    let next = server.submit(&small);
    server.job_within(&next, Duration::from_secs(60), succeeded);
    let (view, _) = server.job(&slow);
    assert_eq!(view["status"], "cancelled", "{view}");
    assert!(view["progress"].get("preparation").is_none(), "{view}");
}

// --- a client that disconnects ---

#[test]
fn a_client_that_disconnects_frees_its_pool_thread() {
    let scratch = Scratch::new("disconnect");
    let server = crate::one_thread_unlimited(&scratch, "server.log");
    // Each alone would keep the only pool thread for many seconds (an
    // evaluation of 40 million arm-configuration samples; a ranking of
    // about 290 million configurations).
    let mut evaluate = gridded(0.01);
    evaluate["trajectory"]["samples"] = json!(10_001);
    let mut pairs = gridded(0.005);
    pairs["top"] = json!(5);
    for (path, body) in [("/v1/evaluate", evaluate), ("/v1/pairs", pairs)] {
        let mut stream = TcpStream::connect(("127.0.0.1", server.port)).expect("connects");
        send(&mut stream, "POST", path, Some(&body.to_string())).expect("sends");
        poll(Duration::from_secs(60), &format!("{path} running"), || {
            (server.metric("graspmap_pool_running") >= 1.0).then_some(())
        });
        let gone = Instant::now();
        drop(stream);
        let freeing = format!("{path}: the pool thread freed after the client left");
        poll(Duration::from_secs(10), &freeing, || {
            (server.metric("graspmap_pool_running") <= 0.0).then_some(())
        });
        let freed = gone.elapsed();
        // The one thread answers a small request now.
        let small = server.call("POST", "/v1/evaluate", Some(PAPER));
        assert_eq!(small.status, 200, "{}", small.text());
        eprintln!("{path}: the pool thread was free {freed:?} after the client left");
    }
    assert_eq!(server.metric("graspmap_pool_queue_depth"), 0.0);
}

// --- keep-alive after an answer that did not read the body ---

/// One request on a kept-alive `stream` (`content_type` as given); the
/// status, the lower-cased head and the body (by Content-Length).
fn exchange(stream: &mut TcpStream, path: &str, content_type: &str, body: &str) -> (u16, String) {
    write!(
        stream,
        "POST {path} HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: {content_type}\r\n\
         Content-Length: {}\r\n\r\n{body}",
        body.len()
    )
    .expect("sends");
    let mut head = Vec::new();
    let mut byte = [0u8; 1];
    while !head.ends_with(b"\r\n\r\n") {
        stream.read_exact(&mut byte).expect("an answer");
        head.push(byte[0]);
    }
    let head = String::from_utf8_lossy(&head).to_ascii_lowercase();
    let length: usize = head
        .lines()
        .find_map(|l| l.strip_prefix("content-length: "))
        .and_then(|n| n.trim().parse().ok())
        .expect("a content length");
    let mut rest = vec![0u8; length];
    stream.read_exact(&mut rest).expect("the body");
    let status = head
        .split(' ')
        .nth(1)
        .and_then(|s| s.parse().ok())
        .expect("a status");
    (status, head)
}

#[test]
fn an_answer_given_before_the_body_was_read_closes_the_connection_and_says_so() {
    let scratch = Scratch::new("keepalive");
    let server = Server::start(&scratch.path("jobs.db"), scratch.path("server.log"), &[]);
    let mut stream = TcpStream::connect(("127.0.0.1", server.port)).expect("connects");
    stream
        .set_read_timeout(Some(Duration::from_secs(60)))
        .expect("a timeout");
    // Read bodies keep the connection: a 200 and a 422 on the same one.
    let (status, head) = exchange(&mut stream, "/v1/evaluate", "application/json", PAPER);
    assert_eq!(status, 200, "{head}");
    assert!(!head.contains("connection: close"), "{head}");
    let (status, head) = exchange(
        &mut stream,
        "/v1/evaluate",
        "application/json",
        "{\"a\": 1}",
    );
    assert_eq!(status, 422, "{head}");
    assert!(!head.contains("connection: close"), "{head}");
    // Answers given without reading the body: the server closes, and says so.
    for (path, content_type) in [
        ("/v1/evaluate", "text/plain"),
        ("/v1/nowhere", "application/json"),
    ] {
        let (status, head) = exchange(&mut stream, path, content_type, PAPER);
        assert!((400..500).contains(&status), "{head}");
        assert!(head.contains("connection: close"), "{path}: {head}");
        let mut rest = Vec::new();
        stream.read_to_end(&mut rest).expect("the server closes");
        assert!(rest.is_empty(), "bytes after the answer: {rest:?}");
        stream = TcpStream::connect(("127.0.0.1", server.port)).expect("connects");
        stream
            .set_read_timeout(Some(Duration::from_secs(60)))
            .expect("a timeout");
    }
}

// --- the connection edge: slow connections, the cap, a bad request line ---

#[test]
fn sigterm_with_slow_connections_open_exits_within_the_grace_and_the_cap_is_logged() {
    let scratch = Scratch::new("edge");
    let mut server = Server::start(
        &scratch.path("jobs.db"),
        scratch.path("server.log"),
        &[
            "--max-connections",
            "8",
            "--header-timeout",
            "3600",
            "--shutdown-grace",
            "5",
        ],
    );
    // A request line hyper cannot parse is answered with a problem.
    let mut bad = TcpStream::connect(("127.0.0.1", server.port)).expect("connects");
    bad.set_read_timeout(Some(Duration::from_secs(60)))
        .expect("a timeout");
    bad.write_all(b"NOT A REQUEST\r\n\r\n").expect("sends");
    let mut answer = Vec::new();
    let _ = bad.read_to_end(&mut answer);
    let answer = String::from_utf8_lossy(&answer).into_owned();
    assert!(answer.starts_with("HTTP/1.1 400"), "{answer}");
    assert!(answer.contains("application/problem+json"), "{answer}");
    assert!(
        answer.contains("urn:graspmap:problem:unparsable-request"),
        "{answer}"
    );
    // Ten connections that never finish their heads: past the cap of 8,
    // each new one closes the oldest, and the cap is logged.
    let slow: Vec<TcpStream> = (0..10)
        .map(|_| {
            let mut s = TcpStream::connect(("127.0.0.1", server.port)).expect("connects");
            s.write_all(b"GET /healthz HTTP/1.1\r\nHost: x\r\n")
                .expect("sends");
            s
        })
        .collect();
    assert_eq!(server.call("GET", "/healthz", None).status, 200);
    poll(Duration::from_secs(60), "the cap logged", || {
        server
            .log_text()
            .contains("the connection cap is reached")
            .then_some(())
    });
    assert!(server.metric("graspmap_http_connections_closed_total{reason=\"evicted\"}") >= 2.0);
    // SIGTERM: the slow connections close at once; the process exits well
    // within the grace (before the fix it waited for them without end).
    server.terminate();
    let status = exit_within(&mut server.child, Duration::from_secs(30));
    assert_eq!(status.code(), Some(0), "{status}");
    drop(slow);
}

// --- a store that cannot serve ---

/// Polls `path` until it answers `status`, for at most `limit`.
fn answers_within(server: &Server, path: &str, status: u16, limit: Duration) -> Reply {
    poll(limit, &format!("{path} answering {status}"), || {
        let reply = server.call("GET", path, None);
        (reply.status == status).then_some(reply)
    })
}

/// A store found unusable: `/readyz` answers 503 saying so, a submission
/// 503 `store-unavailable`, and the process stays alive.
fn refuses_work(server: &Server) {
    let ready = answers_within(server, "/readyz", 503, Duration::from_secs(60));
    assert!(
        ready.text().contains("The job store cannot serve"),
        "{}",
        ready.text()
    );
    let paper = serde_json::from_str::<Value>(PAPER).expect("JSON");
    let job = json!({ "kind": "pairs", "scenario": paper }).to_string();
    let submitted = server.call("POST", "/v1/jobs", Some(&job));
    assert_eq!(submitted.status, 503, "{}", submitted.text());
    assert_eq!(
        submitted.json()["type"],
        "urn:graspmap:problem:store-unavailable"
    );
    assert_eq!(server.call("GET", "/healthz", None).status, 200);
}

#[test]
fn a_database_file_damaged_while_serving_makes_the_service_unready_and_refuse_jobs() {
    let scratch = Scratch::new("damaged-live");
    let db = scratch.path("jobs.db");
    a_real_database(&db);
    let pages = std::fs::metadata(&db).expect("meta").len() / 4096;
    assert!(pages > 210, "a database of more than 210 pages: {pages}");
    // A lease of 1 s: the reaper passes every 0.5 s, the store is checked
    // every 4 s.
    let server = Server::start(&db, scratch.path("server.log"), &["--job-lease", "1"]);
    answers_within(&server, "/readyz", 200, Duration::from_secs(30));
    // 200 pages of the live file overwritten (a fixed xorshift stream),
    // past its first ten (the schema's): the case.
    let garbage = noise(0x2545_f491_4f6c_dd1d, 200 * 4096);
    {
        use std::io::{Seek, SeekFrom};
        let mut file = std::fs::OpenOptions::new()
            .write(true)
            .open(&db)
            .expect("opens the file");
        file.seek(SeekFrom::Start(10 * 4096)).expect("seeks");
        file.write_all(&garbage).expect("overwrites");
        file.sync_all().expect("syncs");
    }
    refuses_work(&server);
}

#[test]
fn a_postgres_store_missing_a_table_makes_the_service_unready_until_it_is_back() {
    const URL: &str = "GRASPMAP_TEST_POSTGRES_URL";
    let url = match std::env::var(URL) {
        Ok(url) if !url.is_empty() => url,
        _ if std::env::var("CI").is_ok_and(|ci| ci == "true") => {
            panic!("{URL} is not set, and CI=true requires this test to run")
        }
        _ => {
            eprintln!("a_postgres_store_missing_a_table…: NOT RUN ({URL} is not set)");
            return;
        }
    };
    let schema = format!("graspmap_unusable_{}", std::process::id());
    let admin = |statement: String| {
        use sqlx::{ConnectOptions, Connection};
        use std::str::FromStr;
        let runtime = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .expect("a runtime");
        runtime.block_on(async {
            let mut conn = sqlx::postgres::PgConnectOptions::from_str(&url)
                .expect("a PostgreSQL URL")
                .connect()
                .await
                .expect("connects to the test database");
            sqlx::query(sqlx::AssertSqlSafe(statement.clone()))
                .execute(&mut conn)
                .await
                .unwrap_or_else(|e| panic!("{statement}: {e}"));
            conn.close().await.expect("closes");
        });
    };
    admin(format!("DROP SCHEMA IF EXISTS {schema} CASCADE"));
    admin(format!("CREATE SCHEMA {schema}"));
    let separator = if url.contains('?') { '&' } else { '?' };
    let scoped = format!("{url}{separator}options=-csearch_path%3D{schema}");
    let scratch = Scratch::new("unusable-postgres");
    let ran = std::panic::catch_unwind(|| {
        let server = Server::start(
            Path::new(&scoped),
            scratch.path("server.log"),
            &["--job-lease", "1"],
        );
        answers_within(&server, "/readyz", 200, Duration::from_secs(30));
        let small = json!({ "kind": "pairs", "scenario": serde_json::from_str::<Value>(PAPER)
            .expect("JSON") })
        .to_string();
        let id = server.submit(&small);
        server.job_until(&id, |v| v["status"] == "succeeded");
        // The table of rankings' rows goes away under the running service.
        admin(format!(
            "ALTER TABLE {schema}.result_rows RENAME TO result_rows_away"
        ));
        refuses_work(&server);
        // Back: the next check passes and the service is ready again.
        admin(format!(
            "ALTER TABLE {schema}.result_rows_away RENAME TO result_rows"
        ));
        answers_within(&server, "/readyz", 200, Duration::from_secs(60));
        let (view, _) = server.job(&id);
        assert_eq!(view["status"], "succeeded", "{view}");
        server.submit(&small);
    });
    admin(format!("DROP SCHEMA IF EXISTS {schema} CASCADE"));
    if let Err(failure) = ran {
        std::panic::resume_unwind(failure);
    }
}
