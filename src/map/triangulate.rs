//! The triangulation under the grasp map: a constrained Delaunay
//! triangulation (spade) of the candidates, with no triangle outside the
//! object or inside a hole.
//!
//! Frames and units: every point is in the object frame (origin at the
//! object's centre of mass), m; areas are m².
//!
//! The object may be concave (the paper's is an L) and may have holes, so a
//! plain Delaunay triangulation of the candidates would bridge cut-out
//! corners and span holes. Two steps keep the triangles inside:
//! 1. the segments between consecutive candidates on the same outline or
//!    hole edge become constraint edges, so the boundary between them is a
//!    triangle edge wherever the candidates allow;
//! 2. every triangle whose open interior meets the boundary, or whose
//!    centroid lies outside the object or in a hole, is dropped. An open
//!    triangle that does not meet the boundary is connected and lies wholly
//!    on one side of it, so its centroid decides.

use nalgebra::Vector2;
use spade::handles::FixedVertexHandle;
use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};

use graspmap_engine::geometry::{contains, distance_to_segment, signed_area};

/// How far a point may lie from an edge and still count as on it, m (the
/// tolerance docs/scenario.md allows a candidate on the outline).
const ON_EDGE: f64 = 1e-9;

/// How far inside a triangle a point must lie to count as in its open
/// interior, m: below this, a boundary segment only touches the triangle.
const INTERIOR: f64 = 1e-9;

/// The area below which a triangle is degenerate and carries no field, m².
const DEGENERATE_AREA: f64 = 1e-18;

/// The object as the map sees it: an outline minus its holes.
#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    /// The outline's vertices in order (either orientation), m.
    pub outline: Vec<Vector2<f64>>,
    /// Each hole's vertices in order, m.
    pub holes: Vec<Vec<Vector2<f64>>>,
}

impl Region {
    /// Whether `p` lies inside the outline and outside every hole (even-odd;
    /// points on the boundary may go either way).
    pub fn contains(&self, p: Vector2<f64>) -> bool {
        contains(&self.outline, p) && !self.holes.iter().any(|h| contains(h, p))
    }

    /// The outline and the holes, each a closed ring.
    pub fn rings(&self) -> impl Iterator<Item = &[Vector2<f64>]> {
        std::iter::once(self.outline.as_slice()).chain(self.holes.iter().map(Vec::as_slice))
    }

    /// Every boundary edge `(from, to)`.
    fn edges(&self) -> impl Iterator<Item = (Vector2<f64>, Vector2<f64>)> + '_ {
        self.rings()
            .flat_map(|r| (0..r.len()).map(move |i| (r[i], r[(i + 1) % r.len()])))
    }
}

/// The convex hull of `points`, counter-clockwise, without collinear
/// vertices (Andrew's monotone chain); fewer than three vertices when the
/// points are all on one line.
pub fn convex_hull(points: &[Vector2<f64>]) -> Vec<Vector2<f64>> {
    let mut p: Vec<Vector2<f64>> = points
        .iter()
        .copied()
        .filter(|v| v.x.is_finite() && v.y.is_finite())
        .collect();
    p.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let turn = |o: Vector2<f64>, a: Vector2<f64>, b: Vector2<f64>| {
        (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x)
    };
    let mut hull: Vec<Vector2<f64>> = Vec::with_capacity(2 * p.len());
    for pass in [p.clone(), p.into_iter().rev().collect()] {
        let start = hull.len();
        for v in pass {
            while hull.len() >= start + 2
                && turn(hull[hull.len() - 2], hull[hull.len() - 1], v) <= 0.0
            {
                hull.pop();
            }
            hull.push(v);
        }
        hull.pop();
    }
    hull
}

/// Whether the segment `[p, q]` meets the open interior of the
/// counter-clockwise triangle `t` (Cyrus–Beck clipping, then the clipped
/// piece's midpoint must lie at least [`INTERIOR`] inside every edge).
fn meets_interior(t: [Vector2<f64>; 3], p: Vector2<f64>, q: Vector2<f64>) -> bool {
    let d = q - p;
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    let mut inward = [(Vector2::zeros(), Vector2::zeros()); 3];
    for i in 0..3 {
        let (a, b) = (t[i], t[(i + 1) % 3]);
        let e = b - a;
        let n = Vector2::new(-e.y, e.x) / e.norm();
        inward[i] = (a, n);
        let at_p = n.dot(&(p - a));
        let rate = n.dot(&d);
        if rate == 0.0 {
            if at_p < 0.0 {
                return false;
            }
        } else if rate > 0.0 {
            t0 = t0.max(-at_p / rate);
        } else {
            t1 = t1.min(-at_p / rate);
        }
    }
    if t0 > t1 {
        return false;
    }
    let m = p + d * (0.5 * (t0 + t1));
    inward.iter().all(|(a, n)| n.dot(&(m - a)) > INTERIOR)
}

/// Whether the counter-clockwise triangle `t` lies inside `region`: its open
/// interior meets no boundary edge and its centroid is inside.
pub fn lies_inside(region: &Region, t: [Vector2<f64>; 3]) -> bool {
    let centroid = (t[0] + t[1] + t[2]) / 3.0;
    region.contains(centroid) && !region.edges().any(|(p, q)| meets_interior(t, p, q))
}

/// The triangles of the constrained Delaunay triangulation of `points`
/// that lie inside `region`, as counter-clockwise index triples into
/// `points`. A point listed twice takes part once (its first index); a
/// point spade cannot take (not finite, or beyond its coordinate range)
/// takes no part.
pub fn triangulate(region: &Region, points: &[Vector2<f64>]) -> Vec<[usize; 3]> {
    let mut cdt = ConstrainedDelaunayTriangulation::<Point2<f64>>::new();
    // spade's vertex index -> the first point inserted there.
    let mut owner: Vec<Option<usize>> = Vec::new();
    let mut handles: Vec<Option<FixedVertexHandle>> = Vec::with_capacity(points.len());
    for (i, p) in points.iter().enumerate() {
        let handle = cdt.insert(Point2::new(p.x, p.y)).ok();
        if let Some(h) = handle {
            if owner.len() <= h.index() {
                owner.resize(h.index() + 1, None);
            }
            owner[h.index()].get_or_insert(i);
        }
        handles.push(handle);
    }
    for (a, b) in region.edges() {
        let along = b - a;
        let length_squared = along.norm_squared();
        if length_squared == 0.0 {
            continue;
        }
        let mut on: Vec<(f64, FixedVertexHandle)> = points
            .iter()
            .zip(&handles)
            .filter_map(|(p, h)| {
                let h = (*h)?;
                (distance_to_segment(*p, a, b) <= ON_EDGE)
                    .then(|| ((p - a).dot(&along) / length_squared, h))
            })
            .collect();
        on.sort_by(|x, y| x.0.total_cmp(&y.0));
        on.dedup_by_key(|x| x.1);
        for w in on.windows(2) {
            // A constraint that would cross an earlier one is skipped: the
            // triangles it would have kept out are dropped below instead.
            cdt.try_add_constraint(w[0].1, w[1].1);
        }
    }
    cdt.inner_faces()
        .filter_map(|face| {
            let [u, v, w] = face
                .vertices()
                .map(|h| owner.get(h.fix().index()).copied().flatten());
            let (mut i, j, mut k) = (u?, v?, w?);
            let area = signed_area(&[points[i], points[j], points[k]]);
            if area.abs() <= DEGENERATE_AREA {
                return None;
            }
            if area < 0.0 {
                std::mem::swap(&mut i, &mut k);
            }
            lies_inside(region, [points[i], points[j], points[k]]).then_some([i, j, k])
        })
        .collect()
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    fn v(x: f64, y: f64) -> Vector2<f64> {
        Vector2::new(x, y)
    }

    /// The paper's object (examples/paper.json): a 0.75 × 0.40 m block with
    /// a 0.50 × 0.20 m piece cut from its top-left corner, and its 16
    /// candidates on the edge (Table II's order).
    pub(crate) fn paper() -> (Region, Vec<Vector2<f64>>) {
        let outline = vec![
            v(-0.44, -0.18),
            v(0.31, -0.18),
            v(0.31, 0.22),
            v(0.06, 0.22),
            v(0.06, 0.02),
            v(-0.44, 0.02),
        ];
        let points = [
            (-0.315, -0.18),
            (-0.44, -0.18),
            (-0.44, 0.02),
            (-0.315, 0.02),
            (-0.19, 0.02),
            (-0.065, 0.02),
            (0.06, 0.02),
            (0.06, 0.22),
            (0.185, 0.22),
            (0.31, 0.22),
            (0.31, 0.02),
            (0.31, -0.18),
            (0.185, -0.18),
            (0.06, -0.18),
            (-0.065, -0.18),
            (-0.19, -0.18),
        ]
        .map(|(x, y)| v(x, y))
        .to_vec();
        (
            Region {
                outline,
                holes: vec![],
            },
            points,
        )
    }

    /// A 2 × 2 m square with a 0.8 × 0.8 m square hole in its middle, and
    /// candidates at the corners and edge midpoints of both.
    pub(crate) fn square_with_hole() -> (Region, Vec<Vector2<f64>>) {
        let square = |h: f64| vec![v(-h, -h), v(h, -h), v(h, h), v(-h, h)];
        let mut points = Vec::new();
        for h in [1.0, 0.4] {
            for (x, y) in [
                (-1., -1.),
                (0., -1.),
                (1., -1.),
                (1., 0.),
                (1., 1.),
                (0., 1.),
                (-1., 1.),
                (-1., 0.),
            ] {
                points.push(v(h * x, h * y));
            }
        }
        (
            Region {
                outline: square(1.0),
                holes: vec![square(0.4)],
            },
            points,
        )
    }

    /// Points spread over the open interior of a triangle (barycentric grid).
    pub(crate) fn interior_samples(t: [Vector2<f64>; 3]) -> Vec<Vector2<f64>> {
        let n = 12;
        let mut out = Vec::new();
        for i in 1..n {
            for j in 1..(n - i) {
                let (a, b) = (i as f64 / n as f64, j as f64 / n as f64);
                out.push(t[0] * (1.0 - a - b) + t[1] * a + t[2] * b);
            }
        }
        out
    }

    fn area_of(points: &[Vector2<f64>], tris: &[[usize; 3]]) -> f64 {
        tris.iter()
            .map(|&[a, b, c]| signed_area(&[points[a], points[b], points[c]]))
            .sum()
    }

    #[test]
    fn the_papers_triangles_lie_inside_the_l_and_cover_it() {
        let (region, points) = paper();
        let tris = triangulate(&region, &points);
        for &[a, b, c] in &tris {
            for p in interior_samples([points[a], points[b], points[c]]) {
                assert!(
                    contains(&region.outline, p),
                    "{:?} leaves the object at {p:?}",
                    [a, b, c]
                );
            }
        }
        // The L's area: 0.75 × 0.20 + 0.25 × 0.20 m². Covering it exactly
        // with nothing outside means no triangle bridges the cut-out corner.
        assert!((area_of(&points, &tris) - 0.2).abs() < 1e-12);
    }

    #[test]
    fn no_triangle_covers_the_papers_cut_out_corner() {
        let (region, points) = paper();
        let notch = v(-0.2, 0.12);
        for &[a, b, c] in &triangulate(&region, &points) {
            let t = [points[a], points[b], points[c]];
            let inside = (0..3).all(|i| signed_area(&[t[i], t[(i + 1) % 3], notch]) >= 0.0);
            assert!(
                !inside,
                "triangle {:?} covers the cut-out corner",
                [a, b, c]
            );
        }
    }

    #[test]
    fn no_triangle_lies_in_the_hole_of_a_square_and_they_cover_the_rest() {
        let (region, points) = square_with_hole();
        let tris = triangulate(&region, &points);
        for &[a, b, c] in &tris {
            for p in interior_samples([points[a], points[b], points[c]]) {
                assert!(p.x.abs() <= 1.0 && p.y.abs() <= 1.0, "outside at {p:?}");
                assert!(p.x.abs() >= 0.4 || p.y.abs() >= 0.4, "in the hole at {p:?}");
            }
        }
        assert!((area_of(&points, &tris) - (4.0 - 0.64)).abs() < 1e-12);
    }

    #[test]
    fn triangles_run_counter_clockwise() {
        let (region, points) = square_with_hole();
        for &[a, b, c] in &triangulate(&region, &points) {
            assert!(signed_area(&[points[a], points[b], points[c]]) > 0.0);
        }
    }

    #[test]
    fn a_point_listed_twice_takes_part_once() {
        let region = Region {
            outline: vec![v(0., 0.), v(1., 0.), v(0., 1.)],
            holes: vec![],
        };
        let points = [v(0., 0.), v(1., 0.), v(0., 1.), v(1., 0.)];
        assert_eq!(triangulate(&region, &points).len(), 1);
        assert!(triangulate(&region, &points)[0].iter().all(|&i| i < 3));
    }

    #[test]
    fn collinear_points_give_no_triangle() {
        let region = Region {
            outline: vec![v(0., 0.), v(2., 0.), v(2., 1.), v(0., 1.)],
            holes: vec![],
        };
        let points = [v(0., 0.), v(1., 0.), v(2., 0.)];
        assert!(triangulate(&region, &points).is_empty());
    }

    #[test]
    fn the_hull_of_a_square_and_its_centre_is_the_square() {
        let pts = [
            v(0., 0.),
            v(1., 0.),
            v(0.5, 0.5),
            v(1., 1.),
            v(0., 1.),
            v(0.5, 0.),
        ];
        let hull = convex_hull(&pts);
        assert_eq!(hull.len(), 4);
        assert!((signed_area(&hull) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn a_segment_along_an_edge_does_not_meet_the_interior_but_a_chord_does() {
        let t = [v(0., 0.), v(2., 0.), v(0., 2.)];
        assert!(!meets_interior(t, v(-1., 0.), v(3., 0.)));
        assert!(!meets_interior(t, v(2., 2.), v(3., 3.)));
        // From a point on one edge to the opposite vertex: no crossing, no
        // vertex inside, and still through the interior.
        assert!(meets_interior(t, v(1., 0.), v(0., 2.)));
    }
}
