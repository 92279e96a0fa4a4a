//! Planar serial-arm kinematics (docs/model.md §2): forward kinematics, the Jacobian
//! of the end-effector (EE) in `(x, y, psi)` (eq. 11 without the spatial
//! form's zero rows), its analytic time derivative, and the two closed-form
//! inverse-kinematics branches of a three-link (RRR) arm.
//!
//! Frames and units: joint angles `q` in rad, relative (joint `i` turns link
//! `i` against link `i-1`); positions in the world frame, m; the EE
//! orientation is the absolute angle of the last link, `q1 + q2 + q3`, rad.

use std::f64::consts::PI;

use nalgebra::{Matrix3, Vector2, Vector3};

use super::model::{Arm, Branch};

/// Wraps an angle into `(-pi, pi]`, rad.
pub fn wrap_angle(angle: f64) -> f64 {
    let y = angle.rem_euclid(2.0 * PI);
    if y > PI {
        y - 2.0 * PI
    } else {
        y
    }
}

/// Absolute angles `phi_j = q_1 + ... + q_j` of the links, rad.
fn absolute_angles(q: &Vector3<f64>) -> [f64; 3] {
    [q[0], q[0] + q[1], q[0] + q[1] + q[2]]
}

/// EE pose `(x, y, orientation)` in the world frame: m, m, rad.
pub fn forward(arm: &Arm, q: &Vector3<f64>) -> Vector3<f64> {
    let phi = absolute_angles(q);
    let mut p = arm.base_in_world;
    for (link, a) in arm.links.iter().zip(phi) {
        p += link.length * Vector2::new(a.cos(), a.sin());
    }
    Vector3::new(p.x, p.y, phi[2])
}

/// The EE Jacobian in `(x, y, psi)`: `d(pose)/dq` (eq. 11). Column `i`:
/// `(-sum_{j>=i} L_j sin phi_j, sum_{j>=i} L_j cos phi_j, 1)`.
pub fn jacobian(arm: &Arm, q: &Vector3<f64>) -> Matrix3<f64> {
    let phi = absolute_angles(q);
    let mut j = Matrix3::zeros();
    let (mut sx, mut sy) = (0.0, 0.0);
    for i in (0..3).rev() {
        let l = arm.links[i].length;
        sx -= l * phi[i].sin();
        sy += l * phi[i].cos();
        j[(0, i)] = sx;
        j[(1, i)] = sy;
        j[(2, i)] = 1.0;
    }
    j
}

/// The Jacobian's time derivative along `qdot`: column `i` is
/// `(-sum_{j>=i} L_j cos phi_j phidot_j, -sum_{j>=i} L_j sin phi_j phidot_j, 0)`
/// with `phidot_j = qdot_1 + ... + qdot_j`.
pub fn jacobian_rate(arm: &Arm, q: &Vector3<f64>, qdot: &Vector3<f64>) -> Matrix3<f64> {
    let phi = absolute_angles(q);
    let phidot = absolute_angles(qdot);
    let mut jd = Matrix3::zeros();
    let (mut sx, mut sy) = (0.0, 0.0);
    for i in (0..3).rev() {
        let l = arm.links[i].length;
        sx -= l * phi[i].cos() * phidot[i];
        sy -= l * phi[i].sin() * phidot[i];
        jd[(0, i)] = sx;
        jd[(1, i)] = sy;
    }
    jd
}

/// Closed-form RRR inverse kinematics (docs/model.md §2) for the EE at `ee_in_world`
/// (m) with absolute orientation `orientation` (rad). `None` when the wrist
/// point is out of reach (`X^2 + Y^2 - c^2 < 0`). The angles are not wrapped.
pub fn inverse(
    arm: &Arm,
    ee_in_world: Vector2<f64>,
    orientation: f64,
    branch: Branch,
) -> Option<Vector3<f64>> {
    let [l1, l2, l3] = [0, 1, 2].map(|i| arm.links[i].length);
    let wrist =
        ee_in_world - l3 * Vector2::new(orientation.cos(), orientation.sin()) - arm.base_in_world;
    let (x, y) = (wrist.x, wrist.y);
    let rho2 = x * x + y * y;
    let c = (rho2 + l1 * l1 - l2 * l2) / (2.0 * l1);
    let disc = rho2 - c * c;
    if disc < 0.0 || disc.is_nan() {
        return None;
    }
    let q1 = y.atan2(x) + branch.sign() * disc.sqrt().atan2(c);
    let q2 = (y - l1 * q1.sin()).atan2(x - l1 * q1.cos()) - q1;
    let q3 = orientation - q1 - q2;
    Some(Vector3::new(q1, q2, q3))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::paper_links;
    use proptest::prelude::*;

    fn arm(base: (f64, f64)) -> Arm {
        crate::testing::arm(Vector2::new(base.0, base.1), 0.0, paper_links(), None)
    }

    #[test]
    fn forward_kinematics_of_a_hand_placed_pose() {
        // q = (90°, -90°, 0): link 1 straight up, links 2 and 3 to the right.
        let a = arm((0.5, -0.25));
        let p = forward(&a, &Vector3::new(PI / 2.0, -PI / 2.0, 0.0));
        assert!((p.x - (0.5 + 1.0)).abs() < 1e-12);
        assert!((p.y - (-0.25 + 0.8)).abs() < 1e-12);
        assert!(p.z.abs() < 1e-15);
    }

    #[test]
    fn wrap_angle_lands_in_the_half_open_interval() {
        assert_eq!(wrap_angle(PI), PI);
        assert_eq!(wrap_angle(-PI), PI);
        assert!((wrap_angle(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-15);
        assert!((wrap_angle(-7.0) - (-7.0 + 2.0 * PI)).abs() < 1e-15);
        assert_eq!(wrap_angle(0.25), 0.25);
    }

    #[test]
    fn det_of_the_jacobian_is_l1_l2_sin_q2() {
        let a = arm((0.0, 0.0));
        let q = Vector3::new(0.3, 1.1, -0.7);
        let det = jacobian(&a, &q).determinant();
        assert!((det - 0.8 * 0.6 * 1.1_f64.sin()).abs() < 1e-14);
    }

    #[test]
    fn an_out_of_reach_target_has_no_solution() {
        let a = arm((0.0, 0.0));
        assert!(inverse(&a, Vector2::new(2.0, 0.0), 0.0, Branch::Positive).is_none());
        assert!(inverse(&a, Vector2::new(1.5, 1.2), 0.3, Branch::Negative).is_none());
    }

    proptest! {
        #[test]
        fn jacobian_equals_central_differences_of_forward_kinematics(
            q in prop::array::uniform3(-3.0f64..3.0)
        ) {
            let a = arm((0.1, -0.2));
            let q = Vector3::from(q);
            let j = jacobian(&a, &q);
            let h = 1e-6;
            for i in 0..3 {
                let mut qp = q; qp[i] += h;
                let mut qm = q; qm[i] -= h;
                let col = (forward(&a, &qp) - forward(&a, &qm)) / (2.0 * h);
                for r in 0..3 {
                    prop_assert!((col[r] - j[(r, i)]).abs() < 1e-8, "J[{r},{i}]");
                }
            }
        }

        #[test]
        fn jacobian_rate_equals_the_derivative_of_the_jacobian_along_the_motion(
            q in prop::array::uniform3(-3.0f64..3.0),
            qd in prop::array::uniform3(-2.0f64..2.0),
        ) {
            let a = arm((0.0, 0.0));
            let (q, qd) = (Vector3::from(q), Vector3::from(qd));
            let h = 1e-6;
            let fd = (jacobian(&a, &(q + qd * h)) - jacobian(&a, &(q - qd * h))) / (2.0 * h);
            let jd = jacobian_rate(&a, &q, &qd);
            prop_assert!((fd - jd).abs().max() < 1e-7);
        }

        #[test]
        fn forward_of_inverse_returns_the_target_on_both_branches(
            q in prop::array::uniform3(-3.0f64..3.0),
        ) {
            // Targets generated from a reachable pose, so each branch has a solution.
            let a = arm((0.3, 0.1));
            let q = Vector3::from(q);
            prop_assume!(q[1].sin().abs() > 1e-3);
            let target = forward(&a, &q);
            let mut solutions = vec![];
            for b in [Branch::Positive, Branch::Negative] {
                let s = inverse(&a, target.xy(), target.z, b).expect("reachable");
                let back = forward(&a, &s);
                prop_assert!((back.xy() - target.xy()).norm() < 1e-9);
                prop_assert!(wrap_angle(back.z - target.z).abs() < 1e-9);
                solutions.push(wrap_angle(s[1]));
            }
            // The two branches are the elbow's mirror images: q2 of opposite sign.
            prop_assert!((solutions[0] + solutions[1]).abs() < 1e-7);
            // And the original pose is one of them.
            prop_assert!(solutions.iter().any(|s2| (s2 - wrap_angle(q[1])).abs() < 1e-7));
        }
    }
}
