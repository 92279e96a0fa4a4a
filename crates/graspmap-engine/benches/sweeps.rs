//! Planar benchmarks (divan): the one-arm evaluation and the pair sweep on
//! the paper's set-up with k candidates drawn (seeded) uniformly inside the
//! object, at T = 101 and 1,001 samples, and the preparation of the issue-11
//! three-arm job (a 2 cm grid) in both dexterity modes, on a pool of both
//! cores. Scenarios are built with the engine's constructors (`common`).
//!
//! `cargo bench -p graspmap-engine --bench sweeps` prints the figures;
//! docs/performance.md records them with the feasible counts this prints
//! first.

mod common;

use std::sync::atomic::AtomicBool;
use std::sync::OnceLock;

use graspmap_engine::compute::Pool;
use graspmap_engine::cooperate::{Partial, Sweep};
use graspmap_engine::evaluate::{evaluation, Evaluation};
use graspmap_engine::mag::Plan;
use graspmap_engine::model::{Dexterity, Scenario};
use graspmap_engine::track::{follow, follow_reference};

fn main() {
    for (k, t) in [(16, 101), (1000, 101), (1000, 1001)] {
        let ev = one_arm_evaluation(&scenario(k, t));
        let f: usize = ev.branch_summary.iter().map(|s| s.feasible).sum();
        println!(
            "one arm, k = {k}, T = {t}: {f} of {} arm configurations feasible",
            2 * k
        );
    }
    for (k, t) in [(16, 101), (200, 101), (1000, 101), (1000, 1001)] {
        let r = ranking(&scenario(k, t), &[0, 1], Partial::new(20));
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

/// The paper's scenario with `k` candidates and `t` samples.
fn scenario(k: usize, t: usize) -> Scenario {
    common::paper(&common::points(k), t, Dexterity::Contact, false)
}

fn one_arm_evaluation(sc: &Scenario) -> Evaluation {
    evaluation(&pool().prepare(sc, &[0]))
}

/// The whole sweep of `arms`, keeping what `empty` keeps.
fn ranking(sc: &Scenario, arms: &[usize], empty: Partial) -> Partial {
    let stop = AtomicBool::new(false);
    let sweep = Sweep::new(pool().prepare(sc, arms)).expect("countable");
    pool()
        .sweep_into(&sweep, &empty, &stop, &|_| {})
        .expect("not stopped")
}

#[divan::bench(args = [(16, 101), (16, 1001), (1000, 101), (1000, 1001)], sample_count = 10, sample_size = 1)]
fn one_arm(bencher: divan::Bencher, (k, t): (usize, usize)) {
    let sc = scenario(k, t);
    bencher.bench(|| one_arm_evaluation(&sc));
}

#[divan::bench(args = [(16, 101), (16, 1001), (200, 101), (200, 1001), (1000, 101), (1000, 1001)], sample_count = 5, sample_size = 1)]
fn pairs(bencher: divan::Bencher, (k, t): (usize, usize)) {
    let sc = scenario(k, t);
    bencher.bench(|| ranking(&sc, &[0, 1], Partial::new(20)).into_ranking());
}

/// The planar track of one arm-sample per thread (IK, `J`, `Jdot`, rates,
/// accelerations, Newton–Euler, power): the paper's 16 candidates on both
/// branches of arm A, each followed along T = 1,001 samples on this thread,
/// by the fast path (`follow`) and by the straightforward one
/// (`follow_reference`). The counter is arm-samples: divan prints the time
/// per arm-sample beside the median.
#[divan::bench(args = [Track::Fast, Track::Reference], sample_count = 20, sample_size = 1)]
fn track(bencher: divan::Bencher, path: Track) {
    let sc = scenario(16, 1001);
    let plan = Plan::new(&sc, &[0]);
    let weights = sc.trajectory().trapezoid_weights();
    let samples = plan.samples();
    let configs: Vec<_> = (0..plan.len()).map(|i| plan.config(i)).collect();
    let follow = match path {
        Track::Fast => follow,
        Track::Reference => follow_reference,
    };
    bencher
        .counter(divan::counter::ItemsCount::new(
            configs.len() * samples.len(),
        ))
        .bench(|| {
            configs
                .iter()
                .map(|cfg| follow(cfg, samples, &weights, false).is_ok() as usize)
                .sum::<usize>()
        });
}

/// Which path [`track`] measures.
#[derive(Debug, Clone, Copy)]
enum Track {
    Fast,
    Reference,
}

/// The pair sweep keeping the Pareto front of every feasible configuration
/// as well (about 4 million for k = 1,000).
#[divan::bench(args = [(200, 101), (1000, 101)], sample_count = 5, sample_size = 1)]
fn pairs_with_pareto(bencher: divan::Bencher, (k, t): (usize, usize)) {
    let sc = scenario(k, t);
    bencher.bench(|| ranking(&sc, &[0, 1], Partial::with_pareto(20)).into_ranking_and_front());
}

/// The preparation of the three-arm job of issue 11 (the paper's object on
/// a 2 cm grid, T = 101): following every arm configuration, then settling
/// which take part (a matching; in the grasp mode a nearest-first search
/// per arm and candidate).
#[divan::bench(args = [Dexterity::Contact, Dexterity::Grasp], sample_count = 5, sample_size = 1)]
fn three_arm_preparation(bencher: divan::Bencher, dexterity: Dexterity) {
    let sc = common::paper(&common::grid(0.02), 101, dexterity, true);
    bencher.bench(|| pool().prepare(&sc, &[0, 1, 2]));
}
