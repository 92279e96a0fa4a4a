//! Engine benchmarks (divan): the one-arm evaluation and the pair sweep on
//! the paper's set-up with k candidates drawn (seeded) uniformly inside the
//! object, at T = 101 and 1,001 samples, on a pool of both cores.
//!
//! `cargo bench --bench sweeps` prints the figures; docs/performance.md records them
//! with the feasible counts this prints first.

use std::sync::atomic::AtomicBool;
use std::sync::OnceLock;

use graspmap::service::scenario::{parse_json, Limits, PairsRequest, PairsWork};
use graspmap::service::work;
use graspmap_engine::compute::Pool;
use graspmap_engine::geometry::contains;
use nalgebra::Vector2;

const PAPER: &str = include_str!("../examples/paper.json");

fn main() {
    for (k, t) in [(16, 101), (1000, 101), (1000, 1001)] {
        let w = work(k, t);
        let ev = work::evaluate(pool(), &w.scenario, 0);
        let f = ev.branch_summary.positive.map_or(0, |s| s.feasible)
            + ev.branch_summary.negative.map_or(0, |s| s.feasible);
        println!(
            "one arm, k = {k}, T = {t}: {f} of {} arm configurations feasible",
            2 * k
        );
    }
    for (k, t) in [(16, 101), (200, 101), (1000, 101), (1000, 1001)] {
        let w = work(k, t);
        let r = work::rank(
            pool(),
            &w.scenario,
            &w.arms,
            20,
            &AtomicBool::new(false),
            &|_| {},
        )
        .expect("runs");
        println!(
            "pairs, k = {k}, T = {t}: {} of {} configurations feasible",
            r.feasible, r.evaluated
        );
    }
    println!("threads: {}", pool().threads());
    divan::main();
}

fn pool() -> &'static Pool {
    static POOL: OnceLock<Pool> = OnceLock::new();
    POOL.get_or_init(|| Pool::new(0).expect("pool"))
}

/// A small deterministic generator (SplitMix64) for the candidates.
fn uniform(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
}

/// The paper's scenario with `k` candidates drawn uniformly inside its
/// outline (seed 1) — or the paper's own 16 for k = 16 — and `t` samples.
fn work(k: usize, t: usize) -> PairsWork {
    let mut v: serde_json::Value = serde_json::from_str(PAPER).expect("json");
    v["trajectory"]["samples"] = t.into();
    if k != 16 {
        let outline: Vec<Vector2<f64>> = v["object"]["outline"]
            .as_array()
            .expect("outline")
            .iter()
            .map(|p| Vector2::new(p[0].as_f64().expect("x"), p[1].as_f64().expect("y")))
            .collect();
        let mut seed = 1u64;
        let mut pts = vec![];
        while pts.len() < k {
            let p = Vector2::new(
                -0.44 + 0.75 * uniform(&mut seed),
                -0.18 + 0.40 * uniform(&mut seed),
            );
            if contains(&outline, p) {
                pts.push(serde_json::json!({ "point": [p.x, p.y] }));
            }
        }
        v["candidates"] = pts.into();
    }
    let req: PairsRequest =
        parse_json(v.to_string().as_bytes()).unwrap_or_else(|_| panic!("parses"));
    req.validate(&Limits::default(), 100).expect("valid")
}

#[divan::bench(args = [(16, 101), (16, 1001), (1000, 101), (1000, 1001)], sample_count = 10, sample_size = 1)]
fn one_arm(bencher: divan::Bencher, (k, t): (usize, usize)) {
    let w = work(k, t);
    bencher.bench(|| work::evaluate(pool(), &w.scenario, 0));
}

#[divan::bench(args = [(16, 101), (16, 1001), (200, 101), (200, 1001), (1000, 101), (1000, 1001)], sample_count = 5, sample_size = 1)]
fn pairs(bencher: divan::Bencher, (k, t): (usize, usize)) {
    let w = work(k, t);
    let stop = AtomicBool::new(false);
    bencher.bench(|| work::rank(pool(), &w.scenario, &w.arms, 20, &stop, &|_| {}).expect("runs"));
}

/// The pair sweep keeping the Pareto front of every feasible configuration
/// as well (about 4 million for k = 1,000).
#[divan::bench(args = [(200, 101), (1000, 101)], sample_count = 5, sample_size = 1)]
fn pairs_with_pareto(bencher: divan::Bencher, (k, t): (usize, usize)) {
    let w = work(k, t);
    let stop = AtomicBool::new(false);
    bencher.bench(|| {
        work::rank_with(pool(), &w.scenario, &w.arms, 20, true, &stop, &|_| {}).expect("runs")
    });
}
