//! The body of `POST /v1/jobs` (docs/scenario.md: a job wraps the scenario) and its
//! validation into the work a job does: `evaluate` (one arm), `pairs` (two
//! cooperating arms) or `cooperate` (two or more).

use std::sync::atomic::AtomicBool;

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use super::scenario::spatial::SpatialScenario;
use super::scenario::{
    map_only, select_arms, select_manipulator, select_top, FieldError, Limits, Rejected, Validated,
    Warning, WireScenario,
};
use graspmap_engine::model::Scenario;

/// What a job computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum JobKind {
    /// One arm: every candidate × branch (the answer of `POST /v1/evaluate`).
    Evaluate,
    /// Two cooperating arms: the ranking (the answer of `POST /v1/pairs`).
    Pairs,
    /// Two or more cooperating arms: every assignment of distinct candidates
    /// to the arms × every branch combination, ranked (the answer's shape is
    /// that of `POST /v1/pairs`).
    Cooperate,
}

/// The body of `POST /v1/jobs`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct JobRequest {
    /// What to compute.
    pub kind: JobKind,
    /// The scenario (docs/scenario.md).
    #[serde(deserialize_with = "map_only")]
    pub scenario: WireScenario,
    /// `evaluate` only: the arm to evaluate. Absent: the first manipulator.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub manipulator: Option<String>,
    /// `pairs` and `cooperate` only: the cooperating arms' names, each once;
    /// exactly two for `pairs`, at least two for `cooperate`. Absent: the
    /// first two manipulators (`pairs`), every manipulator (`cooperate`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(min_items = 2)]
    pub arms: Option<Vec<String>>,
    /// `pairs` and `cooperate` only: how many ranking rows to keep, from 1
    /// to the service's documented job limit. Absent: 20.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1)]
    pub top: Option<u64>,
    /// `true` adds `pareto` to the answer: the feasible configurations that no
    /// other beats on all of `c`, `d`, `r`. Absent: false.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pareto: Option<bool>,
}

/// A valid job request, of a planar scenario (`S`: [`Scenario`]) or a
/// spatial one ([`SpatialJobWork`]).
#[derive(Debug, Clone, PartialEq)]
pub struct JobWork<S = Scenario> {
    pub kind: JobKind,
    pub scenario: S,
    /// Scenario indices of the arms: the one evaluated, or the cooperating ones.
    pub arms: Vec<usize>,
    /// Ranking rows to keep (unused by `evaluate`).
    pub top: usize,
    /// Whether the answer holds the Pareto front.
    pub pareto: bool,
    /// The scenario's implausible values, pointers under `/scenario`.
    pub warnings: Vec<Warning>,
}

/// A valid job request for a spatial scenario.
pub type SpatialJobWork = JobWork<SpatialScenario>;

/// A valid job request of either form.
#[derive(Debug, Clone, PartialEq)]
pub enum JobTask {
    /// Three-link arms in the plane.
    Planar(Box<JobWork>),
    /// Arms from URDF in space.
    Spatial(Box<SpatialJobWork>),
}

impl JobTask {
    /// What the job computes.
    pub fn kind(&self) -> JobKind {
        match self {
            JobTask::Planar(w) => w.kind,
            JobTask::Spatial(w) => w.kind,
        }
    }
}

impl JobRequest {
    /// Validates a planar scenario (pointers under `/scenario`) and the
    /// job's own fields, reporting every problem of all of them; a spatial
    /// scenario is refused (see [`JobRequest::validate_task`]).
    pub fn validate(&self, limits: &Limits, max_top: usize) -> Result<JobWork, Vec<FieldError>> {
        match self.validate_task(limits, max_top)? {
            JobTask::Planar(work) => Ok(*work),
            JobTask::Spatial(_) => Err(vec![FieldError {
                pointer: "/scenario/manipulators".to_owned(),
                detail: "describe a spatial scenario; this call takes planar ones only".to_owned(),
            }]),
        }
    }

    /// Validates the scenario of either form (pointers under `/scenario`)
    /// and the job's own fields, reporting every problem of all of them.
    pub fn validate_task(
        &self,
        limits: &Limits,
        max_top: usize,
    ) -> Result<JobTask, Vec<FieldError>> {
        Rejected::never_stopped(|stop| self.validate_task_until(limits, max_top, stop))
    }

    /// As [`JobRequest::validate_task`], polling `stop` (see
    /// [`WireScenario::validate_until`]).
    pub fn validate_task_until(
        &self,
        limits: &Limits,
        max_top: usize,
        stop: &AtomicBool,
    ) -> Result<JobTask, Rejected> {
        let mut errors = Vec::new();
        let scenario = match self.scenario.validate_form_until(limits, "/scenario", stop) {
            Ok(scenario) => Ok(scenario),
            Err(Rejected::Invalid(errors)) => Err(errors),
            Err(Rejected::Cancelled) => return Err(Rejected::Cancelled),
        };
        let manipulators = &self.scenario.manipulators;
        let not_for = |field: &str, kind: &str| FieldError {
            pointer: format!("/{field}"),
            detail: format!("is not a field of a `{kind}` job"),
        };
        let arms = match self.kind {
            JobKind::Evaluate => {
                if self.arms.is_some() {
                    errors.push(not_for("arms", "evaluate"));
                }
                if self.top.is_some() {
                    errors.push(not_for("top", "evaluate"));
                }
                select_manipulator(manipulators, self.manipulator.as_deref(), "/manipulator")
                    .map(|arm| vec![arm])
                    .map_err(|e| vec![e])
            }
            JobKind::Pairs | JobKind::Cooperate => {
                if self.manipulator.is_some() {
                    errors.push(not_for("manipulator", "pairs` or `cooperate"));
                }
                let all: Vec<String>;
                let names = match (self.kind, self.arms.as_deref()) {
                    (JobKind::Cooperate, None) => {
                        all = manipulators.iter().map(|m| m.name.clone()).collect();
                        Some(all.as_slice())
                    }
                    (_, names) => names,
                };
                let arms = select_arms(manipulators, names, "/arms");
                match (self.kind, &self.arms, arms) {
                    (JobKind::Pairs, Some(names), Ok(_)) if names.len() != 2 => {
                        Err(vec![FieldError {
                            pointer: "/arms".to_owned(),
                            detail: format!(
                                "must name exactly two arms for a `pairs` job (got {}); use \
                                 `cooperate` for more",
                                names.len()
                            ),
                        }])
                    }
                    (_, _, arms) => arms,
                }
            }
        };
        let top = match self.kind {
            JobKind::Evaluate => Ok(0),
            JobKind::Pairs | JobKind::Cooperate => select_top(self.top, max_top, "/top"),
        };
        let (kind, pareto) = (self.kind, self.pareto.unwrap_or(false));
        match (scenario, arms, top) {
            (Ok(Validated::Planar(scenario)), Ok(arms), Ok(top)) if errors.is_empty() => {
                Ok(JobTask::Planar(Box::new(JobWork {
                    warnings: self.scenario.warnings(&scenario, "/scenario"),
                    kind,
                    scenario: *scenario,
                    arms,
                    top,
                    pareto,
                })))
            }
            (Ok(Validated::Spatial(scenario)), Ok(arms), Ok(top)) if errors.is_empty() => {
                Ok(JobTask::Spatial(Box::new(SpatialJobWork {
                    warnings: self.scenario.spatial_warnings(&scenario, "/scenario"),
                    kind,
                    scenario: *scenario,
                    arms,
                    top,
                    pareto,
                })))
            }
            (scenario, arms, top) => {
                let mut all = scenario.err().unwrap_or_default();
                all.extend(arms.err().unwrap_or_default());
                all.extend(top.err());
                all.extend(errors);
                Err(Rejected::Invalid(all))
            }
        }
    }
}
