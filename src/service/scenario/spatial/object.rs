//! The spatial object: its mass, its full inertia tensor about the CoM in
//! the object frame (positive definite; the axes need not be principal),
//! and its box. Masses kg, inertias kg·m², lengths m.

use nalgebra::{Matrix3, Vector3};

use super::super::validate::{show, Report};
use super::super::wire::WireObject;
use super::SpatialObject;
use graspmap_engine::spatial::inertia::Inertia;

/// The object at `{base}/object`, with its box's edges `size` (checked
/// first, by [`size`]).
pub(super) fn object(
    report: &mut Report,
    wire: &WireObject,
    base: &str,
    size: Option<Option<Vector3<f64>>>,
) -> Option<SpatialObject> {
    let pointer = format!("{base}/object");
    let mass = report.positive(&format!("{pointer}/mass"), wire.mass);
    let tensor = tensor(report, wire, &format!("{pointer}/inertia"));
    let (mass, tensor) = (mass?, tensor?);
    match Inertia::new(mass, Vector3::zeros(), tensor) {
        Ok(body) => Some(SpatialObject { body, size: size? }),
        // A positive mass and a positive definite tensor pass.
        Err(problem) => {
            report.push(&pointer, format!("is not a valid rigid body ({problem:?})"));
            None
        }
    }
}

/// The edges of the object's box (`Some(None)` without one), each from
/// 1e-9 m; `None` after a problem is reported.
pub(super) fn size(
    report: &mut Report,
    wire: &WireObject,
    base: &str,
) -> Option<Option<Vector3<f64>>> {
    let Some(b) = &wire.r#box else {
        return Some(None);
    };
    let at = format!("{base}/object/box/size");
    let edges: Vec<Option<f64>> = b
        .size
        .0
        .iter()
        .enumerate()
        .map(|(k, &l)| report.positive(&format!("{at}/{k}"), l))
        .collect();
    Some(Some(Vector3::new(edges[0]?, edges[1]?, edges[2]?)))
}

/// The tensor `[[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]` at
/// `pointer`, if its entries are numbers and it is positive definite.
fn tensor(report: &mut Report, wire: &WireObject, pointer: &str) -> Option<Matrix3<f64>> {
    let i = &wire.inertia;
    let diagonal = |report: &mut Report, name: &str, v: f64| {
        report.non_negative(&format!("{pointer}/{name}"), v)
    };
    let off = |report: &mut Report, name: &str, v: Option<f64>| {
        report.number(&format!("{pointer}/{name}"), v.unwrap_or(0.0))
    };
    let ixx = diagonal(report, "ixx", i.ixx);
    let iyy = diagonal(report, "iyy", i.iyy);
    let izz = diagonal(report, "izz", i.izz);
    let ixy = off(report, "ixy", i.ixy);
    let ixz = off(report, "ixz", i.ixz);
    let iyz = off(report, "iyz", i.iyz);
    let (ixx, iyy, izz, ixy, ixz, iyz) = (ixx?, iyy?, izz?, ixy?, ixz?, iyz?);
    let tensor = Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz);
    // Cholesky succeeds exactly for the symmetric positive definite tensors.
    if tensor.cholesky().is_some() {
        return Some(tensor);
    }
    let mut eigen: Vec<f64> = tensor.symmetric_eigenvalues().iter().copied().collect();
    eigen.sort_by(f64::total_cmp);
    report.push(
        pointer,
        format!(
            "must be positive definite (a rigid body's inertia tensor about its CoM); its \
             eigenvalues are {}, {} and {} kg·m²",
            show(eigen[0]),
            show(eigen[1]),
            show(eigen[2])
        ),
    );
    None
}
