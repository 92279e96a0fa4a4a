//! The engine's own rate for the paper's one-arm evaluation, without the
//! service: two callers keep the CPU pool (one thread per core) busy for a
//! few seconds, each preparing and evaluating the paper's scenario (built
//! with the engine's constructors, as a Rust program embedding the engine
//! would). The load check (scripts/load.sh) compares the HTTP rate with it.
//!
//! usage: cargo run --release -p graspmap-engine --example engine_rate [SECONDS]

#[path = "../benches/common/mod.rs"]
#[expect(
    dead_code,
    reason = "the example takes the paper's points, not the grid"
)]
mod common;
#[path = "../benches/common/rate.rs"]
mod rate;

use graspmap_engine::compute::Pool;
use graspmap_engine::evaluate::evaluation;
use graspmap_engine::model::Dexterity;

fn main() {
    let pool = Pool::new(0).expect("a CPU pool");
    let scenario = common::paper(&common::points(16), 101, Dexterity::Contact, false);
    let rate = rate::rate(rate::seconds(), &|| {
        std::hint::black_box(evaluation(&pool.prepare(&scenario, &[0])));
    });
    println!("threads: {}", pool.threads());
    println!("evaluate alone: {rate:.0} /s");
}
