//! Generated candidates: `grid` and `along_outline`.

use nalgebra::Vector2;
use serde_json::json;

use super::{errors, only_error, paper_with, pointers, valid, validate};
use crate::service::scenario::Limits;
use graspmap_engine::geometry::{contains, distance_to_boundary};

fn points(doc: &serde_json::Value) -> Vec<(String, Vector2<f64>)> {
    valid(doc)
        .candidates()
        .iter()
        .map(|c| (c.id().to_owned(), c.point_in_object()))
        .collect()
}

#[test]
fn a_grid_fills_the_l_shaped_object_and_skips_the_cut_out_corner() {
    let doc = paper_with(&[("/candidates", json!({ "grid": { "spacing": 0.05 } }))]);
    let pts = points(&doc);
    // By hand: the 75 x 40 cm block holds 16 x 9 = 144 grid points (x from
    // -0.44 to 0.31, y from -0.18 to 0.22 by 0.05); the cut-out corner
    // (x < 0.06, y > 0.02) holds 10 x 4 = 40 of them strictly inside.
    assert_eq!(pts.len(), 104);
    let outline: Vec<Vector2<f64>> = [
        (-0.44, -0.18),
        (0.31, -0.18),
        (0.31, 0.22),
        (0.06, 0.22),
        (0.06, 0.02),
        (-0.44, 0.02),
    ]
    .iter()
    .map(|p| Vector2::new(p.0, p.1))
    .collect();
    for (i, (id, p)) in pts.iter().enumerate() {
        assert_eq!(id, &(i + 1).to_string());
        assert!(
            contains(&outline, *p) || distance_to_boundary(*p, &outline) < 1e-9,
            "{p:?}"
        );
    }
    // Row by row from the lower-left corner, at the requested spacing.
    assert!((pts[0].1 - Vector2::new(-0.44, -0.18)).norm() < 1e-12);
    assert!((pts[1].1 - pts[0].1 - Vector2::new(0.05, 0.0)).norm() < 1e-12);
    assert!((pts[16].1 - Vector2::new(-0.44, -0.13)).norm() < 1e-12);
}

#[test]
fn points_along_the_outline_start_at_vertex_0_every_spacing_of_arc_length() {
    let square = json!([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
    let doc = paper_with(&[
        ("/object/outline", square),
        (
            "/candidates",
            json!({ "along_outline": { "spacing": 0.25 } }),
        ),
    ]);
    let pts = points(&doc);
    assert_eq!(pts.len(), 16);
    let expected = [
        (0.0, 0.0),
        (0.25, 0.0),
        (0.5, 0.0),
        (0.75, 0.0),
        (1.0, 0.0),
        (1.0, 0.25),
    ];
    for (p, e) in pts.iter().zip(expected) {
        assert!(
            (p.1 - Vector2::new(e.0, e.1)).norm() < 1e-12,
            "{:?} vs {e:?}",
            p.1
        );
    }
    assert!((pts[15].1 - Vector2::new(0.0, 0.25)).norm() < 1e-12);
    assert_eq!(pts[15].0, "16");
}

#[test]
fn a_grid_inside_a_square_with_a_hole_leaves_the_hole_empty() {
    let doc = paper_with(&[
        (
            "/object/outline",
            json!([[0.0, 0.0], [0.4, 0.0], [0.4, 0.4], [0.0, 0.4]]),
        ),
        (
            "/object/holes",
            json!([[[0.1, 0.1], [0.3, 0.1], [0.3, 0.3], [0.1, 0.3]]]),
        ),
        ("/candidates", json!({ "grid": { "spacing": 0.1 } })),
    ]);
    // 5 x 5 = 25 points; only (0.2, 0.2) lies strictly inside the hole.
    let pts = points(&doc);
    assert_eq!(pts.len(), 24);
    assert!(pts
        .iter()
        .all(|(_, p)| (p - Vector2::new(0.2, 0.2)).norm() > 1e-9));
}

#[test]
fn generators_report_what_is_wrong_at_the_candidates() {
    let mut doc = paper_with(&[("/candidates", json!({ "grid": { "spacing": 0.0 } }))]);
    assert_eq!(only_error(&doc).pointer, "/candidates/grid/spacing");
    doc = paper_with(&[(
        "/candidates",
        json!({ "along_outline": { "spacing": 1e-4 } }),
    )]);
    let e = only_error(&doc);
    assert_eq!(e.pointer, "/candidates");
    assert!(e.detail.contains("limit"), "{}", e.detail);
    let mut no_outline = paper_with(&[("/candidates", json!({ "grid": { "spacing": 0.1 } }))]);
    no_outline["object"]
        .as_object_mut()
        .expect("object")
        .remove("outline");
    assert_eq!(pointers(&errors(&no_outline)), vec!["/candidates"]);
    let small = Limits {
        max_candidates: 10,
        ..Limits::default()
    };
    let doc = paper_with(&[("/candidates", json!({ "grid": { "spacing": 0.05 } }))]);
    let e = validate(&doc, &small).expect_err("104 > 10");
    assert!(e[0].detail.contains("104"), "{}", e[0].detail);
}

#[test]
fn an_unknown_generator_is_rejected_at_its_field() {
    let doc = paper_with(&[("/candidates", json!({ "spiral": { "spacing": 0.1 } }))]);
    let bytes = serde_json::to_vec(&doc).expect("json");
    match crate::service::scenario::parse_json::<crate::service::scenario::WireScenario>(&bytes) {
        Err(crate::service::scenario::ParseError::Data(e)) => {
            assert!(e[0].pointer.starts_with("/candidates"), "{e:?}")
        }
        other => panic!("{other:?}"),
    }
}
