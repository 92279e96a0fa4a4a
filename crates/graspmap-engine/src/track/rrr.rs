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

//!
//! **Blocks of samples.** [`follow`] takes the samples [`LANES`] at a
//! time: the same stages, generic over [`Real`], run on `f64` for one
//! sample ([`Constants::state`]) and on [`F4`] for a block
//! ([`Constants::block`]), each lane of a block's operations the IEEE
//! operation of that lane, so a block's lane is bit for bit its sample's
//! state (the test `blocks_are_the_per_sample_path_bit_for_bit`). A block
//! in which some lane fails, or might (unreachable, a wrist on the
//! shoulder, the singularity bound in doubt, a limit exceeded), and the
//! samples after the last whole block, take the per-sample path, which
//! decides the reason and the first failing sample exactly as before; so
//! do all samples when joint limits are checked (the angles need the IK's
//! `atan2`). On x86-64 CPUs with AVX2 (detected at run time) the blocks'
//! loop is compiled for AVX2, one instruction per operation on four lanes;
//! elsewhere for the baseline (two 2-wide SSE2 instructions on x86-64).

use nalgebra::{Matrix3, Vector2, Vector3};

use super::lanes::{Real, F4, LANES};
use super::{
    exceeds, is_singular, peak_ratio, wrap_angle, ArmConfig, Infeasible, Peaks, Reason,
    SampleState, Track, TrackSums, SINGULAR_RATIO,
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
/// without the joint angles, unless joint limits are checked), in blocks
/// of [`LANES`] samples where it can.
pub(super) fn follow(
    cfg: &ArmConfig,
    samples: &[Sample],
    weights: &[f64],
    keep_series: bool,
) -> Result<Track, Infeasible> {
    follow_with(blocks, cfg, samples, weights, keep_series)
}

/// How a track's whole blocks are added: [`blocks`] (as the CPU allows),
/// [`blocks_portable`], or none (the tests' per-sample reference).
pub(super) type Blocks =
    fn(&Constants, &ArmConfig, &[Sample], &[f64], &mut TrackSums) -> Result<usize, Infeasible>;

/// [`follow`] with the blocks added by `blocks`, the rest per sample.
pub(super) fn follow_with(
    blocks: Blocks,
    cfg: &ArmConfig,
    samples: &[Sample],
    weights: &[f64],
    keep_series: bool,
) -> Result<Track, Infeasible> {
    let per = Constants::new(cfg);
    let mut sums = TrackSums::new(samples.len(), keep_series);
    let done = if per.angles {
        0
    } else {
        blocks(&per, cfg, samples, weights, &mut sums)?
    };
    for (s, w) in samples[done..].iter().zip(&weights[done..]) {
        per.step(cfg, s, *w, &mut sums)?;
    }
    Ok(sums.finish())
}

/// Adds the whole blocks of `samples` to `sums`; returns how many samples
/// they held, or the first failure.
pub(super) fn blocks(
    per: &Constants,
    cfg: &ArmConfig,
    samples: &[Sample],
    weights: &[f64],
    sums: &mut TrackSums,
) -> Result<usize, Infeasible> {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: `blocks_avx2` needs only that the CPU runs AVX2
        // instructions, which was detected just above.
        return unsafe { blocks_avx2(per, cfg, samples, weights, sums) };
    }
    blocks_portable(per, cfg, samples, weights, sums)
}

/// [`blocks`] compiled for AVX2 (the same operations: AVX2 has no other
/// rounding, and nothing is fused).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn blocks_avx2(
    per: &Constants,
    cfg: &ArmConfig,
    samples: &[Sample],
    weights: &[f64],
    sums: &mut TrackSums,
) -> Result<usize, Infeasible> {
    blocks_portable(per, cfg, samples, weights, sums)
}

/// [`blocks`] compiled for the baseline of the target.
#[inline(always)]
pub(super) fn blocks_portable(
    per: &Constants,
    cfg: &ArmConfig,
    samples: &[Sample],
    weights: &[f64],
    sums: &mut TrackSums,
) -> Result<usize, Infeasible> {
    let whole = samples.len() / LANES * LANES;
    let blocks = samples[..whole]
        .chunks_exact(LANES)
        .zip(weights[..whole].chunks_exact(LANES));
    for (s, w) in blocks {
        match per.block(cfg, s) {
            Some(b) if !per.ratios => sums.add_unlimited(w, &(b.det * b.det).0, &b.power.0),
            Some(b) => {
                for (i, w) in w.iter().enumerate() {
                    let ratios = Peaks {
                        velocity: peak_ratio(b.qdot.map(|v| v.0[i]), cfg.velocity_limits),
                        torque: peak_ratio(b.tau.map(|v| v.0[i]), cfg.torque_limits),
                    };
                    sums.add(*w, b.det.0[i] * b.det.0[i], b.power.0[i], ratios);
                }
            }
            None => {
                for (s, w) in s.iter().zip(w) {
                    per.step(cfg, s, *w, sums)?;
                }
            }
        }
    }
    Ok(whole)
}

/// [`LANES`] consecutive samples' states, lane by lane.
struct Block {
    det: F4,
    power: F4,
    qdot: [F4; RRR_LINKS],
    tau: [F4; RRR_LINKS],
}

/// What the fast path hoists out of the loop over samples.
pub(super) struct Constants {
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
    /// Whether some joint has a velocity or a torque limit (the ratios).
    ratios: bool,
}

/// The object's motion at a sample (or at a block's samples, lane by
/// lane): `sin`/`cos psi`, the position, velocity and acceleration.
struct Motion<T> {
    sin: T,
    cos: T,
    pos: (T, T),
    vel: (T, T, T),
    acc: (T, T, T),
}

impl Motion<f64> {
    #[inline(always)]
    fn of(s: &Sample) -> Self {
        Self {
            sin: s.sin_cos_psi.0,
            cos: s.sin_cos_psi.1,
            pos: (s.pos.x, s.pos.y),
            vel: (s.vel.x, s.vel.y, s.vel.z),
            acc: (s.acc.x, s.acc.y, s.acc.z),
        }
    }
}

impl Motion<F4> {
    /// The first [`LANES`] of `s` (at least that many).
    #[inline(always)]
    fn of(s: &[Sample]) -> Self {
        let lane = |f: fn(&Sample) -> f64| F4::from_fn(|i| f(&s[i]));
        Self {
            sin: lane(|s| s.sin_cos_psi.0),
            cos: lane(|s| s.sin_cos_psi.1),
            pos: (lane(|s| s.pos.x), lane(|s| s.pos.y)),
            vel: (lane(|s| s.vel.x), lane(|s| s.vel.y), lane(|s| s.vel.z)),
            acc: (lane(|s| s.acc.x), lane(|s| s.acc.y), lane(|s| s.acc.z)),
        }
    }
}

/// The contact's motion and the wrist point the IK starts from.
struct Wrist<T> {
    /// The contact point in the world frame, m.
    contact: (T, T),
    /// The contact's velocity, m/s, and acceleration, m/s².
    vc: (T, T),
    ac: (T, T),
    /// `(cos, sin)` of the EE orientation `psi + phi_grasp`.
    ee: (T, T),
    /// The wrist relative to the base, m.
    x: T,
    y: T,
    /// `x² + y²`, `c` and the discriminant `rho² - c²` of the IK.
    rho2: T,
    c: T,
    disc: T,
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
            ratios: cfg
                .velocity_limits
                .iter()
                .chain(&cfg.torque_limits)
                .any(Option::is_some),
        }
    }

    /// Adds sample `s` of weight `w` to `sums`, or says why it fails.
    #[inline]
    fn step(
        &self,
        cfg: &ArmConfig,
        s: &Sample,
        w: f64,
        sums: &mut TrackSums,
    ) -> Result<(), Infeasible> {
        let fail = |reason| Infeasible { reason, at: s.t };
        let (det, power, ratios) = match self.state(cfg, s, false) {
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
        sums.add(w, det * det, power, ratios);
        Ok(())
    }

    /// The sample's state, or why it fails there, with the joint angles
    /// when `angles` is set; `None` where the fast path does not apply (a
    /// wrist exactly on the shoulder).
    #[inline]
    fn state(&self, cfg: &ArmConfig, s: &Sample, angles: bool) -> Option<Result<Fast, Reason>> {
        let m = Motion::<f64>::of(s);
        let wr = self.wrist(cfg, &m);
        if wr.disc < 0.0 || wr.disc.is_nan() {
            return Some(Err(Reason::Unreachable));
        }
        if wr.rho2 <= 0.0 {
            return None;
        }
        let (cs, det) = self.links(&wr);
        // The Jacobian (kinematics::jacobian): column i sums links i..3.
        let columns = self.jacobian_columns(&cs);
        let j = Matrix3::from_fn(|r, i| match r {
            0 => columns[i].0,
            1 => columns[i].1,
            _ => 1.0,
        });
        if det == 0.0 || is_singular(&j, det) {
            return Some(Err(Reason::Singular));
        }
        let mut q = None;
        if self.angles || angles {
            let orientation = s.pos.z + cfg.arm.grasp_angle;
            let contact = Vector2::new(wr.contact.0, wr.contact.1);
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
        let inv_det = 1.0 / det;
        let (phidot, qdot) = self.rates(&wr, &cs, inv_det, m.vel.2);
        if cfg.checks.velocity && exceeds(qdot, cfg.velocity_limits) {
            return Some(Err(Reason::VelocityLimit));
        }
        let (qddot, tau) = self.accelerations(cfg, &wr, &cs, &phidot, inv_det, m.acc.2);
        if cfg.checks.torque && exceeds(tau, cfg.torque_limits) {
            return Some(Err(Reason::TorqueLimit));
        }
        Some(Ok(Fast {
            q,
            det,
            qdot: qdot.into(),
            qddot: qddot.into(),
            tau: tau.into(),
            power: power(cfg.power, &qdot, &tau),
        }))
    }

    /// [`Constants::state`] on the first [`LANES`] samples of `s` at once,
    /// without the angles; `None` where some lane fails or might (it takes
    /// the per-sample path, which says how). Where every lane passes, lane
    /// `i` is bit for bit `state` of `s[i]`: the same operations in the
    /// same order, and a singularity bound stricter than `is_singular`'s
    /// cheap one (so no lane passes that would have gone to the SVD).
    #[inline(always)]
    fn block(&self, cfg: &ArmConfig, s: &[Sample]) -> Option<Block> {
        let m = Motion::<F4>::of(s);
        let wr = self.wrist(cfg, &m);
        let zero = F4::splat(0.0);
        if !wr.disc.all_ge(zero) || wr.rho2.any_le(zero) {
            return None;
        }
        let (cs, det) = self.links(&wr);
        // is_singular passes on its cheap bound without the SVD where
        // |det| >= SINGULAR_RATIO |J|_F³; this asks for twice that, in
        // squares (no square root), far beyond the bound's rounding.
        let columns = self.jacobian_columns(&cs);
        let frobenius2 = columns.iter().fold(F4::splat(0.0), |sum, &(x, y)| {
            sum + x * x + y * y + F4::splat(1.0)
        });
        let bound = F4::splat((2.0 * SINGULAR_RATIO) * (2.0 * SINGULAR_RATIO));
        if !(det * det).all_ge(bound * frobenius2 * frobenius2 * frobenius2) {
            return None;
        }
        let inv_det = F4::splat(1.0) / det;
        let over = |values: &[F4; RRR_LINKS], limits: &[Option<f64>; RRR_LINKS]| {
            values
                .iter()
                .zip(limits)
                .any(|(v, l)| l.is_some_and(|l| v.abs().any_gt(F4::splat(l))))
        };
        let (phidot, qdot) = self.rates(&wr, &cs, inv_det, m.vel.2);
        if cfg.checks.velocity && over(&qdot, &cfg.velocity_limits) {
            return None;
        }
        let (_, tau) = self.accelerations(cfg, &wr, &cs, &phidot, inv_det, m.acc.2);
        if cfg.checks.torque && over(&tau, &cfg.torque_limits) {
            return None;
        }
        Some(Block {
            det,
            power: power(cfg.power, &qdot, &tau),
            qdot,
            tau,
        })
    }

    /// The contact's motion and the wrist point (as in
    /// kinematics::inverse, operation for operation, from the EE
    /// orientation by the addition formulas).
    #[inline(always)]
    fn wrist<T: Real>(&self, cfg: &ArmConfig, m: &Motion<T>) -> Wrist<T> {
        let [l1, l2, l3] = self.lengths;
        let (sin, cos) = (m.sin, m.cos);
        let p = cfg.p_contact_obj;
        let (px, py) = (T::splat(p.x), T::splat(p.y));
        let r = (cos * px - sin * py, sin * px + cos * py);
        let (w, dw) = (m.vel.2, m.acc.2);
        let contact = (m.pos.0 + r.0, m.pos.1 + r.1);
        let vc = (m.vel.0 - w * r.1, m.vel.1 + w * r.0);
        let ac = (
            m.acc.0 - dw * r.1 - w * w * r.0,
            m.acc.1 + dw * r.0 - w * w * r.1,
        );
        // The EE orientation psi + phi_grasp by the addition formulas.
        let (sg, cg) = (T::splat(self.grasp.0), T::splat(self.grasp.1));
        let (s3, c3) = (sin * cg + cos * sg, cos * cg - sin * sg);
        let base = cfg.arm.base_in_world;
        let l3 = T::splat(l3);
        let x = contact.0 - l3 * c3 - T::splat(base.x);
        let y = contact.1 - l3 * s3 - T::splat(base.y);
        let rho2 = x * x + y * y;
        let c = (rho2 + T::splat(l1 * l1) - T::splat(l2 * l2)) / T::splat(2.0 * l1);
        Wrist {
            contact,
            vc,
            ac,
            ee: (c3, s3),
            x,
            y,
            rho2,
            c,
            disc: rho2 - c * c,
        }
    }

    /// The links' directions `(cos, sin)` of their absolute angles from
    /// the IK's algebra (the module's doc), and `det J`; `wr` reachable,
    /// off the shoulder.
    #[inline(always)]
    fn links<T: Real>(&self, wr: &Wrist<T>) -> ([(T, T); RRR_LINKS], T) {
        let [l1, l2, _] = self.lengths;
        let (x, y, c) = (wr.x, wr.y, wr.c);
        let sd = T::splat(self.sign) * wr.disc.sqrt();
        let inv_rho2 = T::splat(1.0) / wr.rho2;
        let (c1, s1) = ((x * c - y * sd) * inv_rho2, (y * c + x * sd) * inv_rho2);
        let l1 = T::splat(l1);
        let inv_l2 = T::splat(self.inv_l2);
        let (c2, s2) = ((x - l1 * c1) * inv_l2, (y - l1 * s1) * inv_l2);
        // det J = L1 L2 sin q2, sin q2 = sin(phi2 - phi1).
        let det = l1 * T::splat(l2) * (c1 * s2 - s1 * c2);
        ([(c1, s1), (c2, s2), wr.ee], det)
    }

    /// The Jacobian's first two rows (kinematics::jacobian; its third is
    /// ones): column i sums links i..3.
    #[inline(always)]
    fn jacobian_columns<T: Real>(&self, cs: &[(T, T); RRR_LINKS]) -> [(T, T); RRR_LINKS] {
        let mut columns = [(T::splat(0.0), T::splat(0.0)); RRR_LINKS];
        let (mut sx, mut sy) = (T::splat(0.0), T::splat(0.0));
        for i in (0..RRR_LINKS).rev() {
            let (ci, si) = cs[i];
            let l = T::splat(self.lengths[i]);
            sx = sx - l * si;
            sy = sy + l * ci;
            columns[i] = (sx, sy);
        }
        columns
    }

    /// The absolute rates `phidot` and the joint rates, rad/s, by J's
    /// structure: with the absolute rates phidot_i = qdot_1 + ... + qdot_i
    /// and n_i = (-sin phi_i, cos phi_i), v = sum_i L_i phidot_i n_i and
    /// psidot = phidot_3; so L1 phidot_1 n_1 + L2 phidot_2 n_2 = v - L3
    /// psidot n_3 =: u and, crossing with n_2 and with n_1 (n_1 × n_2 =
    /// sin q2), phidot_1 = L2 (u · e_2) / det, phidot_2 = -L1 (u · e_1) /
    /// det (e_i = (cos phi_i, sin phi_i)). `w` is psidot.
    #[inline(always)]
    fn rates<T: Real>(
        &self,
        wr: &Wrist<T>,
        cs: &[(T, T); RRR_LINKS],
        inv_det: T,
        w: T,
    ) -> ([T; RRR_LINKS], [T; RRR_LINKS]) {
        let l3 = T::splat(self.lengths[2]);
        let (c3, s3) = wr.ee;
        let (w1, w2) = self.solve(cs, inv_det, (wr.vc.0 + l3 * s3 * w, wr.vc.1 - l3 * c3 * w));
        ([w1, w2, w], [w1, w2 - w1, w - w2])
    }

    /// `(phidot_1, phidot_2)` from `u` (see [`Constants::rates`]).
    #[inline(always)]
    fn solve<T: Real>(&self, cs: &[(T, T); RRR_LINKS], inv_det: T, u: (T, T)) -> (T, T) {
        let [(c1, s1), (c2, s2), _] = *cs;
        let [l1, l2, _] = self.lengths;
        (
            T::splat(l2) * (u.0 * c2 + u.1 * s2) * inv_det,
            T::splat(-l1) * (u.0 * c1 + u.1 * s1) * inv_det,
        )
    }

    /// The joint accelerations, rad/s², and torques, N·m: a = sum_i L_i
    /// (phiddot_i n_i - phidot_i^2 e_i), psiddot = phiddot_3 (J qddot +
    /// Jdot qdot, Jdot qdot = -sum_i L_i phidot_i^2 e_i); `dw` is psiddot.
    #[inline(always)]
    fn accelerations<T: Real>(
        &self,
        cfg: &ArmConfig,
        wr: &Wrist<T>,
        cs: &[(T, T); RRR_LINKS],
        phidot: &[T; RRR_LINKS],
        inv_det: T,
        dw: T,
    ) -> ([T; RRR_LINKS], [T; RRR_LINKS]) {
        let l3 = T::splat(self.lengths[2]);
        let (c3, s3) = wr.ee;
        let mut u = (wr.ac.0 - l3 * dw * -s3, wr.ac.1 - l3 * dw * c3);
        for i in 0..RRR_LINKS {
            let (ci, si) = cs[i];
            let centripetal = T::splat(self.lengths[i]) * phidot[i] * phidot[i];
            u = (u.0 + centripetal * ci, u.1 + centripetal * si);
        }
        let (a1, a2) = self.solve(cs, inv_det, u);
        let tau = self.newton_euler(cs, phidot, &[a1, a2, dw], cfg);
        ([a1, a2 - a1, dw - a2], tau)
    }

    /// dynamics::inverse_dynamics for three links, given the directions
    /// `cs` (cos, sin) of the links' absolute angles and their absolute
    /// rates `w` and accelerations `dw` (rad/s, rad/s²).
    #[inline(always)]
    fn newton_euler<T: Real>(
        &self,
        cs: &[(T, T); RRR_LINKS],
        w: &[T; RRR_LINKS],
        dw: &[T; RRR_LINKS],
        cfg: &ArmConfig,
    ) -> [T; RRR_LINKS] {
        let zero = (T::splat(0.0), T::splat(0.0));
        let mut com_offset = [zero; RRR_LINKS];
        let mut to_next = [zero; RRR_LINKS];
        let mut com_acc = [zero; RRR_LINKS];
        let mut joint_acc = (T::splat(-cfg.gravity.x), T::splat(-cfg.gravity.y));
        for i in 0..RRR_LINKS {
            let (c, s, dw) = (cs[i].0, cs[i].1, dw[i]);
            let b = &self.bodies[i];
            let (com_x, com_y) = (T::splat(b.com_in_link.x), T::splat(b.com_in_link.y));
            let rc = (c * com_x - s * com_y, s * com_x + c * com_y);
            let length = T::splat(b.length);
            let l = (c * length, s * length);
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
        let cross = |a: (T, T), b: (T, T)| a.0 * b.1 - a.1 * b.0;
        let mut force = zero;
        let mut moment = T::splat(0.0);
        let mut tau = [T::splat(0.0); RRR_LINKS];
        for i in (0..RRR_LINKS).rev() {
            let b = &self.bodies[i];
            let mass = T::splat(b.mass);
            let inertial = (com_acc[i].0 * mass, com_acc[i].1 * mass);
            // moment += ..., the sum on the right first.
            moment = moment
                + (T::splat(b.inertia) * dw[i]
                    + cross(com_offset[i], inertial)
                    + cross(to_next[i], force));
            force = (force.0 + inertial.0, force.1 + inertial.1);
            tau[i] = moment;
        }
        tau
    }
}

/// The arm's power (as nalgebra sums: `qdot.dot(&tau).abs()`, or
/// `qdot.component_mul(&tau).abs().sum()`), W.
#[inline(always)]
fn power<T: Real>(sum: Power, qdot: &[T; RRR_LINKS], tau: &[T; RRR_LINKS]) -> T {
    let p = |j: usize| qdot[j] * tau[j];
    match sum {
        Power::Net => (p(0) + p(1) + p(2)).abs(),
        Power::Absolute => T::splat(0.0) + p(0).abs() + p(1).abs() + p(2).abs(),
    }
}
