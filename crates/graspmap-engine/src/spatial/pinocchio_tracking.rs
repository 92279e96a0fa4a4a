//! The engine's tracking against one written with Pinocchio, an independent
//! library: `pinocchio_tracking_data.rs` holds every sample of a UR5
//! carrying half a box along a lifting, sliding, rolling, pitching and
//! turning task (joint positions, rates, accelerations, torques and
//! `det J`), printed by `scripts/pinocchio_tracking.py`, which builds the
//! arm from its URDF with Pinocchio's parser and writes the object's motion,
//! the Newton tracking from the predictor, the rates, the accelerations and
//! the torques from the model's formulas on Pinocchio's kinematics and
//! Newton–Euler. Here the solution at t0 is the engine's own IK's.

use std::f64::consts::{PI, TAU};
use std::sync::atomic::AtomicBool;

use nalgebra::{Matrix3, Vector3};

use super::chain::Chain;
use super::fixtures;
use super::ik::{Solutions, Solver};
use super::inertia::Inertia;
use super::kinematics::Joints;
use super::motion::Trajectory;
use super::pinocchio_tracking_data::{
    ARMS, CONTACT, GRAVITY, OBJECT_MASS, OBJECT_TENSOR, SAMPLES, SAMPLES_OF_PINOCCHIO, T0, TF,
    TOOL, WORLD_FROM_BASE,
};
use super::track::{follow, AngularRates, ArmConfig, LimitChecks, SampleState};
use crate::model::{Axis, Power};

/// One sample of Pinocchio's track.
pub struct TrackSample {
    pub t: f64,
    pub q: [f64; 6],
    pub qdot: [f64; 6],
    pub qddot: [f64; 6],
    pub tau: [f64; 6],
    pub det_jacobian: f64,
}

/// The script's task: x, y, z, roll, pitch, yaw.
fn task() -> Trajectory {
    Trajectory {
        t0: T0,
        tf: TF,
        samples: SAMPLES,
        axes: [
            Axis::RestToRest {
                from: 0.0,
                to: 0.04,
            },
            Axis::RestToRest {
                from: -0.05,
                to: 0.05,
            },
            Axis::RestToRest { from: 0.2, to: 0.3 },
            Axis::Quintic([0.0, 0.08, -0.02, 0.0, 0.0, 0.0]),
            Axis::Quintic([0.05, -0.06, 0.01, 0.0, 0.0, 0.0]),
            Axis::RestToRest { from: 0.0, to: 0.3 },
        ],
    }
}

/// `a − b` reduced into `[−π, π)`.
fn angle_between(a: f64, b: f64) -> f64 {
    (a - b + PI).rem_euclid(TAU) - PI
}

#[test]
fn a_tracked_ur5_equals_pinocchios_track_at_every_sample() {
    let mut spec = fixtures::ur5();
    spec.world_from_base = fixtures::pose(WORLD_FROM_BASE.0, WORLD_FROM_BASE.1);
    spec.tip_from_tool = fixtures::pose(TOOL.0, TOOL.1);
    let chain = Chain::new(&spec).expect("a valid fixture");
    let contact = fixtures::pose(CONTACT.0, CONTACT.1);
    let contact = nalgebra::IsometryMatrix3::from_parts(
        contact.translation,
        contact.rotation.to_rotation_matrix(),
    );
    let object = Inertia::new(
        OBJECT_MASS,
        Vector3::zeros(),
        Matrix3::from_row_slice(&OBJECT_TENSOR.concat()),
    )
    .expect("a valid object");
    let cfg = ArmConfig::new(
        &chain,
        contact,
        &object,
        ARMS,
        Vector3::from(GRAVITY),
        Power::Net,
        AngularRates::Velocity,
        LimitChecks {
            position: false,
            velocity: false,
            torque: false,
        },
    );
    let traj = task();
    let samples = traj.all_samples();
    let target = samples[0].contact(&contact).target;
    let Solutions::Found(solutions) = Solver::new(&chain)
        .solve(&target, &[], &AtomicBool::new(false))
        .expect("not stopped")
    else {
        panic!("reachable")
    };
    // The engine's IK lists Pinocchio's solution at t0 (angles modulo 2π).
    let first = Joints::from(SAMPLES_OF_PINOCCHIO[0].q);
    let solution = solutions
        .iter()
        .find(|s| (0..6).all(|j| angle_between(s.q0[j], first[j]).abs() < 1e-9))
        .expect("Pinocchio's solution among the engine's");
    let mut states: Vec<SampleState> = vec![];
    let track = follow(
        &cfg,
        solution,
        &samples,
        &traj.trapezoid_weights(),
        true,
        |s| states.push(*s),
    )
    .expect("feasible");
    assert_eq!(states.len(), SAMPLES_OF_PINOCCHIO.len());
    let close = |what: &str, k: usize, got: &Joints, want: &[f64; 6], tol: f64| {
        for j in 0..6 {
            let scale = want.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
            assert!(
                (got[j] - want[j]).abs() < tol * scale,
                "{what}[{j}] at sample {k}: {} vs Pinocchio's {}",
                got[j],
                want[j]
            );
        }
    };
    for (k, (s, p)) in states.iter().zip(SAMPLES_OF_PINOCCHIO).enumerate() {
        assert!((samples[k].t - p.t).abs() < 1e-15);
        let q = Joints::from_fn(|j, _| first[j] + angle_between(s.q[j], first[j]));
        // Both stop Newton at 1e-11 m and rad: positions agree to about that.
        close("q", k, &q, &p.q, 1e-9);
        close("qdot", k, &s.qdot, &p.qdot, 1e-8);
        close("qddot", k, &s.qddot, &p.qddot, 1e-7);
        close("tau", k, &s.tau, &p.tau, 1e-8);
        assert!(
            (s.det_jacobian - p.det_jacobian).abs() < 1e-9 * p.det_jacobian.abs(),
            "det J at sample {k}"
        );
        // The track's D is det(J)² and its power |qdotᵀ tau| (net).
        let d = track.dexterity.series.as_ref().expect("kept")[k];
        assert!((d / (p.det_jacobian * p.det_jacobian) - 1.0).abs() < 1e-8);
        let power: f64 = (0..6).map(|j| p.qdot[j] * p.tau[j]).sum::<f64>().abs();
        let got = track.power.series.as_ref().expect("kept")[k];
        assert!(
            (got - power).abs() < 1e-7 * power.max(1e-3),
            "P at {k}: {got} vs {power}"
        );
    }
}
