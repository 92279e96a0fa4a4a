//! One arm configuration (arm, candidate, branch) along the trajectory
//! (docs/model.md §2): contact kinematics, inverse kinematics, feasibility (the
//! reasons in the order unreachable, singular, joint_limit, velocity_limit,
//! torque_limit; the earliest failing sample decides), joint rates and
//! accelerations, torques, power and the actuator peaks at every sample.
//!
//! Frames and units: the object's pose `(x, y, psi)` in the world frame
//! (m, m, rad); the contact point `p` in the object frame (m); its world
//! offset `r = R(psi) p`. Joint angles rad, rates rad/s, accelerations
//! rad/s², torques N·m, power W.

use nalgebra::{Matrix3, Vector2, Vector3};

use super::dynamics::{augmented_bodies, inverse_dynamics, Body};
use super::kinematics::{inverse, jacobian, jacobian_rate, wrap_angle};
use super::model::{Arm, Branch, LimitChecks, Object, Power, RRR_LINKS};
use super::trajectory::Sample;

/// A configuration is singular where `sigma_min(J) / sigma_max(J)` falls
/// below this (docs/model.md §2).
pub const SINGULAR_RATIO: f64 = 1e-9;

/// Why an arm configuration cannot follow the trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Reason {
    /// The wrist point is out of the arm's reach.
    Unreachable,
    /// The Jacobian is (numerically) singular.
    Singular,
    /// A wrapped joint angle leaves its limits.
    JointLimit,
    /// A joint's rate exceeds its velocity limit.
    VelocityLimit,
    /// A joint's torque exceeds its effort limit.
    TorqueLimit,
}

impl Reason {
    /// The reason's wire name.
    pub fn as_str(self) -> &'static str {
        match self {
            Reason::Unreachable => "unreachable",
            Reason::Singular => "singular",
            Reason::JointLimit => "joint_limit",
            Reason::VelocityLimit => "velocity_limit",
            Reason::TorqueLimit => "torque_limit",
        }
    }
}

/// The first sample at which a configuration fails.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Infeasible {
    /// What failed.
    pub reason: Reason,
    /// The failing sample's time, s.
    pub at: f64,
}

/// Everything about one arm configuration at one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleState {
    /// Joint angles wrapped into `(-pi, pi]`, rad.
    pub q: Vector3<f64>,
    /// Joint rates, rad/s.
    pub qdot: Vector3<f64>,
    /// Joint accelerations, rad/s².
    pub qddot: Vector3<f64>,
    /// Joint torques, N·m.
    pub tau: Vector3<f64>,
    /// `det(J)`, m² (the EE Jacobian in `(x, y, psi)`).
    pub det_jacobian: f64,
    /// The arm's power `P` in the requested sum (W).
    pub power: f64,
}

/// What [`ArmConfig::new`] builds an arm configuration from.
#[derive(Debug, Clone, Copy)]
pub struct ArmConfigSpec<'a> {
    /// The arm.
    pub arm: &'a Arm,
    /// The contact point in the object frame, m.
    pub p_contact_obj: Vector2<f64>,
    /// The IK branch.
    pub branch: Branch,
    /// The object the arms hold.
    pub object: &'a Object,
    /// How many arms hold it (at least 1): each carries its mass and
    /// inertia divided by this (docs/model.md §2).
    pub arms_sharing: usize,
    /// Gravity in the world frame, m/s².
    pub gravity: Vector2<f64>,
    /// How the arm's power is summed.
    pub power: Power,
    /// Which limit checks run.
    pub limits: LimitChecks,
}

/// What an arm configuration needs that does not change along the task.
#[derive(Debug, Clone)]
pub struct ArmConfig<'a> {
    arm: &'a Arm,
    p_contact_obj: Vector2<f64>,
    branch: Branch,
    /// The arm's bodies with its share of the object on the last link.
    bodies: Vec<Body>,
    gravity: Vector2<f64>,
    power: Power,
    checks: LimitChecks,
    /// Each joint's velocity limit, rad/s (`None`: unlimited).
    velocity_limits: [Option<f64>; RRR_LINKS],
    /// Each joint's torque limit, N·m (`None`: unlimited).
    torque_limits: [Option<f64>; RRR_LINKS],
}

impl<'a> ArmConfig<'a> {
    /// The configuration of `spec.arm` grasping at `spec.p_contact_obj` on
    /// `spec.branch`, carrying its share of the object.
    pub fn new(spec: ArmConfigSpec<'a>) -> Self {
        let n = spec.arms_sharing as f64;
        let bodies = augmented_bodies(
            spec.arm,
            spec.object.mass / n,
            spec.object.izz / n,
            spec.p_contact_obj,
        );
        let links = spec.arm.links();
        Self {
            arm: spec.arm,
            p_contact_obj: spec.p_contact_obj,
            branch: spec.branch,
            bodies,
            gravity: spec.gravity,
            power: spec.power,
            checks: spec.limits,
            velocity_limits: std::array::from_fn(|j| links[j].velocity_limit),
            torque_limits: std::array::from_fn(|j| links[j].torque_limit),
        }
    }

    /// The configuration's state at one sample, or why it fails there
    /// (unreachable before singular before joint_limit before
    /// velocity_limit before torque_limit; a check switched off never
    /// fails). The fast path (the module `rrr`), as [`follow`] takes it.
    pub fn state(&self, s: &Sample) -> Result<SampleState, Reason> {
        rrr::state(self, s)
    }

    /// [`ArmConfig::state`] written straightforwardly from the model's formulas
    /// (the IK's angles, `sin`/`cos` of them in the Jacobian, its rate and
    /// the general Newton–Euler recursion, the rates by `J`'s inverse): the
    /// reference of [`follow_reference`].
    pub fn state_reference(&self, s: &Sample) -> Result<SampleState, Reason> {
        let psi = s.pos.z;
        let (sin, cos) = psi.sin_cos();
        let p = self.p_contact_obj;
        let r = Vector2::new(cos * p.x - sin * p.y, sin * p.x + cos * p.y);
        let (w, dw) = (s.vel.z, s.acc.z);
        let contact = s.pos.xy() + r;
        let vc = Vector3::new(s.vel.x - w * r.y, s.vel.y + w * r.x, w);
        let ac = Vector3::new(
            s.acc.x - dw * r.y - w * w * r.x,
            s.acc.y + dw * r.x - w * w * r.y,
            dw,
        );
        let q = inverse(self.arm, contact, psi + self.arm.grasp_angle, self.branch)
            .ok_or(Reason::Unreachable)?;
        let j = jacobian(self.arm, &q);
        let det = j.determinant();
        if is_singular(&j, det) {
            return Err(Reason::Singular);
        }
        let wrapped = q.map(wrap_angle);
        if let (true, Some(limits)) = (self.checks.position, &self.arm.joint_limits) {
            if limits
                .iter()
                .zip(wrapped.iter())
                .any(|(l, a)| !l.contains(*a))
            {
                return Err(Reason::JointLimit);
            }
        }
        let j_inv = j.try_inverse().ok_or(Reason::Singular)?;
        let qdot = j_inv * vc;
        if self.checks.velocity && exceeds(qdot.iter().copied(), self.velocity_limits) {
            return Err(Reason::VelocityLimit);
        }
        let qddot = j_inv * (ac - jacobian_rate(self.arm, &q, &qdot) * qdot);
        let mut tau = [0.0; 3];
        inverse_dynamics(
            &self.bodies,
            q.as_slice(),
            qdot.as_slice(),
            qddot.as_slice(),
            self.gravity,
            &mut tau,
        );
        let tau = Vector3::from(tau);
        if self.checks.torque && exceeds(tau.iter().copied(), self.torque_limits) {
            return Err(Reason::TorqueLimit);
        }
        let power = match self.power {
            Power::Net => qdot.dot(&tau).abs(),
            Power::Absolute => qdot.component_mul(&tau).abs().sum(),
        };
        Ok(SampleState {
            q: wrapped,
            qdot,
            qddot,
            tau,
            det_jacobian: det,
            power,
        })
    }
}

impl ArmConfig<'_> {
    /// A sample's actuator ratios: `max_j |thetadot_j| / velocity_limit_j`
    /// and `max_j |tau_j| / torque_limit_j` over the limited joints.
    pub fn ratios(&self, st: &SampleState) -> Peaks {
        Peaks {
            velocity: peak_ratio(st.qdot.iter().copied(), self.velocity_limits),
            torque: peak_ratio(st.tau.iter().copied(), self.torque_limits),
        }
    }
}

/// Whether some joint's `|value|` is above its limit (a joint exactly at
/// its limit passes; a joint without a limit never fails).
pub fn exceeds(
    values: impl IntoIterator<Item = f64>,
    limits: impl IntoIterator<Item = Option<f64>>,
) -> bool {
    values
        .into_iter()
        .zip(limits)
        .any(|(v, l)| l.is_some_and(|l| v.abs() > l))
}

/// `max_j |value_j| / limit_j` over the joints that have a limit; `None`
/// when none has one.
pub fn peak_ratio(
    values: impl IntoIterator<Item = f64>,
    limits: impl IntoIterator<Item = Option<f64>>,
) -> Option<f64> {
    values
        .into_iter()
        .zip(limits)
        .filter_map(|(v, l)| l.map(|l| v.abs() / l))
        .reduce(f64::max)
}

/// A feasible configuration's actuator peaks (docs/model.md): the largest
/// `|thetadot_j| / velocity_limit_j` and `|tau_j| / torque_limit_j` over the
/// samples and the joints that have such a limit, `None` when no joint has
/// one. They may exceed 1 when the check is switched off.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Peaks {
    /// The peak velocity ratio.
    pub velocity: Option<f64>,
    /// The peak torque ratio.
    pub torque: Option<f64>,
}

impl Peaks {
    /// The larger of each ratio (`None` only where both are).
    pub fn max(self, other: Peaks) -> Peaks {
        let max = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (Some(a), Some(b)) => Some(a.max(b)),
            (a, b) => a.or(b),
        };
        Peaks {
            velocity: max(self.velocity, other.velocity),
            torque: max(self.torque, other.torque),
        }
    }
}

/// `sigma_min / sigma_max < SINGULAR_RATIO`. Since
/// `sigma_min / sigma_max >= |det| / sigma_max^3 >= |det| / |J|_F^3`, the
/// SVD is needed only when that cheap bound falls below the threshold.
fn is_singular(j: &Matrix3<f64>, det: f64) -> bool {
    let frobenius = j.norm();
    if det.abs() >= SINGULAR_RATIO * frobenius.powi(3) {
        return false;
    }
    let sv = j.svd(false, false).singular_values;
    let max = sv.max();
    // A zero (or NaN) largest singular value is as singular as it gets.
    max.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) || sv.min() / max < SINGULAR_RATIO
}

/// A term's time profile: its trapezoid mean, its maximum and, when asked,
/// every sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// `1/(tf - t0) ∫ f dt` by the trapezoid rule.
    pub mean: f64,
    /// `max_k f(t_k)`.
    pub max: f64,
    /// `f(t_k)` for every sample, kept for per-instant normalisation.
    pub series: Option<Vec<f64>>,
}

/// A feasible configuration's two raw terms along the task: `det(J)^2`
/// (the dexterity `D` before the grasp factor) and the power `P`; and its
/// actuator peaks.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    /// `det(J)^2` along the task.
    pub dexterity: Profile,
    /// The power `P`, W, along the task.
    pub power: Profile,
    /// The actuator peaks along the task.
    pub peaks: Peaks,
}

/// A track being summed up sample by sample (for the planar and the spatial
/// arms alike): the trapezoid means and maxima of `D` and `P`, their series
/// when kept, and the actuator peaks.
#[derive(Debug)]
pub(crate) struct TrackSums {
    dexterity: Profile,
    power: Profile,
    peaks: Peaks,
}

impl TrackSums {
    /// Nothing summed yet; the series of `samples` samples are kept when
    /// `keep_series` is set.
    pub(crate) fn new(samples: usize, keep_series: bool) -> Self {
        let empty = || Profile {
            mean: 0.0,
            max: 0.0,
            series: keep_series.then(|| Vec::with_capacity(samples)),
        };
        Self {
            dexterity: empty(),
            power: empty(),
            peaks: Peaks::default(),
        }
    }

    /// Adds a sample of trapezoid weight `weight` with dexterity `d`, power
    /// `p` and actuator ratios `ratios`.
    #[inline]
    pub(crate) fn add(&mut self, weight: f64, d: f64, p: f64, ratios: Peaks) {
        for (profile, v) in [(&mut self.dexterity, d), (&mut self.power, p)] {
            profile.mean += weight * v;
            profile.max = profile.max.max(v);
            if let Some(series) = &mut profile.series {
                series.push(v);
            }
        }
        self.peaks = self.peaks.max(ratios);
    }

    /// [`TrackSums::add`] of consecutive samples without actuator ratios
    /// (no joint has a velocity or torque limit): weights `weights`,
    /// dexterities `d`, powers `p`. The same sums in the same order (each
    /// profile's apart), the series' checks once for all.
    #[inline]
    pub(crate) fn add_unlimited(&mut self, weights: &[f64], d: &[f64], p: &[f64]) {
        for (profile, values) in [(&mut self.dexterity, d), (&mut self.power, p)] {
            let (mut mean, mut max) = (profile.mean, profile.max);
            for (w, v) in weights.iter().zip(values) {
                mean += w * v;
                max = max.max(*v);
            }
            (profile.mean, profile.max) = (mean, max);
            if let Some(series) = &mut profile.series {
                series.extend_from_slice(values);
            }
        }
    }

    /// The track of the samples added.
    pub(crate) fn finish(self) -> Track {
        Track {
            dexterity: self.dexterity,
            power: self.power,
            peaks: self.peaks,
        }
    }
}

/// Follows the configuration along every sample; stops at the first
/// failing one. `weights` are the trapezoid weights of the samples. The
/// fast path (the module `rrr`: the link directions from the IK's own
/// algebra instead of `sin`/`cos` of its angles); the same answers as
/// [`follow_reference`] to about `1e-15` relative.
pub fn follow(
    cfg: &ArmConfig,
    samples: &[Sample],
    weights: &[f64],
    keep_series: bool,
) -> Result<Track, Infeasible> {
    rrr::follow(cfg, samples, weights, keep_series)
}

/// [`follow`] written straightforwardly: [`ArmConfig::state_reference`] at
/// every sample. The reference the fast path is checked against, and the
/// benchmarks' baseline.
pub fn follow_reference(
    cfg: &ArmConfig,
    samples: &[Sample],
    weights: &[f64],
    keep_series: bool,
) -> Result<Track, Infeasible> {
    let mut sums = TrackSums::new(samples.len(), keep_series);
    for (s, w) in samples.iter().zip(weights) {
        let st = cfg
            .state_reference(s)
            .map_err(|reason| Infeasible { reason, at: s.t })?;
        let d = st.det_jacobian * st.det_jacobian;
        sums.add(*w, d, st.power, cfg.ratios(&st));
    }
    Ok(sums.finish())
}

mod lanes;
mod rrr;

#[cfg(test)]
mod actuators;

#[cfg(test)]
mod fast;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::forward;
    use crate::model::{Axis, JointLimit, Trajectory};
    use crate::testing::{limit, link, paper_links, paper_object, trajectory};

    fn arm(limits: Option<Vec<JointLimit>>) -> Arm {
        crate::testing::arm(Vector2::zeros(), 0.0, paper_links(), limits)
    }

    fn moving() -> Trajectory {
        trajectory(
            0.0,
            2.0,
            41,
            [
                Axis::RestToRest { from: 0.0, to: 0.5 },
                Axis::Quintic([1.0, 0.1, -0.05, 0.0, 0.0, 0.0]),
                Axis::Quintic([0.17, 0.2, -0.1, 0.0, 0.0, 0.0]),
            ],
        )
    }

    fn config<'a>(arm: &'a Arm, object: &'a Object, branch: Branch) -> ArmConfig<'a> {
        ArmConfig::new(ArmConfigSpec {
            arm,
            p_contact_obj: Vector2::new(-0.065, 0.02),
            branch,
            object,
            arms_sharing: 1,
            gravity: Vector2::new(0.0, -9.81),
            power: Power::Net,
            limits: LimitChecks::ALL,
        })
    }

    #[test]
    fn joint_rates_and_accelerations_reproduce_the_contacts_motion() {
        // Differentiate q(t) numerically and compare with qdot, and map
        // through FK: the EE follows the contact point and orientation.
        let (a, o) = (arm(None), paper_object());
        let cfg = config(&a, &o, Branch::Negative);
        let traj = moving();
        let h = 1e-5;
        let at = |t: f64| {
            let mut s = traj.sample(0);
            let st = |axis: &Axis| crate::trajectory::axis_state(axis, t, 2.0);
            let [x, y, p] = [&traj.x, &traj.y, &traj.psi].map(st);
            s.t = t;
            s.pos = Vector3::new(x.pos, y.pos, p.pos);
            s.sin_cos_psi = p.pos.sin_cos();
            s.vel = Vector3::new(x.vel, y.vel, p.vel);
            s.acc = Vector3::new(x.acc, y.acc, p.acc);
            s
        };
        let t = 0.7;
        let mid = cfg.state(&at(t)).expect("feasible");
        let raw = |t: f64| {
            let s = at(t);
            let (sin, cos) = s.pos.z.sin_cos();
            let r = Vector2::new(cos * -0.065 - sin * 0.02, sin * -0.065 + cos * 0.02);
            inverse(&a, s.pos.xy() + r, s.pos.z, Branch::Negative).expect("reachable")
        };
        let (qp, q0, qm) = (raw(t + h), raw(t), raw(t - h));
        let qdot_fd = (qp - qm) / (2.0 * h);
        let qddot_fd = (qp - 2.0 * q0 + qm) / (h * h);
        assert!((qdot_fd - mid.qdot).abs().max() < 1e-7);
        assert!((qddot_fd - mid.qddot).abs().max() < 1e-3);
        let ee = forward(&a, &q0);
        let s = at(t);
        assert!(wrap_angle(ee.z - s.pos.z).abs() < 1e-12);
    }

    #[test]
    fn the_first_failing_sample_is_reported_with_its_time() {
        // x sweeps from 0 to 3 m: the arm (reach 1.8 m) loses the contact.
        let (a, o) = (arm(None), paper_object());
        let cfg = config(&a, &o, Branch::Positive);
        let traj = trajectory(
            0.0,
            1.0,
            11,
            [
                Axis::Quintic([0.0, 3.0, 0.0, 0.0, 0.0, 0.0]),
                Axis::Constant(1.0),
                Axis::Constant(0.0),
            ],
        );
        let samples = traj.all_samples();
        let err = follow(&cfg, &samples, &traj.trapezoid_weights(), false)
            .expect_err("leaves the workspace");
        assert_eq!(err.reason, Reason::Unreachable);
        // Contact x = 3t - 0.065, y = 1.02; wrist = contact - (0.4, 0);
        // reach of the first two links 1.4 m: fails once hypot(3t - 0.465, 1.02) > 1.4.
        let first_out = (0..11)
            .find(|k| ((3.0 * *k as f64 / 10.0 - 0.465_f64).hypot(1.02)) > 1.4)
            .expect("some");
        assert_eq!(err.at, traj.time(first_out));
    }

    #[test]
    fn joint_limits_apply_to_wrapped_angles() {
        let traj = moving();
        let samples = traj.all_samples();
        let w = traj.trapezoid_weights();
        let (free, o) = (arm(None), paper_object());
        let q0 = config(&free, &o, Branch::Positive)
            .state(&samples[0])
            .expect("feasible")
            .q;
        // A limit on joint 2 that excludes its starting angle.
        let mut limits = vec![limit(-3.2, 3.2); 3];
        limits[1] = if q0[1] > 0.0 {
            limit(-3.2, q0[1] - 0.01)
        } else {
            limit(q0[1] + 0.01, 3.2)
        };
        let limited = arm(Some(limits));
        let err = follow(&config(&limited, &o, Branch::Positive), &samples, &w, false)
            .expect_err("limited");
        assert_eq!(
            err,
            Infeasible {
                reason: Reason::JointLimit,
                at: 0.0
            }
        );
    }

    #[test]
    fn an_outstretched_arm_is_singular() {
        // Lengths 1, 0.5, 0.25 and the contact at x = 1.75: the wrist sits at
        // exactly the full reach 1.5 of links 1 and 2 (c = 1.5, disc = 0 in
        // exact binary arithmetic), so q2 = 0 and det J = L1 L2 sin q2 = 0.
        let a = crate::testing::arm(
            Vector2::zeros(),
            0.0,
            vec![
                link(1.0, 1.0, 0.5, 0.1),
                link(0.5, 1.0, 0.25, 0.1),
                link(0.25, 1.0, 0.125, 0.1),
            ],
            None,
        );
        let o = paper_object();
        let cfg = ArmConfig::new(ArmConfigSpec {
            arm: &a,
            p_contact_obj: Vector2::zeros(),
            branch: Branch::Positive,
            object: &o,
            arms_sharing: 1,
            gravity: Vector2::zeros(),
            power: Power::Net,
            limits: LimitChecks::ALL,
        });
        let traj = trajectory(
            0.0,
            1.0,
            2,
            [
                Axis::Constant(1.75),
                Axis::Constant(0.0),
                Axis::Constant(0.0),
            ],
        );
        assert_eq!(cfg.state(&traj.sample(0)), Err(Reason::Singular));
    }
}
