//! Where many points lie in the object, row by row: the candidates' rule of
//! `shape.rs` (inside the outline or within [`BOUNDARY_TOLERANCE`] of it,
//! and not strictly inside a hole) decided for a whole row of points at once,
//! at a cost per point that does not grow with the outline.
//!
//! Lengths in the object frame, m.
//!
//! The simple test asks, for each point `p`, [`contains`] (a ray to the right
//! of `p` crosses the boundary an odd number of times) and, when that is not
//! enough, [`distance_to_boundary`] (the nearest of every edge): each point
//! visits every edge. Here the points are taken a row (one `y`) at a time,
//! rows ascending, and:
//! - the edges that can matter to a row are kept in an *active* list while the
//!   sweep passes their `y` range (widened by [`Boundary::reach`]);
//! - the row's crossings are computed once, with the very expression of
//!   [`contains`] (so they are the same bits), and sorted: walking the row's
//!   points left to right, a polygon contains `p` exactly when an odd number
//!   of its crossings lie at or left of `p.x` (a closed polygon crosses a
//!   line an even number of times, so this is the parity of those to the
//!   right that [`contains`] counts);
//! - an edge can be within the tolerance of a point of the row only if the
//!   point's `x` lies in the edge's *near interval*, the `x` range of the
//!   part of the edge within `reach` of the row, widened by `reach`. Only
//!   those edges are measured, with [`distance_to_segment`], the function
//!   [`distance_to_boundary`] takes the minimum of: "some edge within the
//!   tolerance" is "the minimum within the tolerance", so the verdict is the
//!   simple test's, bit for bit.
//!
//! Why `reach` is enough: [`distance_to_segment`] in `f64` is within
//! `10 ε M` of the exact distance (`ε = 2⁻⁵²`, `M` the largest coordinate
//! magnitude involved): a few roundings of the projection, each at most
//! `ε` times a length at most `2M`. `reach = tolerance + 1e-12 (1 + M)` is
//! more than 200 times that margin above the tolerance, so an edge whose
//! computed distance is within the tolerance is, exactly, within `reach`; the
//! active list and the near intervals use twice `reach`, which also covers
//! their own roundings.
//!
//! The cost of a sweep, counted before the work it counts: the active list
//! visits each edge once per row its widened `y` range spans
//! ([`Boundary::edge_rows`], before the sweep), and each row measures at most
//! the points in its near intervals ([`Row::near_pairs`], before the row's
//! points are walked).

use std::cmp::Ordering;

use nalgebra::Vector2;

use super::shape::BOUNDARY_TOLERANCE;
use graspmap_engine::geometry::distance_to_segment;
#[cfg(doc)]
use graspmap_engine::geometry::{contains, distance_to_boundary};

/// Where a point lies.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) enum Place {
    /// Inside the outline or on it, and not strictly inside a hole: a
    /// candidate may lie here.
    Admitted,
    /// Outside the outline, farther than the tolerance.
    Outside,
    /// Strictly inside these holes (indices into the holes, ascending;
    /// holes are disjoint, so one in exact arithmetic).
    InHoles(Vec<usize>),
}

/// One edge of a ring, as [`contains`] walks it: from vertex `i` to `i + 1`.
#[derive(Debug, Clone, Copy)]
struct Edge {
    /// 0: the outline; `k + 1`: hole `k`.
    ring: usize,
    a: Vector2<f64>,
    b: Vector2<f64>,
    /// The lowest `y` at which the edge can matter to a row.
    from: f64,
    /// The highest.
    to: f64,
}

/// The outline and holes, indexed for sweeps over rows.
#[derive(Debug)]
pub(super) struct Boundary {
    /// Every ring's edges, by `from` ascending.
    edges: Vec<Edge>,
    /// The rings: the outline first, then the holes.
    rings: usize,
    /// How far from a row an edge can matter (see the module's
    /// documentation), m.
    reach: f64,
}

impl Boundary {
    /// The boundary of `outline` minus `holes`, for points whose coordinates
    /// are at most `point_magnitude` in absolute value.
    pub(super) fn new(
        outline: &[Vector2<f64>],
        holes: &[Vec<Vector2<f64>>],
        point_magnitude: f64,
    ) -> Self {
        let rings: Vec<&[Vector2<f64>]> = std::iter::once(outline)
            .chain(holes.iter().map(Vec::as_slice))
            .collect();
        let magnitude = rings
            .iter()
            .flat_map(|r| r.iter())
            .fold(point_magnitude.abs(), |m, p| {
                m.max(p.x.abs()).max(p.y.abs())
            });
        let reach = BOUNDARY_TOLERANCE + 1e-12 * (1.0 + magnitude);
        let widened = 2.0 * reach;
        let mut edges: Vec<Edge> = rings
            .iter()
            .enumerate()
            .flat_map(|(ring, vertices)| {
                let n = vertices.len();
                (0..n).map(move |i| {
                    let (a, b) = (vertices[i], vertices[(i + 1) % n]);
                    Edge {
                        ring,
                        a,
                        b,
                        from: a.y.min(b.y) - widened,
                        to: a.y.max(b.y) + widened,
                    }
                })
            })
            .collect();
        edges.sort_by(|e, f| e.from.total_cmp(&f.from));
        Self {
            edges,
            rings: rings.len(),
            reach,
        }
    }

    /// How many times a sweep over rows at `ys` (ascending) visits an edge:
    /// the sum over the edges of the rows their widened `y` range spans.
    pub(super) fn edge_rows(&self, ys: &[f64]) -> u64 {
        self.edges.iter().map(|e| within(ys, e.from, e.to)).sum()
    }

    /// A sweep over rows, to be taken in ascending `y`.
    pub(super) fn sweep(&self) -> Sweep<'_> {
        Sweep {
            boundary: self,
            next: 0,
            active: Vec::new(),
            odd: vec![false; self.rings],
        }
    }
}

/// A sweep in progress: the edges active at the last row.
pub(super) struct Sweep<'b> {
    boundary: &'b Boundary,
    /// The next edge (by `from`) not yet active.
    next: usize,
    active: Vec<Edge>,
    /// Per ring, whether an odd number of its crossings lie left of the
    /// point (reset after each row).
    odd: Vec<bool>,
}

/// Where the ray of [`contains`] crosses an edge of a ring, on one row.
#[derive(Debug, Clone, Copy)]
struct Crossing {
    x: f64,
    ring: usize,
}

/// The `x` range of a row in which an edge may be within the tolerance.
#[derive(Debug, Clone, Copy)]
struct Near {
    lo: f64,
    hi: f64,
    edge: Edge,
}

/// One row of a sweep: its crossings and near intervals.
pub(super) struct Row<'s, 'b> {
    sweep: &'s mut Sweep<'b>,
    y: f64,
    crossings: Vec<Crossing>,
    near: Vec<Near>,
}

impl<'b> Sweep<'b> {
    /// The row at `y`, which must not be below the previous row's.
    pub(super) fn row(&mut self, y: f64) -> Row<'_, 'b> {
        let edges = &self.boundary.edges;
        while self.next < edges.len() && edges[self.next].from <= y {
            self.active.push(edges[self.next]);
            self.next += 1;
        }
        self.active.retain(|e| e.to >= y);
        let widened = 2.0 * self.boundary.reach;
        let mut crossings = Vec::new();
        let mut near = Vec::with_capacity(self.active.len());
        for &edge in &self.active {
            let (a, b) = (edge.a, edge.b);
            // Exactly the crossing test and abscissa of `contains`.
            if (a.y > y) != (b.y > y) {
                let x = a.x + (y - a.y) * (b.x - a.x) / (b.y - a.y);
                crossings.push(Crossing { x, ring: edge.ring });
            }
            let (x0, x1) = if a.y == b.y {
                (a.x, b.x)
            } else {
                let t0 = (y - widened - a.y) / (b.y - a.y);
                let t1 = (y + widened - a.y) / (b.y - a.y);
                let (lo, hi) = (t0.min(t1).max(0.0), t0.max(t1).min(1.0));
                if lo <= hi {
                    (a.x + lo * (b.x - a.x), a.x + hi * (b.x - a.x))
                } else {
                    // Only rounding puts an active edge out of the strip:
                    // keep its whole range.
                    (a.x, b.x)
                }
            };
            near.push(Near {
                lo: x0.min(x1) - widened,
                hi: x0.max(x1) + widened,
                edge,
            });
        }
        crossings.sort_by(|c, d| c.x.total_cmp(&d.x));
        near.sort_by(|m, n| m.lo.total_cmp(&n.lo));
        Row {
            sweep: self,
            y,
            crossings,
            near,
        }
    }
}

impl Row<'_, '_> {
    /// How many (point, edge) distances walking `xs` may measure at most:
    /// the points of `xs` (ascending) in each near interval.
    pub(super) fn near_pairs(&self, xs: &[f64]) -> u64 {
        self.near.iter().map(|n| within(xs, n.lo, n.hi)).sum()
    }

    /// Where each point `(x, y)` of the row lies, for `xs` ascending: calls
    /// `place(k, where)` for each `xs[k]` in order.
    pub(super) fn walk(self, xs: &[f64], mut place: impl FnMut(usize, Place)) {
        let Row {
            sweep,
            y,
            crossings,
            near,
        } = self;
        let odd = &mut sweep.odd;
        let mut passed = 0;
        let mut opened = 0;
        // Near intervals begun at or before the point, not yet known ended.
        let mut open: Vec<Near> = Vec::new();
        // Holes with an odd count of crossings at or left of the point.
        let mut in_holes: Vec<usize> = Vec::new();
        for (k, &x) in xs.iter().enumerate() {
            // `contains` counts a crossing when `x < crossing.x`; passed are
            // the others (no crossing is NaN: its edge is not horizontal).
            while passed < crossings.len() && crossings[passed].x <= x {
                let ring = crossings[passed].ring;
                odd[ring] = !odd[ring];
                if ring > 0 {
                    if odd[ring] {
                        in_holes.push(ring - 1);
                    } else {
                        in_holes.retain(|&h| h != ring - 1);
                    }
                }
                passed += 1;
            }
            while opened < near.len() && near[opened].lo <= x {
                open.push(near[opened]);
                opened += 1;
            }
            open.retain(|n| n.hi >= x);
            let p = Vector2::new(x, y);
            let on = |ring: usize| {
                open.iter().any(|n| {
                    n.edge.ring == ring
                        && distance_to_segment(p, n.edge.a, n.edge.b) <= BOUNDARY_TOLERANCE
                })
            };
            let verdict = if !odd[0] && !on(0) {
                Place::Outside
            } else {
                let mut inside: Vec<usize> =
                    in_holes.iter().copied().filter(|&h| !on(h + 1)).collect();
                if inside.is_empty() {
                    Place::Admitted
                } else {
                    inside.sort_unstable();
                    Place::InHoles(inside)
                }
            };
            place(k, verdict);
        }
        // Every ring's crossings are even in number: passing the rest clears
        // the parities for the next row.
        for c in &crossings[passed..] {
            odd[c.ring] = !odd[c.ring];
        }
        debug_assert!(odd.iter().all(|o| !o), "a ring crossed the row oddly");
    }
}

/// How many of the ascending `values` lie in `[lo, hi]`.
fn within(values: &[f64], lo: f64, hi: f64) -> u64 {
    let first = values.partition_point(|&v| v < lo);
    let past = values.partition_point(|&v| v <= hi);
    past.saturating_sub(first) as u64
}

/// Sorts `(y, x)` pairs as a sweep takes them: `y`, then `x`, ascending.
pub(super) fn row_order(p: &Vector2<f64>, q: &Vector2<f64>) -> Ordering {
    p.y.total_cmp(&q.y).then(p.x.total_cmp(&q.x))
}
