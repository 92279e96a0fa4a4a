//! The geometric subproblems of inverse kinematics (Paden–Kahan 1–3 and
//! Elias and Wen's subproblem 4, as in their IK-Geo paper, 2022), each a
//! short closed form. `R(k, θ)` is the rotation by `θ` (rad) about the unit
//! axis `k`: `R p = cos θ p + sin θ (k × p) + (1 − cos θ)(k · p) k`.
//!
//! Every function returns exact solutions, and near-exact ones within a
//! relative [`NEAR_MISS`] (a tangent case that rounding pushed just out of
//! reach): the caller polishes each candidate on the real chain and keeps
//! only those that then meet the target, so a spurious candidate costs a
//! polish and nothing else.

use std::f64::consts::PI;

use nalgebra::Vector3;

/// A subproblem with no exact solution is still answered (by its tangent
/// or best-fit angle) when it misses by at most this fraction of its scale.
pub const NEAR_MISS: f64 = 1e-6;

/// `R(k, θ) p`.
pub fn rotate(k: &Vector3<f64>, theta: f64, p: &Vector3<f64>) -> Vector3<f64> {
    let (s, c) = theta.sin_cos();
    p * c + k.cross(p) * s + k * (k.dot(p) * (1.0 - c))
}

/// Subproblem 1: the `θ` with `R(k, θ) p1 = p2` (least squares: the angle
/// between the components of `p1` and `p2` normal to `k`). `None` when
/// `p1` has no component normal to `k` (every angle fits equally).
pub fn sp1(k: &Vector3<f64>, p1: &Vector3<f64>, p2: &Vector3<f64>) -> Option<f64> {
    let a = p1 - k * k.dot(p1);
    let b = p2 - k * k.dot(p2);
    if a.norm() == 0.0 || b.norm() == 0.0 {
        return None;
    }
    Some(k.dot(&a.cross(&b)).atan2(a.dot(&b)))
}

/// Subproblem 4: every `θ` with `hᵀ R(k, θ) p = d` (at most two).
pub fn sp4(h: &Vector3<f64>, k: &Vector3<f64>, p: &Vector3<f64>, d: f64) -> Vec<f64> {
    // hᵀ R p = A cos θ + B sin θ + (k·p)(k·h) with A = hᵀ (p − (k·p) k), B = hᵀ (k × p).
    let kp = k.dot(p);
    let a = h.dot(&(p - k * kp));
    let b = h.dot(&k.cross(p));
    let c = d - kp * k.dot(h);
    let rho = a.hypot(b);
    let scale = h.norm() * p.norm();
    if rho <= NEAR_MISS * scale {
        return Vec::new();
    }
    let phi = b.atan2(a);
    let ratio = c / rho;
    if ratio.abs() > 1.0 + NEAR_MISS * scale / rho {
        return Vec::new();
    }
    if ratio.abs() >= 1.0 {
        return vec![if ratio > 0.0 { phi } else { phi + PI }];
    }
    let delta = ratio.acos();
    vec![phi + delta, phi - delta]
}

/// Subproblem 3: every `θ` with `|R(k, θ) p1 − p2| = d`, as subproblem 4:
/// `p2ᵀ R p1 = (|p1|² + |p2|² − d²) / 2`.
pub fn sp3(k: &Vector3<f64>, p1: &Vector3<f64>, p2: &Vector3<f64>, d: f64) -> Vec<f64> {
    sp4(
        p2,
        k,
        p1,
        0.5 * (p1.norm_squared() + p2.norm_squared() - d * d),
    )
}

/// Subproblem 2: every `(θ1, θ2)` with `R(k1, θ1) p1 = R(k2, θ2) p2`: `θ1`
/// from subproblem 4 (`k2ᵀ R(k1, θ1) p1 = k2ᵀ p2`), then `θ2` from
/// subproblem 1, each pair checked to fit within [`NEAR_MISS`].
pub fn sp2(
    k1: &Vector3<f64>,
    p1: &Vector3<f64>,
    k2: &Vector3<f64>,
    p2: &Vector3<f64>,
) -> Vec<(f64, f64)> {
    let scale = p1.norm().max(p2.norm());
    let mut out = Vec::with_capacity(2);
    for t1 in sp4(k2, k1, p1, k2.dot(p2)) {
        let target = rotate(k1, t1, p1);
        if let Some(t2) = sp1(k2, p2, &target) {
            if (rotate(k2, t2, p2) - target).norm() <= NEAR_MISS * scale.max(1e-300) * 10.0 {
                out.push((t1, t2));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn unit(v: [f64; 3]) -> Vector3<f64> {
        Vector3::from(v).normalize()
    }

    proptest! {
        #[test]
        fn each_subproblem_recovers_the_angles_that_made_its_data(
            k1 in prop::array::uniform3(-1.0f64..1.0), k2 in prop::array::uniform3(-1.0f64..1.0),
            p in prop::array::uniform3(-1.0f64..1.0), h in prop::array::uniform3(-1.0f64..1.0),
            t1 in -3.1f64..3.1, t2 in -3.1f64..3.1,
        ) {
            let (k1, k2, p, h) = (unit(k1), unit(k2), Vector3::from(p), Vector3::from(h));
            prop_assume!(k1.cross(&k2).norm() > 0.1 && k1.cross(&p).norm() > 0.1 && k2.cross(&p).norm() > 0.1);
            let close = |a: f64, b: f64| (a - b + PI).rem_euclid(2.0 * PI) - PI;
            // 1: R(k1, t1) p is reached from p.
            let q = rotate(&k1, t1, &p);
            prop_assert!(close(sp1(&k1, &p, &q).expect("defined"), t1).abs() < 1e-9);
            // 4 and 3: the generating angle is among the solutions.
            let s4 = sp4(&h, &k1, &p, h.dot(&q));
            prop_assert!(s4.iter().any(|s| close(*s, t1).abs() < 1e-6), "{s4:?} vs {t1}");
            let s3 = sp3(&k1, &p, &h, (q - h).norm());
            prop_assert!(s3.iter().any(|s| close(*s, t1).abs() < 1e-6), "{s3:?} vs {t1}");
            for s in s3 { prop_assert!(((rotate(&k1, s, &p) - h).norm() - (q - h).norm()).abs() < 1e-9); }
            // 2: R(k1, t1) p = R(k2, t2) p2 with p2 = R(k2, -t2) R(k1, t1) p.
            let p2 = rotate(&k2, -t2, &q);
            let s2 = sp2(&k1, &p, &k2, &p2);
            prop_assert!(s2.iter().any(|(a, b)| close(*a, t1).abs() < 1e-6 && close(*b, t2).abs() < 1e-6), "{s2:?}");
            for (a, b) in s2 { prop_assert!((rotate(&k1, a, &p) - rotate(&k2, b, &p2)).norm() < 1e-9); }
        }
    }
}
