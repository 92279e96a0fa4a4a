//! The engine's own rate for the paper's one-arm evaluation, without HTTP:
//! two callers keep the CPU pool (one thread per core) busy for a few
//! seconds, each running what `POST /v1/evaluate` runs on the pool — parse,
//! validate, evaluate, serialise — and, separately, the evaluation alone.
//! The load check (scripts/load.sh) compares the HTTP rate with this one.
//!
//! usage: cargo run --release --example engine_rate [SECONDS]

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use graspmap::service::scenario::{parse_json, EvaluateRequest, Limits};
use graspmap::service::work;
use graspmap_engine::compute::Pool;

const PAPER: &str = include_str!("paper.json");

/// Runs `job` from two callers until `seconds` have passed; evaluations/s.
fn rate(seconds: f64, job: &(dyn Fn() + Sync)) -> f64 {
    let done = AtomicU64::new(0);
    let start = Instant::now();
    let until = start + Duration::from_secs_f64(seconds);
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| {
                while Instant::now() < until {
                    job();
                    done.fetch_add(1, Ordering::Relaxed);
                }
            });
        }
    });
    done.load(Ordering::Relaxed) as f64 / start.elapsed().as_secs_f64()
}

fn main() {
    let seconds: f64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(3.0);
    let pool = Pool::new(0).expect("a CPU pool");
    let limits = Limits::default();
    let request: EvaluateRequest = parse_json(PAPER.as_bytes()).expect("the example parses");
    let valid = request.validate(&limits).expect("the example is valid");
    let whole = rate(seconds, &|| {
        let request: EvaluateRequest = parse_json(PAPER.as_bytes()).expect("parses");
        let valid = request.validate(&limits).expect("valid");
        let body = serde_json::to_vec(&work::evaluate(&pool, &valid.scenario, valid.arm))
            .expect("serialises");
        std::hint::black_box(body);
    });
    let engine = rate(seconds, &|| {
        std::hint::black_box(work::evaluate(&pool, &valid.scenario, valid.arm));
    });
    println!("threads: {}", pool.threads());
    println!("parse + validate + evaluate + serialise: {whole:.0} /s");
    println!("evaluate alone: {engine:.0} /s");
}
