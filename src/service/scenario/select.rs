//! The endpoints' own fields: which arm to evaluate, which arms cooperate,
//! how long a ranking to answer.
//!
//! The `select_*` functions check these fields against the request's wire
//! manipulators (whose indices are those of the validated scenario's arms),
//! so their errors are reported together with the scenario's even when the
//! scenario itself is invalid. A job request calls them with its own
//! pointers; [`EvaluateRequest::validate`] and [`PairsRequest::validate`]
//! do everything for the flat bodies of `/v1/evaluate` and `/v1/pairs`.

use std::collections::{HashMap, HashSet};
use std::sync::atomic::AtomicBool;

use super::body::WireSeriesRequest;
use super::body::{EvaluateRequest, Fields, MapRequest, PairsRequest};
use super::map_fields::{BranchChoice, MapOptions, Term, MAX_BANDS, SIZE_RANGE};
use super::spatial::SpatialScenario;
use super::validate::{validate_any, MAX_NAME_CHARS};
use super::warnings::{self, Warning};
use super::wire::WireArm;
use super::{form, FieldError, Limits, Rejected, Validated};
use graspmap_engine::model::{Branch, Scenario};

/// The number of ranking rows `/v1/pairs` answers when `top` is absent.
pub const DEFAULT_TOP: usize = 20;

/// A valid `/v1/evaluate` request.
#[derive(Debug, Clone, PartialEq)]
pub struct EvaluateWork {
    /// The scenario.
    pub scenario: Scenario,
    /// Index of the arm to evaluate in `scenario.arms()`.
    pub arm: usize,
    /// Whether to answer the Pareto front.
    pub pareto: bool,
    /// The configurations (candidate index, branch) whose time series to answer.
    pub series: Vec<(usize, Branch)>,
    /// The scenario's implausible values, pointers from the top of the body.
    pub warnings: Vec<Warning>,
}

/// A valid `/v1/pairs` request, of a planar scenario (`S`: [`Scenario`]) or
/// a spatial one ([`SpatialPairsWork`]).
#[derive(Debug, Clone, PartialEq)]
pub struct PairsWork<S = Scenario> {
    /// The scenario.
    pub scenario: S,
    /// Indices of the cooperating arms in the scenario's arms, distinct, in
    /// the order requested.
    pub arms: Vec<usize>,
    /// How many ranking rows to answer, from 1 to the limit.
    pub top: usize,
    /// Whether to answer the Pareto front.
    pub pareto: bool,
    /// The scenario's implausible values, pointers from the top of the body.
    pub warnings: Vec<Warning>,
}

/// A valid `/v1/evaluate` request for a spatial scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct SpatialEvaluateWork {
    /// The scenario.
    pub scenario: SpatialScenario,
    /// Index of the arm to evaluate in `scenario.arms`.
    pub arm: usize,
    /// Whether to answer the Pareto front.
    pub pareto: bool,
    /// The configurations (candidate index, solution number) whose time
    /// series to answer; each number is checked against the listed
    /// solutions once the IK has run.
    pub series: Vec<(usize, usize)>,
    /// The scenario's implausible values, pointers from the top of the body.
    pub warnings: Vec<Warning>,
}

/// A valid `/v1/pairs` request for a spatial scenario.
pub type SpatialPairsWork = PairsWork<SpatialScenario>;

/// A valid `/v1/evaluate` request of either form.
#[derive(Debug, Clone, PartialEq)]
pub enum EvaluateTask {
    /// Three-link arms in the plane.
    Planar(Box<EvaluateWork>),
    /// Arms from URDF in space.
    Spatial(Box<SpatialEvaluateWork>),
}

/// A valid `/v1/pairs` request of either form.
#[derive(Debug, Clone, PartialEq)]
pub enum PairsTask {
    /// Three-link arms in the plane.
    Planar(Box<PairsWork>),
    /// Arms from URDF in space.
    Spatial(Box<SpatialPairsWork>),
}

/// The scenario of either form at the top of a body, its cancellation apart.
fn any_scenario(
    fields: &Fields<'_>,
    limits: &Limits,
    stop: &AtomicBool,
) -> Result<Result<Validated, Vec<FieldError>>, Rejected> {
    match validate_any(fields, limits, "", stop) {
        Ok(scenario) => Ok(Ok(scenario)),
        Err(Rejected::Invalid(errors)) => Ok(Err(errors)),
        Err(Rejected::Cancelled) => Err(Rejected::Cancelled),
    }
}

impl EvaluateRequest {
    /// Validates a planar scenario (pointers from the top of the body) and
    /// the `manipulator` field, reporting every problem of both; a spatial
    /// scenario is refused (see [`EvaluateRequest::validate_task`]).
    pub fn validate(&self, limits: &Limits) -> Result<EvaluateWork, Vec<FieldError>> {
        Rejected::never_stopped(|stop| self.validate_until(limits, stop))
    }

    /// As [`EvaluateRequest::validate`], polling `stop` (see
    /// [`WireScenario::validate_until`](super::WireScenario::validate_until)).
    pub fn validate_until(
        &self,
        limits: &Limits,
        stop: &AtomicBool,
    ) -> Result<EvaluateWork, Rejected> {
        match self.validate_task_until(limits, stop)? {
            EvaluateTask::Planar(work) => Ok(*work),
            EvaluateTask::Spatial(_) => Err(Rejected::Invalid(vec![form::planar_only("")])),
        }
    }

    /// Validates the scenario of either form and the request's own fields,
    /// reporting every problem of all of them.
    pub fn validate_task(&self, limits: &Limits) -> Result<EvaluateTask, Vec<FieldError>> {
        Rejected::never_stopped(|stop| self.validate_task_until(limits, stop))
    }

    /// As [`EvaluateRequest::validate_task`], polling `stop`.
    pub fn validate_task_until(
        &self,
        limits: &Limits,
        stop: &AtomicBool,
    ) -> Result<EvaluateTask, Rejected> {
        let scenario = any_scenario(&self.fields(), limits, stop)?;
        let arm = select_manipulator(
            &self.manipulators,
            self.manipulator.as_deref(),
            "/manipulator",
        );
        let requested = self.series.as_deref().unwrap_or_default();
        let series = match &scenario {
            Ok(Validated::Planar(sc)) => {
                select_series(sc, requested, limits.max_series, "/series").map(Series::Planar)
            }
            Ok(Validated::Spatial(sc)) => {
                select_spatial_series(sc, requested, limits.max_series, "/series")
                    .map(Series::Spatial)
            }
            Err(_) => Ok(Series::Planar(vec![])),
        };
        let pareto = self.pareto.unwrap_or(false);
        match (scenario, arm, series) {
            (Ok(Validated::Planar(scenario)), Ok(arm), Ok(Series::Planar(series))) => {
                Ok(EvaluateTask::Planar(Box::new(EvaluateWork {
                    warnings: warnings::planar(&self.fields(), &scenario, ""),
                    scenario: *scenario,
                    arm,
                    pareto,
                    series,
                })))
            }
            (Ok(Validated::Spatial(scenario)), Ok(arm), Ok(Series::Spatial(series))) => {
                Ok(EvaluateTask::Spatial(Box::new(SpatialEvaluateWork {
                    warnings: warnings::spatial(&self.fields(), &scenario, ""),
                    scenario: *scenario,
                    arm,
                    pareto,
                    series,
                })))
            }
            (scenario, arm, series) => {
                let mut errors = errors_of(scenario.err(), arm.err().map(|e| vec![e]));
                errors.extend(series.err().into_iter().flatten());
                Err(Rejected::Invalid(errors))
            }
        }
    }
}

impl PairsRequest {
    /// Validates a planar scenario (pointers from the top of the body),
    /// `arms` and `top` (at most `max_top`), reporting every problem of all
    /// three; a spatial scenario is refused (see
    /// [`PairsRequest::validate_task`]).
    pub fn validate(&self, limits: &Limits, max_top: usize) -> Result<PairsWork, Vec<FieldError>> {
        Rejected::never_stopped(|stop| self.validate_until(limits, max_top, stop))
    }

    /// As [`PairsRequest::validate`], polling `stop` (see
    /// [`WireScenario::validate_until`](super::WireScenario::validate_until)).
    pub fn validate_until(
        &self,
        limits: &Limits,
        max_top: usize,
        stop: &AtomicBool,
    ) -> Result<PairsWork, Rejected> {
        match self.validate_task_until(limits, max_top, stop)? {
            PairsTask::Planar(work) => Ok(*work),
            PairsTask::Spatial(_) => Err(Rejected::Invalid(vec![form::planar_only("")])),
        }
    }

    /// Validates the scenario of either form, `arms` and `top`, reporting
    /// every problem of all three.
    pub fn validate_task(
        &self,
        limits: &Limits,
        max_top: usize,
    ) -> Result<PairsTask, Vec<FieldError>> {
        Rejected::never_stopped(|stop| self.validate_task_until(limits, max_top, stop))
    }

    /// As [`PairsRequest::validate_task`], polling `stop`.
    pub fn validate_task_until(
        &self,
        limits: &Limits,
        max_top: usize,
        stop: &AtomicBool,
    ) -> Result<PairsTask, Rejected> {
        let scenario = any_scenario(&self.fields(), limits, stop)?;
        let arms = select_arms(&self.manipulators, self.arms.as_deref(), "/arms");
        let top = select_top(self.top, max_top, "/top");
        let pareto = self.pareto.unwrap_or(false);
        match (scenario, arms, top) {
            (Ok(Validated::Planar(scenario)), Ok(arms), Ok(top)) => {
                Ok(PairsTask::Planar(Box::new(PairsWork {
                    warnings: warnings::planar(&self.fields(), &scenario, ""),
                    scenario: *scenario,
                    arms,
                    top,
                    pareto,
                })))
            }
            (Ok(Validated::Spatial(scenario)), Ok(arms), Ok(top)) => {
                Ok(PairsTask::Spatial(Box::new(SpatialPairsWork {
                    warnings: warnings::spatial(&self.fields(), &scenario, ""),
                    scenario: *scenario,
                    arms,
                    top,
                    pareto,
                })))
            }
            (scenario, arms, top) => {
                let mut errors = errors_of(scenario.err(), arms.err());
                errors.extend(top.err());
                Err(Rejected::Invalid(errors))
            }
        }
    }
}

/// The errors of two parts, in order.
fn errors_of(first: Option<Vec<FieldError>>, second: Option<Vec<FieldError>>) -> Vec<FieldError> {
    first.into_iter().chain(second).flatten().collect()
}

/// The index of the arm named `name`, or of the first arm when `name` is
/// absent. `pointer` is the field's (`/manipulator`). An empty list of
/// manipulators is the scenario's error, not this field's: the index is then
/// 0 and unused.
pub fn select_manipulator(
    manipulators: &[WireArm],
    name: Option<&str>,
    pointer: &str,
) -> Result<usize, FieldError> {
    let Some(name) = name else {
        return Ok(0);
    };
    if let Some(detail) = too_long(name) {
        return Err(FieldError {
            pointer: pointer.to_owned(),
            detail,
        });
    }
    manipulators
        .iter()
        .position(|arm| arm.name == name)
        .ok_or_else(|| FieldError {
            pointer: pointer.to_owned(),
            detail: format!(
                "names no manipulator: {name:?} is not among {}",
                names(manipulators)
            ),
        })
}

/// The indices of the cooperating arms named in `names`, or of the first
/// two when absent. `pointer` is the field's (`/arms`). At least two distinct
/// names of manipulators are needed. An empty list of manipulators is the
/// scenario's error: the answer is then an empty, unused list.
pub fn select_arms(
    manipulators: &[WireArm],
    names_given: Option<&[String]>,
    pointer: &str,
) -> Result<Vec<usize>, Vec<FieldError>> {
    let Some(requested) = names_given else {
        return match manipulators.len() {
            0 => Ok(Vec::new()),
            1 => Err(vec![FieldError {
                pointer: pointer.to_owned(),
                detail: "is absent, so it defaults to the first two manipulators, but there is \
                         only one; cooperation needs at least two arms"
                    .to_owned(),
            }]),
            _ => Ok(vec![0, 1]),
        };
    };
    let mut errors = Vec::new();
    if requested.len() < 2 {
        errors.push(FieldError {
            pointer: pointer.to_owned(),
            detail: format!(
                "must name at least two arms to cooperate (got {})",
                requested.len()
            ),
        });
    }
    // Maps, not scans: both lists come from the body, of any length.
    let mut index_of: HashMap<&str, usize> = HashMap::new();
    for (index, arm) in manipulators.iter().enumerate() {
        index_of.entry(arm.name.as_str()).or_insert(index);
    }
    let mut named: HashSet<&str> = HashSet::new();
    let mut indices = Vec::with_capacity(requested.len());
    for (k, name) in requested.iter().enumerate() {
        let at = format!("{pointer}/{k}");
        if let Some(detail) = too_long(name) {
            errors.push(FieldError {
                pointer: at,
                detail,
            });
            continue;
        }
        if !named.insert(name.as_str()) {
            errors.push(FieldError {
                pointer: at,
                detail: format!("repeats {name:?}; each arm may be named once"),
            });
            continue;
        }
        match index_of.get(name.as_str()) {
            Some(&index) => indices.push(index),
            None => errors.push(FieldError {
                pointer: at,
                detail: format!(
                    "names no manipulator: {name:?} is not among {}",
                    names(manipulators)
                ),
            }),
        }
    }
    if errors.is_empty() {
        Ok(indices)
    } else {
        Err(errors)
    }
}

/// The number of ranking rows: `top`, from 1 to `max`, or [`DEFAULT_TOP`]
/// (at most `max`) when absent. `pointer` is the field's (`/top`).
pub fn select_top(top: Option<u64>, max: usize, pointer: &str) -> Result<usize, FieldError> {
    let Some(top) = top else {
        return Ok(DEFAULT_TOP.min(max));
    };
    let error = |detail: String| FieldError {
        pointer: pointer.to_owned(),
        detail,
    };
    match usize::try_from(top) {
        Ok(0) => Err(error("must be at least 1 (got 0)".to_owned())),
        Ok(n) if n <= max => Ok(n),
        Ok(_) | Err(_) => Err(error(format!(
            "must be at most {max}, the service's limit (got {top})"
        ))),
    }
}

/// Why `name`, a reference to a manipulator or a candidate, cannot name one:
/// it is longer than any name may be (said without repeating it).
fn too_long(name: &str) -> Option<String> {
    let chars = name.chars().count();
    (chars > MAX_NAME_CHARS).then(|| {
        format!(
            "must be at most {MAX_NAME_CHARS} characters long, as every name and id is (got \
             {chars})"
        )
    })
}

/// The manipulators' names for a message, the first eight of them.
fn names(manipulators: &[WireArm]) -> String {
    const SHOWN: usize = 8;
    if manipulators.is_empty() {
        return "the manipulators, of which there are none".to_owned();
    }
    let mut text = manipulators
        .iter()
        .take(SHOWN)
        .map(|arm| format!("{:?}", arm.name))
        .collect::<Vec<_>>()
        .join(", ");
    if manipulators.len() > SHOWN {
        text.push_str(&format!(" and {} more", manipulators.len() - SHOWN));
    }
    text
}

/// The time series an evaluation asks for, as its scenario's form names
/// a configuration.
enum Series {
    /// (candidate index, branch).
    Planar(Vec<(usize, Branch)>),
    /// (candidate index, solution number).
    Spatial(Vec<(usize, usize)>),
}

/// The checks both forms make of `series`: at most `max` entries (else
/// the error), each id naming one of the candidates `ids` (in order). Gives
/// each entry's candidate index, or the error at its `id`.
fn series_candidates<'a>(
    ids: impl Iterator<Item = &'a str>,
    wire: &[WireSeriesRequest],
    max: usize,
    pointer: &str,
) -> Result<Vec<Result<usize, FieldError>>, Vec<FieldError>> {
    if wire.len() > max {
        return Err(vec![FieldError {
            pointer: pointer.to_owned(),
            detail: format!(
                "must list at most {max} configurations, the service's limit (got {})",
                wire.len()
            ),
        }]);
    }
    let index: HashMap<&str, usize> = ids.enumerate().map(|(i, id)| (id, i)).collect();
    let found = wire.iter().enumerate().map(|(i, s)| {
        index.get(s.id.as_str()).copied().ok_or_else(|| FieldError {
            pointer: format!("{pointer}/{i}/id"),
            detail: too_long(&s.id)
                .unwrap_or_else(|| format!("names no candidate (got {:?})", s.id)),
        })
    });
    Ok(found.collect())
}

/// The configurations of `wire` as (candidate index, branch): each id must
/// name a candidate of the valid planar `scenario` and each branch must be
/// one of its requested branches (a `solution` is the spatial form's); at
/// most `max`.
pub fn select_series(
    scenario: &Scenario,
    wire: &[WireSeriesRequest],
    max: usize,
    pointer: &str,
) -> Result<Vec<(usize, Branch)>, Vec<FieldError>> {
    let mut errors = vec![];
    let ids = scenario.candidates().iter().map(|c| c.id());
    let cands = series_candidates(ids, wire, max, pointer)?;
    let mut out = vec![];
    for (i, (s, cand)) in wire.iter().zip(cands).enumerate() {
        let cand = cand.map_err(|e| errors.push(e)).ok();
        let at = |field: &str| format!("{pointer}/{i}/{field}");
        if s.solution.is_some() {
            errors.push(FieldError {
                pointer: at("solution"),
                detail: "is a field of spatial scenarios (an IK solution's number); this \
                         scenario is planar (its manipulators carry no `urdf`): name the \
                         `branch`"
                    .to_owned(),
            });
        }
        let branch = match s.branch.as_deref() {
            None => {
                errors.push(FieldError {
                    pointer: at("branch"),
                    detail: "is required but missing (`positive` or `negative`)".to_owned(),
                });
                None
            }
            Some("positive") => Some(Branch::Positive),
            Some("negative") => Some(Branch::Negative),
            Some(other) => {
                errors.push(FieldError {
                    pointer: at("branch"),
                    detail: too_long(other).unwrap_or_else(|| {
                        format!("must be `positive` or `negative` (got {other:?})")
                    }),
                });
                None
            }
        };
        if let Some(b) = branch {
            if !scenario.settings().branches().contains(&b) {
                errors.push(FieldError {
                    pointer: at("branch"),
                    detail: format!(
                        "must be one of the requested branches (got {:?})",
                        b.as_str()
                    ),
                });
            }
        }
        if let (Some(c), Some(b)) = (cand, branch) {
            out.push((c, b));
        }
    }
    if errors.is_empty() {
        Ok(out)
    } else {
        Err(errors)
    }
}

/// The configurations of `wire` as (candidate index, solution number):
/// each id must name a candidate of the valid spatial `scenario`, each
/// entry name a `solution` (a `branch` is the planar form's; a spatial
/// solution's label follows from its number); at most `max`. Whether the
/// number is listed for its candidate is known once the IK has run.
pub fn select_spatial_series(
    scenario: &SpatialScenario,
    wire: &[WireSeriesRequest],
    max: usize,
    pointer: &str,
) -> Result<Vec<(usize, usize)>, Vec<FieldError>> {
    let mut errors = vec![];
    let ids = scenario.candidates.iter().map(|c| c.id.as_str());
    let cands = series_candidates(ids, wire, max, pointer)?;
    let mut out = vec![];
    for (i, (s, cand)) in wire.iter().zip(cands).enumerate() {
        let cand = cand.map_err(|e| errors.push(e)).ok();
        if s.branch.is_some() {
            errors.push(FieldError {
                pointer: format!("{pointer}/{i}/branch"),
                detail: "is a field of planar scenarios; this scenario is spatial (its \
                         manipulators carry `urdf`): name the IK `solution` by its number, as \
                         in `results[].solutions[].solution` (its branch label follows from it)"
                    .to_owned(),
            });
        }
        if s.solution.is_none() {
            errors.push(FieldError {
                pointer: format!("{pointer}/{i}/solution"),
                detail: "is required but missing: the number of one of the candidate's listed \
                         solutions, as in `results[].solutions[].solution`"
                    .to_owned(),
            });
        }
        if let (Some(c), Some(n)) = (cand, s.solution) {
            out.push((c, n));
        }
    }
    if errors.is_empty() {
        Ok(out)
    } else {
        Err(errors)
    }
}

/// A valid `/v1/map` request, of a planar scenario (`S`: [`Scenario`]) or a
/// spatial one ([`SpatialMapWork`]).
#[derive(Debug, Clone, PartialEq)]
pub struct MapWork<S = Scenario> {
    /// The scenario.
    pub scenario: S,
    /// One arm (a one-arm map) or the cooperating arms, scenario indices.
    pub arms: Vec<usize>,
    /// A cooperative map's pairs to draw.
    pub top: usize,
    pub term: Term,
    /// The branch shown: always [`BranchChoice::Best`] for a spatial
    /// scenario (its arms' own `branches` choose the labels evaluated).
    pub branch: BranchChoice,
    pub options: MapOptions,
}

/// A valid `/v1/map` request for a spatial scenario.
pub type SpatialMapWork = MapWork<SpatialScenario>;

/// A valid `/v1/map` request of either form.
#[derive(Debug, Clone, PartialEq)]
pub enum MapTask {
    /// Three-link arms in the plane: the field over the outline.
    Planar(Box<MapWork>),
    /// Arms from URDF in space: the three orthographic views.
    Spatial(Box<SpatialMapWork>),
}

/// The most pairs a cooperative map draws.
pub const MAX_MAP_PAIRS: usize = 50;

impl MapRequest {
    /// Validates the scenario of either form and the map's own fields,
    /// every problem at once.
    pub fn validate_task(&self, limits: &Limits) -> Result<MapTask, Vec<FieldError>> {
        Rejected::never_stopped(|stop| self.validate_task_until(limits, stop))
    }

    /// As [`MapRequest::validate_task`], polling `stop`. A spatial
    /// scenario's map shows each candidate's best solution (or best
    /// configuration): `branch` is `best` or absent there, else a problem
    /// at `/branch`.
    pub fn validate_task_until(
        &self,
        limits: &Limits,
        stop: &AtomicBool,
    ) -> Result<MapTask, Rejected> {
        let scenario = any_scenario(&self.fields(), limits, stop)?;
        let mut errors = vec![];
        let arms = match &self.arms {
            Some(names) => select_arms(&self.manipulators, Some(names), "/arms"),
            None => select_manipulator(
                &self.manipulators,
                self.manipulator.as_deref(),
                "/manipulator",
            )
            .map(|a| vec![a])
            .map_err(|e| vec![e]),
        };
        let top = select_top(Some(self.top.unwrap_or(5)), MAX_MAP_PAIRS, "/top");
        let defaults = MapOptions::default();
        let mut size = |value: Option<u32>, default: u32, pointer: &str| match value {
            None => default,
            Some(v) if SIZE_RANGE.contains(&v) => v,
            Some(v) => {
                errors.push(FieldError {
                    pointer: pointer.to_owned(),
                    detail: format!(
                        "must be from {} to {} pixels (got {v})",
                        SIZE_RANGE.start(),
                        SIZE_RANGE.end()
                    ),
                });
                default
            }
        };
        let width = size(self.width, defaults.width, "/width");
        let height = size(self.height, defaults.height, "/height");
        let bands = match self.bands {
            None => defaults.bands,
            Some(b) if (1..=MAX_BANDS as u32).contains(&b) => b as usize,
            Some(b) => {
                errors.push(FieldError {
                    pointer: "/bands".to_owned(),
                    detail: format!("must be from 1 to {} (got {b})", MAX_BANDS),
                });
                defaults.bands
            }
        };
        let branch = self.branch.unwrap_or_default();
        if matches!(scenario, Ok(Validated::Spatial(_))) && branch != BranchChoice::Best {
            errors.push(FieldError {
                pointer: "/branch".to_owned(),
                detail: format!(
                    "must be \"best\" or absent for a spatial scenario (got {:?}): its map shows \
                     each candidate's best solution on the branches its arms evaluate; choose \
                     those with the arm's own `branches`",
                    branch.to_string()
                ),
            });
        }
        let options = MapOptions {
            width,
            height,
            bands,
        };
        let term = self.term.unwrap_or_default();
        match (scenario, arms, top) {
            (Ok(scenario), Ok(arms), Ok(top)) if errors.is_empty() => Ok(match scenario {
                Validated::Planar(scenario) => MapTask::Planar(Box::new(MapWork {
                    scenario: *scenario,
                    arms,
                    top,
                    term,
                    branch,
                    options,
                })),
                Validated::Spatial(scenario) => MapTask::Spatial(Box::new(MapWork {
                    scenario: *scenario,
                    arms,
                    top,
                    term,
                    branch,
                    options,
                })),
            }),
            (scenario, arms, top) => {
                let mut all = errors_of(scenario.err(), arms.err());
                all.extend(top.err());
                all.extend(errors);
                Err(Rejected::Invalid(all))
            }
        }
    }
}
