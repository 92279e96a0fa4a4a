//! Planar polygon geometry: areas, containment, distances, intersections.
//!
//! Frames and units: every point is in one planar frame (in graspmap the
//! object frame, origin at the object's centre of mass), in metres; areas are
//! in m². A polygon is a slice of its vertices in order, closed implicitly:
//! edge `i` runs from vertex `i` to vertex `(i + 1) % n`. Either orientation is
//! accepted.
//!
//! The predicates use plain `f64` orientation tests without tolerance, which
//! is enough to check user-given outlines; callers that need a tolerance (a
//! point "on the boundary within 1e-9 m") combine [`contains`] with
//! [`distance_to_boundary`].

use nalgebra::Vector2;

/// The z-component of `(b - a) × (c - a)`: positive when `a, b, c` turn
/// counter-clockwise, negative when clockwise, zero when collinear, m².
fn orientation(a: Vector2<f64>, b: Vector2<f64>, c: Vector2<f64>) -> f64 {
    let ab = b - a;
    let ac = c - a;
    ab.x * ac.y - ab.y * ac.x
}

/// Whether `p`, known to be collinear with `a` and `b`, lies on the closed
/// segment `[a, b]` (inside its bounding box).
fn within_box(a: Vector2<f64>, b: Vector2<f64>, p: Vector2<f64>) -> bool {
    p.x >= a.x.min(b.x) && p.x <= a.x.max(b.x) && p.y >= a.y.min(b.y) && p.y <= a.y.max(b.y)
}

/// The polygon's signed area by the shoelace formula, m²: positive when the
/// vertices run counter-clockwise, negative when clockwise, zero for fewer
/// than three vertices.
pub fn signed_area(polygon: &[Vector2<f64>]) -> f64 {
    let n = polygon.len();
    if n < 3 {
        return 0.0;
    }
    let twice: f64 = (0..n)
        .map(|i| {
            let a = polygon[i];
            let b = polygon[(i + 1) % n];
            a.x * b.y - b.x * a.y
        })
        .sum();
    twice / 2.0
}

/// Whether the closed segments `[a, b]` and `[c, d]` share at least one
/// point: a proper crossing, an endpoint touching the other segment, or a
/// collinear overlap.
pub fn segments_intersect(
    a: Vector2<f64>,
    b: Vector2<f64>,
    c: Vector2<f64>,
    d: Vector2<f64>,
) -> bool {
    let d1 = orientation(c, d, a);
    let d2 = orientation(c, d, b);
    let d3 = orientation(a, b, c);
    let d4 = orientation(a, b, d);
    let opposite = |u: f64, v: f64| (u > 0.0 && v < 0.0) || (u < 0.0 && v > 0.0);
    if opposite(d1, d2) && opposite(d3, d4) {
        return true;
    }
    (d1 == 0.0 && within_box(c, d, a))
        || (d2 == 0.0 && within_box(c, d, b))
        || (d3 == 0.0 && within_box(a, b, c))
        || (d4 == 0.0 && within_box(a, b, d))
}

/// The Euclidean distance from `p` to the closed segment `[a, b]`, m (the
/// distance to `a` when the segment has zero length).
pub fn distance_to_segment(p: Vector2<f64>, a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    let ab = b - a;
    let length_squared = ab.norm_squared();
    if length_squared == 0.0 {
        return (p - a).norm();
    }
    let s = ((p - a).dot(&ab) / length_squared).clamp(0.0, 1.0);
    (p - (a + ab * s)).norm()
}

/// The distance from `p` to the nearest point of the polygon's boundary, m
/// (infinite for an empty polygon).
pub fn distance_to_boundary(p: Vector2<f64>, polygon: &[Vector2<f64>]) -> f64 {
    let n = polygon.len();
    (0..n)
        .map(|i| distance_to_segment(p, polygon[i], polygon[(i + 1) % n]))
        .fold(f64::INFINITY, f64::min)
}

/// Whether `p` lies inside the polygon by the even-odd rule (a horizontal ray
/// from `p` crosses the boundary an odd number of times). Points exactly on
/// the boundary may go either way; test them with [`distance_to_boundary`].
pub fn contains(polygon: &[Vector2<f64>], p: Vector2<f64>) -> bool {
    let n = polygon.len();
    let mut inside = false;
    for i in 0..n {
        let a = polygon[i];
        let b = polygon[(i + 1) % n];
        if (a.y > p.y) != (b.y > p.y) {
            let x_at_p = a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y);
            if p.x < x_at_p {
                inside = !inside;
            }
        }
    }
    inside
}

/// The first pair of edges `(i, j)`, `i < j`, that meet where they should
/// not, or `None` when the polygon is simple. Edges that are not neighbours
/// must not share any point; neighbours share their common vertex and must
/// not fold back over each other. Polygons of fewer than three vertices and
/// zero-length edges are the caller's to reject first: they are not detected
/// here.
pub fn first_self_intersection(polygon: &[Vector2<f64>]) -> Option<(usize, usize)> {
    let n = polygon.len();
    if n < 3 {
        return None;
    }
    let edge = |i: usize| (polygon[i], polygon[(i + 1) % n]);
    for i in 0..n {
        let (a, b) = edge(i);
        for j in (i + 1)..n {
            let (c, d) = edge(j);
            let neighbours = j == i + 1 || (i == 0 && j == n - 1);
            let meet = if neighbours {
                // The shared vertex and the two far ends.
                let (far_a, shared, far_b) = if j == i + 1 { (a, b, d) } else { (c, a, b) };
                orientation(far_a, shared, far_b) == 0.0
                    && (shared - far_a).dot(&(far_b - shared)) < 0.0
            } else {
                segments_intersect(a, b, c, d)
            };
            if meet {
                return Some((i, j));
            }
        }
    }
    None
}

/// The first pair `(i, j)` of an edge `i` of `first` and an edge `j` of
/// `second` that share a point, or `None` when the two boundaries are
/// disjoint.
pub fn first_crossing(first: &[Vector2<f64>], second: &[Vector2<f64>]) -> Option<(usize, usize)> {
    let n = first.len();
    let m = second.len();
    for i in 0..n {
        let (a, b) = (first[i], first[(i + 1) % n]);
        for j in 0..m {
            let (c, d) = (second[j], second[(j + 1) % m]);
            if segments_intersect(a, b, c, d) {
                return Some((i, j));
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64) -> Vector2<f64> {
        Vector2::new(x, y)
    }

    fn unit_square() -> Vec<Vector2<f64>> {
        vec![v(0.0, 0.0), v(1.0, 0.0), v(1.0, 1.0), v(0.0, 1.0)]
    }

    #[test]
    fn signed_area_is_positive_counter_clockwise_and_negative_clockwise() {
        let mut square = unit_square();
        assert_eq!(signed_area(&square), 1.0);
        square.reverse();
        assert_eq!(signed_area(&square), -1.0);
    }

    #[test]
    fn signed_area_of_the_papers_l_shape_is_block_minus_cut() {
        // 0.75 x 0.40 block with a 0.50 x 0.20 piece cut away: 0.30 - 0.10.
        let outline = [
            v(-0.44, -0.18),
            v(0.31, -0.18),
            v(0.31, 0.22),
            v(0.06, 0.22),
            v(0.06, 0.02),
            v(-0.44, 0.02),
        ];
        assert!((signed_area(&outline) - 0.2).abs() < 1e-12);
    }

    #[test]
    fn contains_is_true_inside_and_false_outside() {
        let square = unit_square();
        assert!(contains(&square, v(0.5, 0.5)));
        assert!(!contains(&square, v(1.5, 0.5)));
        assert!(!contains(&square, v(0.5, -0.1)));
        assert!(!contains(&square, v(-1.0, 0.5)));
    }

    #[test]
    fn contains_follows_the_even_odd_rule_in_a_concave_polygon() {
        // A "U": the notch between the arms is outside.
        let u = [
            v(0.0, 0.0),
            v(3.0, 0.0),
            v(3.0, 2.0),
            v(2.0, 2.0),
            v(2.0, 1.0),
            v(1.0, 1.0),
            v(1.0, 2.0),
            v(0.0, 2.0),
        ];
        assert!(contains(&u, v(0.5, 1.5)));
        assert!(contains(&u, v(2.5, 1.5)));
        assert!(!contains(&u, v(1.5, 1.5)));
        assert!(contains(&u, v(1.5, 0.5)));
    }

    #[test]
    fn distance_to_segment_projects_inside_and_clamps_at_the_ends() {
        let (a, b) = (v(0.0, 0.0), v(2.0, 0.0));
        assert_eq!(distance_to_segment(v(1.0, 3.0), a, b), 3.0);
        assert_eq!(distance_to_segment(v(5.0, 4.0), a, b), 5.0);
        assert_eq!(distance_to_segment(v(-3.0, -4.0), a, b), 5.0);
        assert_eq!(distance_to_segment(v(3.0, 4.0), a, a), 5.0);
    }

    #[test]
    fn distance_to_boundary_is_zero_on_an_edge_and_the_nearest_edge_inside() {
        let square = unit_square();
        assert_eq!(distance_to_boundary(v(0.5, 0.0), &square), 0.0);
        assert_eq!(distance_to_boundary(v(1.0, 1.0), &square), 0.0);
        assert!((distance_to_boundary(v(0.5, 0.25), &square) - 0.25).abs() < 1e-15);
        assert!((distance_to_boundary(v(2.0, 0.5), &square) - 1.0).abs() < 1e-15);
        assert_eq!(distance_to_boundary(v(0.0, 0.0), &[]), f64::INFINITY);
    }

    #[test]
    fn segments_intersect_detects_crossing_touching_and_overlap() {
        // Crossing.
        assert!(segments_intersect(
            v(0.0, 0.0),
            v(2.0, 2.0),
            v(0.0, 2.0),
            v(2.0, 0.0)
        ));
        // An endpoint on the other segment.
        assert!(segments_intersect(
            v(0.0, 0.0),
            v(2.0, 0.0),
            v(1.0, 0.0),
            v(1.0, 5.0)
        ));
        // Sharing an endpoint.
        assert!(segments_intersect(
            v(0.0, 0.0),
            v(1.0, 0.0),
            v(1.0, 0.0),
            v(1.0, 1.0)
        ));
        // Collinear overlap.
        assert!(segments_intersect(
            v(0.0, 0.0),
            v(2.0, 0.0),
            v(1.0, 0.0),
            v(3.0, 0.0)
        ));
    }

    #[test]
    fn segments_intersect_is_false_for_disjoint_segments() {
        // Parallel.
        assert!(!segments_intersect(
            v(0.0, 0.0),
            v(2.0, 0.0),
            v(0.0, 1.0),
            v(2.0, 1.0)
        ));
        // Collinear, apart.
        assert!(!segments_intersect(
            v(0.0, 0.0),
            v(1.0, 0.0),
            v(2.0, 0.0),
            v(3.0, 0.0)
        ));
        // The lines cross, the segments do not.
        assert!(!segments_intersect(
            v(0.0, 0.0),
            v(1.0, 1.0),
            v(3.0, 0.0),
            v(2.0, 1.0)
        ));
    }

    #[test]
    fn a_square_and_a_concave_polygon_are_simple() {
        assert_eq!(first_self_intersection(&unit_square()), None);
        let l_shape = [
            v(0.0, 0.0),
            v(2.0, 0.0),
            v(2.0, 1.0),
            v(1.0, 1.0),
            v(1.0, 2.0),
            v(0.0, 2.0),
        ];
        assert_eq!(first_self_intersection(&l_shape), None);
        assert_eq!(
            first_self_intersection(&[v(0.0, 0.0), v(1.0, 0.0), v(0.0, 1.0)]),
            None
        );
    }

    #[test]
    fn a_bow_tie_crosses_its_opposite_edges() {
        let bow_tie = [v(0.0, 0.0), v(1.0, 1.0), v(1.0, 0.0), v(0.0, 1.0)];
        assert_eq!(first_self_intersection(&bow_tie), Some((0, 2)));
    }

    #[test]
    fn collinear_vertices_folding_back_are_not_simple() {
        let flat = [v(0.0, 0.0), v(1.0, 0.0), v(2.0, 0.0)];
        assert!(first_self_intersection(&flat).is_some());
        // A spike: edge 1 runs back along edge 0.
        let spike = [v(0.0, 0.0), v(2.0, 0.0), v(1.0, 0.0), v(1.0, 1.0)];
        assert!(first_self_intersection(&spike).is_some());
    }

    #[test]
    fn a_polygon_touching_itself_at_a_vertex_is_not_simple() {
        // Two triangles joined at (1, 1): the vertex is visited twice.
        let figure_eight = [
            v(0.0, 0.0),
            v(1.0, 1.0),
            v(2.0, 0.0),
            v(2.0, 2.0),
            v(1.0, 1.0),
            v(0.0, 2.0),
        ];
        assert!(first_self_intersection(&figure_eight).is_some());
    }

    #[test]
    fn first_crossing_finds_meeting_boundaries_and_none_for_nested_ones() {
        let outer = [v(-2.0, -2.0), v(2.0, -2.0), v(2.0, 2.0), v(-2.0, 2.0)];
        assert_eq!(first_crossing(&unit_square(), &outer), None);
        let shifted = [v(0.5, 0.5), v(1.5, 0.5), v(1.5, 1.5), v(0.5, 1.5)];
        assert!(first_crossing(&unit_square(), &shifted).is_some());
    }
}
