//! The planar grasp matrix (docs/model.md §2, eq. 1 and 3): contact blocks, the
//! inverse condition number `C = sigma_min(G) / sigma_max(G)` and
//! `det(G G^T)` for the `grasp` dexterity mode.
//!
//! Frames and units: contact offsets `r_j` from the object's CoM, divided by
//! the length scale (dimensionless). `C` and `det(G G^T)` are invariant under
//! a rotation of the object, so the offsets may be given in the object frame.
//!
//! `G G^T = sum_j G_j G_j^T = [[n, 0, -Sy], [0, n, Sx], [-Sy, Sx, n + sum |r_j|^2]]`
//! with `S = sum_j r_j`. Its eigenvalues are `n` (eigenvector `(u, 0)`,
//! `u ⊥ (-Sy, Sx)`) and those of `[[n, |S|], [|S|, n + sum |r_j|^2]]`, whose
//! product is `n^2 + sum_{i<j} |r_i - r_j|^2` (Lagrange's identity) and whose
//! smaller one is at most `n`. So `sigma_max^2 = lambda_+`,
//! `sigma_min^2 = lambda_- = det2 / lambda_+`, `C = sqrt(det2) / lambda_+` and
//! `det(G G^T) = n det2`: closed forms without cancellation.

use nalgebra::{Matrix3, Vector2};

/// The contact block `G_j = [[1, 0, 0], [0, 1, 0], [-r_y, r_x, 1]]`: maps a
/// contact wrench to an object wrench.
pub fn contact_block(r: Vector2<f64>) -> Matrix3<f64> {
    Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, -r.y, r.x, 1.0)
}

/// The two invariants of a grasp that the index uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GraspInvariants {
    /// `sigma_min(G) / sigma_max(G)`, in `(0, 1]`.
    pub inverse_condition: f64,
    /// `det(G G^T)`, >= 1.
    pub gram_determinant: f64,
}

/// `C` and `det(G G^T)` for contacts at `offsets` (already divided by the
/// length scale). The sums run over the offsets sorted by coordinates, so
/// any order of the same contacts gives the same bits.
pub fn invariants(offsets: &[Vector2<f64>]) -> GraspInvariants {
    invariants_in_place(&mut offsets.to_vec())
}

/// [`invariants`] of the contacts at `r`, sorting `r` in place (no copy:
/// the sweeps call it once per assignment).
pub fn invariants_in_place(r: &mut [Vector2<f64>]) -> GraspInvariants {
    r.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    let n = r.len() as f64;
    let mut s = Vector2::zeros();
    let mut rho2 = 0.0;
    let mut spread = 0.0; // sum_{i<j} |r_i - r_j|^2
    for (i, ri) in r.iter().enumerate() {
        s += ri;
        rho2 += ri.norm_squared();
        for rj in &r[i + 1..] {
            spread += (ri - rj).norm_squared();
        }
    }
    let det2 = n * n + spread;
    let half_gap = 0.5 * rho2; // ((n + rho2) - n) / 2
    let lambda_max = n + half_gap + (half_gap * half_gap + s.norm_squared()).sqrt();
    GraspInvariants {
        inverse_condition: det2.sqrt() / lambda_max,
        gram_determinant: n * det2,
    }
}

/// [`invariants`] of two contacts at `a` and `b`, without the copy and the
/// sort: each of its sums then has two terms, and neither a sum of two
/// terms nor `|a − b|²` depends on their order, so these are
/// [`invariants`]'s bits (the planar pair sweep calls it once per pair it
/// scores).
pub fn pair_invariants(a: Vector2<f64>, b: Vector2<f64>) -> GraspInvariants {
    let n = 2.0;
    let s = a + b;
    let rho2 = a.norm_squared() + b.norm_squared();
    let spread = (a - b).norm_squared();
    let det2 = n * n + spread;
    let half_gap = 0.5 * rho2;
    let lambda_max = n + half_gap + (half_gap * half_gap + s.norm_squared()).sqrt();
    GraspInvariants {
        inverse_condition: det2.sqrt() / lambda_max,
        gram_determinant: n * det2,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;
    use proptest::prelude::*;

    /// The literal route: build `G = [G_1 ... G_n]` and take its SVD.
    fn by_svd(offsets: &[Vector2<f64>]) -> (f64, f64) {
        let mut g = DMatrix::zeros(3, 3 * offsets.len());
        for (j, r) in offsets.iter().enumerate() {
            g.view_mut((0, 3 * j), (3, 3)).copy_from(&contact_block(*r));
        }
        let sv = g.clone().svd(false, false).singular_values;
        let (min, max) = (sv.min(), sv.max());
        (min / max, (&g * g.transpose()).determinant())
    }

    #[test]
    fn one_contact_at_distance_rho_has_the_closed_form_c() {
        for rho in [0.0, 0.05, 0.3, 1.0, 7.5] {
            let expected =
                ((rho * rho + 4.0_f64).sqrt() - rho) / ((rho * rho + 4.0_f64).sqrt() + rho);
            let inv = invariants(&[Vector2::new(rho * 0.6, -rho * 0.8)]);
            assert!(
                (inv.inverse_condition - expected).abs() < 1e-15,
                "rho {rho}"
            );
            assert!((inv.gram_determinant - 1.0).abs() < 1e-15);
        }
    }

    #[test]
    fn two_contacts_have_det_8_plus_twice_their_squared_distance() {
        let (a, b) = (Vector2::new(-0.065, 0.02), Vector2::new(0.06, 0.02));
        let inv = invariants(&[a, b]);
        assert!((inv.gram_determinant - (8.0 + 2.0 * (a - b).norm_squared())).abs() < 1e-14);
    }

    #[test]
    fn paper_points_6_and_7_by_hand() {
        // Point 6 (-0.065, 0.02): rho^2 = 0.004625; C = (s - rho)/(s + rho),
        // s = sqrt(rho^2 + 4) = 2.001156..., rho = 0.068007...
        let rho6 = (0.065_f64.powi(2) + 0.02_f64.powi(2)).sqrt();
        let s = (rho6 * rho6 + 4.0).sqrt();
        let c6 = invariants(&[Vector2::new(-0.065, 0.02)]).inverse_condition;
        assert!((c6 - (s - rho6) / (s + rho6)).abs() < 1e-15);
        assert!((c6 - 0.934266).abs() < 1e-6);
        // Pair {6, 7}: S = (-0.005, 0.04), sum rho^2 = 0.004625 + 0.004 = 0.008625,
        // det2 = 4 + 0.125^2 = 4.015625; lambda+ = 2 + 0.0043125
        // + sqrt(0.0043125^2 + 0.001625) = 2.0448538...; C = sqrt(det2) / lambda+ = 0.979973...
        let lp = 2.0 + 0.0043125 + (0.0043125_f64.powi(2) + 0.001625).sqrt();
        let c67 =
            invariants(&[Vector2::new(-0.065, 0.02), Vector2::new(0.06, 0.02)]).inverse_condition;
        assert!((c67 - 4.015625_f64.sqrt() / lp).abs() < 1e-15);
        assert!((c67 - 0.979973).abs() < 1e-6);
    }

    #[test]
    fn the_order_of_the_contacts_does_not_change_a_bit() {
        let pts = [
            Vector2::new(0.31, -0.18),
            Vector2::new(-0.44, 0.02),
            Vector2::new(0.185, 0.22),
        ];
        let a = invariants(&pts);
        let b = invariants(&[pts[2], pts[0], pts[1]]);
        assert_eq!(a.inverse_condition.to_bits(), b.inverse_condition.to_bits());
        assert_eq!(a.gram_determinant.to_bits(), b.gram_determinant.to_bits());
    }

    /// A coordinate: drawn, or one of the values that could tell an order
    /// of the sums apart (signed zeros, a repeat).
    fn coordinate() -> impl Strategy<Value = f64> {
        prop_oneof![-2.0f64..2.0, Just(0.0), Just(-0.0), Just(0.31), Just(-0.31)]
    }

    proptest! {
        #[test]
        fn two_contacts_give_the_general_forms_bits_in_either_order(
            (ax, ay, bx, by) in (coordinate(), coordinate(), coordinate(), coordinate()),
        ) {
            let (a, b) = (Vector2::new(ax, ay), Vector2::new(bx, by));
            let general = invariants(&[a, b]);
            for pair in [pair_invariants(a, b), pair_invariants(b, a)] {
                prop_assert_eq!(pair.inverse_condition.to_bits(), general.inverse_condition.to_bits());
                prop_assert_eq!(pair.gram_determinant.to_bits(), general.gram_determinant.to_bits());
            }
        }

        #[test]
        fn closed_forms_equal_the_svd_of_the_literal_grasp_matrix(
            pts in prop::collection::vec((-2.0f64..2.0, -2.0f64..2.0), 1..5),
            psi in -3.2f64..3.2,
        ) {
            let pts: Vec<Vector2<f64>> = pts.into_iter().map(|(x, y)| Vector2::new(x, y)).collect();
            let inv = invariants(&pts);
            // Rotated by psi, as the world offsets r_j = R(psi) p_j are.
            let rot = nalgebra::Rotation2::new(psi);
            let rotated: Vec<Vector2<f64>> = pts.iter().map(|p| rot * p).collect();
            let (c, det) = by_svd(&rotated);
            prop_assert!((inv.inverse_condition - c).abs() < 1e-12, "{} vs {c}", inv.inverse_condition);
            prop_assert!((inv.gram_determinant - det).abs() < 1e-9 * det);
        }
    }
}
