//! The documented rules of a scenario, checked all at once.
//!
//! Every rule that fails adds one [`FieldError`] at the pointer of the value
//! it is about (the pointers start with the caller's `base`, so a job's
//! scenario is reported under `/scenario`). Nothing stops at the first
//! problem; a value whose own checks failed only skips the checks that
//! depend on it (a mass that is not a number is not also compared with 0).
//!
//! The rules (SI units throughout):
//! - every number is finite and of magnitude at most [`MAX_MAGNITUDE`];
//! - masses, link lengths and `length_scale` are at least [`MIN_POSITIVE`];
//!   inertias are at least 0; a link's `com` may be any number;
//! - `weights` are each at least 0 and sum to 1 within
//!   [`WEIGHT_SUM_TOLERANCE`] (absent: 1/3 each);
//! - the trajectory has `2 <= samples <= max_samples` and `tf > t0`, by at
//!   least [`MIN_DURATION`] (1e-9 s); a quintic has exactly 6 coefficients;
//! - there are 1 to `max_arms` manipulators with unique names of 1 to
//!   [`MAX_NAME_CHARS`] characters, each with exactly three links and, when
//!   given, one `[min, max]` joint limit per link with `min <= max`;
//! - there are 1 to `max_candidates` candidates; ids default to the 1-based
//!   position as text, are 1 to [`MAX_NAME_CHARS`] characters, and are unique
//!   after defaulting (reported at the later one);
//! - `branches`, when given, are non-empty without repeats, and are kept in
//!   the canonical order (positive, negative);
//! - a link's `velocity_limit` and `torque_limit`, when given, are greater
//!   than 0 (null: no limit); the `limits` switches default to `true`;
//! - the outline, holes and the candidates' places in them: see `shape.rs`;
//! - `notes` is at most `max_notes_chars` characters long.
//!
//! The arms' checks are in `arms.rs`, the trajectory's in `trajectory.rs`.
//! The values that pass are built into the engine's model through its
//! checked constructors, which refuse a subset of these rules (`guard.rs`).

use std::collections::HashMap;
use std::sync::atomic::AtomicBool;

use nalgebra::Vector2;

use super::body::{Fields, WireScenario};
use super::candidates::WireCandidates;
use super::form::{self, Form};
use super::shape::{self, Shape};
use super::wire::{Pair, WireBranch, WireCandidate, WireWeights};
use super::{arms, guard, spatial, trajectory, FieldError, Limits, Rejected, Validated};
#[cfg(doc)]
use graspmap_engine::model::MIN_DURATION;
use graspmap_engine::model::{
    Branch, Candidate, Dexterity, LimitChecks, Normalization, Power, Scenario, Settings,
    SettingsSpec, Weights, WeightsSpec, MIN_POSITIVE, WEIGHT_SUM_TOLERANCE,
};

/// The largest magnitude any number may have. Nothing in a table-top grasp
/// comes near it in SI units, so a larger value is a typo, and it keeps
/// products such as `m L² ω²` far from overflow.
pub(super) const MAX_MAGNITUDE: f64 = 1e6;

/// The longest manipulator name or candidate id, in characters.
pub(super) const MAX_NAME_CHARS: usize = 64;

impl WireScenario {
    /// Checks every rule (see the module's documentation) and builds the
    /// engine's scenario, or returns every violation, each at a pointer that
    /// starts with `base` (`""` for a scenario at the top of the body,
    /// `"/scenario"` inside a job request).
    pub fn validate(&self, limits: &Limits, base: &str) -> Result<Scenario, Vec<FieldError>> {
        Rejected::never_stopped(|stop| self.validate_until(limits, base, stop))
    }

    /// As [`WireScenario::validate`], polling `stop` while the candidates
    /// are generated and placed in the object (the part whose cost grows
    /// with the request): [`Rejected::Cancelled`] once it is raised.
    pub fn validate_until(
        &self,
        limits: &Limits,
        base: &str,
        stop: &AtomicBool,
    ) -> Result<Scenario, Rejected> {
        validate_fields(&self.fields(), limits, base, stop)
    }
}

impl WireScenario {
    /// Checks every rule of the scenario's form (planar or spatial) and
    /// builds it, or returns every violation (pointers under `base`).
    pub fn validate_form(&self, limits: &Limits, base: &str) -> Result<Validated, Vec<FieldError>> {
        Rejected::never_stopped(|stop| self.validate_form_until(limits, base, stop))
    }

    /// As [`WireScenario::validate_form`], polling `stop` (see
    /// [`WireScenario::validate_until`]).
    pub fn validate_form_until(
        &self,
        limits: &Limits,
        base: &str,
        stop: &AtomicBool,
    ) -> Result<Validated, Rejected> {
        validate_any(&self.fields(), limits, base, stop)
    }
}

/// [`WireScenario::validate_until`] for the scenario fields of a request
/// that answers planar scenarios only: a valid spatial one is refused.
pub(super) fn validate_fields(
    fields: &Fields<'_>,
    limits: &Limits,
    base: &str,
    stop: &AtomicBool,
) -> Result<Scenario, Rejected> {
    match validate_any(fields, limits, base, stop)? {
        Validated::Planar(scenario) => Ok(*scenario),
        Validated::Spatial(_) => Err(Rejected::Invalid(vec![form::planar_only(base)])),
    }
}

/// The scenario of either form, or every problem with it.
pub(super) fn validate_any(
    fields: &Fields<'_>,
    limits: &Limits,
    base: &str,
    stop: &AtomicBool,
) -> Result<Validated, Rejected> {
    let mut report = Report::default();
    let form = form::of(fields);
    form::misplaced(&mut report, fields, form, base);
    notes(&mut report, fields.notes, base, limits);
    if form == Form::Spatial {
        return spatial::validate(report, fields, limits, base, stop)
            .map(|s| Validated::Spatial(Box::new(s)));
    }
    let (object, shape) = shape::object(&mut report, fields.object, base, limits);
    let arms = arms::arms(&mut report, fields.manipulators, base, limits);
    let trajectory = trajectory::trajectory(&mut report, fields.trajectory, base, limits);
    let candidates = candidates(
        &mut report,
        fields.candidates,
        base,
        limits,
        shape.as_ref(),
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
            Scenario::new(object, arms, trajectory, candidates, settings)
                .map(|s| Validated::Planar(Box::new(s)))
                .map_err(|error| Rejected::Invalid(vec![guard::field_error(base, &error)]))
        }
        _ => {
            debug_assert!(!report.errors.is_empty(), "a part failed without an error");
            Err(Rejected::Invalid(report.errors))
        }
    }
}

/// `notes`, free text, at most [`Limits::max_notes_chars`] characters long.
fn notes(report: &mut Report, notes: Option<&str>, base: &str, limits: &Limits) {
    let Some(text) = notes else {
        return;
    };
    // Never more characters than bytes: only a long text is counted.
    if text.len() <= limits.max_notes_chars {
        return;
    }
    let chars = text.chars().count();
    if chars > limits.max_notes_chars {
        report.push(
            &format!("{base}/notes"),
            format!(
                "must be at most {} characters long, the service's limit (got {chars})",
                limits.max_notes_chars
            ),
        );
    }
}

/// The errors found so far, and the checks of single values.
#[derive(Default)]
pub(super) struct Report {
    pub(super) errors: Vec<FieldError>,
    /// Whether a check stopped because the stop flag was raised.
    pub(super) cancelled: bool,
}

impl Report {
    /// Records a problem at `pointer`.
    pub(super) fn push(&mut self, pointer: &str, detail: impl Into<String>) {
        self.errors.push(FieldError {
            pointer: pointer.to_owned(),
            detail: detail.into(),
        });
    }

    /// `value` if it is finite and at most [`MAX_MAGNITUDE`] in magnitude.
    pub(super) fn number(&mut self, pointer: &str, value: f64) -> Option<f64> {
        if !value.is_finite() {
            self.push(
                pointer,
                format!("must be a finite number (got {})", show(value)),
            );
            None
        } else if value.abs() > MAX_MAGNITUDE {
            self.push(
                pointer,
                format!(
                    "has an absurd magnitude: must be at most {MAX_MAGNITUDE:e} in absolute \
                     value (got {})",
                    show(value)
                ),
            );
            None
        } else {
            Some(value)
        }
    }

    /// `value` if it is a number greater than 0.
    pub(super) fn greater_than_zero(&mut self, pointer: &str, value: f64) -> Option<f64> {
        let value = self.number(pointer, value)?;
        if value <= 0.0 {
            self.push(
                pointer,
                format!("must be greater than 0 (got {})", show(value)),
            );
            None
        } else {
            Some(value)
        }
    }

    /// `value` if it is a number of at least [`MIN_POSITIVE`].
    pub(super) fn positive(&mut self, pointer: &str, value: f64) -> Option<f64> {
        let value = self.greater_than_zero(pointer, value)?;
        if value < MIN_POSITIVE {
            self.push(
                pointer,
                format!("must be at least {MIN_POSITIVE:e} (got {})", show(value)),
            );
            None
        } else {
            Some(value)
        }
    }

    /// `value` if it is a number of at least 0.
    pub(super) fn non_negative(&mut self, pointer: &str, value: f64) -> Option<f64> {
        let value = self.number(pointer, value)?;
        if value < 0.0 {
            self.push(pointer, format!("must be at least 0 (got {})", show(value)));
            None
        } else {
            Some(value)
        }
    }

    /// The pair as a vector if both its numbers pass [`Report::number`].
    pub(super) fn pair(&mut self, pointer: &str, pair: &Pair) -> Option<Vector2<f64>> {
        let [a, b] = pair.0;
        let a = self.number(&format!("{pointer}/0"), a);
        let b = self.number(&format!("{pointer}/1"), b);
        Some(Vector2::new(a?, b?))
    }
}

/// A number for a message: plain, or in scientific notation when tiny or huge.
pub(super) fn show(value: f64) -> String {
    let magnitude = value.abs();
    if value != 0.0 && magnitude.is_finite() && !(1e-4..1e7).contains(&magnitude) {
        format!("{value:e}")
    } else {
        format!("{value}")
    }
}

/// A manipulator name or candidate id: 1 to [`MAX_NAME_CHARS`] characters.
pub(super) fn id_text(report: &mut Report, pointer: &str, text: &str) -> Option<String> {
    let chars = text.chars().count();
    if chars == 0 {
        report.push(pointer, "must not be empty");
        None
    } else if chars > MAX_NAME_CHARS {
        report.push(
            pointer,
            format!("must be at most {MAX_NAME_CHARS} characters long (got {chars})"),
        );
        None
    } else {
        Some(text.to_owned())
    }
}

/// The candidates: their number, their ids and their points; polls `stop`
/// while they are generated or placed in the object.
fn candidates(
    report: &mut Report,
    wire: &WireCandidates,
    base: &str,
    limits: &Limits,
    shape: Option<&Shape>,
    stop: &AtomicBool,
) -> Option<Vec<Candidate>> {
    let pointer = format!("{base}/candidates");
    let wire = match wire {
        WireCandidates::List(list) => list,
        WireCandidates::Generated(generator) => {
            let points = shape::generate(report, generator, &pointer, shape, limits, stop)?;
            let ids = (1..).map(|i: usize| i.to_string());
            // Generated points are finite: the generator's pointer stands
            // for any of them.
            let built: Result<Vec<Candidate>, _> = ids
                .zip(points)
                .map(|(id, p)| Candidate::new(id, p))
                .collect();
            return built
                .map_err(|error| report.errors.push(guard::field_error(&pointer, &error)))
                .ok();
        }
    };
    if wire.is_empty() {
        report.push(&pointer, "must list at least one candidate");
        return None;
    }
    let count_ok = wire.len() <= limits.max_candidates;
    if !count_ok {
        report.push(
            &pointer,
            format!(
                "must list at most {} candidates, the service's limit (got {})",
                limits.max_candidates,
                wire.len()
            ),
        );
    }
    let holes_pointer = format!("{base}/object/holes");
    // Every point's place at once (the checks of its numbers are repeated
    // below, where their errors are reported in order).
    let places = match (shape, count_ok) {
        (Some(shape), true) => {
            let points: Vec<Option<Vector2<f64>>> = wire
                .iter()
                .map(|c| {
                    c.point
                        .planar()
                        .and_then(|p| Report::default().pair("", &p))
                })
                .collect();
            match shape::candidate_problems(shape, &points, &holes_pointer, stop) {
                Ok(problems) => problems,
                Err(halt) => {
                    halt.report(report, &pointer);
                    return None;
                }
            }
        }
        _ => Vec::new(),
    };
    let mut first_with_id: HashMap<String, usize> = HashMap::new();
    let mut candidates = Vec::with_capacity(wire.len());
    for (i, candidate) in wire.iter().enumerate() {
        let id = candidate_id(report, &mut first_with_id, candidate, i, &pointer);
        let point_pointer = format!("{pointer}/{i}/point");
        // A point of three numbers was reported as the other form's.
        let point = candidate
            .point
            .planar()
            .and_then(|p| report.pair(&point_pointer, &p));
        if point.is_some() {
            for detail in places.get(i).into_iter().flatten() {
                report.push(&point_pointer, detail.clone());
            }
        }
        candidates.push(match (id, point) {
            (Some(id), Some(point)) => {
                report.built(&format!("{pointer}/{i}"), Candidate::new(id, point))
            }
            _ => None,
        });
    }
    let candidates: Option<Vec<Candidate>> = candidates.into_iter().collect();
    candidates.filter(|_| count_ok)
}

/// The id of listed candidate `i` (at `{pointer}/{i}/id`): as given, or its
/// 1-based position as text; a repeat of an earlier id (`first_with_id`) is
/// reported at the later one.
pub(super) fn candidate_id(
    report: &mut Report,
    first_with_id: &mut HashMap<String, usize>,
    candidate: &WireCandidate,
    i: usize,
    pointer: &str,
) -> Option<String> {
    let id_pointer = format!("{pointer}/{i}/id");
    let id = match &candidate.id {
        Some(given) => id_text(report, &id_pointer, given),
        None => Some((i + 1).to_string()),
    };
    id.and_then(|id| match first_with_id.get(&id) {
        Some(first) => {
            let what = match candidate.id {
                Some(_) => format!("repeats the id {id:?} of {pointer}/{first}"),
                None => format!(
                    "is absent, so it defaults to {id:?}, the candidate's 1-based \
                     position, which repeats the id of {pointer}/{first}"
                ),
            };
            report.push(&id_pointer, format!("{what}; ids must be unique"));
            None
        }
        None => {
            first_with_id.insert(id.clone(), i);
            Some(id)
        }
    })
}

/// The settings, with their defaults (the engine's: [`SettingsSpec::default`]).
fn settings(report: &mut Report, fields: &Fields<'_>, base: &str) -> Option<Settings> {
    let defaults = SettingsSpec::default();
    let common = common_settings(report, fields, base);
    let gravity = match &fields.gravity {
        // Three numbers were reported as the other form's.
        Some(vector) => vector
            .planar()
            .and_then(|pair| report.pair(&format!("{base}/gravity"), &pair)),
        None => Some(defaults.gravity),
    };
    let branches = match fields.branches {
        Some(listed) => branches(report, listed, &format!("{base}/branches")),
        None => Some(defaults.branches),
    };
    let common = common?;
    let spec = SettingsSpec {
        weights: common.weights,
        normalization: common.normalization,
        dexterity: common.dexterity,
        power: common.power,
        length_scale: common.length_scale,
        gravity: gravity?,
        branches: branches?,
        limits: fields.limits.map_or(defaults.limits, |wire| {
            let on = |switch: Option<bool>, default: bool| switch.unwrap_or(default);
            LimitChecks {
                position: on(wire.position, defaults.limits.position),
                velocity: on(wire.velocity, defaults.limits.velocity),
                torque: on(wire.torque, defaults.limits.torque),
            }
        }),
    };
    report.built(base, Settings::new(spec))
}

/// The settings both forms share.
pub(super) struct CommonSettings {
    pub(super) weights: Weights,
    pub(super) normalization: Normalization,
    pub(super) dexterity: Dexterity,
    pub(super) power: Power,
    pub(super) length_scale: f64,
}

/// The settings both forms share, with their defaults (the engine's).
pub(super) fn common_settings(
    report: &mut Report,
    fields: &Fields<'_>,
    base: &str,
) -> Option<CommonSettings> {
    let defaults = SettingsSpec::default();
    let weights = match fields.weights {
        Some(wire) => weights(report, wire, &format!("{base}/weights")),
        None => Some(defaults.weights),
    };
    let normalization = fields
        .normalization
        .map_or(defaults.normalization, Into::into);
    let dexterity = fields.dexterity.map_or(defaults.dexterity, Into::into);
    let power = fields.power.map_or(defaults.power, Into::into);
    let length_scale = match fields.length_scale {
        Some(scale) => report.positive(&format!("{base}/length_scale"), scale),
        None => Some(defaults.length_scale),
    };
    Some(CommonSettings {
        weights: weights?,
        normalization,
        dexterity,
        power,
        length_scale: length_scale?,
    })
}

/// Weights each at least 0, summing to 1.
fn weights(report: &mut Report, wire: &WireWeights, pointer: &str) -> Option<Weights> {
    let c = report.non_negative(&format!("{pointer}/c"), wire.c);
    let d = report.non_negative(&format!("{pointer}/d"), wire.d);
    let r = report.non_negative(&format!("{pointer}/r"), wire.r);
    let (c, d, r) = (c?, d?, r?);
    let sum = c + d + r;
    if (sum - 1.0).abs() > WEIGHT_SUM_TOLERANCE {
        report.push(
            pointer,
            format!(
                "must sum to 1 within {WEIGHT_SUM_TOLERANCE:e} (got c + d + r = {})",
                show(sum)
            ),
        );
        return None;
    }
    report.built(pointer, Weights::new(WeightsSpec { c, d, r }))
}

/// The requested branches, in canonical order.
fn branches(report: &mut Report, listed: &[WireBranch], pointer: &str) -> Option<Vec<Branch>> {
    if listed.is_empty() {
        report.push(pointer, "must list at least one branch");
        return None;
    }
    let mut ok = true;
    let mut seen: Vec<Branch> = Vec::with_capacity(2);
    for (i, wire) in listed.iter().enumerate() {
        let branch = Branch::from(*wire);
        if seen.contains(&branch) {
            report.push(
                &format!("{pointer}/{i}"),
                format!(
                    "repeats {:?}; each branch may be listed once",
                    branch.as_str()
                ),
            );
            ok = false;
        } else {
            seen.push(branch);
        }
    }
    seen.sort();
    ok.then_some(seen)
}
