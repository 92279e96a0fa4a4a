//! The spatial scenario: its own wire types (`wire.rs`) and its validation
//! into the engine's spatial types, reporting every problem at its JSON
//! pointer: the arms from their URDFs (`arms.rs`), the object's full
//! inertia tensor and box (`object.rs`), the contact frames, listed or
//! generated on the box's faces (`candidates.rs`), the six-axis trajectory
//! and the settings (here).
//!
//! Frames and units: the world frame (z up with the default gravity), the
//! object frame at the CoM; m, kg, kg·m², s, rad.

mod arms;
mod candidates;
mod object;
mod wire;

use std::sync::atomic::AtomicBool;

use nalgebra::{IsometryMatrix3, Vector3};

use super::body::Fields;
use super::trajectory::{axis, span_and_samples};
use super::validate::{common_settings, Report};
use super::{arms as manipulators, Limits, Rejected};
use graspmap_engine::model::LimitChecks;
use graspmap_engine::model::{Axis, Dexterity, Normalization, Power, Weights};
use graspmap_engine::spatial::chain::Chain;
use graspmap_engine::spatial::inertia::Inertia;
use graspmap_engine::spatial::motion::Trajectory;
use graspmap_engine::spatial::track::AngularRates;

use candidates::Shape;
pub use candidates::{box_faces, box_faces_count, rpy_of};
pub use wire::{
    Triple, WireAngularRates, WireBox, WireBoxFaces, WireLimits, WireLocked, WirePose, WireVector,
};

/// Gravity when absent, m/s²: z is up.
pub const DEFAULT_GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

/// A valid spatial scenario, in the engine's types.
#[derive(Debug, Clone, PartialEq)]
pub struct SpatialScenario {
    pub object: SpatialObject,
    pub arms: Vec<SpatialArm>,
    pub trajectory: Trajectory,
    pub candidates: Vec<SpatialCandidate>,
    pub settings: SpatialSettings,
}

/// The object: its body about its CoM in the object frame, and its box.
#[derive(Debug, Clone, PartialEq)]
pub struct SpatialObject {
    /// Mass (kg) and positive definite inertia tensor (kg·m²) about the CoM,
    /// in the object frame (CoM at the origin).
    pub body: Inertia,
    /// The box's edges `[lx, ly, lz]`, m, if one was given.
    pub size: Option<Vector3<f64>>,
}

/// One spatial arm.
#[derive(Debug, Clone, PartialEq)]
pub struct SpatialArm {
    pub name: String,
    /// The base link's origin in the world (`base_pose`'s `xyz`), m.
    pub base_in_world: Vector3<f64>,
    /// The checked chain: `base_pose`, the URDF's joints and bodies, `tool`.
    pub chain: Chain,
    /// The active joints' names, in chain order.
    pub joints: Vec<String>,
    /// The active joints (indices into `joints`) whose signs label a
    /// solution's branch, in the order given.
    pub branch_signs: Vec<usize>,
    /// The branch labels to evaluate, in code-point order; `None`: every
    /// label that occurs.
    pub branches: Option<Vec<String>>,
}

/// One candidate contact frame.
#[derive(Debug, Clone, PartialEq)]
pub struct SpatialCandidate {
    pub id: String,
    /// The contact point in the object frame, m.
    pub point: Vector3<f64>,
    /// The frame's `[roll, pitch, yaw]` as the answers echo it, rad: as
    /// given for a listed candidate, by the ZYX extraction for a generated one.
    pub rpy: Vector3<f64>,
    /// `object_from_contact`.
    pub object_from_contact: IsometryMatrix3<f64>,
}

/// The settings of a spatial scenario, with their defaults.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpatialSettings {
    pub weights: Weights,
    pub normalization: Normalization,
    pub dexterity: Dexterity,
    pub power: Power,
    /// m.
    pub length_scale: f64,
    /// World frame, m/s².
    pub gravity: Vector3<f64>,
    pub angular_rates: AngularRates,
    pub limits: LimitChecks,
}

/// Checks every rule of a spatial scenario (the fields of the other form
/// were reported into `report` already) and builds it, or returns every
/// problem. Polls `stop` while candidates are generated.
pub(super) fn validate(
    mut report: Report,
    fields: &Fields<'_>,
    limits: &Limits,
    base: &str,
    stop: &AtomicBool,
) -> Result<SpatialScenario, Rejected> {
    let size = object::size(&mut report, fields.object, base);
    let object = object::object(&mut report, fields.object, base, size);
    let arms = manipulators::each(&mut report, fields.manipulators, base, limits, |r, w, p| {
        arms::arm(r, w, p, limits)
    });
    let trajectory = trajectory(&mut report, fields, base, limits);
    let candidates = candidates::candidates(
        &mut report,
        fields.candidates,
        base,
        limits,
        Shape {
            size: size.flatten(),
            given: fields.object.r#box.is_some(),
        },
        stop,
    );
    if report.cancelled {
        return Err(Rejected::Cancelled);
    }
    let settings = settings(&mut report, fields, base);
    match (object, arms, trajectory, candidates, settings) {
        (Some(object), Some(arms), Some(trajectory), Some(candidates), Some(settings))
            if report.errors.is_empty() =>
        {
            Ok(SpatialScenario {
                object,
                arms,
                trajectory,
                candidates,
                settings,
            })
        }
        _ => {
            debug_assert!(!report.errors.is_empty(), "a part failed without an error");
            Err(Rejected::Invalid(report.errors))
        }
    }
}

/// The six-axis trajectory: `x`, `y`, `z` required, `roll`, `pitch`, `yaw`
/// `{"constant": 0}` when absent.
fn trajectory(
    report: &mut Report,
    fields: &Fields<'_>,
    base: &str,
    limits: &Limits,
) -> Option<Trajectory> {
    let wire = fields.trajectory;
    let pointer = format!("{base}/trajectory");
    let (span, samples) = span_and_samples(report, wire, &pointer, limits);
    let x = axis(report, &wire.x, &format!("{pointer}/x"));
    let y = axis(report, &wire.y, &format!("{pointer}/y"));
    let z_pointer = format!("{pointer}/z");
    let z = match &wire.z {
        Some(z) => axis(report, z, &z_pointer),
        None => report.required(&z_pointer),
    };
    let mut angle = |given: &Option<super::WireAxis>, name: &str| match given {
        Some(a) => axis(report, a, &format!("{pointer}/{name}")),
        None => Some(Axis::Constant(0.0)),
    };
    let roll = angle(&wire.roll, "roll");
    let pitch = angle(&wire.pitch, "pitch");
    let yaw = angle(&wire.yaw, "yaw");
    let (t0, tf) = span?;
    Some(Trajectory {
        t0,
        tf,
        samples: samples?,
        axes: [x?, y?, z?, roll?, pitch?, yaw?],
    })
}

/// The settings: the common ones, gravity as a 3-vector, the angular rates'
/// reading and the limit switches.
fn settings(report: &mut Report, fields: &Fields<'_>, base: &str) -> Option<SpatialSettings> {
    let common = common_settings(report, fields, base);
    let gravity = match fields.gravity {
        None => Some(Vector3::from(DEFAULT_GRAVITY)),
        Some(WireVector::Spatial(g)) => {
            let pointer = format!("{base}/gravity");
            let v: Vec<Option<f64>> = g
                .iter()
                .enumerate()
                .map(|(k, &v)| report.number(&format!("{pointer}/{k}"), v))
                .collect();
            Some(Vector3::new(v[0]?, v[1]?, v[2]?))
        }
        // A 2-vector was reported as the other form's.
        Some(WireVector::Planar(_)) => None,
    };
    let angular_rates = match fields.angular_rates {
        None | Some(WireAngularRates::Velocity) => AngularRates::Velocity,
        Some(WireAngularRates::Euler) => AngularRates::Euler,
    };
    let switch = |v: Option<bool>| v.unwrap_or(true);
    let limits = fields.limits.map_or(LimitChecks::ALL, |l| LimitChecks {
        position: switch(l.position),
        velocity: switch(l.velocity),
        torque: switch(l.torque),
    });
    let common = common?;
    Some(SpatialSettings {
        weights: common.weights,
        normalization: common.normalization,
        dexterity: common.dexterity,
        power: common.power,
        length_scale: common.length_scale,
        gravity: gravity?,
        angular_rates,
        limits,
    })
}
