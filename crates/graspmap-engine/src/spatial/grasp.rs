//! The spatial grasp matrix (eq. 1, 3): `G_j = [[I3, 0], [[r_j]×, I3]]`
//! (6 × 6), `G = [G_1 … G_n]` (6 × 6n), `C = sqrt(λmin/λmax)` of
//! `G Gᵀ = Σ_j G_j G_jᵀ`, and `det(G Gᵀ)` for the `grasp` dexterity mode;
//! and the Euler-rate reading `diag(I3, S_objᵀ) G_obj`.
//!
//! `G_j G_jᵀ = [[I3, −[r]×], [[r]×, I3 − [r]×²]]`, so
//! `G Gᵀ = [[n I3, −[S]×], [[S]×, n I3 + Σ_j (|r_j|² I3 − r_j r_jᵀ)]]` with
//! `S = Σ_j r_j`. A rotation of the object turns every block alike
//! (`G Gᵀ → diag(R, R) G Gᵀ diag(R, R)ᵀ`), so its eigenvalues, C and the
//! determinant may be taken with the object-frame offsets. The determinant
//! is `n³ det(n I3 + tr(Σ) I3 − Σ)` with `Σ = Σ_j (r_j − r̄)(r_j − r̄)ᵀ` the
//! scatter about the centroid `r̄` (the Schur complement of the block `n I3`;
//! [`crate::participation`] derives it), computed so: no cancellation, and at
//! least `n⁶`.
//!
//! Units: offsets divided by the length scale (dimensionless).

use nalgebra::{Matrix3, Matrix6, Vector3};

use crate::grasp::GraspInvariants;

/// `[r]×`, the cross-product matrix.
fn skew(r: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -r.z, r.y, r.z, 0.0, -r.x, -r.y, r.x, 0.0)
}

/// `G Gᵀ` for contacts at `offsets`, summed over the offsets sorted by
/// coordinates so that any order of the same contacts gives the same bits.
pub fn gram(offsets: &[Vector3<f64>]) -> Matrix6<f64> {
    let mut r: Vec<Vector3<f64>> = offsets.to_vec();
    r.sort_by(|a, b| {
        a.x.total_cmp(&b.x)
            .then(a.y.total_cmp(&b.y))
            .then(a.z.total_cmp(&b.z))
    });
    let n = r.len() as f64;
    let mut s = Vector3::zeros();
    let mut spread = Matrix3::zeros();
    for ri in &r {
        s += ri;
        spread += Matrix3::identity() * ri.norm_squared() - ri * ri.transpose();
    }
    let mut g = Matrix6::zeros();
    g.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * n));
    g.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-skew(&s)));
    g.fixed_view_mut::<3, 3>(3, 0).copy_from(&skew(&s));
    g.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(Matrix3::identity() * n + spread));
    g
}

/// `sqrt(λmin / λmax)` of a Gram matrix `G Gᵀ`: `σmin(G) / σmax(G)`.
pub fn inverse_condition(g: &Matrix6<f64>) -> f64 {
    let eig = g.symmetric_eigenvalues();
    (eig.min().max(0.0) / eig.max()).sqrt()
}

/// `det(G Gᵀ) = n³ det(n I3 + tr(Σ) I3 − Σ)` for contacts at `offsets`
/// (`Σ` their scatter about the centroid), summed over the offsets sorted
/// by coordinates so that any order of the same contacts gives the same
/// bits.
pub fn gram_determinant(offsets: &[Vector3<f64>]) -> f64 {
    let mut r: Vec<Vector3<f64>> = offsets.to_vec();
    r.sort_by(|a, b| {
        a.x.total_cmp(&b.x)
            .then(a.y.total_cmp(&b.y))
            .then(a.z.total_cmp(&b.z))
    });
    let n = r.len() as f64;
    let centroid = r.iter().sum::<Vector3<f64>>() / n;
    let mut scatter = Matrix3::zeros();
    for ri in &r {
        let d = ri - centroid;
        scatter += d * d.transpose();
    }
    let a = Matrix3::identity() * (n + scatter.trace()) - scatter;
    n * n * n * a.determinant()
}

/// `diag(I3, S_objᵀ) M diag(I3, S_obj)` at the attitude `eta`: the Gram
/// matrix of the Euler-rate reading from the angular-velocity one `M`
/// (object-frame offsets).
pub fn euler_gram(g: &Matrix6<f64>, eta: &Vector3<f64>) -> Matrix6<f64> {
    let mut d = Matrix6::identity();
    d.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&s_obj(eta).transpose());
    d * g * d.transpose()
}

/// `C` and `det(G Gᵀ)` in the angular-velocity reading.
pub fn invariants(offsets: &[Vector3<f64>]) -> GraspInvariants {
    GraspInvariants {
        inverse_condition: inverse_condition(&gram(offsets)),
        gram_determinant: gram_determinant(offsets),
    }
}

/// `S_obj` of eq. (2): `Rᵀ omega = S_obj etadot` for `eta = (roll, pitch, yaw)`.
pub fn s_obj(eta: &Vector3<f64>) -> Matrix3<f64> {
    let (sr, cr) = eta.x.sin_cos();
    let (sp, cp) = eta.y.sin_cos();
    Matrix3::new(1.0, 0.0, -sp, 0.0, cr, cp * sr, 0.0, -sr, cp * cr)
}

/// `C` and `det` of the Euler-rate reading `diag(I3, S_objᵀ) G_obj` with
/// the object-frame offsets, at the attitude `eta`.
pub fn euler_invariants(offsets_in_object: &[Vector3<f64>], eta: &Vector3<f64>) -> GraspInvariants {
    let g = euler_gram(&gram(offsets_in_object), eta);
    GraspInvariants {
        inverse_condition: inverse_condition(&g),
        gram_determinant: g.determinant(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;
    use proptest::prelude::*;

    /// The literal route: build the 6 × 6n `G` and take its SVD.
    fn by_svd(offsets: &[Vector3<f64>], left: &Matrix6<f64>) -> f64 {
        let mut g = DMatrix::zeros(6, 6 * offsets.len());
        for (j, r) in offsets.iter().enumerate() {
            let mut b = Matrix6::identity();
            b.fixed_view_mut::<3, 3>(3, 0).copy_from(&skew(r));
            g.view_mut((0, 6 * j), (6, 6)).copy_from(&(left * b));
        }
        let sv = g.svd(false, false).singular_values;
        sv.min() / sv.max()
    }

    #[test]
    fn one_contact_gives_the_planar_closed_form_with_each_singular_value_twice() {
        for rho in [0.0, 0.05, 0.3, 1.0, 7.5] {
            let r = Vector3::new(0.6 * rho, -0.8 * rho, 0.0);
            let s = (rho * rho + 4.0_f64).sqrt();
            let expected = (s - rho) / (s + rho);
            let inv = invariants(&[r]);
            assert!(
                (inv.inverse_condition - expected).abs() < 1e-12,
                "rho {rho}"
            );
            assert!((inv.gram_determinant - 1.0).abs() < 1e-12);
            // Eigenvalues of G Gᵀ: 1, 1 and the planar pair ((ρ² + 2) ± ρ s)/2, each twice.
            let mut eig: Vec<f64> = gram(&[r]).symmetric_eigenvalues().iter().copied().collect();
            eig.sort_by(f64::total_cmp);
            let lo = (rho * rho + 2.0 - rho * s) / 2.0;
            let hi = (rho * rho + 2.0 + rho * s) / 2.0;
            let mut want = [lo, lo, 1.0, 1.0, hi, hi];
            want.sort_by(f64::total_cmp);
            for (a, b) in eig.iter().zip(want) {
                assert!((a - b).abs() < 1e-12, "{eig:?} vs {want:?}");
            }
        }
    }

    #[test]
    fn two_contacts_in_one_plane_differ_from_the_planar_c() {
        // Paper points 6 and 7 in the plane z = 0: the planar C is 0.979973...
        let pts = [
            Vector3::new(-0.065, 0.02, 0.0),
            Vector3::new(0.06, 0.02, 0.0),
        ];
        let planar = crate::grasp::invariants(&[pts[0].xy(), pts[1].xy()]).inverse_condition;
        let spatial = invariants(&pts).inverse_condition;
        assert!((planar - 0.979973).abs() < 1e-6);
        // 0.979068 against 0.979973: the out-of-plane block of G Gᵀ counts.
        assert!((spatial - planar).abs() > 5e-4, "{spatial} vs {planar}");
        assert!((spatial - by_svd(&pts, &Matrix6::identity())).abs() < 1e-12);
    }

    #[test]
    fn the_euler_reading_agrees_at_zero_roll_and_pitch_and_vanishes_at_a_quarter_turn_of_pitch() {
        let pts = [Vector3::new(0.1, -0.2, 0.05), Vector3::new(-0.15, 0.1, 0.2)];
        let flat = euler_invariants(&pts, &Vector3::new(0.0, 0.0, 1.3));
        let velocity = invariants(&pts);
        assert!((flat.inverse_condition - velocity.inverse_condition).abs() < 1e-14);
        let upright = euler_invariants(&pts, &Vector3::new(0.2, std::f64::consts::FRAC_PI_2, 0.0));
        assert!(upright.inverse_condition < 1e-7);
        // det(S_obj) = cos pitch, so det scales by cos² pitch.
        let eta = Vector3::new(0.3, 0.7, -0.4);
        let tilted = euler_invariants(&pts, &eta);
        let ratio = tilted.gram_determinant / velocity.gram_determinant;
        assert!((ratio - 0.7_f64.cos().powi(2)).abs() < 1e-12);
    }

    /// `det(G Gᵀ)` of the literal 6 × 6n `G`.
    fn literal_determinant(offsets: &[Vector3<f64>]) -> f64 {
        let mut g = DMatrix::zeros(6, 6 * offsets.len());
        for (j, r) in offsets.iter().enumerate() {
            let mut b = Matrix6::identity();
            b.fixed_view_mut::<3, 3>(3, 0).copy_from(&skew(r));
            g.view_mut((0, 6 * j), (6, 6)).copy_from(&b);
        }
        (&g * g.transpose()).determinant()
    }

    #[test]
    fn two_contacts_have_the_determinant_of_their_distance_alone() {
        // Two contacts d apart: Σ = u uᵀ/2 with |u| = d, so
        // det = 8 · 2 (2 + d²/2)² = 4 (4 + d²)², wherever they sit.
        for (a, b) in [
            (Vector3::zeros(), Vector3::new(0.3, 0.0, 0.0)),
            (Vector3::new(1.0, -2.0, 0.5), Vector3::new(1.2, -2.1, 0.3)),
        ] {
            let d2 = (a - b).norm_squared();
            let want = 4.0 * (4.0 + d2) * (4.0 + d2);
            assert!((gram_determinant(&[a, b]) / want - 1.0).abs() < 1e-14);
            assert!((literal_determinant(&[a, b]) / want - 1.0).abs() < 1e-12);
        }
        // One contact: det G_1 = 1.
        assert!((gram_determinant(&[Vector3::new(0.4, 0.1, -0.3)]) - 1.0).abs() < 1e-15);
    }

    proptest! {
        #[test]
        fn the_closed_form_determinant_is_that_of_the_literal_grasp_matrix(
            pts in prop::collection::vec(prop::array::uniform3(-2.0f64..2.0), 1..5),
        ) {
            let pts: Vec<Vector3<f64>> = pts.into_iter().map(Vector3::from).collect();
            let closed = gram_determinant(&pts);
            prop_assert!((closed / literal_determinant(&pts) - 1.0).abs() < 1e-9, "{}", closed);
            let mut reversed = pts.clone();
            reversed.reverse();
            prop_assert_eq!(gram_determinant(&reversed).to_bits(), closed.to_bits());
        }

        #[test]
        fn c_equals_the_svd_of_the_literal_grasp_matrix_in_both_readings(
            pts in prop::collection::vec(prop::array::uniform3(-2.0f64..2.0), 1..5),
            eta in prop::array::uniform3(-1.5f64..1.5),
        ) {
            let pts: Vec<Vector3<f64>> = pts.into_iter().map(Vector3::from).collect();
            let c = invariants(&pts).inverse_condition;
            prop_assert!((c - by_svd(&pts, &Matrix6::identity())).abs() < 1e-10);
            let eta = Vector3::from(eta);
            let mut left = Matrix6::identity();
            left.fixed_view_mut::<3, 3>(3, 3).copy_from(&s_obj(&eta).transpose());
            let ce = euler_invariants(&pts, &eta).inverse_condition;
            prop_assert!((ce - by_svd(&pts, &left)).abs() < 1e-9, "{ce}");
        }
    }
}
