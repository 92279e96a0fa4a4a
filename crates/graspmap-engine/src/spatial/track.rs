//! One spatial arm configuration (arm, candidate, solution) along the task:
//! Newton tracking from the solution's representative, the reasons a sample
//! fails (in the order unreachable, singular, joint_limit, velocity_limit,
//! torque_limit; the earliest failing sample decides), joint rates and
//! accelerations, torques, `det(J)²`, power and the actuator peaks.
//!
//! Frames and units: the world frame; joints rad (m), rates rad/s (m/s),
//! accelerations rad/s² (m/s²), torques N·m (N), power W.

use nalgebra::{IsometryMatrix3, Vector3};

use super::chain::{Chain, Motion, ACTIVE_JOINTS};
use super::dynamics::{inverse_dynamics, power};
use super::ik::{is_singular, newton, Solution, LIMIT_TOLERANCE};
use super::inertia::Inertia;
use super::kinematics::{drift_of, jacobian_of, Joints};
use super::motion::Sample;
pub use crate::model::LimitChecks;
use crate::model::Power;
use crate::track::{exceeds, peak_ratio, Infeasible, Peaks, Reason, Track, TrackSums};

/// A tracked joint may move at most this far from the predictor in one
/// sample (rad, or m) before tracking counts as lost.
pub const MAX_JUMP: f64 = 0.5;

/// Under the Euler-rate reading a sample with `|cos pitch|` below this is
/// singular for every configuration.
pub const EULER_SINGULAR_COS: f64 = 1e-6;

/// How the object's angular rates enter `G` and `D`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AngularRates {
    /// The angular velocity `omega` (default).
    Velocity,
    /// The Euler-angle rates `etadot` (the paper's eq. 1 literally).
    Euler,
}

/// What one arm configuration needs that does not change along the task.
#[derive(Debug, Clone)]
pub struct ArmConfig<'c> {
    /// The arm's folded chain.
    pub chain: &'c Chain,
    /// The contact frame in the object frame (the tool coincides with it).
    pub object_from_contact: IsometryMatrix3<f64>,
    /// The chain's bodies with this arm's share of the object on the tip.
    pub bodies: [Inertia; ACTIVE_JOINTS],
    /// World frame, m/s².
    pub gravity: Vector3<f64>,
    /// How the power is summed over the joints.
    pub power: Power,
    /// How the object's angular rates enter `G` and `D`.
    pub angular_rates: AngularRates,
    /// Which limit checks run.
    pub limits: LimitChecks,
}

impl<'c> ArmConfig<'c> {
    /// The configuration of `chain` grasping at `object_from_contact`,
    /// carrying `object` (its inertia about its CoM in the object frame)
    /// divided among `arms` arms.
    #[expect(
        clippy::too_many_arguments,
        reason = "the fields of the configuration, each of its own type"
    )]
    pub fn new(
        chain: &'c Chain,
        object_from_contact: IsometryMatrix3<f64>,
        object: &Inertia,
        arms: usize,
        gravity: Vector3<f64>,
        power: Power,
        angular_rates: AngularRates,
        limits: LimitChecks,
    ) -> Self {
        // tip_from_object = tip_from_tool · (object_from_contact)⁻¹, and the
        // tool frame is last_from_tool in the last active frame.
        let last_from_object = chain.last_from_tool() * object_from_contact.inverse();
        let share = object.share(arms).transformed(&last_from_object);
        let mut bodies = *chain.bodies();
        bodies[ACTIVE_JOINTS - 1] = bodies[ACTIVE_JOINTS - 1].combined(&share);
        Self {
            chain,
            object_from_contact,
            bodies,
            gravity,
            power,
            angular_rates,
            limits,
        }
    }
}

/// One sample's state of a configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleState {
    /// Joint positions, rad or m.
    pub q: Joints,
    /// Joint rates, rad/s or m/s.
    pub qdot: Joints,
    /// Joint accelerations, rad/s² or m/s².
    pub qddot: Joints,
    /// Joint torques (forces), N·m or N.
    pub tau: Joints,
    /// `det(J)` of the 6 × 6 geometric Jacobian.
    pub det_jacobian: f64,
}

fn outside(motion: Motion, v: f64) -> bool {
    motion
        .bounds()
        .is_some_and(|(lo, hi)| v < lo - LIMIT_TOLERANCE || v > hi + LIMIT_TOLERANCE)
}

/// Follows `solution` along `samples` (with their trapezoid `weights`);
/// stops at the first failing sample. A feasible configuration's track holds
/// `D` before the grasp factor (`det(J)²`, over `cos² pitch` in the Euler
/// reading), the power `P` and the actuator peaks. `observe` sees every feasible
/// sample's state (tests use it; pass `|_| ()`).
pub fn follow(
    cfg: &ArmConfig,
    solution: &Solution,
    samples: &[Sample],
    weights: &[f64],
    keep_series: bool,
    mut observe: impl FnMut(&SampleState),
) -> Result<Track, Infeasible> {
    let chain = cfg.chain;
    let joints = chain.joints();
    let mut sums = TrackSums::new(samples.len(), keep_series);
    let mut prev: Option<(f64, SampleState)> = None;
    for (s, w) in samples.iter().zip(weights) {
        let fail = |reason| Infeasible { reason, at: s.t };
        let contact = s.contact(&cfg.object_from_contact);
        let (q, f) = match prev {
            None => newton(chain, &contact.target, solution.q0).ok_or(fail(Reason::Unreachable))?,
            Some((t, p)) => {
                let dt = s.t - t;
                let pred = p.q + p.qdot * dt + p.qddot * (0.5 * dt * dt);
                let (q, f) =
                    newton(chain, &contact.target, pred).ok_or(fail(Reason::Unreachable))?;
                if (q - pred).amax() > MAX_JUMP {
                    return Err(fail(Reason::Unreachable));
                }
                (q, f)
            }
        };
        let j = jacobian_of(chain, &f);
        let det = j.determinant();
        let cos_pitch = s.eta.y.cos();
        if cfg.angular_rates == AngularRates::Euler && cos_pitch.abs() < EULER_SINGULAR_COS {
            return Err(fail(Reason::Singular));
        }
        if prev.is_some_and(|(_, p)| p.det_jacobian * det < 0.0) || is_singular(&j, det) {
            return Err(fail(Reason::Singular));
        }
        if cfg.limits.position
            && joints
                .iter()
                .zip(q.iter())
                .any(|(jt, v)| outside(jt.motion, *v))
        {
            return Err(fail(Reason::JointLimit));
        }
        let lu = j.lu();
        let qdot = lu.solve(&contact.twist).ok_or(fail(Reason::Singular))?;
        let qddot = lu
            .solve(&(contact.acceleration - drift_of(chain, &f, &qdot)))
            .ok_or(fail(Reason::Singular))?;
        let velocity_limits = || joints.iter().map(|jt| jt.velocity_limit);
        let torque_limits = || joints.iter().map(|jt| jt.torque_limit);
        if cfg.limits.velocity && exceeds(qdot.iter().copied(), velocity_limits()) {
            return Err(fail(Reason::VelocityLimit));
        }
        let tau = inverse_dynamics(chain, &cfg.bodies, &q, &qdot, &qddot, &cfg.gravity);
        if cfg.limits.torque && exceeds(tau.iter().copied(), torque_limits()) {
            return Err(fail(Reason::TorqueLimit));
        }
        let ratios = Peaks {
            velocity: peak_ratio(qdot.iter().copied(), velocity_limits()),
            torque: peak_ratio(tau.iter().copied(), torque_limits()),
        };
        let d = match cfg.angular_rates {
            AngularRates::Velocity => det * det,
            AngularRates::Euler => det * det / (cos_pitch * cos_pitch),
        };
        sums.add(*w, d, power(cfg.power, &qdot, &tau), ratios);
        let state = SampleState {
            q,
            qdot,
            qddot,
            tau,
            det_jacobian: det,
        };
        observe(&state);
        prev = Some((s.t, state));
    }
    Ok(sums.finish())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Axis;
    use crate::spatial::fixtures;
    use crate::spatial::ik::{Solutions, Solver};
    use crate::spatial::motion::Trajectory;
    use nalgebra::{Matrix3, Rotation3, Translation3};
    use std::sync::atomic::AtomicBool;

    const ALL: LimitChecks = LimitChecks::ALL;
    const NONE: LimitChecks = LimitChecks {
        position: false,
        velocity: false,
        torque: false,
    };

    fn task(samples: usize, seconds: f64) -> Trajectory {
        Trajectory {
            t0: 0.0,
            tf: seconds,
            samples,
            axes: [
                Axis::RestToRest {
                    from: 0.35,
                    to: 0.5,
                },
                Axis::Quintic([0.15, 0.05, -0.02, 0.0, 0.0, 0.0]),
                Axis::RestToRest { from: 0.3, to: 0.4 },
                Axis::Quintic([0.0, 0.1, -0.05, 0.0, 0.0, 0.0]),
                Axis::Constant(0.1),
                Axis::RestToRest { from: 0.0, to: 0.4 },
            ],
        }
    }

    fn object() -> Inertia {
        Inertia::new(
            2.0,
            Vector3::zeros(),
            Matrix3::from_diagonal(&Vector3::new(0.02, 0.03, 0.04)),
        )
        .expect("valid")
    }

    fn contact() -> IsometryMatrix3<f64> {
        IsometryMatrix3::from_parts(
            Translation3::new(0.05, 0.0, 0.08),
            Rotation3::from_euler_angles(std::f64::consts::PI, 0.0, 0.0),
        )
    }

    fn solutions(cfg: &ArmConfig, traj: &Trajectory) -> Vec<Solution> {
        let target = traj
            .state_at(traj.t0)
            .contact(&cfg.object_from_contact)
            .target;
        match Solver::new(cfg.chain)
            .solve(&target, &[], &AtomicBool::new(false))
            .expect("runs")
        {
            Solutions::Found(v) => v,
            other => panic!("{other:?}"),
        }
    }

    /// The first solution that follows the whole task without limits.
    fn feasible(cfg: &ArmConfig, traj: &Trajectory) -> Solution {
        let samples = traj.all_samples();
        let w = traj.trapezoid_weights();
        solutions(cfg, traj)
            .into_iter()
            .find(|s| follow(cfg, s, &samples, &w, false, |_| ()).is_ok())
            .expect("a feasible solution")
    }

    fn config<'c>(chain: &'c Chain, arms: usize, limits: LimitChecks) -> ArmConfig<'c> {
        ArmConfig::new(
            chain,
            contact(),
            &object(),
            arms,
            Vector3::new(0.0, 0.0, -9.81),
            Power::Net,
            AngularRates::Velocity,
            limits,
        )
    }

    #[test]
    fn tracked_rates_and_accelerations_equal_finite_differences_of_tracked_q() {
        let chain = Chain::new(&fixtures::ur5()).expect("valid");
        let cfg = config(&chain, 1, NONE);
        let traj = task(2001, 2.0);
        let samples = traj.all_samples();
        let w = traj.trapezoid_weights();
        let mut checked = 0;
        for sol in solutions(&cfg, &traj) {
            let mut states = Vec::new();
            if follow(&cfg, &sol, &samples, &w, false, |s| states.push(*s)).is_err() {
                continue;
            }
            checked += 1;
            let h = 2.0 / 2000.0;
            for k in (100..1900).step_by(150) {
                let (a, b, c) = (states[k - 1].q, states[k].q, states[k + 1].q);
                let qdot = (c - a) / (2.0 * h);
                let qddot = (c - 2.0 * b + a) / (h * h);
                assert!(
                    (qdot - states[k].qdot).amax() < 1e-5 * (1.0 + states[k].qdot.amax()),
                    "qdot at {k}"
                );
                assert!(
                    (qddot - states[k].qddot).amax() < 1e-3 * (1.0 + states[k].qddot.amax()),
                    "qddot at {k}"
                );
                // The tracked pose is the contact's.
                let target = samples[k].contact(&cfg.object_from_contact).target;
                let at = crate::spatial::kinematics::world_from_tool(&chain, &states[k].q);
                assert!((at.translation.vector - target.translation.vector).norm() <= 1e-10);
            }
        }
        assert!(checked >= 2, "only {checked} feasible solutions");
    }

    #[test]
    fn a_torque_limit_that_fails_one_arm_can_pass_as_one_of_a_pair() {
        let mut spec = fixtures::ur5();
        let traj = task(41, 2.0);
        let samples = traj.all_samples();
        let w = traj.trapezoid_weights();
        // Measure the peak shoulder-lift torque alone and as one of two, with no limits.
        let free = Chain::new(&spec).expect("valid");
        let sol = feasible(&config(&free, 1, NONE), &traj);
        let peak = |arms: usize| {
            let mut peak = 0.0_f64;
            follow(&config(&free, arms, NONE), &sol, &samples, &w, false, |s| {
                peak = peak.max(s.tau[1].abs())
            })
            .expect("feasible");
            peak
        };
        let (alone, pair) = (peak(1), peak(2));
        assert!(alone > pair, "{alone} vs {pair}");
        spec.joints[1].limits.effort = Some(0.5 * (alone + pair));
        let limited = Chain::new(&spec).expect("valid");
        let err =
            follow(&config(&limited, 1, ALL), &sol, &samples, &w, false, |_| ()).expect_err("over");
        assert_eq!(err.reason, Reason::TorqueLimit);
        let ok =
            follow(&config(&limited, 2, ALL), &sol, &samples, &w, false, |_| ()).expect("within");
        assert!(ok.peaks.torque.expect("limited joints") <= 1.0);
        // Switched off, the alone case passes and reports a peak above one.
        let off = LimitChecks {
            torque: false,
            ..ALL
        };
        let over = follow(&config(&limited, 1, off), &sol, &samples, &w, false, |_| ())
            .expect("unchecked");
        assert!(over.peaks.torque.expect("limited") > 1.0);
    }

    #[test]
    fn a_velocity_limit_fails_at_the_first_sample_that_exceeds_it() {
        let mut spec = fixtures::ur5();
        let traj = task(41, 2.0);
        let samples = traj.all_samples();
        let w = traj.trapezoid_weights();
        let free = Chain::new(&spec).expect("valid");
        let sol = feasible(&config(&free, 1, NONE), &traj);
        let mut rates = Vec::new();
        follow(&config(&free, 1, NONE), &sol, &samples, &w, false, |s| {
            rates.push(s.qdot.amax())
        })
        .expect("feasible");
        let limit = 0.5 * rates.iter().copied().fold(0.0, f64::max);
        for j in &mut spec.joints {
            j.limits.velocity = Some(limit);
        }
        let limited = Chain::new(&spec).expect("valid");
        let err = follow(&config(&limited, 1, ALL), &sol, &samples, &w, false, |_| ())
            .expect_err("too fast");
        let first = rates.iter().position(|r| *r > limit).expect("some");
        assert_eq!(
            err,
            Infeasible {
                reason: Reason::VelocityLimit,
                at: traj.time(first)
            }
        );
    }

    #[test]
    fn leaving_the_workspace_is_unreachable_at_the_first_sample_out_of_reach() {
        let chain = Chain::new(&fixtures::ur5()).expect("valid");
        let cfg = config(&chain, 1, NONE);
        let mut traj = task(21, 1.0);
        traj.axes[0] = Axis::Quintic([0.35, 2.0, 0.0, 0.0, 0.0, 0.0]);
        let samples = traj.all_samples();
        let sol = solutions(&cfg, &traj).remove(0);
        let err = follow(
            &cfg,
            &sol,
            &samples,
            &traj.trapezoid_weights(),
            false,
            |_| (),
        )
        .expect_err("out");
        assert!(
            matches!(err.reason, Reason::Unreachable | Reason::Singular),
            "{err:?}"
        );
        // UR5 reaches about 0.95 m from the shoulder: 0.35 + 2 t > 1.2 well before the end.
        assert!(err.at < 0.5, "{err:?}");
    }

    #[test]
    fn crossing_the_wrist_singularity_between_samples_is_singular() {
        // A UR5 whose wrist-2 axis is the world's z at q*, with q5* = 0 (the
        // wrist singularity: axes 4 and 6 parallel). Turning the object about
        // that axis turns joint 5 alone, so the tracked q5 passes through 0
        // between two samples and det J changes sign.
        let mut spec = fixtures::ur5();
        let q_star = Joints::from([0.3, -1.1, 1.4, -0.9, 0.0, 0.6]);
        let chain0 = Chain::new(&spec).expect("valid");
        let f = crate::spatial::kinematics::frames(&chain0, &q_star);
        let (h5, w) = (f.axes[4], f.origins[4]);
        // world_from_base: turn h5 onto +z and put the wrist-2 origin at the world origin.
        let turn = Rotation3::rotation_between(&h5, &Vector3::z()).expect("not opposite");
        let world_from_base = IsometryMatrix3::from_parts(Translation3::from(-(turn * w)), turn);
        spec.world_from_base = nalgebra::Isometry3::from_parts(
            world_from_base.translation,
            nalgebra::UnitQuaternion::from_rotation_matrix(&world_from_base.rotation),
        );
        let chain = Chain::new(&spec).expect("valid");
        let tool = crate::spatial::kinematics::world_from_tool(&chain, &q_star);
        // The object sits at the world origin with yaw 0 at the crossing: its
        // contact frame is the tool at q*.
        let contact = tool;
        let traj = Trajectory {
            t0: 0.0,
            tf: 2.0,
            samples: 20,
            axes: [
                Axis::Constant(0.0),
                Axis::Constant(0.0),
                Axis::Constant(0.0),
                Axis::Constant(0.0),
                Axis::Constant(0.0),
                Axis::RestToRest {
                    from: -0.2,
                    to: 0.2,
                },
            ],
        };
        let cfg = ArmConfig {
            object_from_contact: contact,
            ..config(&chain, 1, NONE)
        };
        let sols = solutions(&cfg, &traj);
        // The solution that is q* turned back by 0.2 about the axis: q5 = ±0.2.
        let start = sols
            .iter()
            .find(|s| {
                (s.q0 - q_star).iter().enumerate().all(|(i, d)| {
                    if i == 4 {
                        (d.abs() - 0.2).abs() < 1e-6
                    } else {
                        d.abs() < 1e-6
                    }
                })
            })
            .expect("the turned-back solution");
        let samples = traj.all_samples();
        let mut q5 = Vec::new();
        let err = follow(
            &cfg,
            start,
            &samples,
            &traj.trapezoid_weights(),
            false,
            |s| q5.push(s.q[4]),
        )
        .expect_err("crosses");
        assert_eq!(err.reason, Reason::Singular);
        // It fails at the first sample past the crossing (t = 1), where q5 changed sign.
        assert_eq!(err.at, traj.time(10));
        assert!(q5
            .iter()
            .all(|v| v.abs() > 1e-3 && v.signum() == q5[0].signum()));
    }

    #[test]
    fn the_euler_reading_is_singular_at_a_quarter_turn_of_pitch_and_the_velocity_reading_is_not() {
        let chain = Chain::new(&fixtures::ur5()).expect("valid");
        let mut traj = task(11, 1.0);
        traj.axes[3] = Axis::Constant(0.0);
        traj.axes[4] = Axis::Constant(std::f64::consts::FRAC_PI_2);
        let velocity = config(&chain, 1, NONE);
        let sol = feasible(&velocity, &traj);
        let euler = ArmConfig {
            angular_rates: AngularRates::Euler,
            ..velocity.clone()
        };
        let samples = traj.all_samples();
        let w = traj.trapezoid_weights();
        let err = follow(&euler, &sol, &samples, &w, false, |_| ()).expect_err("singular");
        assert_eq!(
            err,
            Infeasible {
                reason: Reason::Singular,
                at: 0.0
            }
        );
    }

    #[test]
    fn a_representative_outside_its_limits_fails_joint_limit_at_t0_unless_waived() {
        let chain = Chain::new(&fixtures::panda()).expect("valid");
        let traj = task(11, 1.0);
        let on = config(&chain, 1, ALL);
        let off = config(
            &chain,
            1,
            LimitChecks {
                position: false,
                ..ALL
            },
        );
        let samples = traj.all_samples();
        let w = traj.trapezoid_weights();
        let sols = solutions(&on, &traj);
        assert!(
            sols.iter().any(|s| s.outside_limits),
            "some Panda solution lies outside its limits"
        );
        for s in &sols {
            let checked = follow(&on, s, &samples, &w, false, |_| ());
            if s.outside_limits {
                assert_eq!(
                    checked,
                    Err(Infeasible {
                        reason: Reason::JointLimit,
                        at: 0.0
                    })
                );
                let waived = follow(&off, s, &samples, &w, false, |_| ());
                assert!(
                    waived
                        .as_ref()
                        .map_or_else(|e| e.reason != Reason::JointLimit, |_| true),
                    "{waived:?}"
                );
            } else {
                assert!(checked
                    .as_ref()
                    .map_or_else(|e| e.at > 0.0 || e.reason != Reason::JointLimit, |_| true));
            }
        }
    }

    #[test]
    fn the_object_share_rides_on_the_tip_at_the_inverse_of_the_contact_frame() {
        // tip_from_object = tip_from_tool · (object_from_contact)⁻¹, with a tool offset.
        let mut spec = fixtures::ur5();
        spec.tip_from_tool = fixtures::pose([0.01, 0.02, 0.15], [0.2, -0.1, 0.4]);
        let chain = Chain::new(&spec).expect("valid");
        let cfg = config(&chain, 3, NONE);
        let c = contact();
        let contact_q = nalgebra::Isometry3::from_parts(
            c.translation,
            nalgebra::UnitQuaternion::from_rotation_matrix(&c.rotation),
        );
        let tip_from_object = spec.tip_from_tool * contact_q.inverse();
        let expected = chain.bodies_with_payload(&object().share(3), &tip_from_object);
        for (a, b) in cfg.bodies.iter().zip(expected.iter()) {
            assert!((a.mass() - b.mass()).abs() < 1e-15);
            assert!((a.com() - b.com()).norm() < 1e-15);
            assert!((a.about_com() - b.about_com()).abs().max() < 1e-15);
        }
        assert!((cfg.bodies[5].mass() - (chain.bodies()[5].mass() + 2.0 / 3.0)).abs() < 1e-15);
    }
}
