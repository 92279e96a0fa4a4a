//! The answers for a spatial scenario on the wire (docs/scenario.md, "The
//! answers for a spatial scenario"): the bodies of `/v1/evaluate` and
//! `/v1/pairs`, built from the engine's spatial evaluation and sweep.
//!
//! They differ from the planar answers where the forms differ and reuse
//! their parts where they do not: each result lists its IK *solutions*
//! (numbered, labelled, with the representative `q0`) where a planar result
//! maps its two branches, points are 3-D with the contact frame's `rpy`,
//! branch labels are the arm's own (`"+-"`, `"all"`), and the settings
//! carry the spatial ones. A solution's scores or reason are the planar
//! [`Outcome`]; the summaries, reasons and the common settings are the
//! planar types.
//!
//! Units: points m, angles rad, times s; every score is dimensionless in
//! `[0, 1]`, unrounded.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use crate::service::answer::{
    no_feasible_candidate, no_feasible_configuration, FeasibleOut, InfeasibleOut, LimitsOut,
    Outcome, SummaryOut, WireReason,
};
use crate::service::scenario::spatial::{
    SpatialArm, SpatialCandidate, SpatialScenario, SpatialSettings, Triple, WireAngularRates,
};
use crate::service::scenario::{Warning, WireDexterity, WireNormalization, WirePower, WireWeights};
use graspmap_engine::cooperate::Row;
use graspmap_engine::spatial::evaluate::{Best, Evaluation, SolutionResult};
use graspmap_engine::spatial::kinematics::Joints;
use graspmap_engine::spatial::plan::Configuration;
use graspmap_engine::spatial::set::SpatialSeriesSample;
use graspmap_engine::spatial::sweep::SpatialSweep;
use graspmap_engine::spatial::track::{AngularRates, LimitChecks};
use graspmap_engine::track::Infeasible;

impl From<AngularRates> for WireAngularRates {
    fn from(a: AngularRates) -> Self {
        match a {
            AngularRates::Velocity => WireAngularRates::Velocity,
            AngularRates::Euler => WireAngularRates::Euler,
        }
    }
}

/// One arm's own settings, as it was evaluated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct ArmSettingsOut {
    /// The active joints whose signs make a solution's branch label, in
    /// the order given (empty: every solution's branch is `"all"`).
    pub branch_signs: Vec<String>,
    /// The branch labels evaluated, in code-point order; null: every label
    /// that occurs.
    pub branches: Option<Vec<String>>,
}

impl From<&SpatialArm> for ArmSettingsOut {
    fn from(arm: &SpatialArm) -> Self {
        Self {
            branch_signs: arm
                .branch_signs
                .iter()
                .map(|&j| arm.joints[j].clone())
                .collect(),
            branches: arm.branches.clone(),
        }
    }
}

/// The settings a spatial answer was computed with (the documented
/// defaults filled in).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct SpatialSettingsOut {
    pub weights: WireWeights,
    pub normalization: WireNormalization,
    pub dexterity: WireDexterity,
    pub power: WirePower,
    /// The length the grasp matrix's offsets are divided by, m.
    pub length_scale: f64,
    /// Gravitational acceleration `[gx, gy, gz]` in the world frame, m/s².
    pub gravity: Triple,
    /// How the object's angular rates entered `G` and `D`.
    pub angular_rates: WireAngularRates,
    /// Which limit checks ran.
    pub limits: LimitsOut,
    /// The arms of the call, by name: their `branch_signs` and `branches`.
    pub arm_settings: BTreeMap<String, ArmSettingsOut>,
}

impl SpatialSettingsOut {
    /// The settings of `scenario` for its arms `arms`.
    pub fn new(scenario: &SpatialScenario, arms: &[usize]) -> Self {
        let s: &SpatialSettings = &scenario.settings;
        Self {
            weights: WireWeights {
                c: s.weights.c(),
                d: s.weights.d(),
                r: s.weights.r(),
            },
            normalization: s.normalization.into(),
            dexterity: s.dexterity.into(),
            power: s.power.into(),
            length_scale: s.length_scale,
            gravity: Triple(s.gravity.into()),
            angular_rates: s.angular_rates.into(),
            limits: s.limits.into(),
            arm_settings: arms
                .iter()
                .map(|&a| {
                    let arm = &scenario.arms[a];
                    (arm.name.clone(), ArmSettingsOut::from(arm))
                })
                .collect(),
        }
    }
}

/// One IK solution of an arm at a candidate, and how it fares: its scores
/// and actuator peaks, or why it is infeasible. (Two object shapes rather
/// than one object with a flattened choice, so that the OpenAPI document is
/// a `oneOf` of objects, which generated clients can read.)
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(untagged)]
pub enum SolutionOut {
    Feasible(FeasibleSolutionOut),
    Infeasible(InfeasibleSolutionOut),
}

/// Which solution: its number, branch and representative.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct SolutionLabel {
    /// Its number in the full (lexicographic) order of the candidate's
    /// solutions, from 0; the solutions listed are those on the requested
    /// branches, so numbers may be missing.
    pub solution: usize,
    /// Its branch label (the signs of its `branch_signs` joints, or `"all"`).
    pub branch: String,
    /// Its representative at t0: the active joints' values in chain order
    /// (`joints`), rad (m for a prismatic joint).
    pub q0: Vec<f64>,
}

/// A feasible solution: which, and its scores and actuator peaks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct FeasibleSolutionOut {
    #[serde(flatten)]
    pub label: SolutionLabel,
    #[serde(flatten)]
    pub scores: FeasibleOut,
}

/// An infeasible solution: which, and why (the reason and its time).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct InfeasibleSolutionOut {
    #[serde(flatten)]
    pub label: SolutionLabel,
    #[serde(flatten)]
    pub why: InfeasibleOut,
}

impl From<&SolutionResult> for SolutionOut {
    fn from(s: &SolutionResult) -> Self {
        let label = SolutionLabel {
            solution: s.number,
            branch: s.branch.clone(),
            q0: s.q0.iter().copied().collect(),
        };
        let outcome = match &s.outcome {
            Ok(scored) => Outcome::feasible(&scored.scores, scored.peaks),
            Err(why) => Outcome::infeasible(why),
        };
        match outcome {
            Outcome::Feasible(scores) => Self::Feasible(FeasibleSolutionOut { label, scores }),
            Outcome::Infeasible(why) => Self::Infeasible(InfeasibleSolutionOut { label, why }),
        }
    }
}

/// One candidate's results for one spatial arm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct SpatialCandidateOut {
    pub id: String,
    /// The contact point `[x, y, z]` in the object frame, m.
    pub point: Triple,
    /// The contact frame's `[roll, pitch, yaw]` in the object frame, rad
    /// (as given, or extracted ZYX for a generated candidate).
    pub rpy: Triple,
    /// The solutions on the requested branches, in number order; empty
    /// when the pose has no (non-singular) solution at t0 (then `reason`
    /// and `at` say why) or all its solutions lie on other branches.
    pub solutions: Vec<SolutionOut>,
    /// The feasible solution with the highest `mag` (the lower number on a
    /// tie within 1e-12); null when none is feasible.
    pub best_solution: Option<usize>,
    /// The feasible branch with the highest `mag` (the label first in
    /// code-point order on a tie); null when none is feasible.
    pub best_branch: Option<String>,
    /// Only when no solution is listed at t0: `unreachable` or `singular`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<WireReason>,
    /// Only with `reason`: t0, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub at: Option<f64>,
}

/// The best configuration of a spatial evaluation: a candidate and one of
/// its solutions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct SpatialBestOut {
    pub id: String,
    /// The candidate's contact point `[x, y, z]` in the object frame, m.
    pub point: Triple,
    /// The solution's number.
    pub solution: usize,
    /// The solution's branch label.
    pub branch: String,
    /// The MAG index, in `[0, 1]`.
    pub mag: f64,
}

/// A configuration on the Pareto front of a spatial one-arm evaluation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct SpatialParetoOut {
    pub id: String,
    /// The candidate's contact point `[x, y, z]` in the object frame, m.
    pub point: Triple,
    /// The solution's number.
    pub solution: usize,
    /// The solution's branch label.
    pub branch: String,
    /// The MAG index, in `[0, 1]`.
    pub mag: f64,
    /// The C-index, in `[0, 1]`.
    pub c: f64,
    /// The D-index, in `[0, 1]`.
    pub d: f64,
    /// The R-index, in `[0, 1]`.
    pub r: f64,
    /// As in the solution's result: the largest joint rate over its
    /// velocity limit; null when no active joint has one.
    pub peak_velocity_ratio: Option<f64>,
    /// As in the solution's result: the largest joint torque over its
    /// torque limit; null when no active joint has one.
    pub peak_torque_ratio: Option<f64>,
}

/// The answer of `POST /v1/evaluate` for a spatial scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct SpatialEvaluateResponse {
    /// The evaluated arm's name.
    pub manipulator: String,
    /// The arm's active joints in chain order: the order of every `q0`.
    pub joints: Vec<String>,
    /// Per candidate, in the request's (or the generator's) order.
    pub results: Vec<SpatialCandidateOut>,
    /// The best feasible configuration (the earlier candidate, then the
    /// lower solution number, on a tie within 1e-12); null when none is.
    pub best: Option<SpatialBestOut>,
    /// The branch with the highest mean `mag` over the candidates feasible
    /// on every summarised branch; null when there is no such candidate.
    pub recommended_branch: Option<String>,
    /// Per branch label (the requested ones, or every label that occurs),
    /// in code-point order: the candidates feasible on it, each with the
    /// best `mag` of its solutions there.
    pub branch_summary: BTreeMap<String, SummaryOut>,
    pub settings: SpatialSettingsOut,
    /// With `"pareto": true`: the feasible configurations that no other
    /// beats on all of `c`, `d`, `r`, `mag` descending.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pareto: Option<Vec<SpatialParetoOut>>,
    /// With `series`: the requested solutions' time series, in the order
    /// asked.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub series: Option<Vec<SpatialSeriesOut>>,
    /// The request's values that are valid but probably not what was meant,
    /// each at its pointer (docs/scenario.md, *Warnings*); absent when there
    /// are none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<Warning>,
}

/// The limits a spatial time series is checked against, per active joint
/// in the answer's `joints` order: the URDF's, each null where the joint
/// has none or its check is switched off (`settings.limits`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct SeriesLimitsOut {
    /// `[lower, upper]` of each joint's value (rad, m for a prismatic
    /// joint; a tracked value fails beyond either by more than 1e-9); null
    /// for a continuous joint.
    pub position: Vec<Option<[f64; 2]>>,
    /// Each joint's largest `|qdot_j|`, rad/s (m/s).
    pub velocity: Vec<Option<f64>>,
    /// Each joint's largest `|tau_j|`, N·m (N), the object's share
    /// included.
    pub torque: Vec<Option<f64>>,
}

impl SeriesLimitsOut {
    /// The limits of `arm`'s active joints under the checks `checks`.
    pub fn new(arm: &SpatialArm, checks: LimitChecks) -> Self {
        let joints = arm.chain.joints();
        let on = |check: bool, v: Option<f64>| v.filter(|_| check);
        Self {
            position: joints
                .iter()
                .map(|j| j.motion.bounds().filter(|_| checks.position))
                .map(|b| b.map(|(lo, hi)| [lo, hi]))
                .collect(),
            velocity: joints
                .iter()
                .map(|j| on(checks.velocity, j.velocity_limit))
                .collect(),
            torque: joints
                .iter()
                .map(|j| on(checks.torque, j.torque_limit))
                .collect(),
        }
    }
}

/// One IK solution's time series along the task, one entry per sample in
/// each column (the joint columns per sample an array over the active
/// joints, in `joints` order); an infeasible solution has `reason` and
/// `at` and empty columns, as a planar series does.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct SpatialSeriesOut {
    pub id: String,
    /// The solution's number in the full order of the candidate's solutions.
    pub solution: usize,
    /// The solution's branch label.
    pub branch: String,
    /// Whether the solution follows the whole task; when not, `reason` and
    /// `at` say why and the columns are empty.
    pub feasible: bool,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<WireReason>,
    /// The first failing sample's time, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub at: Option<f64>,
    /// Sample times, s.
    pub t: Vec<f64>,
    /// The joints as the tracking follows them (the values the limit check
    /// sees, not wrapped), rad (m for a prismatic joint).
    pub q: Vec<Vec<f64>>,
    /// Joint rates `J⁻¹ V_c`, rad/s (m/s).
    pub qdot: Vec<Vec<f64>>,
    /// Joint accelerations `J⁻¹ (A_c − J̇ q̇)`, rad/s² (m/s²).
    pub qddot: Vec<Vec<f64>>,
    /// Joint torques (forces) by inverse dynamics with the object's share,
    /// N·m (N).
    pub tau: Vec<Vec<f64>>,
    /// The arm's power `P` (net or absolute, as requested), W.
    pub power: Vec<f64>,
    /// The grasp's `C` at each sample, in `[0, 1]`.
    pub c: Vec<f64>,
    /// The normalised dexterity `D / D_max` at each sample, in `[0, 1]`.
    pub d: Vec<f64>,
    /// `1 − P / P_max` at each sample, in `[0, 1]`.
    pub r: Vec<f64>,
    /// The limits the checks compare the columns with.
    pub limits: SeriesLimitsOut,
}

impl SpatialSeriesOut {
    /// The series of the listed solution `conf` of candidate `id`, or why
    /// it has none; `limits` those of its arm.
    pub fn new(
        id: &str,
        conf: &Configuration,
        series: Result<Vec<SpatialSeriesSample>, Infeasible>,
        limits: SeriesLimitsOut,
    ) -> Self {
        let mut out = Self {
            id: id.to_owned(),
            solution: conf.number,
            branch: conf.solution.branch.clone(),
            feasible: series.is_ok(),
            reason: None,
            at: None,
            t: vec![],
            q: vec![],
            qdot: vec![],
            qddot: vec![],
            tau: vec![],
            power: vec![],
            c: vec![],
            d: vec![],
            r: vec![],
            limits,
        };
        match series {
            Err(e) => {
                out.reason = Some(e.reason.into());
                out.at = Some(e.at);
            }
            Ok(samples) => {
                let list = |v: &Joints| v.iter().copied().collect::<Vec<f64>>();
                for s in samples {
                    out.t.push(s.t);
                    out.q.push(list(&s.state.q));
                    out.qdot.push(list(&s.state.qdot));
                    out.qddot.push(list(&s.state.qddot));
                    out.tau.push(list(&s.state.tau));
                    out.power.push(s.power);
                    out.c.push(s.c);
                    out.d.push(s.d);
                    out.r.push(s.r);
                }
            }
        }
        out
    }
}

/// A candidate's id, point and frame as the answers echo them.
fn echo(c: &SpatialCandidate) -> (String, Triple) {
    (c.id.clone(), Triple(c.point.into()))
}

impl SpatialEvaluateResponse {
    /// The answer for arm `arm` of `scenario`, evaluated as `ev`; with the
    /// Pareto front when `pareto` is set.
    pub fn new(scenario: &SpatialScenario, arm: usize, ev: &Evaluation, pareto: bool) -> Self {
        let cands = &scenario.candidates;
        let results = cands
            .iter()
            .zip(&ev.results)
            .map(|(c, r)| {
                let (id, point) = echo(c);
                SpatialCandidateOut {
                    id,
                    point,
                    rpy: Triple(c.rpy.into()),
                    solutions: r.solutions.iter().map(SolutionOut::from).collect(),
                    best_solution: r.best_solution,
                    best_branch: r.best_branch.clone(),
                    reason: r.unlisted.map(|w| w.reason.into()),
                    at: r.unlisted.map(|w| w.at),
                }
            })
            .collect();
        let best = |b: &Best| {
            let (id, point) = echo(&cands[b.candidate]);
            (id, point, b.solution, b.branch.clone())
        };
        Self {
            manipulator: scenario.arms[arm].name.clone(),
            joints: scenario.arms[arm].joints.clone(),
            results,
            best: ev.best.as_ref().map(|b| {
                let (id, point, solution, branch) = best(b);
                SpatialBestOut {
                    id,
                    point,
                    solution,
                    branch,
                    mag: b.scores.mag,
                }
            }),
            recommended_branch: ev.recommended_branch.clone(),
            branch_summary: ev
                .branch_summary
                .iter()
                .map(|s| {
                    let out = SummaryOut {
                        feasible: s.feasible,
                        mean_mag: s.mean_mag,
                        best_mag: s.best_mag,
                    };
                    (s.branch.clone(), out)
                })
                .collect(),
            settings: SpatialSettingsOut::new(scenario, &[arm]),
            pareto: pareto.then(|| {
                ev.pareto
                    .iter()
                    .map(|b| {
                        let (id, point, solution, branch) = best(b);
                        let peaks = ev.results[b.candidate]
                            .solutions
                            .iter()
                            .find(|s| s.number == solution)
                            .and_then(|s| s.outcome.as_ref().ok())
                            .map(|s| s.peaks)
                            .unwrap_or_default();
                        SpatialParetoOut {
                            id,
                            point,
                            solution,
                            branch,
                            mag: b.scores.mag,
                            c: b.scores.c,
                            d: b.scores.d,
                            r: b.scores.r,
                            peak_velocity_ratio: peaks.velocity,
                            peak_torque_ratio: peaks.torque,
                        }
                    })
                    .collect()
            }),
            series: None,
            warnings: Vec::new(),
        }
    }

    /// The solutions listed over all candidates: the configurations the
    /// answer scored (the IK's actual count, not the bound checked before).
    pub fn solutions(&self) -> u64 {
        self.results.iter().map(|r| r.solutions.len() as u64).sum()
    }

    /// The answer with the scenario's `warnings` and, when no solution of
    /// any candidate is feasible, one more at `{base}/candidates` saying why.
    pub fn warned(mut self, warnings: &[Warning], base: &str) -> Self {
        self.warnings = warnings.to_vec();
        if self.best.is_none() {
            let reasons = self.results.iter().flat_map(|r| {
                let listed = r.solutions.iter().filter_map(|s| match s {
                    SolutionOut::Infeasible(i) => Some(i.why.reason),
                    SolutionOut::Feasible(_) => None,
                });
                r.reason.into_iter().chain(listed)
            });
            let warning = no_feasible_candidate(base, &self.manipulator, reasons);
            self.warnings.push(warning);
        }
        self
    }
}

/// One ranked spatial configuration: a candidate and a solution per arm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct SpatialRankOut {
    /// 1-based position in the ranking.
    pub rank: u64,
    /// Candidate ids, one per arm in the order of `arms`.
    pub ids: Vec<String>,
    /// The candidates' contact points `[x, y, z]` in the object frame, m,
    /// one per arm in the order of `arms`.
    pub points: Vec<Triple>,
    /// Each arm's solution number at its candidate, in the order of `arms`.
    pub solutions: Vec<usize>,
    /// Those solutions' branch labels, in the order of `arms`.
    pub branches: Vec<String>,
    /// The MAG index, in `[0, 1]`.
    pub mag: f64,
    /// The C-index of the grasp, in `[0, 1]`.
    pub c: f64,
    /// The mean over the arms of their D-index, in `[0, 1]`.
    pub d: f64,
    /// The mean over the arms of their R-index, in `[0, 1]`.
    pub r: f64,
    /// Per arm in the order of `arms`: the largest `|qdot_j| /
    /// velocity_limit_j` over the samples and the active joints that have a
    /// velocity limit, dimensionless; null for an arm with no such limit.
    pub peak_velocity_ratio: Vec<Option<f64>>,
    /// Per arm in the order of `arms`: the largest `|tau_j| /
    /// torque_limit_j` (with the object's share `m/n`), dimensionless; null
    /// for an arm with no such limit.
    pub peak_torque_ratio: Vec<Option<f64>>,
}

/// An infeasible spatial arm configuration, listed once; `solution` and
/// `branch` are null for a candidate with no listed solution at t0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct SpatialInfeasibleOut {
    pub arm: String,
    pub id: String,
    /// The solution's number; null when the candidate has none at t0.
    pub solution: Option<usize>,
    /// The solution's branch label; null when the candidate has none at t0.
    pub branch: Option<String>,
    pub reason: WireReason,
    /// The first failing sample's time, s.
    pub at: f64,
}

/// The answer of `POST /v1/pairs` (and of a `pairs` or `cooperate` job)
/// for a spatial scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct SpatialRankingResponse {
    /// The cooperating arms, in the order of the ranking's `ids`.
    pub arms: Vec<String>,
    /// Configurations in the set: over the assignments of distinct
    /// candidates to the arms, the product of the arms' listed solutions.
    pub evaluated: u64,
    /// Of them, feasible (and so ranked).
    pub feasible: u64,
    /// The best configurations, best first (`mag` descending; ties within
    /// 1e-12 by candidate indices, then solution numbers, arm A's first).
    pub ranking: Vec<SpatialRankOut>,
    /// Every infeasible arm configuration once: arm by arm, candidate by
    /// candidate, solution by solution.
    pub infeasible: Vec<SpatialInfeasibleOut>,
    pub settings: SpatialSettingsOut,
    /// With `"pareto": true`: the feasible configurations that no other
    /// beats on all of `c`, `d`, `r`, `mag` descending (`rank` is the
    /// position in this list).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pareto: Option<Vec<SpatialRankOut>>,
    /// The request's values that are valid but probably not what was meant,
    /// each at its pointer (docs/scenario.md, *Warnings*); absent when there
    /// are none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<Warning>,
}

impl SpatialRankingResponse {
    /// The answer from a finished sweep of the arms `arms` of `scenario`:
    /// `rows` and `front` in ranking order.
    pub fn new(
        scenario: &SpatialScenario,
        arms: &[usize],
        sweep: &SpatialSweep,
        counts: (u64, u64),
        rows: &[Row],
        front: Option<&[Row]>,
    ) -> Self {
        let set = sweep.set();
        let names: Vec<String> = arms
            .iter()
            .map(|&a| scenario.arms[a].name.clone())
            .collect();
        let infeasible = sweep
            .infeasible()
            .into_iter()
            .map(|x| {
                let listed = x.position.map(|p| &set.listed(x.slot, x.candidate)[p]);
                SpatialInfeasibleOut {
                    arm: names[x.slot].clone(),
                    id: scenario.candidates[x.candidate].id.clone(),
                    solution: listed.map(|c| c.number),
                    branch: listed.map(|c| c.solution.branch.clone()),
                    reason: x.why.reason.into(),
                    at: x.why.at,
                }
            })
            .collect();
        Self {
            arms: names,
            evaluated: counts.0,
            feasible: counts.1,
            ranking: rank_rows(scenario, sweep, rows),
            infeasible,
            settings: SpatialSettingsOut::new(scenario, arms),
            pareto: front.map(|front| rank_rows(scenario, sweep, front)),
            warnings: Vec::new(),
        }
    }

    /// The answer with the scenario's `warnings` and, when no configuration
    /// is feasible, one more at `{base}/candidates` saying why.
    pub fn warned(mut self, warnings: &[Warning], base: &str) -> Self {
        self.warnings = warnings.to_vec();
        if self.feasible == 0 {
            let reasons = self.infeasible.iter().map(|x| x.reason);
            let warning = no_feasible_configuration(base, &self.arms, self.evaluated, reasons);
            self.warnings.push(warning);
        }
        self
    }
}

/// Rows as the wire's ranking entries, ranked in the order given.
fn rank_rows(
    scenario: &SpatialScenario,
    sweep: &SpatialSweep,
    rows: &[Row],
) -> Vec<SpatialRankOut> {
    let set = sweep.set();
    rows.iter()
        .enumerate()
        .map(|(i, row)| {
            let picks = sweep.decode(row);
            let mut out = SpatialRankOut {
                rank: i as u64 + 1,
                ids: Vec::with_capacity(picks.len()),
                points: Vec::with_capacity(picks.len()),
                solutions: Vec::with_capacity(picks.len()),
                branches: Vec::with_capacity(picks.len()),
                mag: row.scores.mag,
                c: row.scores.c,
                d: row.scores.d,
                r: row.scores.r,
                peak_velocity_ratio: Vec::with_capacity(picks.len()),
                peak_torque_ratio: Vec::with_capacity(picks.len()),
            };
            for (slot, pick) in picks.iter().enumerate() {
                let (id, point) = echo(&scenario.candidates[pick.candidate]);
                let conf = &set.listed(slot, pick.candidate)[pick.position];
                // A ranked row is feasible, so is each of its arm configurations.
                let peaks = set
                    .peaks(slot, pick.candidate, pick.position)
                    .unwrap_or_default();
                out.ids.push(id);
                out.points.push(point);
                out.solutions.push(conf.number);
                out.branches.push(conf.solution.branch.clone());
                out.peak_velocity_ratio.push(peaks.velocity);
                out.peak_torque_ratio.push(peaks.torque);
            }
            out
        })
        .collect()
}
