//! The mass matrix of the recursive Newton–Euler algorithm against docs/model.md §2's
//! corrected closed form for three links (`direct::closed_form_mass`), on
//! the links' axes and with the object's share off the last link's axis.

use nalgebra::{Matrix3, Vector2};
use proptest::prelude::*;

use graspmap_engine::dynamics::{augmented_bodies, mass_matrix, Body};
use graspmap_engine::model::{Arm, ArmSpec};

use super::direct::closed_form_mass;
use super::paper_links;

/// The closed form for `bodies`, the last one's CoM at distance `r3` and
/// angle `delta` from its axis.
fn closed_form(b: &[Body], q: &[f64]) -> Matrix3<f64> {
    let link = |b: &Body| (b.length, b.mass, b.com_in_link.x, b.inertia);
    let delta = b[2].com_in_link.y.atan2(b[2].com_in_link.x);
    let last = (b[2].mass, b[2].inertia, b[2].com_in_link.norm(), delta);
    closed_form_mass([link(&b[0]), link(&b[1])], last, q)
}

fn assert_matches_closed_form(b: &[Body], q: &[f64]) -> Result<(), TestCaseError> {
    let m = mass_matrix(b, q);
    let cf = closed_form(b, q);
    for r in 0..3 {
        for c in 0..3 {
            prop_assert!(
                (m[(r, c)] - cf[(r, c)]).abs() < 1e-12,
                "M[{r},{c}] {} vs {}",
                m[(r, c)],
                cf[(r, c)]
            );
        }
    }
    prop_assert!((m.clone() - m.transpose()).abs().max() < 1e-13);
    prop_assert!(m.cholesky().is_some(), "positive definite");
    Ok(())
}

proptest! {
    #[test]
    fn mass_matrix_equals_the_closed_form_on_the_link_axes(q in prop::array::uniform3(-3.2f64..3.2)) {
        let bodies: Vec<Body> = paper_links().iter().map(Body::from_link).collect();
        assert_matches_closed_form(&bodies, &q)?;
    }

    #[test]
    fn mass_matrix_equals_the_closed_form_with_an_off_axis_augmented_link(
        q in prop::array::uniform3(-3.2f64..3.2),
        px in -0.5f64..0.5, py in -0.3f64..0.3, phi in -3.2f64..3.2,
    ) {
        let arm = Arm::new(ArmSpec {
            name: "A".into(),
            base_in_world: Vector2::zeros(),
            grasp_angle: phi,
            links: paper_links(),
            joint_limits: None,
        })
        .expect("a valid arm");
        let b = augmented_bodies(&arm, 2.5, 0.15, Vector2::new(px, py));
        assert_matches_closed_form(&b, &q)?;
    }
}
