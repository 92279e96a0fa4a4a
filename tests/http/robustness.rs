//! No input makes the service panic, hang or answer 500: random bytes, and
//! the hostile bodies of `tests/service/hostile/gen.rs` (arbitrary JSON inside the
//! paper's scenario, extreme numbers, deep nesting, repeated keys, unicode)
//! sent to every endpoint that reads a body get 200/202 with finite terms,
//! or a 4xx problem whose pointers name fields of the request. The same
//! bodies run many more times in process in `tests/service/hostile`.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use serde_json::Value;

use crate::hostile::{as_job, check_answer, check_errors, edited, replacement, span_of, PAPER};
use crate::support::{Reply, TestApp};
use graspmap::jobs::JobSettings;

/// Checks one answer to `request`: a status the contract allows, and the
/// body that goes with it.
fn check(request: &[u8], reply: &Reply) -> Result<(), TestCaseError> {
    let status = reply.status.as_u16();
    prop_assert!(
        [200, 202, 400, 413, 422].contains(&status),
        "status {} for {:?}",
        status,
        reply.body
    );
    match status {
        200 if reply.headers["content-type"] == "application/json" => {
            let request: Value = serde_json::from_slice(request).unwrap_or(Value::Null);
            check_answer(&reply.json(), span_of(&request))?;
        }
        200 => prop_assert!(reply.headers["content-type"]
            .to_str()
            .is_ok_and(|t| t.starts_with("image/"))),
        202 => prop_assert!(reply.json()["id"].is_string()),
        _ => {
            let p = reply.problem();
            let kind = p["type"].as_str().unwrap_or("");
            let body_level = [
                "malformed-json",
                "body-too-large",
                "too-large-for-sync",
                "too-large-for-job",
            ]
            .iter()
            .any(|k| kind.ends_with(k));
            let errors: Vec<(String, String)> = p["errors"]
                .as_array()
                .into_iter()
                .flatten()
                .map(|e| {
                    let text = |f: &str| e[f].as_str().unwrap_or("").to_owned();
                    (text("pointer"), text("detail"))
                })
                .collect();
            check_errors(request, &errors, body_level)?;
        }
    }
    Ok(())
}

fn runtime() -> tokio::runtime::Runtime {
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .expect("a runtime")
}

/// An app whose job queue never fills during the test (its workers are off).
fn app(rt: &tokio::runtime::Runtime) -> TestApp {
    let jobs = JobSettings {
        max_active: u64::MAX,
        ..JobSettings::default()
    };
    rt.block_on(TestApp::with_jobs(jobs, false))
}

#[test]
fn random_bytes_get_400_or_422() {
    let rt = runtime();
    let app = app(&rt);
    let mut runner = TestRunner::new(Config {
        cases: 64,
        ..Config::default()
    });
    let bytes = prop::collection::vec(any::<u8>(), 0..256);
    runner
        .run(&bytes, |bytes| {
            let reply = rt.block_on(app.post_json("/v1/evaluate", bytes.clone()));
            prop_assert!([400, 422].contains(&reply.status.as_u16()));
            check(&bytes, &reply)
        })
        .expect("no failing case");
}

#[test]
fn hostile_scenarios_on_every_endpoint_are_answered_or_named() {
    let rt = runtime();
    let app = app(&rt);
    let paper: Value = serde_json::from_str(PAPER).expect("examples/paper.json is JSON");
    // A fixed seed: the same 160 bodies on every run (the in-process fuzz
    // draws new ones each time).
    let mut runner = TestRunner::new_with_rng(
        Config {
            cases: 160,
            ..Config::default()
        },
        TestRng::deterministic_rng(RngAlgorithm::ChaCha),
    );
    let case = (
        prop::collection::vec((any::<prop::sample::Index>(), replacement()), 1..4),
        0..5usize,
    );
    let answered = std::sync::atomic::AtomicUsize::new(0);
    runner
        .run(&case, |(edits, endpoint)| {
            let scenario = edited(paper.clone(), &edits);
            let (path, body) = match endpoint {
                0 => ("/v1/evaluate", scenario),
                1 => ("/v1/pairs", scenario),
                2 => ("/v1/map", scenario),
                3 => ("/v1/jobs", as_job("pairs", &scenario)),
                _ => ("/v1/jobs", as_job("evaluate", &scenario)),
            };
            let reply = rt.block_on(app.post_json(path, body.clone()));
            if reply.status.is_success() {
                answered.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            }
            check(body.as_bytes(), &reply)
        })
        .expect("no failing case");
    // The edits leave some requests valid, so the engine's answers are checked too.
    let answered = answered.into_inner();
    eprintln!("{answered} of 160 hostile requests answered");
    assert!(answered >= 5, "only {answered} of 160 answered");
}
