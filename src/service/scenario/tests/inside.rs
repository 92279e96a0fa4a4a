//! The row-by-row placement of points (`inside.rs`) against the simple test,
//! written here literally from the rule: inside the outline ([`contains`])
//! or within 1e-9 m of it ([`distance_to_boundary`], every edge), and not
//! strictly inside a hole. Random star-shaped outlines with holes, and
//! points anywhere, exactly on vertices, on edges, and just either side of
//! the tolerance.

use std::f64::consts::TAU;
use std::sync::atomic::AtomicBool;

use nalgebra::Vector2;
use proptest::prelude::*;
use serde_json::json;

use super::{paper_with, valid, validate};
use crate::service::scenario::inside::{row_order, Boundary, Place};
use crate::service::scenario::Limits;
use graspmap_engine::geometry::{contains, distance_to_boundary};

const TOLERANCE: f64 = 1e-9;

/// The simple test, point by point and edge by edge.
fn simple(outline: &[Vector2<f64>], holes: &[Vec<Vector2<f64>>], p: Vector2<f64>) -> Place {
    if !contains(outline, p) && distance_to_boundary(p, outline) > TOLERANCE {
        return Place::Outside;
    }
    let inside: Vec<usize> = (0..holes.len())
        .filter(|&k| contains(&holes[k], p) && distance_to_boundary(p, &holes[k]) > TOLERANCE)
        .collect();
    if inside.is_empty() {
        Place::Admitted
    } else {
        Place::InHoles(inside)
    }
}

/// The fast test on every point, rows ascending, in the points' order.
fn fast(
    outline: &[Vector2<f64>],
    holes: &[Vec<Vector2<f64>>],
    points: &[Vector2<f64>],
) -> Vec<Place> {
    let magnitude = points
        .iter()
        .fold(0.0f64, |m, p| m.max(p.x.abs()).max(p.y.abs()));
    let boundary = Boundary::new(outline, holes, magnitude);
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&i, &j| row_order(&points[i], &points[j]));
    let mut places = vec![Place::Admitted; points.len()];
    let mut sweep = boundary.sweep();
    let mut start = 0;
    while start < order.len() {
        let y = points[order[start]].y;
        let end = start
            + order[start..]
                .iter()
                .take_while(|&&i| points[i].y.total_cmp(&y).is_eq())
                .count();
        let members = &order[start..end];
        let xs: Vec<f64> = members.iter().map(|&i| points[i].x).collect();
        sweep
            .row(y)
            .walk(&xs, |k, place| places[members[k]] = place);
        start = end;
    }
    places
}

/// A star-shaped polygon around `centre`: `radii.len()` vertices at evenly
/// spread, jittered angles (so it is simple), radii as given.
fn star(centre: Vector2<f64>, radii: &[f64], jitter: &[f64]) -> Vec<Vector2<f64>> {
    let n = radii.len() as f64;
    radii
        .iter()
        .zip(jitter)
        .enumerate()
        .map(|(k, (&r, &j))| {
            // Jitter up to 0.4 of the gap: the angles stay increasing.
            let a = (k as f64 + 0.4 * j) * TAU / n;
            centre + Vector2::new(a.cos(), a.sin()) * r
        })
        .collect()
}

/// An object: an outline with radii in [1, 2] and 8 to 40 vertices (so each
/// edge stays farther than 0.43 from the centre), and up to three holes of
/// radius at most 0.15 around fixed centres 0.2 to 0.25 from it (inside
/// the 0.43 disc and apart from each other).
fn object() -> impl Strategy<Value = (Vec<Vector2<f64>>, Vec<Vec<Vector2<f64>>>)> {
    let ring = |n: std::ops::Range<usize>, r: std::ops::Range<f64>| {
        n.prop_flat_map(move |n| {
            (
                prop::collection::vec(r.clone(), n),
                prop::collection::vec(-1.0..1.0f64, n),
            )
        })
    };
    let centres = [
        Vector2::new(-0.2, 0.0),
        Vector2::new(0.2, 0.0),
        Vector2::new(0.0, 0.25),
    ];
    (
        ring(8..40, 1.0..2.0),
        prop::collection::vec(ring(3..12, 0.05..0.15), 0..=3),
    )
        .prop_map(move |((radii, jitter), holes)| {
            let outline = star(Vector2::zeros(), &radii, &jitter);
            let holes = holes
                .iter()
                .zip(centres)
                .map(|((r, j), c)| star(c, r, j))
                .collect();
            (outline, holes)
        })
}

/// Points to place: for each `(kind, ring, edge, u, offset)` one point,
/// anywhere, on a vertex, on an edge, or off an edge by an offset close to
/// the tolerance; plus each such point's row at other abscissae.
fn points_on(
    rings: &[&[Vector2<f64>]],
    picks: &[(u8, usize, usize, f64, usize)],
) -> Vec<Vector2<f64>> {
    // Offsets across the edge, m: inside and just past the tolerance.
    const OFFSETS: [f64; 8] = [
        0.5e-9,
        0.999_999e-9,
        1e-9,
        1.000_001e-9,
        1.5e-9,
        3e-9,
        1e-6,
        0.0,
    ];
    let mut points = Vec::new();
    for &(kind, ring, edge, u, offset) in picks {
        let ring = rings[ring % rings.len()];
        let (a, b) = (ring[edge % ring.len()], ring[(edge + 1) % ring.len()]);
        let along = a + (b - a) * u;
        let normal = Vector2::new(a.y - b.y, b.x - a.x).normalize();
        let sign = if offset % 2 == 0 { 1.0 } else { -1.0 };
        let p = match kind % 4 {
            0 => Vector2::new(5.0 * u - 2.5, 5.0 * (offset as f64 / 16.0) - 2.5),
            1 => a,
            2 => along,
            _ => along + normal * (sign * OFFSETS[offset % OFFSETS.len()]),
        };
        points.push(p);
        // The same row, elsewhere: across the object and at a vertex's x.
        points.push(Vector2::new(p.x - 0.5 * u, p.y));
        points.push(Vector2::new(b.x, p.y));
    }
    points
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn the_row_sweep_places_every_point_as_the_simple_test_does(
        (outline, holes) in object(),
        picks in prop::collection::vec(
            (0u8..4, 0usize..4, 0usize..64, 0.0..1.0f64, 0usize..16), 1..40),
    ) {
        let rings: Vec<&[Vector2<f64>]> = std::iter::once(outline.as_slice())
            .chain(holes.iter().map(Vec::as_slice))
            .collect();
        let points = points_on(&rings, &picks);
        let got = fast(&outline, &holes, &points);
        for (p, place) in points.iter().zip(got) {
            prop_assert_eq!(place, simple(&outline, &holes, *p), "at {:?}", p);
        }
    }

    #[test]
    fn a_generated_grid_is_the_simple_tests_grid_point_for_point(
        (outline, holes) in object(),
        spacing in 0.05..0.5f64,
    ) {
        // As the request reads them: JSON text parsed back (serde_json may
        // round a number's last bit).
        let reread = |ring: &[Vector2<f64>]| -> Vec<Vector2<f64>> {
            let text = serde_json::to_string(&ring.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>())
                .expect("numbers");
            let pairs: Vec<[f64; 2]> = serde_json::from_str(&text).expect("pairs");
            pairs.into_iter().map(Vector2::from).collect()
        };
        let outline = reread(&outline);
        let spacing: f64 = serde_json::from_str(&spacing.to_string()).expect("a number");
        let holes: Vec<Vec<Vector2<f64>>> = holes.iter().map(|h| reread(h)).collect();
        let wire = |ring: &[Vector2<f64>]| ring.iter().map(|p| json!([p.x, p.y])).collect::<Vec<_>>();
        let doc = paper_with(&[
            ("/object/outline", json!(wire(&outline))),
            ("/object/holes", json!(holes.iter().map(|h| wire(h)).collect::<Vec<_>>())),
            ("/candidates", json!({ "grid": { "spacing": spacing } })),
        ]);
        // Today's loop, written out: the bounding box's lattice, row by row.
        let (lo, hi) = outline.iter().fold(
            (Vector2::repeat(f64::INFINITY), Vector2::repeat(f64::NEG_INFINITY)),
            |(lo, hi), p| (lo.inf(p), hi.sup(p)),
        );
        let steps = |w: f64| (w / spacing + 1e-9).floor() as usize + 1;
        let mut expected = Vec::new();
        for j in 0..steps(hi.y - lo.y) {
            for i in 0..steps(hi.x - lo.x) {
                let p = lo + Vector2::new(i as f64 * spacing, j as f64 * spacing);
                if simple(&outline, &holes, p) == Place::Admitted {
                    expected.push(p);
                }
            }
        }
        let got: Vec<Vector2<f64>> = match validate(&doc, &Limits::default()) {
            Ok(scenario) => scenario.candidates().iter().map(|c| c.point_in_object()).collect(),
            Err(errors) => {
                // Only "none" is an error here (fewer than 10,000 points).
                prop_assert!(expected.is_empty(), "{:?}", errors);
                vec![]
            }
        };
        let first_difference = got.iter().zip(&expected).position(|(g, e)| g != e);
        prop_assert_eq!(first_difference, None, "{:?}", first_difference.map(|k| (got[k], expected[k])));
        prop_assert_eq!(got.len(), expected.len());
    }
}

#[test]
fn points_on_a_vertex_row_follow_the_half_open_crossing_rule() {
    // A diamond: rows through its left and right corners, and through its
    // top, cross two edges at one point.
    let diamond = [
        Vector2::new(0.0, -1.0),
        Vector2::new(1.0, 0.0),
        Vector2::new(0.0, 1.0),
        Vector2::new(-1.0, 0.0),
    ];
    let points: Vec<Vector2<f64>> = [-1.5, -1.0, -0.5, 0.0, 0.5, 1.0, 1.0 + 2e-9, 1.5]
        .iter()
        .flat_map(|&x| {
            [
                Vector2::new(x, 0.0),
                Vector2::new(x, 1.0),
                Vector2::new(x, -1.0),
            ]
        })
        .collect();
    let got = fast(&diamond, &[], &points);
    for (p, place) in points.iter().zip(got) {
        assert_eq!(place, simple(&diamond, &[], *p), "at {p:?}");
    }
    // By hand: the corners are on the boundary, 2 nm past one is outside.
    assert_eq!(
        fast(&diamond, &[], &[Vector2::new(1.0, 0.0)]),
        [Place::Admitted]
    );
    assert_eq!(
        fast(&diamond, &[], &[Vector2::new(1.0 + 2e-9, 0.0)]),
        [Place::Outside]
    );
}

#[test]
fn the_sweep_counts_the_rows_each_edge_spans() {
    // The unit square and rows at y = 0, 0.25, …, 1, and one below it: by
    // hand, the bottom and top edges span one row each, the sides all five.
    let square = [
        Vector2::new(0.0, 0.0),
        Vector2::new(1.0, 0.0),
        Vector2::new(1.0, 1.0),
        Vector2::new(0.0, 1.0),
    ];
    let boundary = Boundary::new(&square, &[], 1.0);
    let rows = [-1e-3, 0.0, 0.25, 0.5, 0.75, 1.0];
    assert_eq!(boundary.edge_rows(&rows), 1 + 5 + 1 + 5);
}

#[test]
fn a_grid_beyond_the_boundary_test_limit_is_refused_at_the_candidates() {
    // A sawtooth of 4,000 teeth 2 µm wide and 1 m high (8,002 vertices) and
    // a 5e-5 m spacing: 161 columns × 20,021 rows, 3.2e6 points (within
    // the point budget), but each of the 8,000 teeth edges spans about
    // 20,000 rows: 1.6e8 edge-rows, past the limit of 1e8.
    let (teeth, width) = (4_000, 2e-6);
    let mut outline = vec![[0.0, 0.0]];
    for k in 0..teeth {
        let x = f64::from(k) * width;
        outline.push([x + 0.5 * width, 1.0]);
        outline.push([x + width, 0.0]);
    }
    outline.push([f64::from(teeth) * width, -1e-3]);
    outline.push([0.0, -1e-3]);
    let doc = paper_with(&[
        ("/object/outline", json!(outline)),
        ("/candidates", json!({ "grid": { "spacing": 5e-5 } })),
    ]);
    let errors = validate(&doc, &Limits::default()).expect_err("too much work");
    assert_eq!(errors.len(), 1, "{errors:?}");
    assert_eq!(errors[0].pointer, "/candidates");
    let limit = crate::service::scenario::shape::MAX_BOUNDARY_TESTS.to_string();
    assert!(
        errors[0].detail.contains("boundary tests") && errors[0].detail.contains(&limit),
        "{}",
        errors[0].detail
    );
}

#[test]
fn validation_stops_when_its_stop_flag_is_raised() {
    let doc = paper_with(&[("/candidates", json!({ "grid": { "spacing": 0.01 } }))]);
    let bytes = serde_json::to_vec(&doc).expect("json");
    let wire: crate::service::scenario::WireScenario =
        crate::service::scenario::parse_json(&bytes).expect("parses");
    let raised = AtomicBool::new(true);
    assert_eq!(
        wire.validate_until(&Limits::default(), "", &raised),
        Err(crate::service::scenario::Rejected::Cancelled)
    );
    // Not raised: the same request is valid.
    assert!(!valid(&doc).candidates().is_empty());
}
