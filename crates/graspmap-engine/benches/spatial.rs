//! Spatial benchmarks (divan): a UR5 arm configuration followed along a
//! 101-sample task (Newton tracking, rates, accelerations, Newton–Euler
//! torques, power: the cost per arm-sample is the figure divided by 101),
//! and every IK solution at one pose, for a UR5 (closed form), a Panda with
//! joint 7 locked (closed form on the reversed chain) and a general 6R arm
//! (the multi-start search); and the two-UR5 pair sweep of 100 candidates
//! at T = 101 (every IK solution, each followed, the participation, then
//! 9,900 ordered pairs × up to 64 solution combinations ranked in chunks on
//! a two-thread pool), whole and its ranking alone.
//!
//! `cargo bench -p graspmap-engine --bench spatial`; docs/performance.md
//! records the figures.

#![expect(dead_code, reason = "the benchmark takes three of the shared fixtures")]

use std::sync::atomic::AtomicBool;

use graspmap_engine::compute::Pool;
use graspmap_engine::cooperate::Partial;
use graspmap_engine::model::{Axis, Dexterity, Normalization, Power, Weights};
use graspmap_engine::spatial::chain::Chain;
use graspmap_engine::spatial::ik::{Solutions, Solver};
use graspmap_engine::spatial::inertia::Inertia;
use graspmap_engine::spatial::kinematics::{world_from_tool, Joints};
use graspmap_engine::spatial::motion::Trajectory;
use graspmap_engine::spatial::plan::{SetSpec, SpatialArm};
use graspmap_engine::spatial::sweep::SpatialSweep;
use graspmap_engine::spatial::track::{follow, AngularRates, ArmConfig, LimitChecks};
use nalgebra::{IsometryMatrix3, Matrix3, Rotation3, Translation3, Vector3};

/// The engine's test fixtures (real arms typed from example-robot-data).
#[path = "../src/spatial"]
mod spatial {
    pub use graspmap_engine::spatial::{chain, inertia};
    pub mod fixtures;
    pub mod fixtures_data;
}

const SAMPLES: usize = 101;

fn main() {
    divan::main();
}

fn task() -> Trajectory {
    Trajectory {
        t0: 0.0,
        tf: 2.0,
        samples: SAMPLES,
        axes: [
            Axis::RestToRest {
                from: 0.35,
                to: 0.5,
            },
            Axis::Constant(0.15),
            Axis::RestToRest { from: 0.3, to: 0.4 },
            Axis::Constant(0.0),
            Axis::Constant(0.1),
            Axis::RestToRest { from: 0.0, to: 0.4 },
        ],
    }
}

fn contact() -> IsometryMatrix3<f64> {
    IsometryMatrix3::from_parts(
        Translation3::new(0.05, 0.0, 0.08),
        Rotation3::from_euler_angles(std::f64::consts::PI, 0.0, 0.0),
    )
}

#[divan::bench(sample_count = 200)]
fn ur5_arm_configuration_along_101_samples(bencher: divan::Bencher) {
    let chain = Chain::new(&spatial::fixtures::ur5()).expect("valid");
    let object = Inertia::new(
        2.0,
        Vector3::zeros(),
        Matrix3::from_diagonal(&Vector3::new(0.02, 0.03, 0.04)),
    )
    .expect("valid");
    let limits = LimitChecks::ALL;
    let cfg = ArmConfig::new(
        &chain,
        contact(),
        &object,
        1,
        Vector3::new(0.0, 0.0, -9.81),
        Power::Net,
        AngularRates::Velocity,
        limits,
    );
    let traj = task();
    let samples = traj.all_samples();
    let weights = traj.trapezoid_weights();
    let target = samples[0].contact(&contact()).target;
    let Solutions::Found(sols) = Solver::new(&chain)
        .solve(&target, &[], &AtomicBool::new(false))
        .expect("runs")
    else {
        panic!("reachable")
    };
    let sol = sols
        .into_iter()
        .find(|s| follow(&cfg, s, &samples, &weights, false, |_| ()).is_ok())
        .expect("a feasible solution");
    bencher
        .counter(divan::counter::ItemsCount::new(SAMPLES))
        .bench(|| {
            follow(
                &cfg,
                divan::black_box(&sol),
                &samples,
                &weights,
                false,
                |_| (),
            )
        });
}

fn bench_ik(bencher: divan::Bencher, chain: &Chain, q: Joints) {
    let solver = Solver::new(chain);
    let target = world_from_tool(chain, &q);
    let stop = AtomicBool::new(false);
    bencher.bench(|| solver.solve(divan::black_box(&target), &[], &stop));
}

#[divan::bench]
fn ik_every_solution_ur5(bencher: divan::Bencher) {
    let chain = Chain::new(&spatial::fixtures::ur5()).expect("valid");
    bench_ik(
        bencher,
        &chain,
        Joints::from([0.4, -1.2, 1.5, -1.9, -1.4, 0.7]),
    );
}

#[divan::bench]
fn ik_every_solution_panda(bencher: divan::Bencher) {
    let chain = Chain::new(&spatial::fixtures::panda()).expect("valid");
    bench_ik(
        bencher,
        &chain,
        Joints::from([0.3, -0.4, 0.2, -2.0, 0.5, 1.8]),
    );
}

#[divan::bench(sample_count = 10)]
fn ik_every_solution_general_6r_search(bencher: divan::Bencher) {
    let mut spec = spatial::fixtures::kinova();
    spec.joints[2].parent_from_joint.translation.vector += Vector3::new(0.03, 0.0, 0.02);
    spec.joints[4].parent_from_joint.translation.vector += Vector3::new(0.02, 0.015, 0.0);
    spec.joints[3].axis = Vector3::new(0.1, 0.0, 1.0);
    let chain = Chain::new(&spec).expect("valid");
    bench_ik(
        bencher,
        &chain,
        Joints::from([0.1, 2.0, 1.0, 0.3, 2.0, 0.5]),
    );
}

/// A UR5 at `x` on the world's x axis, facing the origin, its elbow's sign
/// as the branch label.
fn ur5_at(x: f64, yaw: f64) -> SpatialArm {
    let mut spec = spatial::fixtures::ur5();
    spec.world_from_base = spatial::fixtures::pose([x, 0.0, 0.0], [0.0, 0.0, yaw]);
    SpatialArm {
        chain: Chain::new(&spec).expect("valid"),
        branch_joints: vec![2],
        branches: None,
    }
}

/// 100 contacts on a 10 × 10 grid over the top face of a 0.3 m box,
/// approaching downwards.
fn top_face() -> Vec<IsometryMatrix3<f64>> {
    let down = Rotation3::from_euler_angles(std::f64::consts::PI, 0.0, 0.0);
    (0..100)
        .map(|i| {
            let at = |j: usize| -0.15 + (j as f64 + 0.5) * 0.03;
            IsometryMatrix3::from_parts(Translation3::new(at(i / 10), at(i % 10), 0.15), down)
        })
        .collect()
}

fn pair_spec<'a>(
    arms: &'a [&'a SpatialArm],
    candidates: &'a [IsometryMatrix3<f64>],
    traj: &'a Trajectory,
) -> SetSpec<'a> {
    SetSpec {
        arms,
        candidates,
        object: Inertia::new(
            2.0,
            Vector3::zeros(),
            Matrix3::from_diagonal(&Vector3::new(0.03, 0.03, 0.03)),
        )
        .expect("valid"),
        trajectory: traj,
        gravity: Vector3::new(0.0, 0.0, -9.81),
        power: Power::Net,
        angular_rates: AngularRates::Velocity,
        limits: LimitChecks::ALL,
        weights: Weights::EQUAL,
        normalization: Normalization::Global,
        dexterity: Dexterity::Contact,
        length_scale: 1.0,
    }
}

/// The box at the centre between the arms, lifted and turned.
fn pair_task() -> Trajectory {
    Trajectory {
        t0: 0.0,
        tf: 2.0,
        samples: SAMPLES,
        axes: [
            Axis::Constant(0.0),
            Axis::RestToRest {
                from: -0.05,
                to: 0.05,
            },
            Axis::RestToRest { from: 0.2, to: 0.3 },
            Axis::Constant(0.0),
            Axis::Constant(0.0),
            Axis::RestToRest { from: 0.0, to: 0.3 },
        ],
    }
}

/// The ten best rows of the pair sweep, prepared and swept on `pool`.
fn pair_sweep(pool: &Pool, spec: SetSpec) -> Partial {
    let never = AtomicBool::new(false);
    let set = pool
        .prepare_spatial(spec, &never, &|_| ())
        .expect("not stopped");
    let sweep = SpatialSweep::new(set).expect("small");
    pool.sweep_into(&sweep, &Partial::new(10), &never, &|_| ())
        .expect("not stopped")
}

#[divan::bench(sample_count = 10)]
fn ur5_pair_sweep_100_candidates_101_samples(bencher: divan::Bencher) {
    let (a, b) = (ur5_at(-0.6, 0.0), ur5_at(0.6, std::f64::consts::PI));
    let arms = [&a, &b];
    let (cands, traj) = (top_face(), pair_task());
    let pool = Pool::new(2).expect("pool");
    let whole = pair_sweep(&pool, pair_spec(&arms, &cands, &traj));
    eprintln!(
        "pair sweep: {} configurations, {} feasible",
        whole.evaluated, whole.feasible
    );
    bencher.bench(|| pair_sweep(&pool, pair_spec(&arms, &cands, &traj)));
}

#[divan::bench(sample_count = 20)]
fn ur5_pair_sweep_100_candidates_ranking_only(bencher: divan::Bencher) {
    let (a, b) = (ur5_at(-0.6, 0.0), ur5_at(0.6, std::f64::consts::PI));
    let arms = [&a, &b];
    let (cands, traj) = (top_face(), pair_task());
    let pool = Pool::new(2).expect("pool");
    let never = AtomicBool::new(false);
    let set = pool
        .prepare_spatial(pair_spec(&arms, &cands, &traj), &never, &|_| ())
        .expect("not stopped");
    let sweep = SpatialSweep::new(set).expect("small");
    bencher.bench(|| {
        pool.sweep_into(&sweep, &Partial::new(10), &never, &|_| ())
            .expect("not stopped")
    });
}
