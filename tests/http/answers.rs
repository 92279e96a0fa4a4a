//! Success shapes, and the same bytes as the engine and the command line.

use std::sync::atomic::AtomicBool;

use graspmap::service::scenario::{parse_json, EvaluateRequest, Limits, PairsRequest};
use graspmap::service::work;
use graspmap_engine::compute::Pool;
use serde_json::Value;

use crate::common::graspmap;
use crate::support::{paper, TestApp, PAPER};

/// The command line's answer for the paper's example.
fn cli(args: &[&str]) -> Value {
    let out = graspmap(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON on stdout")
}

#[tokio::test]
async fn evaluate_answers_the_engines_bytes_for_the_papers_example() {
    let app = TestApp::new();
    let reply = app.post_json("/v1/evaluate", PAPER).await;
    assert_eq!(reply.status, 200);
    let request: EvaluateRequest = parse_json(PAPER.as_bytes()).expect("the example parses");
    let valid = request
        .validate(&Limits::default())
        .expect("the example is valid");
    let pool = Pool::new(1).expect("a pool");
    let expected =
        serde_json::to_vec(&work::evaluate(&pool, &valid.scenario, valid.arm)).expect("serialises");
    assert_eq!(reply.body, expected);
}

#[tokio::test]
async fn evaluate_equals_the_command_line_and_has_the_spec_shape() {
    let app = TestApp::new();
    let body = app.post_json("/v1/evaluate", PAPER).await.json();
    assert_eq!(body, cli(&["evaluate", "examples/paper.json"]));
    assert_eq!(body["manipulator"], "A");
    assert_eq!(body["results"].as_array().map(Vec::len), Some(16));
    for key in ["best", "recommended_branch", "branch_summary", "settings"] {
        assert!(body.get(key).is_some(), "no {key} in {body}");
    }
    let first = &body["results"][0];
    assert_eq!(first["id"], "1");
    assert!(first["branches"]["positive"]["feasible"].is_boolean());
}

#[tokio::test]
async fn pairs_answers_the_engines_bytes_and_the_command_lines_ranking() {
    let app = TestApp::new();
    let reply = app.post_json("/v1/pairs", PAPER).await;
    assert_eq!(reply.status, 200);
    let request: PairsRequest = parse_json(PAPER.as_bytes()).expect("the example parses");
    let valid = request
        .validate(&Limits::default(), 1000)
        .expect("the example is valid");
    let pool = Pool::new(1).expect("a pool");
    let stop = AtomicBool::new(false);
    let answer = work::rank(
        &pool,
        &valid.scenario,
        &valid.arms,
        valid.top,
        &stop,
        &|_| {},
    )
    .expect("ranks");
    assert_eq!(reply.body, serde_json::to_vec(&answer).expect("serialises"));
    let body = reply.json();
    assert_eq!(body, cli(&["pairs", "examples/paper.json"]));
    // 16 candidates: 240 ordered pairs × 4 branch combinations; top defaults to 20.
    assert_eq!(body["evaluated"], 960);
    assert_eq!(body["arms"], serde_json::json!(["A", "B"]));
    assert_eq!(body["ranking"].as_array().map(Vec::len), Some(20));
    assert_eq!(body["ranking"][0]["rank"], 1);
}

#[tokio::test]
async fn pairs_takes_top_and_arms_from_the_body() {
    let app = TestApp::new();
    let mut body = paper();
    body["top"] = 3.into();
    body["arms"] = serde_json::json!(["B", "A"]);
    let answer = app.pairs(&body).await.json();
    assert_eq!(answer["ranking"].as_array().map(Vec::len), Some(3));
    assert_eq!(answer["arms"], serde_json::json!(["B", "A"]));
}

#[tokio::test]
async fn the_unversioned_paths_answer_exactly_as_their_v1_twins() {
    let app = TestApp::new();
    for (short, long) in [("/evaluate", "/v1/evaluate"), ("/pairs", "/v1/pairs")] {
        let a = app.post_json(short, PAPER).await;
        let b = app.post_json(long, PAPER).await;
        assert_eq!((a.status, &a.body), (b.status, &b.body), "{short}");
    }
    let bad = app.post_json("/evaluate", "{").await;
    assert_eq!(bad.status, 400);
    bad.problem();
}

#[tokio::test]
async fn evaluate_takes_the_manipulator_from_the_body() {
    let app = TestApp::new();
    let mut body = paper();
    body["manipulator"] = "B".into();
    assert_eq!(app.evaluate(&body).await.json()["manipulator"], "B");
}

#[tokio::test]
async fn pareto_and_series_are_added_on_request_and_checked() {
    let app = TestApp::new();
    let mut body = paper();
    body["pareto"] = true.into();
    body["series"] = serde_json::json!([{ "id": "6", "branch": "negative" }]);
    let answer = app.evaluate(&body).await.json();
    let front = answer["pareto"].as_array().expect("a front");
    assert!(!front.is_empty() && front.len() < 32);
    assert!(front
        .iter()
        .any(|p| p["id"] == answer["best"]["id"] && p["branch"] == answer["best"]["branch"]));
    let series = &answer["series"][0];
    assert_eq!(series["t"].as_array().map(Vec::len), Some(101));
    assert_eq!(series["q"][0].as_array().map(Vec::len), Some(3));
    // Without the flags, neither appears.
    let plain = app.evaluate(&paper()).await.json();
    assert!(plain.get("pareto").is_none() && plain.get("series").is_none());
    // A series for a candidate that does not exist, on a branch not asked for.
    body["branches"] = serde_json::json!(["positive"]);
    body["series"] = serde_json::json!([{ "id": "99", "branch": "negative" }]);
    let reply = app.evaluate(&body).await;
    assert_eq!(reply.status, 422);
    assert_eq!(reply.pointers(), vec!["/series/0/id", "/series/0/branch"]);
    let mut pairs = paper();
    pairs["pareto"] = true.into();
    let ranked = app.pairs(&pairs).await.json();
    assert!(ranked["pareto"].as_array().is_some_and(|f| !f.is_empty()));
}

#[tokio::test]
async fn nothing_feasible_is_a_200_with_every_reason_over_http() {
    // y = 10 m: out of reach of both 1.8 m arms from the first sample on.
    let app = TestApp::new();
    let mut body = paper();
    body["trajectory"]["y"] = serde_json::json!({ "constant": 10.0 });
    let reply = app.evaluate(&body).await;
    assert_eq!(reply.status, 200);
    let answer = reply.json();
    assert!(answer["best"].is_null() && answer["recommended_branch"].is_null());
    for r in answer["results"].as_array().expect("results") {
        for b in ["positive", "negative"] {
            assert_eq!(r["branches"][b]["reason"], "unreachable");
            assert_eq!(r["branches"][b]["at"], 0.0);
        }
    }
    let reply = app.pairs(&body).await;
    assert_eq!(reply.status, 200);
    let ranking = reply.json();
    assert_eq!(ranking["evaluated"], 960);
    assert_eq!(ranking["feasible"], 0);
    assert_eq!(ranking["ranking"], serde_json::json!([]));
    // Each arm configuration once: 2 arms × 16 candidates × 2 branches.
    assert_eq!(ranking["infeasible"].as_array().map(Vec::len), Some(64));
}
