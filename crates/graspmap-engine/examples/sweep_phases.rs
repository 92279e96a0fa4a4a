//! The planar pair sweep's two phases timed apart: the preparation
//! (following every arm configuration of both arms along the task, then the
//! participation) and the pair phase (every ordered pair of candidates ×
//! branch combination scored and ranked, the ten best kept), on the
//! benchmarks' scenario (the paper's set-up, K candidates drawn with seed 1,
//! T samples, both branches), on a pool of THREADS threads (0: one per
//! core), the best of REPEATS runs of each. Under callgrind (THREADS 1)
//! it counts the instructions of each phase repeatably.
//!
//! usage: cargo run --release -p graspmap-engine --example sweep_phases [K] [T] [THREADS] [REPEATS]

#[path = "../benches/common/mod.rs"]
#[expect(
    dead_code,
    reason = "the example draws its points, it does not grid them"
)]
mod common;

use std::sync::atomic::AtomicBool;
use std::time::Instant;

use graspmap_engine::compute::Pool;
use graspmap_engine::cooperate::{Partial, Sweep};
use graspmap_engine::model::Dexterity;

fn main() {
    let mut args = std::env::args().skip(1).map(|a| a.parse::<usize>().ok());
    let mut next = |default: usize| args.next().flatten().unwrap_or(default);
    let (k, t, threads, repeats) = (next(1000), next(1001), next(0), next(3));
    let pool = Pool::new(threads).expect("a CPU pool");
    let sc = common::paper(&common::points(k), t, Dexterity::Contact, false);
    let stop = AtomicBool::new(false);
    let (mut prepare, mut pairs) = (f64::INFINITY, f64::INFINITY);
    let mut feasible = 0;
    for _ in 0..repeats.max(1) {
        let start = Instant::now();
        let set = pool.prepare(&sc, &[0, 1]);
        prepare = prepare.min(start.elapsed().as_secs_f64());
        let sweep = Sweep::new(set).expect("countable");
        let start = Instant::now();
        let ranked = pool
            .sweep_into(&sweep, &Partial::new(10), &stop, &|_| {})
            .expect("not stopped");
        pairs = pairs.min(start.elapsed().as_secs_f64());
        feasible = ranked.feasible;
    }
    let arm_samples = 2 * 2 * k * t;
    println!(
        "k = {k}, T = {t}, {} threads: preparation {:.1} ms ({arm_samples} arm-samples, {:.1} ns each per thread), \
         pair phase {:.1} ms ({feasible} feasible configurations), pair phase {:.0} % of the sweep",
        pool.threads(),
        1e3 * prepare,
        1e9 * prepare * pool.threads() as f64 / arm_samples as f64,
        1e3 * pairs,
        100.0 * pairs / (prepare + pairs)
    );
}
