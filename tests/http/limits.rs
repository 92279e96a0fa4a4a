//! Every configurable limit (docs/operations.md, *Limits*), at the limit and one past
//! it, over a real server on a loopback port configured with small limits:
//! the value at the limit is answered 200 (202 for a job), one more is the
//! documented 4xx problem naming the field. The limits whose bodies are the
//! paper's with one thing more are one table (`cases`).

use axum::http::Method;
use graspmap::http::server::Config;
use serde_json::{json, Value};

use crate::support::{paper, Reply, Served, PAPER};

/// Asserts `reply` is the problem `status`/`kind` whose errors are at exactly `pointers`.
fn assert_problem(reply: &Reply, status: u16, kind: &str, pointers: &[&str]) {
    assert_eq!(reply.status, status, "{:?}", reply.body);
    let p = reply.problem();
    assert_eq!(p["type"], format!("urn:graspmap:problem:{kind}"), "{p}");
    assert_eq!(reply.pointers(), pointers, "{p}");
}

/// The detail of the problem's first error.
fn first_detail(reply: &Reply) -> String {
    reply.problem()["errors"][0]["detail"]
        .as_str()
        .unwrap_or("")
        .to_owned()
}

/// The paper's body with one more candidate, `extra`, inside the outline.
fn with_candidate(mut body: Value, id: &str, point: [f64; 2]) -> Value {
    body["candidates"]
        .as_array_mut()
        .expect("candidates")
        .push(json!({ "id": id, "point": point }));
    body
}

/// `body` with `notes` replaced by `text`.
fn with_notes(mut body: Value, text: &str) -> Value {
    body["notes"] = text.into();
    body
}

/// A server whose configuration `configure` changes.
async fn served(configure: impl FnOnce(&mut Config)) -> Served {
    Served::start(configure).await
}

#[tokio::test]
async fn a_body_of_exactly_the_limit_is_accepted_and_one_byte_more_is_413() {
    let limit = PAPER.len() + 100;
    let server = served(|c| c.http.limits.max_body_bytes = limit).await;
    // Valid JSON padded with whitespace to exactly `limit` bytes.
    let at = format!("{PAPER}{}", " ".repeat(limit - PAPER.len()));
    assert_eq!(at.len(), limit);
    let ok = server.send(Method::POST, "/v1/evaluate", &at).await;
    assert_eq!(ok.status, 200, "{:?}", ok.body);
    let past = format!("{at} ");
    let reply = server.send(Method::POST, "/v1/evaluate", &past).await;
    assert_problem(&reply, 413, "body-too-large", &[""]);
    assert!(reply.problem()["detail"]
        .as_str()
        .is_some_and(|d| d.contains(&format!("{limit} bytes"))));
    // The same limit guards the job and map endpoints.
    for path in ["/v1/jobs", "/v1/map"] {
        let reply = server.send(Method::POST, path, &past).await;
        assert_problem(&reply, 413, "body-too-large", &[""]);
    }
    server.stop().await;
}

#[tokio::test]
async fn outline_vertices_at_the_limit_are_answered_and_one_more_is_422() {
    // The paper's L-shaped outline has 6 vertices.
    let server = served(|c| c.http.limits.scenario.max_outline_vertices = 6).await;
    assert_eq!(server.post("/v1/evaluate", &paper()).await.status, 200);
    // A seventh vertex on the bottom edge leaves the shape as it was.
    let mut past = paper();
    past["object"]["outline"]
        .as_array_mut()
        .expect("outline")
        .insert(1, json!([0.0, -0.18]));
    let reply = server.post("/v1/evaluate", &past).await;
    assert_problem(&reply, 422, "invalid-request", &["/object/outline"]);
    assert!(first_detail(&reply).contains("7 vertices"));
    // Holes count with the outline: the limit at 7 takes the seven-vertex
    // outline, and a triangular hole (10 in all) is reported at the holes.
    let server_7 = served(|c| c.http.limits.scenario.max_outline_vertices = 7).await;
    assert_eq!(server_7.post("/v1/evaluate", &past).await.status, 200);
    past["object"]["holes"] = json!([[[-0.2, -0.1], [-0.1, -0.1], [-0.15, -0.05]]]);
    let reply = server_7.post("/v1/evaluate", &past).await;
    assert_problem(&reply, 422, "invalid-request", &["/object/holes"]);
    server.stop().await;
    server_7.stop().await;
}

/// The paper's evaluation with the time series of candidates 1 to `n` on
/// the negative branch.
fn series(n: usize) -> Value {
    let mut body = paper();
    body["series"] = (1..=n)
        .map(|i| json!({ "id": i.to_string(), "branch": "negative" }))
        .collect();
    body
}

/// A body at a limit and the status it is answered, with a further check.
struct At {
    path: &'static str,
    body: Value,
    status: u16,
    check: fn(&Reply),
}

/// A body one past a limit and the problem it is answered: its status,
/// kind, pointers and words its first error's detail holds.
struct Past {
    path: &'static str,
    body: Value,
    status: u16,
    kind: &'static str,
    pointers: &'static [&'static str],
    says: &'static [&'static str],
}

/// One limit: the server's configuration, and the bodies at it and past it.
struct Case {
    limit: &'static str,
    configure: fn(&mut Config),
    at: Vec<At>,
    past: Vec<Past>,
}

fn at(path: &'static str, body: Value, status: u16) -> At {
    At {
        path,
        body,
        status,
        check: |_| {},
    }
}

fn job(kind: &str, scenario: Value) -> Value {
    json!({ "kind": kind, "scenario": scenario })
}

/// The limits whose bodies at and past them are the paper's with one
/// thing more. The expected counts are worked out by hand in each row.
fn cases() -> Vec<Case> {
    let plus_one = || with_candidate(paper(), "17", [0.0, 0.0]);
    let mut more_samples = paper();
    more_samples["trajectory"]["samples"] = 102.into();
    let mut three_arms = paper();
    let mut third = three_arms["manipulators"][1].clone();
    third["name"] = "C".into();
    three_arms["manipulators"]
        .as_array_mut()
        .expect("arms")
        .push(third);
    // A grid of 5 cm inside the L-shaped outline has more than 16 points.
    let mut grid = paper();
    grid["candidates"] = json!({ "grid": { "spacing": 0.05 } });
    let with_top = |mut body: Value, top: u64| {
        body["top"] = top.into();
        body
    };
    let mut cooperative = paper();
    cooperative["arms"] = json!(["A", "B"]);
    vec![
        Case {
            // The paper lists 16 candidates; generated candidates count too.
            limit: "max_candidates",
            configure: |c| c.http.limits.scenario.max_candidates = 16,
            at: vec![at("/v1/evaluate", paper(), 200)],
            past: vec![
                Past {
                    path: "/v1/evaluate",
                    body: plus_one(),
                    status: 422,
                    kind: "invalid-request",
                    pointers: &["/candidates"],
                    says: &["at most 16"],
                },
                Past {
                    path: "/v1/evaluate",
                    body: grid,
                    status: 422,
                    kind: "invalid-request",
                    pointers: &["/candidates"],
                    says: &[],
                },
            ],
        },
        Case {
            // Inside a job, the pointer is under /scenario.
            limit: "max_samples",
            configure: |c| c.http.limits.scenario.max_samples = 101,
            at: vec![at("/v1/evaluate", paper(), 200)],
            past: vec![
                Past {
                    path: "/v1/evaluate",
                    body: more_samples.clone(),
                    status: 422,
                    kind: "invalid-request",
                    pointers: &["/trajectory/samples"],
                    says: &["at most 101"],
                },
                Past {
                    path: "/v1/jobs",
                    body: job("evaluate", more_samples),
                    status: 422,
                    kind: "invalid-request",
                    pointers: &["/scenario/trajectory/samples"],
                    says: &[],
                },
            ],
        },
        Case {
            limit: "max_arms",
            configure: |c| c.http.limits.scenario.max_arms = 2,
            at: vec![at("/v1/pairs", paper(), 200)],
            past: vec![Past {
                path: "/v1/pairs",
                body: three_arms,
                status: 422,
                kind: "invalid-request",
                pointers: &["/manipulators"],
                says: &["at most 2"],
            }],
        },
        Case {
            limit: "max_series",
            configure: |c| c.http.limits.scenario.max_series = 2,
            at: vec![At {
                check: |ok| assert_eq!(ok.json()["series"].as_array().map(Vec::len), Some(2)),
                ..at("/v1/evaluate", series(2), 200)
            }],
            past: vec![Past {
                path: "/v1/evaluate",
                body: series(3),
                status: 422,
                kind: "invalid-request",
                pointers: &["/series"],
                says: &["at most 2"],
            }],
        },
        Case {
            // The paper's evaluation: 16 candidates × 2 branches × 101
            // samples = 3232; with a 17th, 17 × 2 × 101 = 3434.
            limit: "max_sync_samples",
            configure: |c| c.http.limits.max_sync_samples = 3232,
            at: vec![at("/v1/evaluate", paper(), 200)],
            past: vec![Past {
                path: "/v1/evaluate",
                body: plus_one(),
                status: 422,
                kind: "too-large-for-sync",
                pointers: &[""],
                says: &["3434", "3232"],
            }],
        },
        Case {
            // The paper's pairs: 16 × 15 ordered pairs × 4 branch
            // combinations = 960; with a 17th candidate, 17 × 16 × 4 = 1088.
            limit: "max_sync_configurations",
            configure: |c| c.http.limits.max_sync_configurations = 960,
            at: vec![at("/v1/pairs", paper(), 200)],
            past: vec![Past {
                path: "/v1/pairs",
                body: plus_one(),
                status: 422,
                kind: "too-large-for-sync",
                pointers: &[""],
                says: &["1088", "960"],
            }],
        },
        Case {
            limit: "max_top",
            configure: |c| c.http.limits.max_top = 5,
            at: vec![At {
                check: |ok| assert_eq!(ok.json()["ranking"].as_array().map(Vec::len), Some(5)),
                ..at("/v1/pairs", with_top(paper(), 5), 200)
            }],
            past: vec![Past {
                path: "/v1/pairs",
                body: with_top(paper(), 6),
                status: 422,
                kind: "invalid-request",
                pointers: &["/top"],
                says: &["at most 5"],
            }],
        },
        Case {
            // The cooperative map of the paper's pairs: 960 configurations.
            limit: "max_map_configurations",
            configure: |c| c.http.limits.max_map_configurations = 960,
            at: vec![At {
                check: |ok| assert_eq!(ok.headers["content-type"], "image/svg+xml"),
                ..at("/v1/map", cooperative.clone(), 200)
            }],
            past: vec![Past {
                path: "/v1/map",
                body: with_candidate(cooperative, "17", [0.0, 0.0]),
                status: 422,
                kind: "invalid-request",
                pointers: &["/candidates"],
                says: &["1088"],
            }],
        },
        Case {
            // A pairs job: 2 arms × 16 candidates × 2 branches × 101
            // samples = 6464; with a 17th, 2 × 17 × 2 × 101 = 6868.
            limit: "jobs.max_samples",
            configure: |c| c.jobs.max_samples = 6464,
            at: vec![at("/v1/jobs", job("pairs", paper()), 202)],
            past: vec![Past {
                path: "/v1/jobs",
                body: job("pairs", plus_one()),
                status: 422,
                kind: "too-large-for-job",
                pointers: &[""],
                says: &["6868", "6464"],
            }],
        },
        Case {
            limit: "jobs.max_configurations",
            configure: |c| c.jobs.max_configurations = 960,
            at: vec![at("/v1/jobs", job("pairs", paper()), 202)],
            past: vec![Past {
                path: "/v1/jobs",
                body: job("pairs", plus_one()),
                status: 422,
                kind: "too-large-for-job",
                pointers: &[""],
                says: &["1088"],
            }],
        },
        Case {
            // Characters, not bytes: 20 two-byte characters are 40 bytes.
            // The paper's own notes are longer: they are replaced.
            limit: "max_notes_chars",
            configure: |c| c.http.limits.scenario.max_notes_chars = 20,
            at: vec![
                at("/v1/evaluate", with_notes(paper(), &"é".repeat(20)), 200),
                at(
                    "/v1/jobs",
                    job("pairs", with_notes(paper(), &"é".repeat(20))),
                    202,
                ),
            ],
            past: vec![
                Past {
                    path: "/v1/evaluate",
                    body: with_notes(paper(), &"é".repeat(21)),
                    status: 422,
                    kind: "invalid-request",
                    pointers: &["/notes"],
                    says: &["at most 20 characters", "got 21"],
                },
                Past {
                    path: "/v1/jobs",
                    body: job("pairs", with_notes(paper(), &"x".repeat(21))),
                    status: 422,
                    kind: "invalid-request",
                    pointers: &["/scenario/notes"],
                    says: &["at most 20 characters", "got 21"],
                },
            ],
        },
        Case {
            limit: "jobs.max_top",
            configure: |c| c.jobs.max_top = 7,
            at: vec![at("/v1/jobs", with_top(job("pairs", paper()), 7), 202)],
            past: vec![Past {
                path: "/v1/jobs",
                body: with_top(job("pairs", paper()), 8),
                status: 422,
                kind: "invalid-request",
                pointers: &["/top"],
                says: &["at most 7"],
            }],
        },
    ]
}

#[tokio::test]
async fn each_limit_answers_at_its_value_and_refuses_one_more_naming_the_field() {
    for case in cases() {
        let limit = case.limit;
        let server = served(case.configure).await;
        for At {
            path,
            body,
            status,
            check,
        } in &case.at
        {
            let ok = server.post(path, body).await;
            assert_eq!(ok.status, *status, "{limit} at {path}: {:?}", ok.body);
            check(&ok);
        }
        for past in &case.past {
            let reply = server.post(past.path, &past.body).await;
            assert_problem(&reply, past.status, past.kind, past.pointers);
            let detail = first_detail(&reply);
            for word in past.says {
                assert!(detail.contains(word), "{limit} at {}: {detail}", past.path);
            }
        }
        server.stop().await;
    }
}

#[tokio::test]
async fn a_request_too_large_to_answer_at_once_is_pointed_to_jobs() {
    let server = served(|c| c.http.limits.max_sync_samples = 3232).await;
    let past = with_candidate(paper(), "17", [0.0, 0.0]);
    let reply = server.post("/v1/evaluate", &past).await;
    assert_problem(&reply, 422, "too-large-for-sync", &[""]);
    assert!(reply.problem()["detail"]
        .as_str()
        .is_some_and(|d| d.contains("POST /v1/jobs")));
    server.stop().await;
}

#[tokio::test]
async fn series_samples_at_the_limit_are_answered_and_one_more_is_422() {
    // The paper's trajectory has 101 samples: two series are 202 of them.
    let server = served(|c| c.http.limits.max_series_samples = 202).await;
    let ok = server.post("/v1/evaluate", &series(2)).await;
    assert_eq!(ok.status, 200);
    let reply = server.post("/v1/evaluate", &series(3)).await;
    assert_problem(&reply, 422, "invalid-request", &["/series"]);
    let detail = first_detail(&reply);
    assert!(
        detail.contains("3 series of 101 samples")
            && detail.contains("303")
            && detail.contains("202"),
        "{detail}"
    );
    server.stop().await;
    // By default, the 2.7 KB request of a 521 MB answer (8 candidates, 16
    // series of 100,001 samples) is refused before any work.
    let server = served(|c| c.http.limits.max_sync_samples = 10_000_000).await;
    let mut huge = series(16);
    let candidates = huge["candidates"].as_array().expect("candidates")[..8].to_vec();
    huge["candidates"] = json!(candidates);
    huge["trajectory"]["samples"] = json!(100_001);
    huge["series"] = (1..=8)
        .flat_map(|i| ["positive", "negative"].map(|b| json!({ "id": i.to_string(), "branch": b })))
        .collect();
    assert!(huge.to_string().len() < 4_000);
    let reply = server.post("/v1/evaluate", &huge).await;
    assert_problem(&reply, 422, "invalid-request", &["/series"]);
    server.stop().await;
}

/// Three arms (the third below the object) over `k` candidates on a grid
/// inside the paper's object: k (k-1) (k-2) × 8 configurations, seconds of
/// one CPU thread for k = 150, long enough to stay queued while a test
/// submits more.
fn long_job(k: usize) -> Value {
    let mut scenario = paper();
    let mut third = scenario["manipulators"][0].clone();
    third["name"] = "C".into();
    third["base"] = json!([0.3, -0.2]);
    third["grasp_angle"] = std::f64::consts::FRAC_PI_2.into();
    scenario["manipulators"]
        .as_array_mut()
        .expect("arms")
        .push(third);
    scenario["candidates"] = (0..k)
        .map(|n| json!({ "point": [-0.43 + (n % 20) as f64 * 0.024, -0.17 + (n / 20) as f64 * 0.018] }))
        .collect();
    json!({ "kind": "cooperate", "scenario": scenario, "top": 1 })
}

#[tokio::test]
async fn the_job_queue_takes_jobs_up_to_its_length_and_sheds_one_more_with_503() {
    let server = served(|c| {
        c.jobs.max_active = 2;
        c.jobs.workers = 1;
    })
    .await;
    // The first runs (on one CPU thread) for seconds, the second waits.
    let long = long_job(150);
    let mut ids = Vec::new();
    for _ in 0..2 {
        let reply = server.post("/v1/jobs", &long).await;
        assert_eq!(reply.status, 202, "{:?}", reply.body);
        ids.push(reply.json()["id"].as_str().expect("an id").to_owned());
    }
    let reply = server.post("/v1/jobs", &job("pairs", paper())).await;
    assert_problem(&reply, 503, "queue-full", &[]);
    assert!(reply.headers.contains_key("retry-after"));
    for id in ids {
        let reply = server
            .send(Method::POST, &format!("/v1/jobs/{id}/cancel"), "")
            .await;
        assert_eq!(reply.status, 200, "{:?}", reply.body);
    }
    // Cancelled jobs free their places.
    assert_eq!(
        server.post("/v1/jobs", &job("pairs", paper())).await.status,
        202
    );
    server.stop().await;
}

#[tokio::test]
async fn notes_of_the_default_limit_are_stored_and_longer_ones_are_refused_unechoed() {
    let server = served(|_| {}).await;
    // 10,000 characters by default: a job with them is accepted.
    let at = job("evaluate", with_notes(paper(), &"n".repeat(10_000)));
    assert_eq!(server.post("/v1/jobs", &at).await.status, 202);
    // The 2 MB notes of the attack in issue 11 (here just under the body
    // limit) are refused at their pointer, and not echoed.
    let huge = "n".repeat(2 * 1024 * 1024 - 8_192);
    let reply = server
        .post("/v1/jobs", &job("evaluate", with_notes(paper(), &huge)))
        .await;
    assert_problem(&reply, 422, "invalid-request", &["/scenario/notes"]);
    let detail = first_detail(&reply);
    assert!(
        detail.contains("at most 10000 characters") && detail.contains(&huge.len().to_string()),
        "{detail}"
    );
    assert!(reply.body.len() < 2_000, "{} bytes", reply.body.len());
    server.stop().await;
}

#[tokio::test]
async fn a_name_longer_than_any_name_is_refused_without_repeating_it() {
    let server = served(|_| {}).await;
    let long = "A".repeat(100_000);
    let mut evaluate = paper();
    evaluate["manipulator"] = long.clone().into();
    let mut pairs = paper();
    pairs["arms"] = json!(["A", long]);
    let mut series = series(1);
    series["series"][0]["id"] = long.clone().into();
    for (path, body, pointer) in [
        ("/v1/evaluate", evaluate, "/manipulator"),
        ("/v1/pairs", pairs, "/arms/1"),
        ("/v1/evaluate", series, "/series/0/id"),
    ] {
        let reply = server.post(path, &body).await;
        assert_problem(&reply, 422, "invalid-request", &[pointer]);
        let detail = first_detail(&reply);
        assert!(
            detail.contains("at most 64 characters") && detail.contains("100000"),
            "{pointer}: {detail}"
        );
        assert!(
            reply.body.len() < 2_000,
            "{pointer}: {} bytes",
            reply.body.len()
        );
    }
    server.stop().await;
}
