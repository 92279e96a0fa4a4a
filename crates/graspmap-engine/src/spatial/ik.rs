//! Every inverse-kinematics solution of a six-joint chain at one tool pose,
//! with the representatives, order, labels and t0 reasons the answers use.
//!
//! Method (docs/ik.md says why): the chain's geometry picks one of three
//! routes, detected once per arm with [`FAMILY_TOLERANCE`]:
//! - **three parallel axes** (2, 3, 4 parallel; axes 5 and 6 intersecting:
//!   UR arms, Unitree Z1), or the same on the reversed chain: closed forms
//!   from subproblems 1, 3 and 4, up to 8 solutions;
//! - **a spherical wrist** (axes 4, 5, 6 through one point) whose first three
//!   axes have two intersecting or two parallel neighbours (Kinova Jaco,
//!   OPW arms), or a **spherical shoulder** (axes 1, 2, 3 through one point:
//!   Panda and xArm7 with joint 7 locked) by reversing the chain: closed
//!   forms from subproblems 1–4, up to 8 solutions;
//! - any other chain (or one with a prismatic joint): a deterministic
//!   multi-start search, bounded by [`NUMERIC_STARTS`] starts of at most
//!   [`NUMERIC_ITERATIONS`] damped steps each, polling the stop flag.
//!
//! Every candidate is then polished by Newton's method on the real chain to
//! [`NEWTON_TOLERANCE`] and kept only when it meets the target within
//! [`POSITION_TOLERANCE`] and [`ROTATION_TOLERANCE`], so the geometry a
//! closed form assumes (axes parallel or concurrent within the tolerance)
//! never leaks into an answer.
//!
//! Frames and units: the tool target in the world; POE form at `q = 0`
//! (each axis's unit direction `h_i` and a point `r_i` on it, world frame, m).

use std::f64::consts::PI;
use std::sync::atomic::{AtomicBool, Ordering};

use nalgebra::{IsometryMatrix3, Matrix6, Rotation3, Unit, Vector3, Vector6};

use super::chain::{Chain, Motion, ACTIVE_JOINTS};
use super::kinematics::{frames, jacobian_of, log3, Frames, Joints};
use super::subproblems::{rotate, sp1, sp2, sp3, sp4};
use crate::Error;

/// Axes count as parallel when `|h_i × h_j|` is at most this, and as
/// intersecting when the lines pass within this distance (m). xArm7's
/// URDF rounds π/2 to 1.5708, which leaves its shoulder axes 4e-6 rad and
/// 1e-6 m from concurrent: a closed form on the ideal geometry and Newton
/// on the real one then find its solutions.
pub const FAMILY_TOLERANCE: f64 = 1e-5;
/// A solution meets the target's position within this, m.
pub const POSITION_TOLERANCE: f64 = 1e-10;
/// ... and its rotation within this, rad (`|log3(R* Rᵀ)|`).
pub const ROTATION_TOLERANCE: f64 = 1e-10;
/// Newton's method stops when both errors are at most this (m, rad).
pub const NEWTON_TOLERANCE: f64 = 1e-11;
/// Newton's method takes at most this many steps.
pub const NEWTON_STEPS: usize = 50;
/// A configuration is singular where `σmin(J)/σmax(J)` is below this.
pub const SINGULAR_RATIO: f64 = 1e-9;
/// Two solutions are the same when every joint differs by less than this
/// (rad modulo 2π, or m).
pub const SAME_SOLUTION: f64 = 1e-7;
/// Components within this compare equal when solutions are ordered.
pub const ORDER_TIE: f64 = 1e-9;
/// A value may pass its position limit by this much (rad or m).
pub const LIMIT_TOLERANCE: f64 = 1e-9;
/// The numerical search's starts (a Halton sequence over the joints' ranges).
pub const NUMERIC_STARTS: usize = 1000;
/// Damped steps per start before the polish.
pub const NUMERIC_ITERATIONS: usize = 60;
/// A 6-DOF chain has at most this many solutions; the search stops there.
pub const MAX_SOLUTIONS: usize = 16;

/// Which closed form a chain's geometry admits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Family {
    /// Axes 2, 3, 4 parallel, axes 5 and 6 intersecting.
    ThreeParallel,
    /// Axes 4, 5, 6 concurrent; the position part by one of four cases.
    SphericalWrist(PositionCase),
}

/// How the first three joints place the wrist centre.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PositionCase {
    /// Axes 1 and 2 intersect.
    FirstTwoIntersect,
    /// Axes 2 and 3 intersect.
    LastTwoIntersect,
    /// Axes 2 and 3 are parallel.
    LastTwoParallel,
    /// Axes 1 and 2 are parallel.
    FirstTwoParallel,
}

/// The route the solver takes for a chain.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// A closed form, on the chain as given or reversed (tool to base).
    Analytic {
        /// The closed form.
        family: Family,
        /// Whether it solves the reversed chain.
        reversed: bool,
    },
    /// The bounded multi-start search.
    Numerical,
}

/// One solution at t0.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// The representative (rad, m): each angle `mid + w`, `w` in `[−π, π)`.
    pub q0: Joints,
    /// The label from the signs of `w` of the branch joints, or `"all"`.
    pub branch: String,
    /// Whether the representative lies outside a joint's limits (by more
    /// than [`LIMIT_TOLERANCE`]): the configuration fails `joint_limit` at t0.
    pub outside_limits: bool,
}

/// All solutions at a pose, or why there are none.
#[derive(Debug, Clone, PartialEq)]
pub enum Solutions {
    /// Non-singular solutions, numbered by their position (lexicographic order).
    Found(Vec<Solution>),
    /// No solution reaches the pose.
    Unreachable,
    /// Only singular solutions reach it.
    Singular,
}

/// The chain in product-of-exponentials form at `q = 0`.
#[derive(Debug, Clone, Copy)]
struct Poe {
    h: [Vector3<f64>; ACTIVE_JOINTS],
    r: [Vector3<f64>; ACTIVE_JOINTS],
    home: IsometryMatrix3<f64>,
}

impl Poe {
    /// Tool to base: `T⁻¹ = exp(−ξ'_6 q_6) … exp(−ξ'_1 q_1) M⁻¹` with
    /// `ξ' = Ad(M⁻¹) ξ`, so joint `j` of the reversed chain is joint `5 − j`
    /// with axis `−R_Mᵀ h` through `M⁻¹ r`, at the same angle.
    fn reversed(&self) -> Poe {
        let inv = self.home.inverse();
        let mut h = [Vector3::zeros(); ACTIVE_JOINTS];
        let mut r = [Vector3::zeros(); ACTIVE_JOINTS];
        for j in 0..ACTIVE_JOINTS {
            let i = ACTIVE_JOINTS - 1 - j;
            h[j] = -(inv.rotation * self.h[i]);
            r[j] = inv.transform_point(&self.r[i].into()).coords;
        }
        Poe { h, r, home: inv }
    }
}

/// The closest points of two lines `a + s u`, `b + t v` (unit `u`, `v`)
/// and their distance; `None` for parallel lines.
fn closest(
    a: &Vector3<f64>,
    u: &Vector3<f64>,
    b: &Vector3<f64>,
    v: &Vector3<f64>,
) -> Option<(Vector3<f64>, f64)> {
    let uv = u.dot(v);
    let den = 1.0 - uv * uv;
    if den < FAMILY_TOLERANCE * FAMILY_TOLERANCE {
        return None;
    }
    let w = a - b;
    let s = (uv * v.dot(&w) - u.dot(&w)) / den;
    let t = (v.dot(&w) - uv * u.dot(&w)) / den;
    let (p, q) = (a + u * s, b + v * t);
    Some(((p + q) * 0.5, (p - q).norm()))
}

fn parallel(a: &Vector3<f64>, b: &Vector3<f64>) -> bool {
    a.cross(b).norm() <= FAMILY_TOLERANCE
}

/// The intersection point of axes `i` and `j` when they intersect (and are not parallel).
fn meet(p: &Poe, i: usize, j: usize) -> Option<Vector3<f64>> {
    closest(&p.r[i], &p.h[i], &p.r[j], &p.h[j])
        .and_then(|(m, d)| (d <= FAMILY_TOLERANCE).then_some(m))
}

/// The family of `p` with its reference points moved onto the
/// intersections the closed form needs, or `None`.
fn detect(p: &Poe) -> Option<(Family, Poe)> {
    let mut ideal = *p;
    let h = p.h[1];
    if parallel(&h, &p.h[2])
        && parallel(&h, &p.h[3])
        && !parallel(&h, &p.h[0])
        && !parallel(&h, &p.h[4])
    {
        if let Some(x) = meet(p, 4, 5) {
            ideal.r[4] = x;
            ideal.r[5] = x;
            return Some((Family::ThreeParallel, ideal));
        }
    }
    let w = meet(p, 3, 4)?;
    let w6 = meet(p, 4, 5)?;
    if (w - w6).norm() > FAMILY_TOLERANCE
        || meet(p, 3, 5).is_some_and(|x| (x - w).norm() > FAMILY_TOLERANCE)
    {
        return None;
    }
    let w = (w + w6) * 0.5;
    ideal.r[3] = w;
    ideal.r[4] = w;
    ideal.r[5] = w;
    let case = if let Some(x) = meet(p, 0, 1) {
        ideal.r[0] = x;
        ideal.r[1] = x;
        PositionCase::FirstTwoIntersect
    } else if let Some(x) = meet(p, 1, 2) {
        ideal.r[1] = x;
        ideal.r[2] = x;
        PositionCase::LastTwoIntersect
    } else if parallel(&p.h[1], &p.h[2]) && !parallel(&p.h[0], &p.h[1]) {
        PositionCase::LastTwoParallel
    } else if parallel(&p.h[0], &p.h[1]) && !parallel(&p.h[1], &p.h[2]) {
        PositionCase::FirstTwoParallel
    } else {
        return None;
    };
    Some((Family::SphericalWrist(case), ideal))
}

fn rot(h: &Vector3<f64>, q: f64) -> Rotation3<f64> {
    Rotation3::from_axis_angle(&Unit::new_unchecked(*h), q)
}

/// A unit vector normal to `h`.
fn normal(h: &Vector3<f64>) -> Vector3<f64> {
    let e = if h.x.abs() < 0.6 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    h.cross(&e).normalize()
}

/// The angle of the rotation `r` about `h` (which `r` is, up to rounding).
fn angle_about(h: &Vector3<f64>, r: &Rotation3<f64>) -> Option<f64> {
    let x = normal(h);
    sp1(h, &x, &(r * x))
}

/// The closed-form candidates of `family` on the (ideal) chain `p` for the target.
fn analytic(family: Family, p: &Poe, target: &IsometryMatrix3<f64>) -> Vec<Joints> {
    let r06 = target.rotation * p.home.rotation.inverse();
    let p6t = p.home.translation.vector - p.r[5];
    let d = target.translation.vector - r06 * p6t - p.r[0];
    let h = &p.h;
    let step = |i: usize| p.r[i + 1] - p.r[i];
    let mut out = Vec::new();
    match family {
        Family::ThreeParallel => {
            let k = h[1];
            let (p12, p23, p34, p45) = (step(0), step(1), step(2), step(3));
            for t1 in sp4(&k, &h[0], &d, k.dot(&(p12 + p23 + p34 + p45))) {
                let q1 = -t1;
                let r01 = rot(&h[0], q1);
                let c5 = k.dot(&(r01.inverse() * (r06 * h[5])));
                for q5 in sp4(&k, &h[4], &h[5], c5) {
                    let from = rotate(&h[4], -q5, &k);
                    let Some(t6) = sp1(&h[5], &from, &(r06.inverse() * (r01 * k))) else {
                        continue;
                    };
                    let q6 = -t6;
                    let r14 =
                        r01.inverse() * r06 * rot(&h[5], q6).inverse() * rot(&h[4], q5).inverse();
                    let Some(q14) = angle_about(&k, &r14) else {
                        continue;
                    };
                    let v = r01.inverse() * d - r14 * p45 - p12;
                    for q3 in sp3(&k, &p34, &(-p23), v.norm()) {
                        let u = p23 + rotate(&k, q3, &p34);
                        let Some(q2) = sp1(&k, &u, &v) else { continue };
                        out.push(Joints::from([q1, q2, q3, q14 - q2 - q3, q5, q6]));
                    }
                }
            }
        }
        Family::SphericalWrist(case) => {
            let (p12, p23, p34) = (step(0), step(1), step(2));
            let mut arm = Vec::new();
            match case {
                PositionCase::FirstTwoIntersect => {
                    for q3 in sp3(&h[2], &p34, &(-p23), d.norm()) {
                        let v = p23 + rotate(&h[2], q3, &p34);
                        for (t1, q2) in sp2(&h[0], &d, &h[1], &v) {
                            arm.push([-t1, q2, q3]);
                        }
                    }
                }
                PositionCase::LastTwoIntersect => {
                    for q1 in sp3(&h[0], &p12, &d, p34.norm()) {
                        let w = rotate(&h[0], -q1, &d) - p12;
                        for (t2, q3) in sp2(&h[1], &w, &h[2], &p34) {
                            arm.push([q1, -t2, q3]);
                        }
                    }
                }
                PositionCase::LastTwoParallel => {
                    let k = h[1];
                    for t1 in sp4(&k, &h[0], &d, k.dot(&(p12 + p23 + p34))) {
                        let q1 = -t1;
                        let v = rotate(&h[0], -q1, &d) - p12;
                        for q3 in sp3(&k, &p34, &(-p23), v.norm()) {
                            let u = p23 + rotate(&k, q3, &p34);
                            if let Some(q2) = sp1(&k, &u, &v) {
                                arm.push([q1, q2, q3]);
                            }
                        }
                    }
                }
                PositionCase::FirstTwoParallel => {
                    let k = h[0];
                    for q3 in sp4(&k, &h[2], &p34, k.dot(&d) - k.dot(&(p12 + p23))) {
                        let u = p23 + rotate(&h[2], q3, &p34);
                        for q1 in sp3(&k, &p12, &d, u.norm()) {
                            let w = d - rotate(&k, q1, &p12);
                            if let Some(q12) = sp1(&k, &u, &w) {
                                arm.push([q1, q12 - q1, q3]);
                            }
                        }
                    }
                }
            }
            for [q1, q2, q3] in arm {
                let r03 = rot(&h[0], q1) * rot(&h[1], q2) * rot(&h[2], q3);
                let r36 = r03.inverse() * r06;
                for (t4, q5) in sp2(&h[3], &(r36 * h[5]), &h[4], &h[5]) {
                    let q4 = -t4;
                    let rest = rot(&h[4], q5).inverse() * rot(&h[3], q4).inverse() * r36;
                    if let Some(q6) = angle_about(&h[5], &rest) {
                        out.push(Joints::from([q1, q2, q3, q4, q5, q6]));
                    }
                }
            }
        }
    }
    out
}

/// The pose error `(p* − p, log3(R* Rᵀ))`, world frame (m, rad).
pub fn pose_error(target: &IsometryMatrix3<f64>, at: &IsometryMatrix3<f64>) -> Vector6<f64> {
    let mut e = Vector6::zeros();
    e.fixed_rows_mut::<3>(0)
        .copy_from(&(target.translation.vector - at.translation.vector));
    e.fixed_rows_mut::<3>(3)
        .copy_from(&log3(&(target.rotation * at.rotation.inverse())));
    e
}

fn within(e: &Vector6<f64>, position: f64, rotation: f64) -> bool {
    e.fixed_rows::<3>(0).norm() <= position && e.fixed_rows::<3>(3).norm() <= rotation
}

/// `σmin(J) / σmax(J) < SINGULAR_RATIO`, skipping the SVD when
/// `|det J| / ‖J‖_F⁶ ≥ SINGULAR_RATIO` already proves the ratio above it
/// (`σmin/σmax ≥ σmin σ2…σ6 / σmax⁶ = |det| / σmax⁶ ≥ |det| / ‖J‖_F⁶`).
pub fn is_singular(j: &Matrix6<f64>, det: f64) -> bool {
    let f = j.norm();
    if det.abs() >= SINGULAR_RATIO * f.powi(6) {
        return false;
    }
    let sv = j.svd(false, false).singular_values;
    let max = sv.max();
    max.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) || sv.min() / max < SINGULAR_RATIO
}

/// Newton's method `q ← q + J⁻¹ e` from `q` until both errors are at most
/// [`NEWTON_TOLERANCE`] (tested before each step and after the last of
/// [`NEWTON_STEPS`]); `None` when it has not converged. Returns the
/// converged joints with their frames.
pub fn newton(
    chain: &Chain,
    target: &IsometryMatrix3<f64>,
    mut q: Joints,
) -> Option<(Joints, Frames)> {
    for step in 0..=NEWTON_STEPS {
        let f = frames(chain, &q);
        let e = pose_error(target, &f.tool);
        if within(&e, NEWTON_TOLERANCE, NEWTON_TOLERANCE) {
            return Some((q, f));
        }
        if step == NEWTON_STEPS || !e.iter().all(|v| v.is_finite()) {
            return None;
        }
        q += jacobian_of(chain, &f).lu().solve(&e)?;
    }
    None
}

/// The inverse-kinematics solver of one chain (its route is fixed once).
#[derive(Debug, Clone)]
pub struct Solver<'c> {
    chain: &'c Chain,
    method: Method,
    /// The ideal POE chain of the closed form (reversed when the method says so).
    ideal: Option<(Family, Poe)>,
}

impl<'c> Solver<'c> {
    /// Detects the chain's family (all joints turning) or falls back to the search.
    pub fn new(chain: &'c Chain) -> Self {
        let turning = chain.joints().iter().all(|j| j.motion.is_rotation());
        let f = frames(chain, &Joints::zeros());
        let poe = Poe {
            h: f.axes,
            r: f.origins,
            home: f.tool,
        };
        let found = if turning {
            detect(&poe)
                .map(|d| (d, false))
                .or_else(|| detect(&poe.reversed()).map(|d| (d, true)))
        } else {
            None
        };
        match found {
            Some(((family, ideal), reversed)) => Self {
                chain,
                method: Method::Analytic { family, reversed },
                ideal: Some((family, ideal)),
            },
            None => Self {
                chain,
                method: Method::Numerical,
                ideal: None,
            },
        }
    }

    /// The route taken.
    pub fn method(&self) -> Method {
        self.method
    }

    /// Raw candidates (before polishing) for the target.
    fn candidates(
        &self,
        target: &IsometryMatrix3<f64>,
        stop: &AtomicBool,
    ) -> Result<Vec<Joints>, Error> {
        match (self.method, &self.ideal) {
            (Method::Analytic { reversed, .. }, Some((family, ideal))) => {
                if reversed {
                    let raw = analytic(*family, ideal, &target.inverse());
                    Ok(raw
                        .into_iter()
                        .map(|q| Joints::from_fn(|i, _| q[ACTIVE_JOINTS - 1 - i]))
                        .collect())
                } else {
                    Ok(analytic(*family, ideal, target))
                }
            }
            _ => self.search(target, stop),
        }
    }

    /// The multi-start search: Levenberg–Marquardt steps from each start of
    /// a Halton sequence (bases 2, 3, 5, 7, 11, 13) over `[−π, π)` for a
    /// turning joint and the limits for a prismatic one.
    fn search(
        &self,
        target: &IsometryMatrix3<f64>,
        stop: &AtomicBool,
    ) -> Result<Vec<Joints>, Error> {
        const BASES: [u32; 6] = [2, 3, 5, 7, 11, 13];
        let mut found: Vec<Joints> = Vec::new();
        for s in 0..NUMERIC_STARTS {
            if stop.load(Ordering::Relaxed) {
                return Err(Error::Cancelled);
            }
            let mut q = Joints::from_fn(|i, _| {
                let u = halton(s as u32 + 1, BASES[i]);
                match self.chain.joints()[i].motion {
                    Motion::Prismatic { lower, upper } => lower + u * (upper - lower),
                    _ => -PI + 2.0 * PI * u,
                }
            });
            let mut lambda = 1e-3;
            let mut f = frames(self.chain, &q);
            let mut e = pose_error(target, &f.tool);
            for _ in 0..NUMERIC_ITERATIONS {
                if within(&e, 1e-8, 1e-8) {
                    break;
                }
                let j = jacobian_of(self.chain, &f);
                let jt = j.transpose();
                let a = jt * j + Matrix6::identity() * lambda;
                let Some(dq) = a.cholesky().map(|c| c.solve(&(jt * e))) else {
                    break;
                };
                let trial = q + dq;
                let ft = frames(self.chain, &trial);
                let et = pose_error(target, &ft.tool);
                if et.norm() < e.norm() {
                    (q, f, e) = (trial, ft, et);
                    lambda = (lambda / 3.0).max(1e-12);
                } else {
                    lambda *= 4.0;
                }
            }
            if !within(&e, 1e-6, 1e-6) {
                continue;
            }
            // Polished before comparing, so that two rough ends of one
            // solution count once towards the early stop.
            let Some((q, _)) = newton(self.chain, target, q) else {
                continue;
            };
            if !found.iter().any(|x| same(self.chain, x, &q)) {
                found.push(q);
                if found.len() >= MAX_SOLUTIONS {
                    break;
                }
            }
        }
        Ok(found)
    }

    /// Every solution at `target` (the model's t0 rules), labelled by the signs
    /// of `branch_joints` (active-joint indices). Polls `stop`.
    pub fn solve(
        &self,
        target: &IsometryMatrix3<f64>,
        branch_joints: &[usize],
        stop: &AtomicBool,
    ) -> Result<Solutions, Error> {
        let mut singular = false;
        let mut kept: Vec<Joints> = Vec::new();
        for raw in self.candidates(target, stop)? {
            let Some((q, f)) = newton(self.chain, target, raw) else {
                continue;
            };
            if !within(
                &pose_error(target, &f.tool),
                POSITION_TOLERANCE,
                ROTATION_TOLERANCE,
            ) {
                continue;
            }
            let rep = representative(self.chain, &q);
            let prismatic_ok =
                self.chain
                    .joints()
                    .iter()
                    .zip(rep.iter())
                    .all(|(j, v)| match j.motion {
                        Motion::Prismatic { lower, upper } => {
                            *v >= lower - LIMIT_TOLERANCE && *v <= upper + LIMIT_TOLERANCE
                        }
                        _ => true,
                    });
            if !prismatic_ok {
                continue;
            }
            let j = jacobian_of(self.chain, &f);
            if is_singular(&j, j.determinant()) {
                singular = true;
                continue;
            }
            match kept.iter().position(|k| same(self.chain, k, &rep)) {
                Some(i) => {
                    if lexicographic(&rep, &kept[i]) == std::cmp::Ordering::Less {
                        kept[i] = rep;
                    }
                }
                None => kept.push(rep),
            }
        }
        if kept.is_empty() {
            return Ok(if singular {
                Solutions::Singular
            } else {
                Solutions::Unreachable
            });
        }
        // Insertion sort: the tie rule is not a total order, which the
        // standard sorts may refuse; there are at most a few dozen.
        for i in 1..kept.len() {
            let mut k = i;
            while k > 0 && lexicographic(&kept[k], &kept[k - 1]) == std::cmp::Ordering::Less {
                kept.swap(k, k - 1);
                k -= 1;
            }
        }
        Ok(Solutions::Found(
            kept.into_iter()
                .map(|q0| Solution {
                    branch: label(self.chain, &q0, branch_joints),
                    outside_limits: outside_limits(self.chain, &q0),
                    q0,
                })
                .collect(),
        ))
    }
}

/// The `i`-th point of the van der Corput sequence in `base`, in `[0, 1)`.
fn halton(mut i: u32, base: u32) -> f64 {
    let (mut f, mut r) = (1.0, 0.0);
    while i > 0 {
        f /= base as f64;
        r += f * (i % base) as f64;
        i /= base;
    }
    r
}

/// The midpoint a joint's representative is centred on: the limits'
/// midpoint for a revolute joint, 0 for continuous and prismatic ones.
pub fn mid(motion: Motion) -> f64 {
    match motion {
        Motion::Revolute { lower, upper } => 0.5 * (lower + upper),
        _ => 0.0,
    }
}

/// `w = q − mid` reduced into `[−π, π)`, then lowered by 2π above `π − 1e-9`.
fn offset(q: f64, mid: f64) -> f64 {
    let mut w = (q - mid + PI).rem_euclid(2.0 * PI) - PI;
    if w > PI - 1e-9 {
        w -= 2.0 * PI;
    }
    w
}

/// Each turning joint's angle as `mid + w`; prismatic values as they are.
pub fn representative(chain: &Chain, q: &Joints) -> Joints {
    Joints::from_fn(|i, _| {
        let m = chain.joints()[i].motion;
        if m.is_rotation() {
            let c = mid(m);
            c + offset(q[i], c)
        } else {
            q[i]
        }
    })
}

/// Whether two solutions are the same (every joint within [`SAME_SOLUTION`],
/// angles modulo 2π).
fn same(chain: &Chain, a: &Joints, b: &Joints) -> bool {
    chain.joints().iter().enumerate().all(|(i, j)| {
        let d = a[i] - b[i];
        let d = if j.motion.is_rotation() {
            offset(d, 0.0).abs()
        } else {
            d.abs()
        };
        d < SAME_SOLUTION
    })
}

/// Lexicographic order, components within [`ORDER_TIE`] comparing equal.
pub fn lexicographic(a: &Joints, b: &Joints) -> std::cmp::Ordering {
    for i in 0..ACTIVE_JOINTS {
        if (a[i] - b[i]).abs() > ORDER_TIE {
            return a[i].total_cmp(&b[i]);
        }
    }
    std::cmp::Ordering::Equal
}

/// The branch label of a representative.
fn label(chain: &Chain, q0: &Joints, branch_joints: &[usize]) -> String {
    if branch_joints.is_empty() {
        return "all".to_string();
    }
    branch_joints
        .iter()
        .map(|&i| {
            if q0[i] - mid(chain.joints()[i].motion) > -1e-9 {
                '+'
            } else {
                '-'
            }
        })
        .collect()
}

/// Whether a turning joint's representative lies outside its limits.
fn outside_limits(chain: &Chain, q0: &Joints) -> bool {
    chain
        .joints()
        .iter()
        .zip(q0.iter())
        .any(|(j, v)| match j.motion {
            Motion::Revolute { lower, upper } => {
                *v < lower - LIMIT_TOLERANCE || *v > upper + LIMIT_TOLERANCE
            }
            _ => false,
        })
}

#[cfg(test)]
mod tests;
