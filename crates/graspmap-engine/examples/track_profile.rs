//! The planar track alone on one thread, for a profiler (callgrind counts
//! instructions repeatably on a shared machine): the `track` benchmark's
//! work (the paper's 16 candidates on both branches of arm A, T = 1,001
//! samples each, 32,032 arm-samples a round) for ROUNDS rounds by PATH,
//! `fast` (`follow`, the default) or `reference` (`follow_reference`).
//!
//! usage: cargo run --release -p graspmap-engine --example track_profile [ROUNDS] [PATH]
//!        valgrind --tool=callgrind target/release/examples/track_profile 3

#[path = "../benches/common/mod.rs"]
#[expect(
    dead_code,
    reason = "the example takes the paper's points, not the grid"
)]
mod common;

use std::time::Instant;

use graspmap_engine::mag::Plan;
use graspmap_engine::model::Dexterity;
use graspmap_engine::track::{follow, follow_reference};

fn main() {
    let mut args = std::env::args().skip(1);
    let rounds: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(10);
    let follow = match args.next().as_deref() {
        None | Some("fast") => follow,
        Some("reference") => follow_reference,
        Some(other) => panic!("PATH is fast or reference, not {other}"),
    };
    let sc = common::paper(&common::points(16), 1001, Dexterity::Contact, false);
    let plan = Plan::new(&sc, &[0]);
    let weights = sc.trajectory().trapezoid_weights();
    let samples = plan.samples();
    let configs: Vec<_> = (0..plan.len()).map(|i| plan.config(i)).collect();
    let start = Instant::now();
    let mut feasible = 0;
    for _ in 0..rounds {
        for cfg in &configs {
            feasible +=
                std::hint::black_box(follow(cfg, samples, &weights, false)).is_ok() as usize;
        }
    }
    let elapsed = start.elapsed().as_secs_f64();
    let arm_samples = rounds * configs.len() * samples.len();
    println!(
        "{arm_samples} arm-samples ({feasible} feasible tracks) in {elapsed:.4} s: {:.1} ns each",
        1e9 * elapsed / arm_samples as f64
    );
}
