//! Tests of the spatial map's three views: where known points land, the
//! box's outline, the best ring, coinciding markers, bases, sizes and ids,
//! read back from the SVG (and one PNG) and checked against geometry worked
//! out by hand.

use std::sync::atomic::AtomicBool;

use nalgebra::{Vector2, Vector3};
use resvg::tiny_skia::Pixmap;

use super::colour::band_colour;
use super::views::{
    edge_point, marker_radius, scale_length, Layout, View, MARKER_MAX, MARKER_MIN, MAX_LABELS_DENSE,
};
use super::*;
use crate::service::scenario::spatial::box_faces;

const SIZE: [f64; 3] = [0.3, 0.2, 0.15];

fn point(id: &str, p: [f64; 3], value: Option<f64>) -> SpatialPoint {
    SpatialPoint {
        id: id.to_owned(),
        point: Vector3::from(p),
        value,
    }
}

fn input(points: Vec<SpatialPoint>) -> SpatialMapInput {
    SpatialMapInput {
        size: Some(Vector3::from(SIZE)),
        points,
        best: vec![],
        segments: vec![],
        bases: vec![],
        lower_is_better: false,
        title: "test".to_owned(),
        label: "MAG index".to_owned(),
    }
}

fn svg(input: &SpatialMapInput) -> String {
    render_spatial_svg(input, &MapOptions::default()).expect("drawn")
}

fn attr(n: &roxmltree::Node, name: &str) -> f64 {
    n.attribute(name)
        .unwrap_or_else(|| panic!("no {name}"))
        .parse()
        .expect("a number")
}

/// The elements of `class` inside the view `view`.
fn in_view<'a>(
    doc: &'a roxmltree::Document,
    view: View,
    class: &str,
) -> Vec<roxmltree::Node<'a, 'a>> {
    let g = doc
        .descendants()
        .find(|n| n.attribute("id") == Some(view.id()))
        .expect("the view");
    g.descendants()
        .filter(|n| n.attribute("class") == Some(class))
        .collect()
}

/// `[x, y, width, height]` of the box's rectangle in `view`.
fn box_rect(doc: &roxmltree::Document, view: View) -> [f64; 4] {
    let r = &in_view(doc, view, "box")[0];
    [
        attr(r, "x"),
        attr(r, "y"),
        attr(r, "width"),
        attr(r, "height"),
    ]
}

/// The centre of candidate `id`'s marker in `view`.
fn marker(doc: &roxmltree::Document, view: View, id: &str) -> Vector2<f64> {
    let c = in_view(doc, view, "candidate")
        .into_iter()
        .find(|n| n.attribute("data-id") == Some(id))
        .unwrap_or_else(|| panic!("no marker {id}"));
    Vector2::new(attr(&c, "cx"), attr(&c, "cy"))
}

fn close(a: f64, b: f64, what: &str) {
    // The SVG writes two decimals.
    assert!((a - b).abs() <= 0.011, "{what}: {a} against {b}");
}

#[test]
fn a_known_point_lands_at_the_pixel_worked_out_by_hand() {
    // The box 0.3 × 0.2 × 0.15 alone, padded by 8 % of 0.3 = 0.024 m on each
    // side: extents 0.348, 0.248, 0.198 m. In 800 × 560 px the views may use
    // 800 − 2·16 − 120 − 26 = 622 px across (x + y) and
    // 560 − 40 − 30 − 2·18 − 26 = 428 px down (y + z): the scale is
    // min(622/0.596, 428/0.446) = 959.641 px/m, the height binding. The
    // first column starts at 16 + (622 − 0.596·959.641)/2 = 41.027 px, the
    // top row at 40 + 18 = 58 px. (0.15, 0.05, 0.0375) in the top view:
    // 41.027 + (0.15 + 0.174)·959.641 = 351.951, 58 + (0.124 − 0.05)·959.641
    // = 129.013. The side view's column starts at 41.027 + 0.348·959.641
    // + 26 = 400.982, its row at 58 + 0.248·959.641 + 26 + 18 = 339.991; the
    // point at y = 0.05, z = 0.0375 there: 400.982 + 0.174·959.641 = 567.960,
    // 339.991 + (0.099 − 0.0375)·959.641 = 399.009.
    let doc_text = svg(&input(vec![point("1", [0.15, 0.05, 0.0375], Some(0.5))]));
    let doc = roxmltree::Document::parse(&doc_text).expect("XML");
    let top = marker(&doc, View::Top, "1");
    close(top.x, 351.951, "top x");
    close(top.y, 129.013, "top y");
    let side = marker(&doc, View::Side, "1");
    close(side.x, 567.960, "side x");
    close(side.y, 399.009, "side y");
    let layout = Layout::fit(&input(vec![]), 800, 560);
    assert!((layout.scale - 428.0 / 0.446).abs() < 1e-9);
}

#[test]
fn the_box_outline_has_its_edges_at_one_scale_and_the_views_line_up() {
    let doc_text = svg(&input(vec![]));
    let doc = roxmltree::Document::parse(&doc_text).expect("XML");
    let (top, front, side) = (
        box_rect(&doc, View::Top),
        box_rect(&doc, View::Front),
        box_rect(&doc, View::Side),
    );
    let s = top[2] / SIZE[0];
    // Each view shows two of the three edges, at one length scale.
    close(top[3], SIZE[1] * s, "top: y edge");
    close(front[2], SIZE[0] * s, "front: x edge");
    close(front[3], SIZE[2] * s, "front: z edge");
    close(side[2], SIZE[1] * s, "side: y edge");
    close(side[3], SIZE[2] * s, "side: z edge");
    // x lines up between top and front, z between front and side; the top
    // view is above the front view, the side view right of it.
    close(top[0], front[0], "top and front share x");
    close(front[1], side[1], "front and side share z");
    assert!(top[1] + top[3] < front[1]);
    assert!(front[0] + front[2] < side[0]);
}

#[test]
fn each_view_draws_right_and_up_the_axes_it_names() {
    // Face centres: +x (0.15, 0, 0), +y (0, 0.1, 0), +z (0, 0, 0.075).
    let points = vec![
        point("px", [0.15, 0.0, 0.0], Some(0.1)),
        point("py", [0.0, 0.1, 0.0], Some(0.2)),
        point("pz", [0.0, 0.0, 0.075], Some(0.3)),
    ];
    let doc_text = svg(&input(points));
    let doc = roxmltree::Document::parse(&doc_text).expect("XML");
    let centre = |r: [f64; 4]| Vector2::new(r[0] + r[2] / 2.0, r[1] + r[3] / 2.0);
    // Top (x right, y up): +x on the right edge's middle, +y on the top
    // edge's middle, +z seen face on at the centre.
    let r = box_rect(&doc, View::Top);
    let at = |id| marker(&doc, View::Top, id);
    close(at("px").x, r[0] + r[2], "top: +x right");
    close(at("px").y, centre(r).y, "top: +x mid-height");
    close(at("py").y, r[1], "top: +y up");
    close((at("pz") - centre(r)).norm(), 0.0, "top: +z centre");
    // Front (x right, z up): +z on the top edge, +y seen face on.
    let r = box_rect(&doc, View::Front);
    let at = |id| marker(&doc, View::Front, id);
    close(at("px").x, r[0] + r[2], "front: +x right");
    close(at("pz").y, r[1], "front: +z up");
    close((at("py") - centre(r)).norm(), 0.0, "front: +y centre");
    // Side (y right, z up): +y on the right edge, +x seen face on.
    let r = box_rect(&doc, View::Side);
    let at = |id| marker(&doc, View::Side, id);
    close(at("py").x, r[0] + r[2], "side: +y right");
    close(at("pz").y, r[1], "side: +z up");
    close((at("px") - centre(r)).norm(), 0.0, "side: +x centre");
}

#[test]
fn the_best_is_ringed_in_every_view_and_the_pairs_are_segments() {
    let mut i = input(vec![
        point("1", [0.15, 0.05, 0.0], Some(0.4)),
        point("2", [-0.15, -0.05, 0.02], Some(0.9)),
        point("3", [0.0, 0.1, 0.03], None),
    ]);
    i.best = vec![1];
    i.segments = vec![(1, 0)];
    let doc_text = svg(&i);
    let doc = roxmltree::Document::parse(&doc_text).expect("XML");
    for view in View::ALL {
        let rings = in_view(&doc, view, "best");
        assert_eq!(rings.len(), 1, "{view:?}");
        assert_eq!(rings[0].attribute("data-id"), Some("2"));
        let ring = Vector2::new(attr(&rings[0], "cx"), attr(&rings[0], "cy"));
        close((ring - marker(&doc, view, "2")).norm(), 0.0, "ring on 2");
        let lines = in_view(&doc, view, "segment");
        assert_eq!(lines.len(), 1);
        let (a, b) = (
            Vector2::new(attr(&lines[0], "x1"), attr(&lines[0], "y1")),
            Vector2::new(attr(&lines[0], "x2"), attr(&lines[0], "y2")),
        );
        close((a - marker(&doc, view, "2")).norm(), 0.0, "segment from 2");
        close((b - marker(&doc, view, "1")).norm(), 0.0, "segment to 1");
        // The infeasible candidate is open.
        let open = in_view(&doc, view, "candidate")
            .into_iter()
            .find(|n| n.attribute("data-id") == Some("3"))
            .expect("3");
        assert_eq!(open.attribute("fill"), Some("white"));
    }
    assert!(doc_text.contains("red ring: best (2)"));
}

#[test]
fn markers_take_the_colour_of_their_band_and_the_better_is_on_top() {
    // Two candidates at one point (two rolls) and one elsewhere; 10 bands
    // over [0.2, 0.9]: 0.2 is band 0, 0.9 band 9, 0.55 band 5 (0.35/0.07).
    let mut i = input(vec![
        point("hi", [0.15, 0.0, 0.0], Some(0.9)),
        point("lo", [0.15, 0.0, 0.0], Some(0.2)),
        point("mid", [0.0, 0.1, 0.0], Some(0.55)),
    ]);
    let doc_text = svg(&i);
    let doc = roxmltree::Document::parse(&doc_text).expect("XML");
    let fill = |id: &str| {
        in_view(&doc, View::Top, "candidate")
            .into_iter()
            .find(|n| n.attribute("data-id") == Some(id))
            .and_then(|n| n.attribute("fill").map(str::to_owned))
            .expect("marker")
    };
    assert_eq!(fill("lo"), band_colour(0, 10).hex());
    assert_eq!(fill("hi"), band_colour(9, 10).hex());
    assert_eq!(fill("mid"), band_colour(5, 10).hex());
    let ids = |doc: &roxmltree::Document| -> Vec<String> {
        in_view(doc, View::Top, "candidate")
            .iter()
            .filter_map(|n| n.attribute("data-id").map(str::to_owned))
            .collect()
    };
    // Drawn later is on top: 0.9 after 0.2.
    assert_eq!(ids(&doc), ["lo", "mid", "hi"]);
    // A lower-is-better term puts the lowest on top.
    i.lower_is_better = true;
    let doc_text = svg(&i);
    let doc = roxmltree::Document::parse(&doc_text).expect("XML");
    assert_eq!(ids(&doc), ["hi", "mid", "lo"]);
}

#[test]
fn a_base_inside_a_view_is_a_diamond_and_outside_an_arrow_at_the_edge() {
    // A base 0.6 m along −y: below the top view (x = 0: the arrow's tip at
    // the bottom edge's middle), seen straight through in the front view
    // (it projects to the origin, inside), left of the side view (z = 0: the
    // left edge's middle).
    let mut i = input(vec![]);
    i.bases = vec![ArmBase {
        name: "left".to_owned(),
        point: Vector3::new(0.0, -0.6, 0.0),
    }];
    let doc_text = svg(&i);
    let doc = roxmltree::Document::parse(&doc_text).expect("XML");
    let frame = |view| {
        let f = &in_view(&doc, view, "frame")[0];
        [
            attr(f, "x"),
            attr(f, "y"),
            attr(f, "width"),
            attr(f, "height"),
        ]
    };
    let arrow = |view| {
        let a = in_view(&doc, view, "base-arrow");
        assert_eq!(a.len(), 1, "{view:?}");
        Vector2::new(attr(&a[0], "data-x"), attr(&a[0], "data-y"))
    };
    let f = frame(View::Top);
    let tip = arrow(View::Top);
    close(tip.x, f[0] + f[2] / 2.0, "top: below the middle");
    close(tip.y, f[1] + f[3], "top: at the bottom edge");
    assert!(in_view(&doc, View::Top, "base").is_empty());
    let f = frame(View::Side);
    let tip = arrow(View::Side);
    close(tip.x, f[0], "side: at the left edge");
    close(tip.y, f[1] + f[3] / 2.0, "side: at mid-height");
    assert_eq!(in_view(&doc, View::Front, "base").len(), 1);
    assert!(in_view(&doc, View::Front, "base-arrow").is_empty());
    assert!(doc_text.contains("left (0.6 m)"));
}

#[test]
fn edge_points_leave_the_rectangle_toward_the_target() {
    // A 100 × 50 rectangle centred on (50, 25); the target (250, 75) is 200
    // right and 50 down: the right edge (half-width 50) is met at t = 1/4,
    // (100, 37.5).
    let (p, d) = edge_point([0.0, 0.0, 100.0, 50.0], Vector2::new(250.0, 75.0));
    assert!((p - Vector2::new(100.0, 37.5)).norm() < 1e-12);
    assert!((d - Vector2::new(200.0, 50.0).normalize()).norm() < 1e-12);
    // Straight up: the top edge's middle.
    let (p, _) = edge_point([0.0, 0.0, 100.0, 50.0], Vector2::new(50.0, -400.0));
    assert!((p - Vector2::new(50.0, 0.0)).norm() < 1e-12);
}

#[test]
fn marker_size_follows_the_spacing_and_ignores_coinciding_markers() {
    let row = |step: f64, n: usize| -> Vec<Vector2<f64>> {
        (0..n).map(|k| Vector2::new(k as f64 * step, 7.0)).collect()
    };
    // 0.4 of the spacing, within [1.2, 4.5].
    assert!((marker_radius(&row(5.0, 50)) - 2.0).abs() < 1e-12);
    assert_eq!(marker_radius(&row(40.0, 5)), MARKER_MAX);
    assert_eq!(marker_radius(&row(1.0, 1000)), MARKER_MIN);
    // Every position twice (two rolls): still 5 px apart.
    let mut twice = row(5.0, 50);
    twice.extend(row(5.0, 50));
    assert!((marker_radius(&twice) - 2.0).abs() < 1e-12);
    // The nearest pair decides, wherever it is: 3 px apart in a 2-D grid of
    // 10 px, across a cell boundary of the search grid.
    let mut grid: Vec<Vector2<f64>> = (0..20)
        .flat_map(|i| (0..20).map(move |j| Vector2::new(i as f64 * 10.0, j as f64 * 10.0)))
        .collect();
    grid.push(Vector2::new(110.0 + 3.0, 50.0));
    assert!((marker_radius(&grid) - 1.2).abs() < 1e-12);
    grid.pop();
    assert!((marker_radius(&grid) - 4.0).abs() < 1e-12);
}

#[test]
fn the_metre_scale_is_a_round_length_no_longer_than_allowed() {
    assert_eq!(scale_length(0.104), 0.1);
    assert_eq!(scale_length(0.25), 0.2);
    assert_eq!(scale_length(0.09), 0.05);
    assert_eq!(scale_length(1.0), 1.0);
    assert_eq!(scale_length(7.3), 5.0);
    let doc_text = svg(&input(vec![]));
    let doc = roxmltree::Document::parse(&doc_text).expect("XML");
    let scale = doc
        .descendants()
        .find(|n| n.attribute("id") == Some("scale"))
        .expect("scale");
    // 100 px at 959.641 px/m is 0.104 m: 10 cm, 95.96 px.
    assert_eq!(scale.attribute("data-metres"), Some("0.1"));
    close(attr(&scale, "data-px"), 95.964, "the bar's length");
    assert!(doc_text.contains(">10 cm<"));
}

/// Every frame of `box_faces` on the box, valued by a plane through them.
fn dense(spacing: f64, rolls: &[f64]) -> SpatialMapInput {
    let frames = box_faces(
        &Vector3::from(SIZE),
        spacing,
        rolls,
        &AtomicBool::new(false),
    )
    .expect("not stopped");
    let points: Vec<SpatialPoint> = frames
        .iter()
        .enumerate()
        .map(|(k, (p, _))| SpatialPoint {
            id: (k + 1).to_string(),
            point: *p,
            value: Some(0.5 + p.x - p.y + 0.5 * p.z + 0.001 * (k % 7) as f64),
        })
        .collect();
    let best = (0..points.len())
        .max_by(|&a, &b| {
            points[a]
                .value
                .partial_cmp(&points[b].value)
                .expect("finite")
        })
        .expect("some");
    let mut i = input(points);
    i.best = vec![best];
    i
}

#[test]
fn a_dense_set_keeps_few_ids_that_never_overlap_and_small_markers() {
    // Spacing 0.01 m: 20·15 + 30·15 + 30·20 = 1,350 points on three
    // faces, 2,700 on six. In each view the faces seen edge on lie on the
    // box's edge, half a cell (0.005 m) from the nearest points seen face
    // on: markers 0.4 · 0.005 m at the layout's scale.
    let i = dense(0.01, &[0.0]);
    assert_eq!(i.points.len(), 2_700);
    let doc_text = svg(&i);
    let doc = roxmltree::Document::parse(&doc_text).expect("XML");
    let s = Layout::fit(&i, 800, 560).scale;
    for view in View::ALL {
        let labels = in_view(&doc, view, "label");
        assert!(
            labels.len() <= MAX_LABELS_DENSE,
            "{view:?}: {}",
            labels.len()
        );
        let best_id = &i.points[i.best[0]].id;
        assert!(labels.iter().any(|l| l.text() == Some(best_id.as_str())));
        let r = attr(&in_view(&doc, view, "candidate")[0], "r");
        close(r, 0.4 * 0.005 * s, "marker radius");
        // The labels' boxes (11 px text, 6.6 px a character) are disjoint,
        // 6 px apart at least.
        let boxes: Vec<[f64; 4]> = labels
            .iter()
            .map(|l| {
                let (x, y) = (attr(l, "x"), attr(l, "y"));
                let n = l.text().unwrap_or("").chars().count() as f64;
                [x - 3.0, y - 15.0, x + 6.6 * n + 3.0, y + 5.0]
            })
            .collect();
        for (a, p) in boxes.iter().enumerate() {
            for q in &boxes[a + 1..] {
                let overlap = p[0] < q[2] && q[0] < p[2] && p[1] < q[3] && q[1] < p[3];
                assert!(!overlap, "{view:?}: {p:?} and {q:?}");
            }
        }
    }
}

#[test]
fn the_png_shows_the_ring_where_the_svg_puts_it() {
    let i = dense(0.05, &[0.0]);
    let options = MapOptions::default();
    let png = render_spatial_png(&i, &options).expect("PNG");
    let pixmap = Pixmap::decode_png(&png).expect("decoded");
    assert_eq!((pixmap.width(), pixmap.height()), (800, 560));
    let doc_text = svg(&i);
    let doc = roxmltree::Document::parse(&doc_text).expect("XML");
    let ring = &in_view(&doc, View::Top, "best")[0];
    let (cx, cy, r) = (attr(ring, "cx"), attr(ring, "cy"), attr(ring, "r"));
    // The ring's red (#d6002a) on its circle, to the ring's left.
    let (x, y) = ((cx - r).round() as u32, cy.round() as u32);
    let red = (x.saturating_sub(1)..=x + 1).any(|x| {
        let p = pixmap.pixel(x, y).expect("inside");
        p.red() > 150 && p.green() < 80 && p.blue() < 90
    });
    assert!(red, "no red at ({x}, {y})");
}

#[test]
fn bad_input_is_an_error_and_nothing_feasible_still_draws() {
    let mut i = input(vec![point("1", [f64::NAN, 0.0, 0.0], Some(0.5))]);
    assert_eq!(
        render_spatial_svg(&i, &MapOptions::default()),
        Err(MapError::NotFinite { id: "1".to_owned() })
    );
    i.points = vec![point("1", [0.0, 0.0, 0.0], None)];
    i.best = vec![3];
    assert_eq!(
        render_spatial_svg(&i, &MapOptions::default()),
        Err(MapError::NoSuchPoint {
            index: 3,
            points: 1
        })
    );
    i.best = vec![];
    let small = MapOptions {
        width: 100,
        ..MapOptions::default()
    };
    assert!(matches!(
        render_spatial_svg(&i, &small),
        Err(MapError::BadSize { .. })
    ));
    let drawn = svg(&i);
    assert!(drawn.contains("none feasible"));
}

/// A spatial example parsed and validated (its URDF read from beside it).
fn example(
    name: &str,
    edit: impl FnOnce(&mut serde_json::Value),
) -> crate::service::scenario::spatial::SpatialScenario {
    use crate::service::scenario::{parse_json, Limits, Validated, WireScenario};
    let text = std::fs::read_to_string(format!("examples/{name}")).expect("example");
    let mut doc: serde_json::Value = serde_json::from_str(&text).expect("JSON");
    for arm in doc["manipulators"].as_array_mut().expect("arms") {
        let file = arm["urdf_file"].as_str().expect("urdf_file").to_owned();
        let urdf = std::fs::read_to_string(format!("examples/{file}")).expect("URDF");
        let arm = arm.as_object_mut().expect("an object");
        arm.remove("urdf_file");
        arm.insert("urdf".to_owned(), urdf.into());
    }
    edit(&mut doc);
    let wire: WireScenario = parse_json(doc.to_string().as_bytes()).expect("parsed");
    match wire.validate_form(&Limits::DEFAULT, "") {
        Ok(Validated::Spatial(s)) => *s,
        other => panic!("not a valid spatial scenario: {other:?}"),
    }
}

#[test]
fn the_arms_bases_are_placed_in_the_object_frame_at_the_start() {
    // Two UR5s at (0, ∓0.6, 0) in the world, the object's CoM at
    // (0, 0, 0.3) at t0 with no rotation: the bases at (0, ∓0.6, −0.3).
    let s = example("ur5-pair.json", |_| {});
    let i = SpatialMapInput::of_scenario(&s, &[]);
    assert_eq!(i.bases.len(), 2);
    assert_eq!(i.bases[0].name, "left");
    assert!((i.bases[0].point - Vector3::new(0.0, -0.6, -0.3)).norm() < 1e-12);
    assert!((i.bases[1].point - Vector3::new(0.0, 0.6, -0.3)).norm() < 1e-12);
    assert_eq!(i.size, Some(Vector3::new(0.3, 0.2, 0.15)));
    // 10 cm on 0.3 × 0.2 × 0.15: 2·(2·1 + 3·1 + 3·2) = 22 points, 2 rolls.
    assert_eq!(i.points.len(), 44);
    assert!(i.points.iter().all(|p| p.value.is_none()));
    // Only the arms asked for.
    let one = SpatialMapInput::of_scenario(&s, &["right"]);
    assert_eq!(one.bases.len(), 1);
    assert_eq!(one.bases[0].name, "right");
    // The object turned by +90° about z at t0: the world's −y is the
    // object's −x, so the left base (0, −0.6, −0.3) relative to the CoM in
    // the world is at (−0.6, 0, −0.3) in the object frame.
    let turned = example("ur5-pair.json", |doc| {
        doc["trajectory"]["yaw"] =
            serde_json::json!({"rest_to_rest": {"from": std::f64::consts::FRAC_PI_2, "to": 2.0}});
    });
    let i = SpatialMapInput::of_scenario(&turned, &["left"]);
    assert!(
        (i.bases[0].point - Vector3::new(-0.6, 0.0, -0.3)).norm() < 1e-12,
        "{:?}",
        i.bases[0].point
    );
}
