//! Actuator limits against closed forms: the object turns about its CoM,
//! which sits on the arm's wrist (joint 3), and is held at a contact one
//! `L3` away on link 3's axis. The wrist point then stays put, so joints 1
//! and 2 are still (`theta1 = 0`, `theta2 = pi/2` on the negative branch)
//! and joint 3 turns with the object: `thetadot3 = psidot`,
//! `thetaddot3 = psiddot`. Link 3 and the object's share turn about a fixed
//! axis through the share's CoM, so
//! `tau3 = (I3 + m3 r3² + Izz/n) psiddot + m3 g r3 cos psi` (the absolute
//! angle of link 3 is `psi`; the share's mass sits on the axis).

use std::f64::consts::FRAC_PI_2;

use nalgebra::Vector2;

use super::*;
use crate::model::{Axis, JointLimit, Link, Trajectory};
use crate::testing::{limit, link, trajectory};

const G: f64 = 9.81;
/// `(L, m, r, I)` of the three links.
const LINKS: [(f64, f64, f64, f64); 3] = [
    (1.0, 2.0, 0.5, 0.1),
    (0.5, 1.0, 0.25, 0.05),
    (0.25, 0.5, 0.125, 0.01),
];
const OBJECT_MASS: f64 = 1.0;
const OBJECT_IZZ: f64 = 0.2;

/// The object's moment about joint 3 shared by `n` arms, with link 3's.
fn inertia_about_wrist(n: f64) -> f64 {
    let (_, m3, r3, i3) = LINKS[2];
    i3 + m3 * r3 * r3 + OBJECT_IZZ / n
}

/// Joint 3's torque by the closed form of the module's doc.
fn tau3(psi: f64, psiddot: f64, n: f64) -> f64 {
    let (_, m3, r3, _) = LINKS[2];
    inertia_about_wrist(n) * psiddot + m3 * G * r3 * psi.cos()
}

/// `psi, psidot, psiddot` of the rest-to-rest turn from 0 to 1 rad over 1 s.
fn turn(t: f64) -> (f64, f64, f64) {
    (
        10.0 * t.powi(3) - 15.0 * t.powi(4) + 6.0 * t.powi(5),
        30.0 * t * t - 60.0 * t.powi(3) + 30.0 * t.powi(4),
        60.0 * t - 180.0 * t * t + 120.0 * t.powi(3),
    )
}

const SAMPLES: usize = 21;

fn time(k: usize) -> f64 {
    k as f64 / (SAMPLES - 1) as f64
}

/// The object's CoM on the wrist point (1, 0.5) m, turning by `psi`.
fn task(psi: Axis) -> Trajectory {
    trajectory(
        0.0,
        1.0,
        SAMPLES,
        [Axis::Constant(1.0), Axis::Constant(0.5), psi],
    )
}

fn rest_to_rest() -> Trajectory {
    task(Axis::RestToRest { from: 0.0, to: 1.0 })
}

/// The arm with joint 3's limits (rad/s, N·m) and these joint limits.
fn arm(velocity3: Option<f64>, torque3: Option<f64>, joints: Option<Vec<JointLimit>>) -> Arm {
    let mut links: Vec<Link> = LINKS.iter().map(|&(l, m, r, i)| link(l, m, r, i)).collect();
    links[2].velocity_limit = velocity3;
    links[2].torque_limit = torque3;
    crate::testing::arm(Vector2::zeros(), 0.0, links, joints)
}

fn object() -> Object {
    Object::new(crate::model::ObjectSpec {
        mass: OBJECT_MASS,
        ixx: 0.0,
        iyy: 0.0,
        izz: OBJECT_IZZ,
        outline: None,
        holes: vec![],
    })
    .expect("a valid object")
}

/// The configuration of the module's doc: the contact one `L3` from the
/// object's CoM, the negative branch, the object shared by `arms_sharing`.
fn config<'a>(
    arm: &'a Arm,
    object: &'a Object,
    arms_sharing: usize,
    limits: LimitChecks,
) -> ArmConfig<'a> {
    ArmConfig::new(ArmConfigSpec {
        arm,
        p_contact_obj: Vector2::new(LINKS[2].0, 0.0),
        branch: Branch::Negative,
        object,
        arms_sharing,
        gravity: Vector2::new(0.0, -G),
        power: Power::Net,
        limits,
    })
}

fn run(
    arm: &Arm,
    traj: &Trajectory,
    arms_sharing: usize,
    limits: LimitChecks,
) -> Result<Track, Infeasible> {
    let o = object();
    let cfg = config(arm, &o, arms_sharing, limits);
    follow(&cfg, &traj.all_samples(), &traj.trapezoid_weights(), false)
}

/// Every sample's state, unchecked.
fn states(traj: &Trajectory, arms_sharing: usize) -> Vec<SampleState> {
    let (a, o) = (arm(None, None, None), object());
    let cfg = config(&a, &o, arms_sharing, LimitChecks::ALL);
    traj.all_samples()
        .iter()
        .map(|s| cfg.state(s).expect("feasible without limits"))
        .collect()
}

fn fails(reason: Reason, at: f64) -> Result<(), Infeasible> {
    Err(Infeasible { reason, at })
}

fn outcome(r: Result<Track, Infeasible>) -> Result<(), Infeasible> {
    r.map(|_| ())
}

#[test]
fn the_engine_follows_the_closed_form_of_the_turning_wrist() {
    for n in [1, 2] {
        for (k, st) in states(&rest_to_rest(), n).iter().enumerate() {
            let (psi, psidot, psiddot) = turn(time(k));
            assert!(st.q[0].abs() < 1e-12 && (st.q[1] - FRAC_PI_2).abs() < 1e-12);
            assert!((st.q[2] - (psi - FRAC_PI_2)).abs() < 1e-12, "q3 at {k}");
            assert!(st.qdot[0].abs() < 1e-12 && st.qdot[1].abs() < 1e-12);
            assert!((st.qdot[2] - psidot).abs() < 1e-12, "qdot3 at {k}");
            assert!((st.qddot[2] - psiddot).abs() < 1e-11, "qddot3 at {k}");
            let expected = tau3(psi, psiddot, n as f64);
            assert!((st.tau[2] - expected).abs() < 1e-12, "tau3 at {k}, n = {n}");
        }
    }
}

#[test]
fn a_joint_at_its_velocity_limit_passes_and_one_just_above_fails_at_its_sample() {
    let traj = rest_to_rest();
    // The peak rate of the rest-to-rest turn is 1.875 rad/s at t = 0.5 s
    // (sample 10); its neighbours are below 1.84 rad/s.
    let peak = turn(0.5).1;
    assert_eq!(peak, 1.875);
    assert!(turn(time(9)).1 < 1.84 && turn(time(11)).1 < 1.84);
    let with = |v: f64| run(&arm(Some(v), None, None), &traj, 1, LimitChecks::ALL);
    let above = with(peak * (1.0 + 1e-9)).expect("within its limit");
    let ratio = above.peaks.velocity.expect("joint 3 is limited");
    assert!((ratio - 1.0 / (1.0 + 1e-9)).abs() < 1e-12, "{ratio}");
    assert_eq!(above.peaks.torque, None);
    assert_eq!(
        outcome(with(peak * (1.0 - 1e-9))),
        fails(Reason::VelocityLimit, 0.5)
    );
    // Exactly at the limit: the limit is the rate the engine computes at
    // that sample (the closed form's within 1e-12, as checked above).
    let exact = states(&traj, 1)[10].qdot[2];
    let at_limit = with(exact).expect("a joint at its limit passes");
    assert_eq!(at_limit.peaks.velocity, Some(1.0));
    assert_eq!(
        outcome(with(exact.next_down())),
        fails(Reason::VelocityLimit, 0.5)
    );
    // A lower limit fails at the first sample whose closed-form rate exceeds it.
    let first = (0..SAMPLES).find(|&k| turn(time(k)).1 > 1.5).expect("some");
    assert_eq!(first, 7);
    assert_eq!(outcome(with(1.5)), fails(Reason::VelocityLimit, time(7)));
}

#[test]
fn a_joint_at_its_torque_limit_passes_and_one_just_above_fails_at_its_sample() {
    let traj = rest_to_rest();
    let hand: Vec<f64> = (0..SAMPLES)
        .map(|k| {
            let (psi, _, psiddot) = turn(time(k));
            tau3(psi, psiddot, 1.0).abs()
        })
        .collect();
    let (top, peak) = hand
        .iter()
        .copied()
        .enumerate()
        .fold((0, 0.0), |a, (k, v)| if v > a.1 { (k, v) } else { a });
    let runner_up = hand
        .iter()
        .enumerate()
        .filter(|(k, _)| *k != top)
        .map(|(_, v)| *v)
        .fold(0.0, f64::max);
    assert!(runner_up < peak * (1.0 - 1e-6), "a clear peak");
    let with = |t: f64| run(&arm(None, Some(t), None), &traj, 1, LimitChecks::ALL);
    let ok = with(peak * (1.0 + 1e-9)).expect("within its limit");
    let ratio = ok.peaks.torque.expect("joint 3 is limited");
    assert!((ratio - 1.0 / (1.0 + 1e-9)).abs() < 1e-11, "{ratio}");
    assert_eq!(
        outcome(with(peak * (1.0 - 1e-9))),
        fails(Reason::TorqueLimit, time(top))
    );
    let exact = states(&traj, 1)[top].tau[2].abs();
    assert_eq!(with(exact).expect("at its limit").peaks.torque, Some(1.0));
    assert_eq!(
        outcome(with(exact.next_down())),
        fails(Reason::TorqueLimit, time(top))
    );
    // 0.9 N·m: the first sample above it.
    let first = hand.iter().position(|&v| v > 0.9).expect("some");
    assert_eq!(outcome(with(0.9)), fails(Reason::TorqueLimit, time(first)));
}

#[test]
fn a_torque_limit_can_fail_an_arm_alone_and_pass_it_as_one_of_a_pair() {
    // With the object shared by two arms, joint 3 carries Izz/2.
    let traj = rest_to_rest();
    let peak = |n: f64| {
        (0..SAMPLES)
            .map(|k| {
                let (psi, _, psiddot) = turn(time(k));
                tau3(psi, psiddot, n).abs()
            })
            .fold(0.0, f64::max)
    };
    let (alone, pair) = (peak(1.0), peak(2.0));
    assert!(pair < alone * 0.9, "{pair} vs {alone}");
    let limited = arm(None, Some(0.5 * (alone + pair)), None);
    assert_eq!(
        outcome(run(&limited, &traj, 1, LimitChecks::ALL)).map_err(|e| e.reason),
        Err(Reason::TorqueLimit)
    );
    let shared = run(&limited, &traj, 2, LimitChecks::ALL).expect("within as one of two");
    let ratio = shared.peaks.torque.expect("limited");
    assert!((ratio - pair / (0.5 * (alone + pair))).abs() < 1e-12);
}

#[test]
fn the_earliest_failing_sample_decides_whatever_the_reason() {
    // The torque peaks early (psiddot is largest near t = 0.21 s), the rate
    // at mid-task: with both limited, the torque's first sample wins.
    let traj = rest_to_rest();
    let first_torque = (0..SAMPLES)
        .find(|&k| {
            let (psi, _, psiddot) = turn(time(k));
            tau3(psi, psiddot, 1.0).abs() > 0.9
        })
        .expect("some");
    let first_rate = (0..SAMPLES).find(|&k| turn(time(k)).1 > 1.5).expect("some");
    assert!(first_torque < first_rate);
    let both = arm(Some(1.5), Some(0.9), None);
    assert_eq!(
        outcome(run(&both, &traj, 1, LimitChecks::ALL)),
        fails(Reason::TorqueLimit, time(first_torque))
    );
}

/// The object turning at a constant 1 rad/s: `thetadot3 = 1`,
/// `tau3 = m3 g r3 cos psi`, `theta3 = psi - pi/2`.
fn steady() -> Trajectory {
    task(Axis::Quintic([0.0, 1.0, 0.0, 0.0, 0.0, 0.0]))
}

/// Joint 3 outside `[-1, 1]` rad, faster than 0.5 rad/s and above 0.3 N·m
/// from the first sample on (`theta3(0) = -pi/2`, `thetadot3 = 1`,
/// `tau3(0) = 0.613125` N·m).
fn over_everything() -> Arm {
    let free = limit(-std::f64::consts::PI, std::f64::consts::PI);
    arm(
        Some(0.5),
        Some(0.3),
        Some(vec![free, free, limit(-1.0, 1.0)]),
    )
}

#[test]
fn at_one_sample_joint_limit_comes_before_velocity_limit_before_torque_limit() {
    let (a, traj) = (over_everything(), steady());
    let checks = |position, velocity, torque| LimitChecks {
        position,
        velocity,
        torque,
    };
    // (position, velocity, torque) switched on, and the reason at t0.
    let cases = [
        (checks(true, true, true), Reason::JointLimit),
        (checks(false, true, true), Reason::VelocityLimit),
        (checks(false, false, true), Reason::TorqueLimit),
        (checks(true, false, false), Reason::JointLimit),
        (checks(false, true, false), Reason::VelocityLimit),
    ];
    for (on, reason) in cases {
        assert_eq!(outcome(run(&a, &traj, 1, on)), fails(reason, 0.0), "{on:?}");
    }
}

#[test]
fn switched_off_checks_pass_and_the_peaks_are_reported_above_one() {
    let (a, traj) = (over_everything(), steady());
    let off = LimitChecks {
        position: false,
        velocity: false,
        torque: false,
    };
    let track = run(&a, &traj, 1, off).expect("nothing is checked");
    // thetadot3 = 1 rad/s throughout against 0.5 rad/s.
    let v = track.peaks.velocity.expect("limited");
    assert!((v - 2.0).abs() < 1e-12, "{v}");
    // |tau3| = m3 g r3 |cos psi| is largest at psi = 0 (t0) on [0, 1] rad.
    let (_, m3, r3, _) = LINKS[2];
    let t = track.peaks.torque.expect("limited");
    assert!((t - m3 * G * r3 / 0.3).abs() < 1e-12, "{t}");
    // An arm without actuator limits has no peaks, whatever is checked.
    let free = run(&arm(None, None, None), &traj, 1, LimitChecks::ALL).expect("feasible");
    assert_eq!(free.peaks, Peaks::default());
}
