//! The object's rules: its inertial parameters, its outline and holes, and
//! where the candidates may lie in them.
//!
//! Lengths in the object frame, m. The rules:
//! - `mass` is at least 1e-9 kg; `ixx`, `iyy`, `izz` are at least 0;
//! - the outline and every hole have at least 3 vertices, no vertex within
//!   [`BOUNDARY_TOLERANCE`] of the one before it (zero-length edges), and no
//!   self-intersection (a simple polygon, checked in O(n²): the outline and
//!   the holes together have at most `max_outline_vertices` vertices);
//! - holes need an outline; each lies strictly inside it (no vertex within
//!   the tolerance of the outline or outside it, no edge meeting it) and
//!   holes are disjoint;
//! - with an outline, every candidate lies inside it or on its boundary
//!   within the tolerance, and not strictly inside a hole (a hole's boundary,
//!   within the tolerance, is the object's edge and allowed).

use nalgebra::Vector2;

use std::sync::atomic::{AtomicBool, Ordering as AtomicOrdering};

use super::candidates::WireGenerator;
use super::inside::{row_order, Boundary, Place};
use super::validate::{show, Report};
use super::wire::{Pair, WireObject};
use super::Limits;
use graspmap_engine::geometry::{
    contains, distance_to_boundary, first_crossing, first_self_intersection,
};
use graspmap_engine::model::{Object, ObjectSpec};

/// How close to a boundary counts as on it, m (docs/scenario.md), and the shortest
/// edge a polygon may have.
pub(super) const BOUNDARY_TOLERANCE: f64 = 1e-9;

/// The validated outline and holes, for the candidates' checks.
pub(super) struct Shape {
    /// The outline, if one was given.
    outline: Option<Vec<Vector2<f64>>>,
    /// The holes (none without an outline).
    holes: Vec<Vec<Vector2<f64>>>,
}

/// The object, and its shape (valid even when, say, the mass is not, so
/// that the candidates are still checked against it).
pub(super) fn object(
    report: &mut Report,
    wire: &WireObject,
    base: &str,
    limits: &Limits,
) -> (Option<Object>, Option<Shape>) {
    let pointer = format!("{base}/object");
    let mass = report.positive(&format!("{pointer}/mass"), wire.mass);
    let inertia = format!("{pointer}/inertia");
    let ixx = report.non_negative(&format!("{inertia}/ixx"), wire.inertia.ixx);
    let iyy = report.non_negative(&format!("{inertia}/iyy"), wire.inertia.iyy);
    let izz = report.non_negative(&format!("{inertia}/izz"), wire.inertia.izz);
    let shape = shape(report, wire, &pointer, limits);
    let object = match (mass, ixx, iyy, izz, &shape) {
        (Some(mass), Some(ixx), Some(iyy), Some(izz), Some(shape)) => {
            let spec = ObjectSpec {
                mass,
                ixx,
                iyy,
                izz,
                outline: shape.outline.clone(),
                holes: shape.holes.clone(),
            };
            report.built(&pointer, Object::new(spec))
        }
        _ => None,
    };
    (object, shape)
}

/// The outline and holes of the object at `pointer`.
fn shape(report: &mut Report, wire: &WireObject, pointer: &str, limits: &Limits) -> Option<Shape> {
    let holes_wire = wire.holes.as_deref().unwrap_or_default();
    let holes_pointer = format!("{pointer}/holes");
    let outline_pointer = format!("{pointer}/outline");
    let outline_len = wire.outline.as_ref().map_or(0, Vec::len);
    let total = outline_len + holes_wire.iter().map(Vec::len).sum::<usize>();
    let small_enough = total <= limits.max_outline_vertices;
    if !small_enough {
        let at = if outline_len > limits.max_outline_vertices {
            &outline_pointer
        } else {
            &holes_pointer
        };
        report.push(
            at,
            format!(
                "the outline and holes have {total} vertices together; the service's limit \
                 is {}",
                limits.max_outline_vertices
            ),
        );
    }
    let outline = match &wire.outline {
        None => Some(None),
        Some(vertices) => polygon(report, vertices, &outline_pointer, small_enough).map(Some),
    };
    if wire.outline.is_none() && !holes_wire.is_empty() {
        report.push(
            &holes_pointer,
            "needs an outline: holes are cut from `outline`, which is absent",
        );
    }
    let holes: Vec<Option<Vec<Vector2<f64>>>> = holes_wire
        .iter()
        .enumerate()
        .map(|(k, hole)| polygon(report, hole, &format!("{holes_pointer}/{k}"), small_enough))
        .collect();
    let holes: Vec<Vec<Vector2<f64>>> = holes.into_iter().collect::<Option<_>>()?;
    let outline = outline?;
    let fits = match &outline {
        Some(outline) => holes_fit(report, outline, &holes, &holes_pointer),
        // Holes without an outline were reported above.
        None => holes.is_empty(),
    };
    fits.then_some(Shape { outline, holes })
}

/// The vertices of a simple polygon at `pointer`; the shape checks run only
/// when the vertex count is within the limit (`check_shape`).
fn polygon(
    report: &mut Report,
    vertices: &[Pair],
    pointer: &str,
    check_shape: bool,
) -> Option<Vec<Vector2<f64>>> {
    let points: Vec<Option<Vector2<f64>>> = vertices
        .iter()
        .enumerate()
        .map(|(k, vertex)| report.pair(&format!("{pointer}/{k}"), vertex))
        .collect();
    let n = vertices.len();
    if n < 3 {
        report.push(pointer, format!("must have at least 3 vertices (got {n})"));
        return None;
    }
    let points: Vec<Vector2<f64>> = points.into_iter().collect::<Option<_>>()?;
    if !check_shape {
        return None;
    }
    let mut edges_ok = true;
    for k in 0..n {
        let previous = (k + n - 1) % n;
        if (points[k] - points[previous]).norm() <= BOUNDARY_TOLERANCE {
            report.push(
                &format!("{pointer}/{k}"),
                format!(
                    "coincides with vertex {previous}, the one before it (within 1e-9 m); \
                     edges must have non-zero length"
                ),
            );
            edges_ok = false;
        }
    }
    if !edges_ok {
        return None;
    }
    if let Some((i, j)) = first_self_intersection(&points) {
        report.push(
            pointer,
            format!(
                "is not a simple polygon: edge {i} (vertex {i} to {}) meets edge {j} (vertex {j} \
                 to {}); the boundary must not cross or touch itself",
                (i + 1) % n,
                (j + 1) % n
            ),
        );
        return None;
    }
    Some(points)
}

/// Whether every hole lies strictly inside the outline and apart from the
/// other holes; reports each hole that does not.
fn holes_fit(
    report: &mut Report,
    outline: &[Vector2<f64>],
    holes: &[Vec<Vector2<f64>>],
    holes_pointer: &str,
) -> bool {
    let mut ok = true;
    for (k, hole) in holes.iter().enumerate() {
        let strictly_inside = |p: Vector2<f64>| {
            contains(outline, p) && distance_to_boundary(p, outline) > BOUNDARY_TOLERANCE
        };
        let problem = if let Some(v) = hole.iter().position(|&p| !strictly_inside(p)) {
            Some(format!("its vertex {v} does not"))
        } else {
            first_crossing(hole, outline)
                .map(|(i, j)| format!("its edge {i} meets the outline's edge {j}"))
        };
        if let Some(problem) = problem {
            report.push(
                &format!("{holes_pointer}/{k}"),
                format!("must lie strictly inside the outline, but {problem}"),
            );
            ok = false;
        }
    }
    for b in 0..holes.len() {
        for a in 0..b {
            let (first, second) = (&holes[a], &holes[b]);
            let overlap = first_crossing(first, second).is_some()
                || contains(first, second[0])
                || contains(second, first[0]);
            if overlap {
                report.push(
                    &format!("{holes_pointer}/{b}"),
                    format!("overlaps {holes_pointer}/{a}; holes must be disjoint"),
                );
                ok = false;
            }
        }
    }
    ok
}

/// The most boundary tests the candidates' places may take: edges visited
/// on a row of points, distances measured, and points placed (see
/// `inside.rs`). About a second of one core; a request beyond it is
/// refused at `/candidates` before the work, not left to run.
pub(super) const MAX_BOUNDARY_TESTS: u64 = 100_000_000;

/// Why the candidates' places were not all decided.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Halt {
    /// The stop flag was raised.
    Cancelled,
    /// The work would pass [`MAX_BOUNDARY_TESTS`]: `counted` tests, or more
    /// when `at_least`.
    TooMuch { counted: u64, at_least: bool },
}

impl Halt {
    /// Records the halt: a cancellation in the report's flag, too much work
    /// as an error at `pointer` (the `candidates` field).
    pub(super) fn report(self, report: &mut Report, pointer: &str) {
        match self {
            Halt::Cancelled => report.cancelled = true,
            Halt::TooMuch { counted, at_least } => report.push(
                pointer,
                format!(
                    "placing these candidates in the object takes {}{counted} boundary tests \
                     (the edges near each row of points, the points near each edge), more \
                     than the service's limit of {MAX_BOUNDARY_TESTS}: use fewer outline \
                     vertices, fewer candidates or a larger spacing",
                    if at_least { "at least " } else { "" }
                ),
            ),
        }
    }
}

/// The boundary tests spent so far, against [`MAX_BOUNDARY_TESTS`].
struct Budget(u64);

impl Budget {
    /// Spends `tests`, or halts when that passes the limit; `at_least` when
    /// the total is a lower bound of the work that remains.
    fn spend(&mut self, tests: u64, at_least: bool) -> Result<(), Halt> {
        self.0 = self.0.saturating_add(tests);
        if self.0 > MAX_BOUNDARY_TESTS {
            Err(Halt::TooMuch {
                counted: self.0,
                at_least,
            })
        } else {
            Ok(())
        }
    }
}

/// Halts when `stop` is raised.
fn poll(stop: &AtomicBool) -> Result<(), Halt> {
    if stop.load(AtomicOrdering::Relaxed) {
        Err(Halt::Cancelled)
    } else {
        Ok(())
    }
}

/// The largest coordinate magnitude among `points`.
fn magnitude(points: impl IntoIterator<Item = Vector2<f64>>) -> f64 {
    points
        .into_iter()
        .fold(0.0, |m, p| m.max(p.x.abs()).max(p.y.abs()))
}

/// What is wrong with each candidate's place (`points[i]` is `None` when
/// the point is not a valid pair, and then not checked): per candidate, the
/// details to report at its point, none when it lies inside the outline or
/// on its boundary within the tolerance and not strictly inside a hole.
/// Polls `stop` between rows of points.
pub(super) fn candidate_problems(
    shape: &Shape,
    points: &[Option<Vector2<f64>>],
    holes_pointer: &str,
    stop: &AtomicBool,
) -> Result<Vec<Vec<String>>, Halt> {
    let mut problems = vec![Vec::new(); points.len()];
    let Some(outline) = &shape.outline else {
        return Ok(problems);
    };
    let mut order: Vec<usize> = (0..points.len()).filter(|&i| points[i].is_some()).collect();
    let at = |i: usize| points[i].unwrap_or_default();
    order.sort_by(|&i, &j| row_order(&at(i), &at(j)));
    let boundary = Boundary::new(
        outline,
        &shape.holes,
        magnitude(order.iter().map(|&i| at(i))),
    );
    // The rows: runs of one `y` in `order`.
    let mut rows: Vec<std::ops::Range<usize>> = Vec::new();
    for (k, &i) in order.iter().enumerate() {
        match rows.last_mut() {
            Some(row) if at(order[row.start]).y.total_cmp(&at(i).y).is_eq() => row.end = k + 1,
            _ => rows.push(k..k + 1),
        }
    }
    let ys: Vec<f64> = rows.iter().map(|r| at(order[r.start]).y).collect();
    let mut budget = Budget(0);
    budget.spend(boundary.edge_rows(&ys), false)?;
    budget.spend(order.len() as u64, false)?;
    let mut sweep = boundary.sweep();
    let mut places = Vec::with_capacity(order.len());
    for (row, &y) in rows.iter().zip(&ys) {
        poll(stop)?;
        let members = &order[row.clone()];
        let xs: Vec<f64> = members.iter().map(|&i| at(i).x).collect();
        let line = sweep.row(y);
        budget.spend(line.near_pairs(&xs), true)?;
        line.walk(&xs, |k, place| places.push((members[k], place)));
    }
    for (i, place) in places {
        let point = at(i);
        match place {
            Place::Admitted => {}
            Place::Outside => {
                budget.spend(outline.len() as u64, true)?;
                let distance = distance_to_boundary(point, outline);
                problems[i].push(format!(
                    "lies outside the object's outline ({} m from it); candidates must lie \
                     inside the outline or on its boundary (within 1e-9 m)",
                    show_distance(distance)
                ));
            }
            Place::InHoles(holes) => {
                for k in holes {
                    let hole = &shape.holes[k];
                    budget.spend(hole.len() as u64, true)?;
                    let distance = distance_to_boundary(point, hole);
                    problems[i].push(format!(
                        "lies inside the hole {holes_pointer}/{k} ({} m from its edge); \
                         candidates may lie on a hole's boundary but not inside it",
                        show_distance(distance)
                    ));
                }
            }
        }
    }
    Ok(problems)
}

/// A distance for a message, m, rounded to the tolerance's resolution (1 nm)
/// so that rounding noise such as `0.09999999999999999` reads `0.1`.
fn show_distance(distance: f64) -> String {
    const NANOMETRES_PER_METRE: f64 = 1e9;
    show((distance * NANOMETRES_PER_METRE).round() / NANOMETRES_PER_METRE)
}

/// Grid points examined at most for one `grid` generator (the bounding box
/// of a thin, slanted outline holds many more points than the outline).
const GRID_BUDGET: f64 = 4e6;

/// The points of a candidate generator (see `candidates.rs` for the order),
/// or `None` with the problem reported at `pointer` (the `candidates` field;
/// a cancellation in the report's flag). Polls `stop` between grid rows.
pub(super) fn generate(
    report: &mut Report,
    generator: &WireGenerator,
    pointer: &str,
    shape: Option<&Shape>,
    limits: &Limits,
    stop: &AtomicBool,
) -> Option<Vec<Vector2<f64>>> {
    let (kind, spacing) = match generator {
        WireGenerator::Grid(s) => ("grid", s.spacing),
        WireGenerator::AlongOutline(s) => ("along_outline", s.spacing),
        // Spatial: in a planar scenario the form's check reports it (form.rs).
        WireGenerator::BoxFaces(_) => return None,
    };
    let spacing = report.positive(&format!("{pointer}/{kind}/spacing"), spacing);
    let shape = shape?;
    let Some(outline) = &shape.outline else {
        report.push(pointer, "generated candidates need the object's outline");
        return None;
    };
    let s = spacing?;
    let too_many = |report: &mut Report, n: f64| {
        report.push(
            pointer,
            format!(
                "generates {} candidates at spacing {} m, more than the service's limit of {}",
                show(n.round()),
                show(s),
                limits.max_candidates
            ),
        );
    };
    let points = match generator {
        WireGenerator::Grid(_) => {
            let (lo, hi) = outline.iter().fold(
                (
                    Vector2::repeat(f64::INFINITY),
                    Vector2::repeat(f64::NEG_INFINITY),
                ),
                |(lo, hi), p| (lo.inf(p), hi.sup(p)),
            );
            // The 1e-9 keeps an edge that is a whole number of spacings away
            // (0.75 / 0.05 = 14.999…) in the grid.
            let steps = |w: f64| (w / s + 1e-9).floor() + 1.0;
            let (nx, ny) = (steps(hi.x - lo.x), steps(hi.y - lo.y));
            if nx * ny > GRID_BUDGET {
                report.push(
                    pointer,
                    format!(
                        "spacing {} m puts {} grid points over the outline's bounding box; \
                         at most {} are examined: use a larger spacing",
                        show(s),
                        show(nx * ny),
                        show(GRID_BUDGET)
                    ),
                );
                return None;
            }
            match grid(
                shape,
                outline,
                lo,
                s,
                (nx as usize, ny as usize),
                limits,
                stop,
            ) {
                Ok(Generated::Points(points)) => points,
                Ok(Generated::TooMany(count)) => {
                    too_many(report, count as f64);
                    return None;
                }
                Err(halt) => {
                    halt.report(report, pointer);
                    return None;
                }
            }
        }
        WireGenerator::BoxFaces(_) => return None,
        WireGenerator::AlongOutline(_) => {
            let edges: Vec<(Vector2<f64>, Vector2<f64>)> = (0..outline.len())
                .map(|i| (outline[i], outline[(i + 1) % outline.len()]))
                .collect();
            let perimeter: f64 = edges.iter().map(|(a, b)| (b - a).norm()).sum();
            let count = (perimeter / s).ceil();
            if count > limits.max_candidates as f64 {
                too_many(report, count);
                return None;
            }
            let mut points = vec![];
            let mut start = 0.0; // arc length at the current edge's start
            let mut m = 0usize;
            for (a, b) in edges {
                let len = (b - a).norm();
                while (m as f64) * s < start + len && (m as f64) * s < perimeter {
                    let u = ((m as f64) * s - start) / len;
                    points.push(a + (b - a) * u);
                    m += 1;
                }
                start += len;
            }
            points
        }
    };
    if points.is_empty() {
        report.push(
            pointer,
            format!("generates no candidate at spacing {} m", show(s)),
        );
        return None;
    }
    if points.len() > limits.max_candidates {
        too_many(report, points.len() as f64);
        return None;
    }
    Some(points)
}

/// A grid's admitted points, or their number when it passes the limit.
enum Generated {
    Points(Vec<Vector2<f64>>),
    TooMany(usize),
}

/// The points `lo + (i s, j s)`, `i < nx`, `j < ny`, that may hold a
/// candidate, row by row (`j`, then `i`, ascending); only their number once
/// it passes `limits.max_candidates`.
fn grid(
    shape: &Shape,
    outline: &[Vector2<f64>],
    lo: Vector2<f64>,
    s: f64,
    (nx, ny): (usize, usize),
    limits: &Limits,
    stop: &AtomicBool,
) -> Result<Generated, Halt> {
    // As `lo + Vector2::new(i as f64 * s, j as f64 * s)`, coordinate by coordinate.
    let xs: Vec<f64> = (0..nx).map(|i| lo.x + i as f64 * s).collect();
    let ys: Vec<f64> = (0..ny).map(|j| lo.y + j as f64 * s).collect();
    let far = Vector2::new(
        xs.last().copied().unwrap_or(lo.x),
        ys.last().copied().unwrap_or(lo.y),
    );
    let boundary = Boundary::new(outline, &shape.holes, magnitude([lo, far]));
    let mut budget = Budget(0);
    budget.spend(boundary.edge_rows(&ys), false)?;
    budget.spend((nx * ny) as u64, false)?;
    let mut sweep = boundary.sweep();
    let mut points = Vec::new();
    let mut count = 0usize;
    for &y in &ys {
        poll(stop)?;
        let row = sweep.row(y);
        budget.spend(row.near_pairs(&xs), true)?;
        row.walk(&xs, |i, place| {
            if place == Place::Admitted {
                count += 1;
                if count <= limits.max_candidates {
                    points.push(Vector2::new(xs[i], y));
                }
            }
        });
    }
    Ok(if count > limits.max_candidates {
        Generated::TooMany(count)
    } else {
        Generated::Points(points)
    })
}
