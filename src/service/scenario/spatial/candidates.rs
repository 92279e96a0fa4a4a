//! Spatial candidates: contact frames `object_from_contact` in the object
//! frame, listed (`point` `[x, y, z]`, `rpy`) or generated on the faces of
//! the object's box (`box_faces`). Lengths m, angles rad.
//!
//! `box_faces` makes, on the faces `+x, −x, +y, −y, +z, −z` in that order,
//! frames whose z axis points into the object (the approach) and whose x
//! axis is, at roll 0, the object's `+z` on the four side faces and `+x` on
//! `±z`; y completes a right-handed frame, and a roll turns the frame about
//! its own z. A face with edges `a` (along the first of its two in-plane
//! object axes, in the order x, y, z) and `b` holds `n_a × n_b` points,
//! `n = max(1, floor(edge/spacing + 1e-9))`, at the centres of equal cells
//! (`−a/2 + (i + ½) a/n_a`, increasing), the first axis in the outer loop,
//! rolls innermost. Ids are the 1-based positions. The count is checked
//! against the limit before any frame is made.

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};

use nalgebra::{IsometryMatrix3, Matrix3, Rotation3, Translation3, Vector3};

use super::super::candidates::{WireCandidates, WireGenerator};
use super::super::shape::BOUNDARY_TOLERANCE;
use super::super::validate::{candidate_id, show, Report};
use super::super::Limits;
use super::arms::triple;
use super::wire::{WireBoxFaces, WireVector};
use super::SpatialCandidate;

/// The ZYX extraction falls back to `yaw = 0` when `hypot(R11, R21)` is
/// below this (pitch at ±π/2: roll and yaw turn about the same axis).
const GIMBAL: f64 = 1e-9;

/// The 1e-9 keeps an edge that is a whole number of spacings long
/// (`0.3 / 0.1 = 2.9999…`) at that number of cells.
const CELL_SLACK: f64 = 1e-9;

/// `[roll, pitch, yaw]` of `R = Rz(yaw) Ry(pitch) Rx(roll)` by the ZYX
/// extraction: `c = hypot(R11, R21)`, `pitch = atan2(−R31, c)`, and when
/// `c > 1e-9` `roll = atan2(R32, R33)`, `yaw = atan2(R21, R11)`; else
/// `yaw = 0`, `roll = atan2(−R23, R22)`.
pub fn rpy_of(r: &Matrix3<f64>) -> Vector3<f64> {
    let c = r[(0, 0)].hypot(r[(1, 0)]);
    let pitch = (-r[(2, 0)]).atan2(c);
    if c > GIMBAL {
        Vector3::new(
            r[(2, 1)].atan2(r[(2, 2)]),
            pitch,
            r[(1, 0)].atan2(r[(0, 0)]),
        )
    } else {
        Vector3::new((-r[(1, 2)]).atan2(r[(1, 1)]), pitch, 0.0)
    }
}

/// One face of the box: the axis it is normal to, its side, its two
/// in-plane axes in order, and the frame's x axis at roll 0.
struct Face {
    normal: usize,
    side: f64,
    plane: [usize; 2],
    x_axis: usize,
}

/// The faces in their order: `+x, −x, +y, −y, +z, −z`.
const FACES: [Face; 6] = [
    Face {
        normal: 0,
        side: 1.0,
        plane: [1, 2],
        x_axis: 2,
    },
    Face {
        normal: 0,
        side: -1.0,
        plane: [1, 2],
        x_axis: 2,
    },
    Face {
        normal: 1,
        side: 1.0,
        plane: [0, 2],
        x_axis: 2,
    },
    Face {
        normal: 1,
        side: -1.0,
        plane: [0, 2],
        x_axis: 2,
    },
    Face {
        normal: 2,
        side: 1.0,
        plane: [0, 1],
        x_axis: 0,
    },
    Face {
        normal: 2,
        side: -1.0,
        plane: [0, 1],
        x_axis: 0,
    },
];

/// The cells along an edge of length `edge`: at least one.
fn cells(edge: f64, spacing: f64) -> f64 {
    (edge / spacing + CELL_SLACK).floor().max(1.0)
}

/// How many frames `box_faces` makes (as a float: it may be huge).
pub fn box_faces_count(size: &Vector3<f64>, spacing: f64, rolls: usize) -> f64 {
    FACES
        .iter()
        .map(|f| cells(size[f.plane[0]], spacing) * cells(size[f.plane[1]], spacing))
        .sum::<f64>()
        * rolls as f64
}

/// The frames `box_faces` makes on a box of edges `size` (m, each > 0), in
/// their order (see the module's documentation). Polls `stop` per face row;
/// `None` once it is raised. The caller bounds the count first
/// ([`box_faces_count`]).
pub fn box_faces(
    size: &Vector3<f64>,
    spacing: f64,
    rolls: &[f64],
    stop: &AtomicBool,
) -> Option<Vec<(Vector3<f64>, Rotation3<f64>)>> {
    let mut frames = Vec::new();
    for face in &FACES {
        let mut z = Vector3::zeros();
        z[face.normal] = -face.side;
        let x = Vector3::ith(face.x_axis, 1.0);
        let y = z.cross(&x);
        let at_zero = Matrix3::from_columns(&[x, y, z]);
        let [a, b] = face.plane;
        let (na, nb) = (cells(size[a], spacing), cells(size[b], spacing));
        let centre = |k: usize, edge: f64, n: f64| -edge / 2.0 + (k as f64 + 0.5) * edge / n;
        for i in 0..na as usize {
            if stop.load(Ordering::Relaxed) {
                return None;
            }
            for j in 0..nb as usize {
                let mut p = Vector3::zeros();
                p[face.normal] = face.side * size[face.normal] / 2.0;
                p[a] = centre(i, size[a], na);
                p[b] = centre(j, size[b], nb);
                for &roll in rolls {
                    let turn = Rotation3::from_axis_angle(&Vector3::z_axis(), roll);
                    let r = Rotation3::from_matrix_unchecked(at_zero * turn.matrix());
                    frames.push((p, r));
                }
            }
        }
    }
    Some(frames)
}

/// The object's box as the candidates see it.
pub(super) struct Shape {
    /// Its edges, m, when given and valid.
    pub size: Option<Vector3<f64>>,
    /// Whether one was given (valid or not).
    pub given: bool,
}

/// The candidates at `{base}/candidates`.
pub(super) fn candidates(
    report: &mut Report,
    wire: &WireCandidates,
    base: &str,
    limits: &Limits,
    shape: Shape,
    stop: &AtomicBool,
) -> Option<Vec<SpatialCandidate>> {
    let size = shape.size;
    let pointer = format!("{base}/candidates");
    let list = match wire {
        WireCandidates::List(list) => list,
        WireCandidates::Generated(WireGenerator::BoxFaces(faces)) => {
            return generated(report, faces, &pointer, &shape, limits, stop);
        }
        // Planar generators were reported as the other form's.
        WireCandidates::Generated(_) => return None,
    };
    if list.is_empty() {
        report.push(&pointer, "must list at least one candidate");
        return None;
    }
    if list.len() > limits.max_candidates {
        report.push(
            &pointer,
            format!(
                "must list at most {} candidates, the service's limit (got {})",
                limits.max_candidates,
                list.len()
            ),
        );
        return None;
    }
    let mut first_with_id = HashMap::new();
    let mut candidates = Vec::with_capacity(list.len());
    for (i, c) in list.iter().enumerate() {
        let id = candidate_id(report, &mut first_with_id, c, i, &pointer);
        let point_pointer = format!("{pointer}/{i}/point");
        let point = match c.point {
            WireVector::Spatial(p) => triple(report, Some(p), &point_pointer).map(Vector3::from),
            // Two numbers were reported as the other form's.
            WireVector::Planar(_) => None,
        };
        if let (Some(p), Some(size)) = (point, size) {
            in_box(report, &p, &size, &point_pointer);
        }
        let rpy = triple(report, c.rpy.map(|t| t.0), &format!("{pointer}/{i}/rpy"));
        candidates.push(match (id, point, rpy) {
            (Some(id), Some(point), Some(rpy)) => Some(SpatialCandidate {
                id,
                point,
                rpy: Vector3::from(rpy),
                object_from_contact: IsometryMatrix3::from_parts(
                    Translation3::from(point),
                    Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]),
                ),
            }),
            _ => None,
        });
    }
    candidates.into_iter().collect()
}

/// Reports a point outside the box (beyond [`BOUNDARY_TOLERANCE`]).
fn in_box(report: &mut Report, p: &Vector3<f64>, size: &Vector3<f64>, pointer: &str) {
    for (k, axis) in ["x", "y", "z"].iter().enumerate() {
        let half = size[k] / 2.0;
        if p[k].abs() > half + BOUNDARY_TOLERANCE {
            report.push(
                pointer,
                format!(
                    "lies outside object.box: |{axis}| = {} m is more than l{axis}/2 = {} m \
                     (within {BOUNDARY_TOLERANCE:e} m)",
                    show(p[k].abs()),
                    show(half)
                ),
            );
        }
    }
}

/// The `box_faces` candidates.
fn generated(
    report: &mut Report,
    wire: &WireBoxFaces,
    pointer: &str,
    shape: &Shape,
    limits: &Limits,
    stop: &AtomicBool,
) -> Option<Vec<SpatialCandidate>> {
    let at = format!("{pointer}/box_faces");
    let spacing = report.positive(&format!("{at}/spacing"), wire.spacing);
    let rolls: Option<Vec<f64>> = match &wire.rolls {
        None => Some(vec![0.0]),
        Some(rolls) if rolls.is_empty() => {
            report.push(&format!("{at}/rolls"), "must list at least one roll");
            None
        }
        Some(rolls) => rolls
            .iter()
            .enumerate()
            .map(|(k, &r)| report.number(&format!("{at}/rolls/{k}"), r))
            .collect::<Vec<_>>()
            .into_iter()
            .collect(),
    };
    let Some(size) = shape.size else {
        // A box that failed its own checks was reported there.
        if !shape.given {
            report.push(pointer, "box_faces needs the object's box (`object.box`)");
        }
        return None;
    };
    let (spacing, rolls) = (spacing?, rolls?);
    let count = box_faces_count(&size, spacing, rolls.len());
    if count > limits.max_candidates as f64 {
        report.push(
            pointer,
            format!(
                "generates {} candidates at spacing {} m with {} rolls, more than the \
                 service's limit of {}",
                show(count),
                show(spacing),
                rolls.len(),
                limits.max_candidates
            ),
        );
        return None;
    }
    let Some(frames) = box_faces(&size, spacing, &rolls, stop) else {
        report.cancelled = true;
        return None;
    };
    Some(
        frames
            .into_iter()
            .enumerate()
            .map(|(i, (point, rotation))| SpatialCandidate {
                id: (i + 1).to_string(),
                point,
                rpy: rpy_of(rotation.matrix()),
                object_from_contact: IsometryMatrix3::from_parts(
                    Translation3::from(point),
                    rotation,
                ),
            })
            .collect(),
    )
}
