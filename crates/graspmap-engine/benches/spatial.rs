//! Spatial benchmarks (divan): a UR5 arm configuration followed along a
//! 101-sample task (Newton tracking, rates, accelerations, Newton–Euler
//! torques, power: the cost per arm-sample is the figure divided by 101),
//! and every IK solution at one pose, for a UR5 (closed form), a Panda with
//! joint 7 locked (closed form on the reversed chain) and a general 6R arm
//! (the multi-start search).
//!
//! `cargo bench -p graspmap-engine --bench spatial`; docs/performance.md
//! records the figures.

#![expect(dead_code, reason = "the benchmark takes three of the shared fixtures")]

use std::sync::atomic::AtomicBool;

use graspmap_engine::model::{Axis, Power};
use graspmap_engine::spatial::chain::Chain;
use graspmap_engine::spatial::ik::{Solutions, Solver};
use graspmap_engine::spatial::inertia::Inertia;
use graspmap_engine::spatial::kinematics::{world_from_tool, Joints};
use graspmap_engine::spatial::motion::Trajectory;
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
    let limits = LimitChecks {
        position: true,
        velocity: true,
        torque: true,
    };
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
