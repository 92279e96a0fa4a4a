//! The grasp map's field: values interpolated linearly (barycentric) inside
//! each triangle of the candidates' triangulation, and its filled contour
//! bands (isobands).
//!
//! Frames and units: points are in the object frame, m; values are the
//! shown term's, dimensionless.
//!
//! The bands come from the `contour` crate (marching squares) run on the
//! field sampled over a square grid. Grid nodes outside every triangle take
//! the nearest triangle's linear function, clamped to that triangle's range,
//! so the bands run on smoothly across the triangulation's border; the SVG
//! then clips them to the triangles and to the object, so nothing is painted
//! where there is no field.

use std::collections::VecDeque;

use contour::ContourBuilder;
use nalgebra::Vector2;

use super::triangulate::{triangulate, Region};
use super::MapError;

/// Grid cells along the longer side of the triangulation's bounding box:
/// fine enough that a band's edge sits within a fraction of a pixel of the
/// exact piecewise-linear contour at the default map size.
const GRID_CELLS: f64 = 320.0;

/// Barycentric coordinates may fall this far below zero for a point on a
/// triangle's edge to count as inside (rounding).
const ON_TRIANGLE: f64 = 1e-12;

/// A value range below which the field is flat and gets one band.
const FLAT: f64 = 1e-12;

/// The z-component of `a × b`.
fn cross(a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    a.x * b.y - a.y * b.x
}

/// The barycentric coordinates of `p` in the triangle `t` (non-degenerate).
fn barycentric(t: [Vector2<f64>; 3], p: Vector2<f64>) -> [f64; 3] {
    let twice_area = cross(t[1] - t[0], t[2] - t[0]);
    let l1 = cross(p - t[0], t[2] - t[0]) / twice_area;
    let l2 = cross(t[1] - t[0], p - t[0]) / twice_area;
    [1.0 - l1 - l2, l1, l2]
}

/// The field over a triangulation of the feasible candidates.
#[derive(Debug, Clone)]
pub struct Field {
    points: Vec<Vector2<f64>>,
    values: Vec<f64>,
    triangles: Vec<[usize; 3]>,
}

/// One filled band: the values in `[lo, hi]` (the last band includes `hi`),
/// as polygons whose first ring is the exterior and the others its holes.
#[derive(Debug, Clone)]
pub struct Band {
    pub lo: f64,
    pub hi: f64,
    pub polygons: Vec<Vec<Vec<Vector2<f64>>>>,
}

/// The band thresholds: `bands` equal steps from `lo` to `hi`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Levels {
    pub lo: f64,
    pub hi: f64,
    pub bands: usize,
}

impl Levels {
    /// `bands` equal bands between the least and the greatest of `values`
    /// (finite); one band when they are all equal (within 1e-12).
    pub fn spanning(values: &[f64], bands: usize) -> Self {
        let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let bands = if hi - lo <= FLAT { 1 } else { bands.max(1) };
        Self { lo, hi, bands }
    }

    /// The `bands + 1` threshold values, `lo` first and `hi` last.
    pub fn thresholds(&self) -> Vec<f64> {
        let step = (self.hi - self.lo) / self.bands as f64;
        (0..=self.bands)
            .map(|k| {
                if k == self.bands {
                    self.hi
                } else {
                    self.lo + step * k as f64
                }
            })
            .collect()
    }
}

impl Field {
    /// The field of `values` at `points` over their triangulation inside
    /// `region`; [`MapError::TooFewCandidates`] when no triangle is left
    /// (fewer than three points, all on one line, or none spanning a
    /// triangle inside the object).
    pub fn new(
        region: &Region,
        points: Vec<Vector2<f64>>,
        values: Vec<f64>,
    ) -> Result<Self, MapError> {
        let triangles = triangulate(region, &points);
        if triangles.is_empty() {
            return Err(MapError::TooFewCandidates {
                feasible: points.len(),
            });
        }
        Ok(Self {
            points,
            values,
            triangles,
        })
    }

    /// The triangles, counter-clockwise index triples into the points.
    pub fn triangles(&self) -> &[[usize; 3]] {
        &self.triangles
    }

    /// The vertices of triangle `i`.
    pub fn corners(&self, i: usize) -> [Vector2<f64>; 3] {
        self.triangles[i].map(|k| self.points[k])
    }

    fn corner_values(&self, i: usize) -> [f64; 3] {
        self.triangles[i].map(|k| self.values[k])
    }

    /// Triangle `i`'s linear function at `p` (also outside the triangle).
    fn linear(&self, i: usize, p: Vector2<f64>) -> f64 {
        let l = barycentric(self.corners(i), p);
        let v = self.corner_values(i);
        l[0] * v[0] + l[1] * v[1] + l[2] * v[2]
    }

    /// The interpolated value at `p`, or `None` where no triangle covers it
    /// (outside the object, in a hole, or beyond the candidates).
    pub fn value_at(&self, p: Vector2<f64>) -> Option<f64> {
        (0..self.triangles.len())
            .find(|&i| {
                barycentric(self.corners(i), p)
                    .iter()
                    .all(|&l| l >= -ON_TRIANGLE)
            })
            .map(|i| self.linear(i, p))
    }

    /// The filled bands of `levels`, one per band, lowest first.
    pub fn bands(&self, levels: &Levels) -> Result<Vec<Band>, MapError> {
        let grid = Grid::over(self);
        let values = grid.sample(self);
        // The first and last thresholds sit beyond every value, so the end
        // bands take in `lo` and `hi` themselves (contour's bands are
        // half-open, `[min, max)`).
        let margin = (levels.hi - levels.lo).abs().max(1.0);
        let mut thresholds = levels.thresholds();
        if let Some(first) = thresholds.first_mut() {
            *first = levels.lo - margin;
        }
        if let Some(last) = thresholds.last_mut() {
            *last = levels.hi + margin;
        }
        // contour places the sample of column `i` at `x_origin + (i + 0.5) x_step`.
        let bands = ContourBuilder::new(grid.nx, grid.ny, true)
            .x_origin(grid.origin.x - 0.5 * grid.step)
            .y_origin(grid.origin.y - 0.5 * grid.step)
            .x_step(grid.step)
            .y_step(grid.step)
            .isobands(&values, &thresholds)
            .map_err(|e| MapError::Render(format!("isobands: {e}")))?;
        let edges = levels.thresholds();
        Ok(bands
            .into_iter()
            .zip(edges.windows(2))
            .map(|(band, edge)| Band {
                lo: edge[0],
                hi: edge[1],
                polygons: band
                    .geometry()
                    .0
                    .iter()
                    .map(|poly| {
                        std::iter::once(poly.exterior())
                            .chain(poly.interiors())
                            .map(|r| r.0.iter().map(|c| Vector2::new(c.x, c.y)).collect())
                            .collect()
                    })
                    .collect(),
            })
            .collect())
    }
}

/// A square grid over the triangulation's bounding box, one cell beyond it
/// on every side.
struct Grid {
    origin: Vector2<f64>,
    step: f64,
    nx: usize,
    ny: usize,
}

impl Grid {
    fn over(field: &Field) -> Self {
        let used = field.triangles.iter().flatten().map(|&k| field.points[k]);
        let (mut min, mut max) = (
            Vector2::repeat(f64::INFINITY),
            Vector2::repeat(f64::NEG_INFINITY),
        );
        for p in used {
            min = min.inf(&p);
            max = max.sup(&p);
        }
        let size = max - min;
        let step = size.x.max(size.y) / GRID_CELLS;
        let cells = |extent: f64| (extent / step).ceil() as usize + 3;
        Self {
            origin: min - Vector2::repeat(step),
            step,
            nx: cells(size.x),
            ny: cells(size.y),
        }
    }

    fn node(&self, i: usize, j: usize) -> Vector2<f64> {
        self.origin + Vector2::new(i as f64, j as f64) * self.step
    }

    /// The field at every node, row by row (`j * nx + i`).
    fn sample(&self, field: &Field) -> Vec<f64> {
        let mut owner: Vec<Option<usize>> = vec![None; self.nx * self.ny];
        let mut values = vec![0.0; self.nx * self.ny];
        let to_cell = |x: f64, o: f64| ((x - o) / self.step).max(0.0);
        for t in 0..field.triangles.len() {
            let c = field.corners(t);
            let lo = c[0].inf(&c[1]).inf(&c[2]);
            let hi = c[0].sup(&c[1]).sup(&c[2]);
            let i0 = to_cell(lo.x, self.origin.x).floor() as usize;
            let j0 = to_cell(lo.y, self.origin.y).floor() as usize;
            let i1 = (to_cell(hi.x, self.origin.x).ceil() as usize).min(self.nx - 1);
            let j1 = (to_cell(hi.y, self.origin.y).ceil() as usize).min(self.ny - 1);
            for j in j0..=j1 {
                for i in i0..=i1 {
                    let k = j * self.nx + i;
                    let p = self.node(i, j);
                    if owner[k].is_none() && barycentric(c, p).iter().all(|&l| l >= -ON_TRIANGLE) {
                        owner[k] = Some(t);
                        values[k] = field.linear(t, p);
                    }
                }
            }
        }
        // Nodes outside every triangle: breadth-first from the covered ones,
        // each taking a neighbour's triangle, extrapolated and clamped.
        let mut queue: VecDeque<usize> = (0..owner.len()).filter(|&k| owner[k].is_some()).collect();
        while let Some(k) = queue.pop_front() {
            let Some(t) = owner[k] else { continue };
            let (i, j) = (k % self.nx, k / self.nx);
            let neighbours = [
                (i > 0).then(|| k - 1),
                (i + 1 < self.nx).then(|| k + 1),
                (j > 0).then(|| k - self.nx),
                (j + 1 < self.ny).then(|| k + self.nx),
            ];
            for n in neighbours.into_iter().flatten() {
                if owner[n].is_none() {
                    owner[n] = Some(t);
                    let v = field.corner_values(t);
                    let (lo, hi) = (v[0].min(v[1]).min(v[2]), v[0].max(v[1]).max(v[2]));
                    values[n] = field
                        .linear(t, self.node(n % self.nx, n / self.nx))
                        .clamp(lo, hi);
                    queue.push_back(n);
                }
            }
        }
        values
    }
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::super::triangulate::tests::{interior_samples, paper, square_with_hole};
    use super::super::triangulate::{convex_hull, Region};
    use super::*;
    use graspmap_engine::geometry::contains;

    fn v(x: f64, y: f64) -> Vector2<f64> {
        Vector2::new(x, y)
    }

    fn one_triangle(t: [Vector2<f64>; 3], values: [f64; 3]) -> Field {
        let region = Region {
            outline: convex_hull(&t),
            holes: vec![],
        };
        Field::new(&region, t.to_vec(), values.to_vec()).expect("a triangle has a field")
    }

    proptest! {
        #[test]
        fn the_value_at_a_triangles_centroid_is_the_mean_of_its_corners(
            xs in prop::array::uniform6(-5.0..5.0f64),
            vals in prop::array::uniform3(-2.0..2.0f64),
        ) {
            let t = [v(xs[0], xs[1]), v(xs[2], xs[3]), v(xs[4], xs[5])];
            let twice_area = cross(t[1] - t[0], t[2] - t[0]);
            prop_assume!(twice_area.abs() > 1e-2);
            let field = one_triangle(t, vals);
            let centroid = (t[0] + t[1] + t[2]) / 3.0;
            let mean = (vals[0] + vals[1] + vals[2]) / 3.0;
            let got = field.value_at(centroid);
            prop_assert!(got.is_some());
            prop_assert!((got.unwrap_or(f64::NAN) - mean).abs() < 1e-9);
        }

        #[test]
        fn the_field_never_leaves_the_range_of_its_triangles_corners(
            xs in prop::array::uniform6(-5.0..5.0f64),
            vals in prop::array::uniform3(-2.0..2.0f64),
            a in 0.0..1.0f64,
            b in 0.0..1.0f64,
        ) {
            let t = [v(xs[0], xs[1]), v(xs[2], xs[3]), v(xs[4], xs[5])];
            prop_assume!(cross(t[1] - t[0], t[2] - t[0]).abs() > 1e-2);
            let field = one_triangle(t, vals);
            // A point of the triangle: fold (a, b) into the simplex.
            let (a, b) = if a + b > 1.0 { (1.0 - a, 1.0 - b) } else { (a, b) };
            let p = t[0] * (1.0 - a - b) + t[1] * a + t[2] * b;
            let lo = vals[0].min(vals[1]).min(vals[2]);
            let hi = vals[0].max(vals[1]).max(vals[2]);
            let got = field.value_at(p).unwrap_or(f64::NAN);
            prop_assert!(got >= lo - 1e-9 && got <= hi + 1e-9, "{got} outside [{lo}, {hi}]");
        }
    }

    #[test]
    fn the_field_takes_each_candidates_own_value_at_its_point() {
        let (region, points) = paper();
        let values: Vec<f64> = (0..points.len()).map(|i| i as f64 * 0.1).collect();
        let field = Field::new(&region, points.clone(), values.clone()).expect("the paper's field");
        for (p, want) in points.iter().zip(&values) {
            let got = field.value_at(*p).expect("a candidate is on a triangle");
            assert!((got - want).abs() < 1e-9, "{got} != {want} at {p:?}");
        }
    }

    #[test]
    fn a_point_inside_a_hole_has_no_value_and_no_band_paints_it() {
        let (region, points) = square_with_hole();
        let values: Vec<f64> = points.iter().map(|p| p.x + 2.0 * p.y).collect();
        let field = Field::new(&region, points, values.clone()).expect("the square's field");
        assert_eq!(field.value_at(v(0.0, 0.0)), None);
        assert_eq!(field.value_at(v(0.3, -0.2)), None);
        assert!(field.value_at(v(0.7, 0.0)).is_some());
        // The painted area is the bands clipped to the triangles: no
        // triangle covers the hole's points.
        for t in 0..field.triangles().len() {
            for p in interior_samples(field.corners(t)) {
                assert!(
                    !(p.x.abs() < 0.4 && p.y.abs() < 0.4),
                    "a triangle paints {p:?}"
                );
            }
        }
    }

    #[test]
    fn band_edges_of_a_ramp_lie_where_the_ramp_crosses_the_thresholds() {
        // f(x, y) = x over the unit square: the band [0.4, 0.6] is the strip
        // 0.4 <= x <= 0.6, whatever the grid.
        let square = [v(0., 0.), v(1., 0.), v(1., 1.), v(0., 1.)];
        let region = Region {
            outline: square.to_vec(),
            holes: vec![],
        };
        let field = Field::new(&region, square.to_vec(), vec![0., 1., 1., 0.]).expect("field");
        let levels = Levels::spanning(&[0.0, 1.0], 5);
        let bands = field.bands(&levels).expect("bands");
        assert_eq!(bands.len(), 5);
        let middle = &bands[2];
        assert!((middle.lo - 0.4).abs() < 1e-12 && (middle.hi - 0.6).abs() < 1e-12);
        // Away from the grid's border, every vertex of the band's rings
        // lies on one of the two lines.
        let vertices: Vec<Vector2<f64>> = middle
            .polygons
            .iter()
            .flatten()
            .flatten()
            .copied()
            .filter(|p| (0.01..0.99).contains(&p.x) && (0.01..0.99).contains(&p.y))
            .collect();
        assert!(vertices.len() > 20, "the band's edges have vertices");
        for p in vertices {
            assert!(
                (p.x - 0.4).abs() < 1e-9 || (p.x - 0.6).abs() < 1e-9,
                "edge at {p:?}"
            );
        }
        // The strip's middle is in the band; either side of it is not.
        let in_band = |p: Vector2<f64>| {
            middle.polygons.iter().any(|poly| {
                contains(&poly[0], p) && !poly[1..].iter().any(|hole| contains(hole, p))
            })
        };
        assert!(in_band(v(0.5, 0.5)));
        assert!(!in_band(v(0.3, 0.5)) && !in_band(v(0.7, 0.5)));
    }

    #[test]
    fn equal_values_give_one_band() {
        let levels = Levels::spanning(&[0.7, 0.7, 0.7], 10);
        assert_eq!(levels.bands, 1);
        assert_eq!(levels.thresholds(), vec![0.7, 0.7]);
    }

    #[test]
    fn ten_levels_run_from_the_least_to_the_greatest_value() {
        let t = Levels::spanning(&[0.2, 0.9, 0.4], 10).thresholds();
        assert_eq!(t.len(), 11);
        assert_eq!((t[0], t[10]), (0.2, 0.9));
        assert!((t[5] - 0.55).abs() < 1e-12);
    }
}
