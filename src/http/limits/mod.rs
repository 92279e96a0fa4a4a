//! The documented limits of the synchronous endpoints, and the cost check
//! that runs before any work: a request beyond them is answered 422 with
//! its size, the limit, and a pointer to `POST /v1/jobs`. Every
//! configurable limit is a row of [`table`].

pub mod table;

use axum::http::StatusCode;

use super::problem::Problem;
use crate::service::scenario::{FieldError, Limits};
use crate::service::work::Cost;
use graspmap_engine::model::Scenario;

/// Limits of the HTTP service (defaults: the rows of [`table`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ServiceLimits {
    /// The scenario's own limits (candidates, samples, arms, outline).
    pub scenario: Limits,
    /// At most this many arm-configuration samples per synchronous request:
    /// arms × candidates × branches × samples ([`table::SYNC_SAMPLES`]).
    pub max_sync_samples: u64,
    /// At most this many configurations per synchronous request:
    /// `k!/(k-n)!` × branch combinations ([`table::SYNC_CONFIGURATIONS`]).
    pub max_sync_configurations: u64,
    /// At most this many ranking rows (`top`) from `/v1/pairs` ([`table::TOP`]).
    pub max_top: usize,
    /// At most this many bytes of request body ([`table::BODY_BYTES`]).
    pub max_body_bytes: usize,
    /// At most this many configurations in a cooperative map
    /// ([`table::MAP_CONFIGURATIONS`]): it scores and keeps every one of them
    /// to give each candidate its best value, so it is bounded more tightly
    /// than pairs.
    pub max_map_configurations: u64,
    /// At most this many samples in the time series of one evaluation
    /// together, `series` × trajectory samples ([`table::SERIES_SAMPLES`]):
    /// they are most of the answer's bytes.
    pub max_series_samples: u64,
    /// At most this many bytes of request bodies held at once, each from
    /// before it is read until it is answered ([`table::BODY_BYTES_IN_FLIGHT`]).
    pub max_body_bytes_in_flight: u64,
    /// At most this many characters in a client's `X-Request-Id`
    /// ([`table::REQUEST_ID_LENGTH`]).
    pub max_request_id_length: usize,
}

impl Default for ServiceLimits {
    fn default() -> Self {
        Self {
            scenario: Limits::default(),
            max_sync_samples: table::SYNC_SAMPLES.default,
            max_sync_configurations: table::SYNC_CONFIGURATIONS.default,
            max_top: table::TOP.default_as(),
            max_body_bytes: table::BODY_BYTES.default_as(),
            max_map_configurations: table::MAP_CONFIGURATIONS.default,
            max_series_samples: table::SERIES_SAMPLES.default,
            max_body_bytes_in_flight: table::BODY_BYTES_IN_FLIGHT.default,
            max_request_id_length: table::REQUEST_ID_LENGTH.default_as(),
        }
    }
}

impl ServiceLimits {
    /// The cost of `slots` cooperating arms over `scenario`, checked against
    /// the synchronous limits; every limit exceeded is one error.
    pub fn check(&self, scenario: &Scenario, slots: usize) -> Result<Cost, Problem> {
        self.check_cost(Cost::of(scenario, slots))
    }

    /// A request's cost (`None`: past 64 bits) checked against the
    /// synchronous limits; every limit exceeded is one error.
    pub fn check_cost(&self, cost: Option<Cost>) -> Result<Cost, Problem> {
        let Some(cost) = cost else {
            return Err(too_large(vec![FieldError {
                pointer: String::new(),
                detail: "needs more configurations than can be counted in 64 bits".to_owned(),
            }]));
        };
        let mut errors = Vec::new();
        if cost.samples > self.max_sync_samples {
            errors.push(FieldError {
                pointer: String::new(),
                detail: format!(
                    "needs {} arm-configuration samples ({}), more than the synchronous limit \
                     of {}",
                    cost.samples,
                    cost.samples_counted(),
                    self.max_sync_samples
                ),
            });
        }
        if cost.configurations > self.max_sync_configurations {
            errors.push(FieldError {
                pointer: String::new(),
                detail: format!(
                    "needs {} configurations ({}), more than the synchronous limit of {}",
                    cost.configurations,
                    cost.configurations_counted(),
                    self.max_sync_configurations
                ),
            });
        }
        if errors.is_empty() {
            Ok(cost)
        } else {
            Err(too_large(errors))
        }
    }
}

impl ServiceLimits {
    /// The size of an evaluation's time series, `series` of `samples`
    /// samples of `numbers` numbers each ([`series_numbers`]), checked
    /// against [`ServiceLimits::max_series_samples`] before any work: they
    /// are most of the answer, which is built whole. The limit counts
    /// samples of a planar arm's [`PLANAR_SAMPLE_NUMBERS`] numbers, so a
    /// spatial sample, with more joints, counts for more of it.
    pub fn check_series(&self, series: usize, samples: usize, numbers: u64) -> Result<(), Problem> {
        let total = (series as u64)
            .saturating_mul(samples as u64)
            .saturating_mul(numbers);
        let limit = self
            .max_series_samples
            .saturating_mul(PLANAR_SAMPLE_NUMBERS);
        if total <= limit {
            return Ok(());
        }
        Err(Problem::invalid(vec![FieldError {
            pointer: "/series".to_owned(),
            detail: format!(
                "asks for {series} series of {samples} samples each ({} samples of {numbers} \
                 numbers, {total} numbers), more than the limit of {} samples of \
                 {PLANAR_SAMPLE_NUMBERS} numbers ({limit} numbers) of time series in one \
                 answer; ask for fewer series or fewer trajectory samples",
                (series as u64).saturating_mul(samples as u64),
                self.max_series_samples
            ),
        }]))
    }
}

/// The numbers of one sample of a time series of an arm with `joints`
/// joints: `t`, `power`, `c`, `d`, `r`, and `q`, `qdot`, `qddot`, `tau` per
/// joint.
pub const fn series_numbers(joints: usize) -> u64 {
    4 * joints as u64 + 5
}

/// The numbers of one sample of a planar (three-joint) series, the unit
/// of [`ServiceLimits::max_series_samples`].
pub const PLANAR_SAMPLE_NUMBERS: u64 = series_numbers(3);

/// The 422 for a request too large to answer synchronously.
fn too_large(errors: Vec<FieldError>) -> Problem {
    Problem::new(
        StatusCode::UNPROCESSABLE_ENTITY,
        "too-large-for-sync",
        "Too large to answer synchronously",
        "The request is too large to answer synchronously; submit it as a job with POST /v1/jobs.",
    )
    .with_errors(errors)
}
