//! The rate of what `POST /v1/evaluate` runs on the CPU pool — parse,
//! validate, evaluate, serialise — for the paper's one-arm scenario, without
//! HTTP: two callers keep the pool (one thread per core) busy for a few
//! seconds. The load check (scripts/load.sh) compares the HTTP rate with it
//! and with the engine's alone (`cargo run --release -p graspmap-engine
//! --example engine_rate`).
//!
//! usage: cargo run --release --example request_rate [SECONDS]

#[path = "../crates/graspmap-engine/benches/common/rate.rs"]
mod rate;

use graspmap::service::scenario::{parse_json, EvaluateRequest, Limits};
use graspmap::service::work;
use graspmap_engine::compute::Pool;

const PAPER: &str = include_str!("paper.json");

fn main() {
    let pool = Pool::new(0).expect("a CPU pool");
    let limits = Limits::default();
    let rate = rate::rate(rate::seconds(), &|| {
        let request: EvaluateRequest = parse_json(PAPER.as_bytes()).expect("parses");
        let valid = request.validate(&limits).expect("valid");
        let answer = work::evaluate(&pool, &valid.scenario, valid.arm);
        let body = serde_json::to_vec(&answer).expect("serialises");
        std::hint::black_box(body);
    });
    println!("threads: {}", pool.threads());
    println!("parse + validate + evaluate + serialise: {rate:.0} /s");
}
