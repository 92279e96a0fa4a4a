//! The outline, the holes and where candidates may lie.

use serde_json::json;

use super::{errors, only_error, paper, paper_with, pointers, remove, valid, validate};
use crate::service::scenario::{FieldError, Limits};

/// The paper's block, less its cut corner, with a 0.1 m square hole around
/// `(0.2, -0.05)`.
fn with_hole() -> serde_json::Value {
    paper_with(&[(
        "/object/holes",
        json!([[[0.15, -0.1], [0.25, -0.1], [0.25, 0.0], [0.15, 0.0]]]),
    )])
}

#[test]
fn candidates_on_the_outline_are_accepted_within_the_tolerance() {
    // Every paper candidate lies on the outline, several at its corners.
    valid(&paper());
    // 0.5 nm outside the bottom edge still counts as on it.
    valid(&paper_with(&[(
        "/candidates/0/point",
        json!([-0.315, -0.1800000005]),
    )]));
}

#[test]
fn a_candidate_outside_the_outline_is_rejected_at_its_point() {
    // In the cut-away corner of the block.
    let got = only_error(&paper_with(&[("/candidates/2/point", json!([-0.2, 0.12]))]));
    assert_eq!(got.pointer, "/candidates/2/point");
    assert!(
        got.detail
            .starts_with("lies outside the object's outline (0.1 m from it)"),
        "{}",
        got.detail
    );
    // 2 nm outside is beyond the tolerance.
    let got = only_error(&paper_with(&[(
        "/candidates/0/point",
        json!([-0.315, -0.180000002]),
    )]));
    assert_eq!(got.pointer, "/candidates/0/point");
}

#[test]
fn without_an_outline_candidates_may_lie_anywhere() {
    let mut doc = paper_with(&[("/candidates/2/point", json!([5.0, 5.0]))]);
    remove(&mut doc, "/object/outline");
    remove(&mut doc, "/object/holes");
    let scenario = valid(&doc);
    assert!(scenario.object().outline().is_none() && scenario.object().holes().is_empty());
}

#[test]
fn a_candidate_strictly_inside_a_hole_is_rejected() {
    let doc = with_hole();
    assert_eq!(valid(&doc).object().holes().len(), 1);
    let got = only_error(&paper_with(&[
        ("/object/holes", doc["object"]["holes"].clone()),
        ("/candidates/4/point", json!([0.2, -0.05])),
    ]));
    assert_eq!(
        got,
        FieldError {
            pointer: "/candidates/4/point".into(),
            detail: "lies inside the hole /object/holes/0 (0.05 m from its edge); candidates may \
                     lie on a hole's boundary but not inside it"
                .into(),
        }
    );
}

#[test]
fn a_candidate_on_a_holes_edge_is_accepted() {
    let holes = with_hole()["object"]["holes"].clone();
    valid(&paper_with(&[
        ("/object/holes", holes.clone()),
        ("/candidates/4/point", json!([0.2, 0.0])),
    ]));
    valid(&paper_with(&[
        ("/object/holes", holes),
        ("/candidates/4/point", json!([0.15, -0.1])),
    ]));
}

#[test]
fn an_outline_needs_three_vertices() {
    let got = only_error(&paper_with(&[("/object/outline", json!([[0, 0], [1, 0]]))]));
    assert_eq!(
        got,
        FieldError {
            pointer: "/object/outline".into(),
            detail: "must have at least 3 vertices (got 2)".into()
        }
    );
}

#[test]
fn an_outline_with_a_repeated_vertex_is_rejected_at_the_repeat() {
    let outline = json!([
        [-0.44, -0.18],
        [0.31, -0.18],
        [0.31, -0.18],
        [0.31, 0.22],
        [-0.44, 0.22]
    ]);
    let got = only_error(&paper_with(&[("/object/outline", outline)]));
    assert_eq!(got.pointer, "/object/outline/2");
    assert!(
        got.detail
            .starts_with("coincides with vertex 1, the one before it"),
        "{}",
        got.detail
    );
    // The closing edge too: the last vertex repeats the first.
    let outline = json!([[0, 0], [1, 0], [1, 1], [0, 0]]);
    assert_eq!(
        only_error(&paper_with(&[("/object/outline", outline)])).pointer,
        "/object/outline/0"
    );
}

#[test]
fn a_self_intersecting_outline_is_rejected() {
    let bow_tie = json!([[-0.5, -0.5], [0.5, 0.5], [0.5, -0.5], [-0.5, 0.5]]);
    let mut all = errors(&paper_with(&[("/object/outline", bow_tie)]));
    assert_eq!(
        all.remove(0),
        FieldError {
            pointer: "/object/outline".into(),
            detail:
                "is not a simple polygon: edge 0 (vertex 0 to 1) meets edge 2 (vertex 2 to 3); \
                     the boundary must not cross or touch itself"
                    .into(),
        }
    );
    // With the outline invalid, the candidates are not checked against it.
    assert!(all.is_empty(), "{all:#?}");
}

#[test]
fn the_outline_and_holes_together_stay_within_the_vertex_limit() {
    let limits = Limits {
        max_outline_vertices: 9,
        ..Limits::default()
    };
    let got = validate(&with_hole(), &limits).expect_err("too many vertices");
    assert_eq!(
        got,
        vec![FieldError {
            pointer: "/object/holes".into(),
            detail: "the outline and holes have 10 vertices together; the service's limit is 9"
                .into(),
        }]
    );
    let limits = Limits {
        max_outline_vertices: 5,
        ..Limits::default()
    };
    let got = validate(&with_hole(), &limits).expect_err("too many vertices");
    assert_eq!(pointers(&got), ["/object/outline"]);
}

#[test]
fn holes_need_an_outline() {
    let mut doc = with_hole();
    remove(&mut doc, "/object/outline");
    let got = only_error(&doc);
    assert_eq!(got.pointer, "/object/holes");
    assert!(got.detail.starts_with("needs an outline"), "{}", got.detail);
}

#[test]
fn a_hole_must_lie_strictly_inside_the_outline() {
    // Reaching into the cut-away corner.
    let hole = json!([[[-0.2, -0.1], [-0.1, -0.1], [-0.1, 0.1], [-0.2, 0.1]]]);
    let got = only_error(&paper_with(&[("/object/holes", hole)]));
    assert_eq!(
        got,
        FieldError {
            pointer: "/object/holes/0".into(),
            detail: "must lie strictly inside the outline, but its vertex 2 does not".into(),
        }
    );
    // Touching the bottom edge.
    let hole = json!([[[-0.2, -0.18], [-0.1, -0.1], [-0.2, -0.1]]]);
    assert_eq!(
        only_error(&paper_with(&[("/object/holes", hole)])).pointer,
        "/object/holes/0"
    );
}

#[test]
fn a_hole_crossing_a_concave_corner_is_rejected_though_its_vertices_are_inside() {
    // All three vertices lie inside the L; the edge back to the first one
    // cuts through the notch at (0.06, 0.02).
    let tilted = json!([[[0.0, 0.0], [0.1, 0.0], [0.1, 0.07]]]);
    let got = only_error(&paper_with(&[("/object/holes", tilted)]));
    assert_eq!(got.pointer, "/object/holes/0");
    assert!(
        got.detail.contains("meets the outline's edge"),
        "{}",
        got.detail
    );
}

#[test]
fn holes_must_not_overlap() {
    let holes = json!([
        [[0.15, -0.1], [0.25, -0.1], [0.25, 0.0], [0.15, 0.0]],
        [[0.2, -0.05], [0.28, -0.05], [0.28, 0.05], [0.2, 0.05]],
        [[0.16, -0.09], [0.2, -0.09], [0.2, -0.06]]
    ]);
    let all = errors(&paper_with(&[("/object/holes", holes)]));
    assert_eq!(
        all,
        vec![
            FieldError {
                pointer: "/object/holes/1".into(),
                detail: "overlaps /object/holes/0; holes must be disjoint".into(),
            },
            FieldError {
                pointer: "/object/holes/2".into(),
                detail: "overlaps /object/holes/0; holes must be disjoint".into(),
            },
        ]
    );
}

#[test]
fn a_hole_is_itself_a_simple_polygon() {
    let holes = json!([[[0.15, -0.1], [0.25, 0.0], [0.25, -0.1], [0.15, 0.0]]]);
    let got = only_error(&paper_with(&[("/object/holes", holes)]));
    assert_eq!(got.pointer, "/object/holes/0");
    assert!(
        got.detail.starts_with("is not a simple polygon"),
        "{}",
        got.detail
    );
    let holes = json!([[[0.15, -0.1], [0.25, -0.1]]]);
    assert_eq!(
        only_error(&paper_with(&[("/object/holes", holes)])).pointer,
        "/object/holes/0"
    );
}
