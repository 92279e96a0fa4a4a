//! The fast path of [`super::follow`] and [`ArmConfig::state`] for the
//! three-link (RRR) arm: the same maths as [`ArmConfig::state_reference`]
//! (docs/model.md §2), with the transcendental
//! functions the straightforward path calls at every sample replaced by
//! the algebra they share.
//!
//! The straightforward path takes `sin` and `cos` of the object's angle and
//! of the EE's orientation, three `atan2` and a `sin`/`cos` pair in the
//! inverse kinematics, then `sin`/`cos` of the three absolute link angles
//! again in each of the Jacobian, its derivative and the Newton–Euler
//! recursion: 12 `sin`/`cos` pairs and 3 `atan2` per arm-sample. The link
//! angles are never needed as angles (only for the joint limits), only as
//! directions, and those follow from the IK's own construction:
//!
//! - the EE orientation `psi + phi_grasp` by the addition formulas from
//!   `sin`/`cos psi` and the arm's `sin`/`cos phi_grasp` (computed once);
//! - link 1: `q1 = atan2(Y, X) + s atan2(sqrt(disc), c)` with
//!   `c^2 + disc = X^2 + Y^2 = rho^2`, so by the addition formulas
//!   `cos q1 = (X c - s Y sqrt(disc)) / rho^2` and
//!   `sin q1 = (Y c + s X sqrt(disc)) / rho^2`;
//! - link 2 points from the elbow `L1 (cos q1, sin q1)` to the wrist
//!   `(X, Y)`, a vector of length `L2`: its direction is that vector over
//!   `L2`;
//! - link 3's absolute angle is the EE orientation itself.
//!
//! With those directions `e_i = (cos phi_i, sin phi_i)` and
//! `n_i = (-sin phi_i, cos phi_i)`, the rates need no matrix inverse: the
//! contact moves at `v = sum_i L_i phidot_i n_i` with the absolute rates
//! `phidot_i = qdot_1 + ... + qdot_i` and `psidot = phidot_3`, so the dot
//! products with `e_2` and `e_1` give `phidot_1` and `phidot_2` by one
//! division by `det J = L1 L2 sin q2`; the accelerations likewise, with
//! `Jdot qdot = -sum_i L_i phidot_i^2 e_i`. The three-link Newton–Euler
//! recursion is unrolled on the same directions and absolute rates.
//!
//! One `sin`/`cos` pair per sample (the object's angle, taken once for all
//! arm configurations by [`Sample`]) and one square root per arm-sample
//! remain, and the IK's `atan2` only where joint limits are checked. The
//! reachability test (`disc < 0`) and `sqrt(disc)` are the straightforward
//! path's operations on a wrist point that differs from its own by a unit
//! in the last place at most (none with a zero grasp angle), and every
//! other quantity agrees with it to a few units in the last place, scaled
//! by the Jacobian's conditioning (the property test in `fast.rs` checks
//! the same verdicts and `1e-12` relative on random arms and tasks). A wrist exactly on the
//! shoulder (`rho = 0`), where the directions are undefined, takes the
//! straightforward path.

use nalgebra::{Matrix3, Vector2, Vector3};

use super::{
    exceeds, is_singular, peak_ratio, wrap_angle, ArmConfig, Infeasible, Peaks, Reason,
    SampleState, Track, TrackSums,
};
use crate::dynamics::Body;
use crate::kinematics::inverse;
use crate::model::{Power, RRR_LINKS};
use crate::trajectory::Sample;

/// One arm-sample's state; the joint angles only when asked for.
struct Fast {
    q: Option<Vector3<f64>>,
    det: f64,
    qdot: Vector3<f64>,
    qddot: Vector3<f64>,
    tau: Vector3<f64>,
    power: f64,
}

/// [`ArmConfig::state`] by the fast path (the wrapped angles by the IK's
/// `atan2`).
pub(super) fn state(cfg: &ArmConfig, s: &Sample) -> Result<SampleState, Reason> {
    match Constants::new(cfg).state(cfg, s, true) {
        Some(st) => st.map(|st| SampleState {
            q: st.q.unwrap_or_default().map(wrap_angle),
            qdot: st.qdot,
            qddot: st.qddot,
            tau: st.tau,
            det_jacobian: st.det,
            power: st.power,
        }),
        None => cfg.state_reference(s),
    }
}

/// Follows `cfg` along `samples` (trapezoid `weights`) like
/// [`super::follow_reference`], without its repeated transcendentals (and
/// without the joint angles, unless joint limits are checked).
pub(super) fn follow(
    cfg: &ArmConfig,
    samples: &[Sample],
    weights: &[f64],
    keep_series: bool,
) -> Result<Track, Infeasible> {
    let per = Constants::new(cfg);
    let mut sums = TrackSums::new(samples.len(), keep_series);
    for (s, w) in samples.iter().zip(weights) {
        let fail = |reason| Infeasible { reason, at: s.t };
        let (det, power, ratios) = match per.state(cfg, s, false) {
            Some(st) => {
                let st = st.map_err(fail)?;
                let ratios = Peaks {
                    velocity: peak_ratio(st.qdot.iter().copied(), cfg.velocity_limits),
                    torque: peak_ratio(st.tau.iter().copied(), cfg.torque_limits),
                };
                (st.det, st.power, ratios)
            }
            None => {
                let st = cfg.state_reference(s).map_err(fail)?;
                (st.det_jacobian, st.power, cfg.ratios(&st))
            }
        };
        sums.add(*w, det * det, power, ratios);
    }
    Ok(sums.finish())
}

/// What the fast path hoists out of the loop over samples.
struct Constants {
    lengths: [f64; RRR_LINKS],
    bodies: [Body; RRR_LINKS],
    /// `1 / L2`, 1/m.
    inv_l2: f64,
    /// `sin`, `cos` of the arm's grasp angle.
    grasp: (f64, f64),
    /// The branch's sign `s`.
    sign: f64,
    /// Whether the wrapped angles are needed (joint limits checked).
    angles: bool,
}

impl Constants {
    fn new(cfg: &ArmConfig) -> Self {
        let links = cfg.arm.links();
        Self {
            lengths: std::array::from_fn(|i| links[i].length),
            bodies: std::array::from_fn(|i| cfg.bodies[i]),
            inv_l2: 1.0 / links[1].length,
            grasp: cfg.arm.grasp_angle.sin_cos(),
            sign: cfg.branch.sign(),
            angles: cfg.checks.position && cfg.arm.joint_limits.is_some(),
        }
    }

    /// The sample's state, or why it fails there, with the joint angles
    /// when `angles` is set; `None` where the fast path does not apply (a
    /// wrist exactly on the shoulder).
    #[inline]
    fn state(&self, cfg: &ArmConfig, s: &Sample, angles: bool) -> Option<Result<Fast, Reason>> {
        let [l1, l2, l3] = self.lengths;
        let (sin, cos) = s.sin_cos_psi;
        let p = cfg.p_contact_obj;
        let r = (cos * p.x - sin * p.y, sin * p.x + cos * p.y);
        let (w, dw) = (s.vel.z, s.acc.z);
        let contact = (s.pos.x + r.0, s.pos.y + r.1);
        let vc = (s.vel.x - w * r.1, s.vel.y + w * r.0);
        let ac = (
            s.acc.x - dw * r.1 - w * w * r.0,
            s.acc.y + dw * r.0 - w * w * r.1,
        );
        // The EE orientation psi + phi_grasp by the addition formulas.
        let (sg, cg) = self.grasp;
        let (s3, c3) = (sin * cg + cos * sg, cos * cg - sin * sg);
        let base = cfg.arm.base_in_world;
        let x = contact.0 - l3 * c3 - base.x;
        let y = contact.1 - l3 * s3 - base.y;
        // As in kinematics::inverse, operation for operation.
        let rho2 = x * x + y * y;
        let c = (rho2 + l1 * l1 - l2 * l2) / (2.0 * l1);
        let disc = rho2 - c * c;
        if disc < 0.0 || disc.is_nan() {
            return Some(Err(Reason::Unreachable));
        }
        if rho2 <= 0.0 {
            return None;
        }
        let sd = self.sign * disc.sqrt();
        let inv_rho2 = 1.0 / rho2;
        let (c1, s1) = ((x * c - y * sd) * inv_rho2, (y * c + x * sd) * inv_rho2);
        let (c2, s2) = ((x - l1 * c1) * self.inv_l2, (y - l1 * s1) * self.inv_l2);
        let cs = [(c1, s1), (c2, s2), (c3, s3)];
        // The Jacobian (kinematics::jacobian): column i sums links i..3.
        let mut j = Matrix3::zeros();
        let (mut sx, mut sy) = (0.0, 0.0);
        for i in (0..RRR_LINKS).rev() {
            let (ci, si) = cs[i];
            sx -= self.lengths[i] * si;
            sy += self.lengths[i] * ci;
            j[(0, i)] = sx;
            j[(1, i)] = sy;
            j[(2, i)] = 1.0;
        }
        // det J = L1 L2 sin q2, sin q2 = sin(phi2 - phi1).
        let det = l1 * l2 * (c1 * s2 - s1 * c2);
        if det == 0.0 || is_singular(&j, det) {
            return Some(Err(Reason::Singular));
        }
        let mut q = None;
        if self.angles || angles {
            let orientation = s.pos.z + cfg.arm.grasp_angle;
            let contact = Vector2::new(contact.0, contact.1);
            let Some(angles) = inverse(cfg.arm, contact, orientation, cfg.branch) else {
                return Some(Err(Reason::Unreachable));
            };
            let limits = cfg.arm.joint_limits.as_deref().unwrap_or_default();
            if self.angles
                && limits
                    .iter()
                    .zip(angles.iter())
                    .any(|(l, a)| !l.contains(wrap_angle(*a)))
            {
                return Some(Err(Reason::JointLimit));
            }
            q = Some(angles);
        }
        // The rates by J's structure: with the absolute rates
        // phidot_i = qdot_1 + ... + qdot_i and n_i = (-sin phi_i, cos phi_i),
        // v = sum_i L_i phidot_i n_i and psidot = phidot_3; so
        // L1 phidot_1 n_1 + L2 phidot_2 n_2 = v - L3 psidot n_3 =: u and,
        // crossing with n_2 and with n_1 (n_1 × n_2 = sin q2),
        // phidot_1 = L2 (u · e_2) / det, phidot_2 = -L1 (u · e_1) / det
        // (e_i = (cos phi_i, sin phi_i)).
        let inv_det = 1.0 / det;
        let solve = |u: (f64, f64)| {
            (
                l2 * (u.0 * c2 + u.1 * s2) * inv_det,
                -l1 * (u.0 * c1 + u.1 * s1) * inv_det,
            )
        };
        let (w1, w2) = solve((vc.0 + l3 * s3 * w, vc.1 - l3 * c3 * w));
        let phidot = [w1, w2, w];
        let qdot = Vector3::new(w1, w2 - w1, w - w2);
        if cfg.checks.velocity && exceeds(qdot.iter().copied(), cfg.velocity_limits) {
            return Some(Err(Reason::VelocityLimit));
        }
        // a = sum_i L_i (phiddot_i n_i - phidot_i^2 e_i), psiddot = phiddot_3
        // (J qddot + Jdot qdot, Jdot qdot = -sum_i L_i phidot_i^2 e_i).
        let mut u = (ac.0 - l3 * dw * -s3, ac.1 - l3 * dw * c3);
        for i in 0..RRR_LINKS {
            let (ci, si) = cs[i];
            let centripetal = self.lengths[i] * phidot[i] * phidot[i];
            u = (u.0 + centripetal * ci, u.1 + centripetal * si);
        }
        let (a1, a2) = solve(u);
        let phiddot = [a1, a2, dw];
        let tau = self.newton_euler(&cs, &phidot, &phiddot, cfg);
        if cfg.checks.torque && exceeds(tau.iter().copied(), cfg.torque_limits) {
            return Some(Err(Reason::TorqueLimit));
        }
        let power = match cfg.power {
            Power::Net => qdot.dot(&tau).abs(),
            Power::Absolute => qdot.component_mul(&tau).abs().sum(),
        };
        Some(Ok(Fast {
            q,
            det,
            qdot,
            qddot: Vector3::new(a1, a2 - a1, dw - a2),
            tau,
            power,
        }))
    }

    /// dynamics::inverse_dynamics for three links, given the directions
    /// `cs` (cos, sin) of the links' absolute angles and their absolute
    /// rates `w` and accelerations `dw` (rad/s, rad/s²).
    #[inline]
    fn newton_euler(
        &self,
        cs: &[(f64, f64); RRR_LINKS],
        w: &[f64; RRR_LINKS],
        dw: &[f64; RRR_LINKS],
        cfg: &ArmConfig,
    ) -> Vector3<f64> {
        let mut com_offset = [(0.0, 0.0); RRR_LINKS];
        let mut to_next = [(0.0, 0.0); RRR_LINKS];
        let mut com_acc = [(0.0, 0.0); RRR_LINKS];
        let mut joint_acc = (-cfg.gravity.x, -cfg.gravity.y);
        for i in 0..RRR_LINKS {
            let (c, s, dw) = (cs[i].0, cs[i].1, dw[i]);
            let b = &self.bodies[i];
            let rc = (
                c * b.com_in_link.x - s * b.com_in_link.y,
                s * b.com_in_link.x + c * b.com_in_link.y,
            );
            let l = (c * b.length, s * b.length);
            let w2 = w[i] * w[i];
            // joint_acc + dw × rc - w² rc
            com_acc[i] = (
                joint_acc.0 + -dw * rc.1 - rc.0 * w2,
                joint_acc.1 + dw * rc.0 - rc.1 * w2,
            );
            joint_acc = (
                joint_acc.0 + (-dw * l.1 - l.0 * w2),
                joint_acc.1 + (dw * l.0 - l.1 * w2),
            );
            com_offset[i] = rc;
            to_next[i] = l;
        }
        let cross = |a: (f64, f64), b: (f64, f64)| a.0 * b.1 - a.1 * b.0;
        let mut force = (0.0, 0.0);
        let mut moment = 0.0;
        let mut tau = Vector3::zeros();
        for i in (0..RRR_LINKS).rev() {
            let b = &self.bodies[i];
            let inertial = (com_acc[i].0 * b.mass, com_acc[i].1 * b.mass);
            moment += b.inertia * dw[i] + cross(com_offset[i], inertial) + cross(to_next[i], force);
            force = (force.0 + inertial.0, force.1 + inertial.1);
            tau[i] = moment;
        }
        tau
    }
}
