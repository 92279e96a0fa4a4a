//! The scenario on the wire (docs/scenario.md) and its validation into the engine's
//! [`Scenario`].
//!
//! Reading order: the wire types (`wire.rs`) and the request bodies that
//! hold them (`body.rs`); [`parse_json`] turns request bytes into them
//! (`parse.rs`), rejecting malformed JSON, unknown, missing and repeated
//! fields with a JSON pointer; [`WireScenario::validate`] then checks every
//! documented rule (`validate.rs`, with `arms.rs`, `trajectory.rs` and
//! `shape.rs` for the outline) and reports *every* violation, each as a
//! [`FieldError`]; the requests' own fields are checked in `select.rs`.
//! A scenario is planar or spatial (`form.rs` decides, and reports the
//! fields of the other form); [`spatial`] validates the spatial form. A
//! valid scenario's implausible values are [`Warning`]s (`warnings.rs`),
//! which the validated work carries into its answers.

mod arms;
mod body;
mod candidates;
mod form;
mod guard;
mod inside;
mod map_fields;
mod parse;
mod select;
mod shape;
pub mod spatial;
mod trajectory;
mod validate;
mod warnings;
mod wire;

#[cfg(test)]
mod tests;

use std::sync::atomic::AtomicBool;

use super::urdf::UrdfLimits;
use graspmap_engine::model::Scenario;

pub use body::{EvaluateRequest, MapRequest, PairsRequest, WireScenario, WireSeriesRequest};
pub use candidates::{WireCandidates, WireGenerator, WireSpacing};
pub use form::{Form, Place, FORM_FIELDS};
pub use map_fields::{BranchChoice, MapOptions, Term, UnknownChoice, MAX_BANDS, SIZE_RANGE};
pub use parse::{map_only, parse_json, ParseError};
pub use select::{
    select_arms, select_manipulator, select_top, EvaluateTask, EvaluateWork, MapTask, MapWork,
    PairsTask, PairsWork, SpatialEvaluateWork, SpatialMapWork, SpatialPairsWork, DEFAULT_TOP,
    MAX_MAP_PAIRS,
};
pub use warnings::{Warning, MAX_PLAUSIBLE_ANGLE};
pub use wire::{
    Pair, WireArm, WireAxis, WireBranch, WireCandidate, WireDexterity, WireInertia, WireLimits,
    WireLink, WireNormalization, WireObject, WirePower, WireRestToRest, WireTrajectory,
    WireWeights,
};

/// One problem with a request: where (an RFC 6901 JSON pointer into the
/// request body) and what (a plain sentence saying what is wrong and what is
/// allowed).
#[derive(Debug, Clone, PartialEq, serde::Serialize, utoipa::ToSchema)]
pub struct FieldError {
    /// JSON pointer to the offending value, e.g. `/trajectory/samples`; empty
    /// for the whole body.
    pub pointer: String,
    /// What is wrong and what is allowed, e.g. `must be greater than 0 (got -3)`.
    pub detail: String,
}

/// A valid scenario of either form.
#[derive(Debug, Clone, PartialEq)]
pub enum Validated {
    /// Three-link arms in the plane: the engine's model.
    Planar(Box<Scenario>),
    /// Arms from URDF in space.
    Spatial(Box<spatial::SpatialScenario>),
}

/// Why a request gave no work.
#[derive(Debug, Clone, PartialEq)]
pub enum Rejected {
    /// It breaks documented rules: every problem, each at its pointer.
    Invalid(Vec<FieldError>),
    /// The stop flag was raised before validation finished.
    Cancelled,
}

impl Rejected {
    /// Runs a validation with a stop flag that is never raised: its errors.
    pub(crate) fn never_stopped<T>(
        validate: impl FnOnce(&AtomicBool) -> Result<T, Rejected>,
    ) -> Result<T, Vec<FieldError>> {
        validate(&AtomicBool::new(false)).map_err(|rejected| match rejected {
            Rejected::Invalid(errors) => errors,
            Rejected::Cancelled => unreachable!("a stop flag that is never raised does not stop"),
        })
    }
}

/// The service's documented limits on a scenario's size. The HTTP layer makes
/// them configurable; the defaults are those of [`Limits::default`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// At most this many candidates (default 10 000).
    pub max_candidates: usize,
    /// At most this many trajectory samples (default 100 001).
    pub max_samples: usize,
    /// At most this many manipulators (default 8).
    pub max_arms: usize,
    /// At most this many vertices in the outline and its holes together
    /// (default 10 000): the simple-polygon check is quadratic in them.
    pub max_outline_vertices: usize,
    /// At most this many time series (`series`) in one evaluation
    /// (default 16): each is every sample of a configuration.
    pub max_series: usize,
    /// The bounds on each spatial arm's URDF (default 1 MiB, 1,000 links).
    pub urdf: UrdfLimits,
    /// At most this many characters of `notes` (default 10 000): free text
    /// that a job stores with its request.
    pub max_notes_chars: usize,
}

impl Limits {
    /// The defaults (the HTTP layer's limits table reads them from here).
    pub const DEFAULT: Self = Self {
        max_candidates: 10_000,
        max_samples: 100_001,
        max_arms: 8,
        max_outline_vertices: 10_000,
        max_series: 16,
        urdf: UrdfLimits::DEFAULT,
        max_notes_chars: 10_000,
    };
}

impl Default for Limits {
    fn default() -> Self {
        Self::DEFAULT
    }
}
