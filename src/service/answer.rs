//! The answers on the wire (docs/scenario.md): `/v1/evaluate` and `/v1/pairs`
//! bodies, built from the engine's results. The command line prints the
//! same bodies.
//!
//! Every score is dimensionless in `[0, 1]`, unrounded; times are s.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use super::scenario::{
    Pair, Warning, WireBranch, WireDexterity, WireNormalization, WirePower, WireWeights,
};
use graspmap_engine::cooperate::{Row, Sweep};
use graspmap_engine::evaluate::Evaluation;
use graspmap_engine::mag::{ConfigSet, Scores};
use graspmap_engine::model::{Branch, LimitChecks, Settings};
use graspmap_engine::track::{Infeasible, Peaks, Reason};

/// Why a configuration is infeasible.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum WireReason {
    /// The wrist point leaves the arm's reach.
    Unreachable,
    /// `sigma_min(J) / sigma_max(J) < 1e-9`.
    Singular,
    /// A joint angle (wrapped into `(-pi, pi]`) leaves its limits.
    JointLimit,
    /// A joint's rate exceeds its velocity limit.
    VelocityLimit,
    /// A joint's torque exceeds its effort limit.
    TorqueLimit,
}

impl WireReason {
    /// The reason as the wire writes it (`joint_limit`).
    pub fn as_str(self) -> &'static str {
        match self {
            WireReason::Unreachable => "unreachable",
            WireReason::Singular => "singular",
            WireReason::JointLimit => "joint_limit",
            WireReason::VelocityLimit => "velocity_limit",
            WireReason::TorqueLimit => "torque_limit",
        }
    }
}

impl From<Reason> for WireReason {
    fn from(r: Reason) -> Self {
        match r {
            Reason::Unreachable => WireReason::Unreachable,
            Reason::Singular => WireReason::Singular,
            Reason::JointLimit => WireReason::JointLimit,
            Reason::VelocityLimit => WireReason::VelocityLimit,
            Reason::TorqueLimit => WireReason::TorqueLimit,
        }
    }
}

/// The settings an answer was computed with (the documented defaults filled in).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct SettingsOut {
    pub weights: WireWeights,
    pub normalization: WireNormalization,
    pub dexterity: WireDexterity,
    pub power: WirePower,
    /// The length the grasp matrix's offsets are divided by, m.
    pub length_scale: f64,
    /// Gravitational acceleration `[gx, gy]` in the world frame, m/s².
    pub gravity: Pair,
    /// The evaluated branches, positive first.
    pub branches: Vec<WireBranch>,
    /// Which limit checks ran.
    pub limits: LimitsOut,
}

/// Which limit checks ran: all three, defaults filled in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
pub struct LimitsOut {
    /// Whether the joint ranges were checked (`joint_limit`).
    pub position: bool,
    /// Whether the joint rates were checked against the links'
    /// `velocity_limit` (`velocity_limit`).
    pub velocity: bool,
    /// Whether the joint torques were checked against the links'
    /// `torque_limit` (`torque_limit`).
    pub torque: bool,
}

impl From<LimitChecks> for LimitsOut {
    fn from(l: LimitChecks) -> Self {
        Self {
            position: l.position,
            velocity: l.velocity,
            torque: l.torque,
        }
    }
}

impl From<&Settings> for SettingsOut {
    fn from(s: &Settings) -> Self {
        Self {
            weights: WireWeights {
                c: s.weights().c(),
                d: s.weights().d(),
                r: s.weights().r(),
            },
            normalization: s.normalization().into(),
            dexterity: s.dexterity().into(),
            power: s.power().into(),
            length_scale: s.length_scale(),
            gravity: Pair::from(s.gravity()),
            branches: s.branches().iter().map(|&b| b.into()).collect(),
            limits: s.limits().into(),
        }
    }
}

/// One configuration's result: its scores, or why it is infeasible.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(untagged)]
pub enum Outcome {
    Feasible(FeasibleOut),
    Infeasible(InfeasibleOut),
}

/// A feasible configuration's index and its three time-averaged terms
/// (`mag = W1 c + W2 d + W3 r`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct FeasibleOut {
    /// Always `true`.
    pub feasible: bool,
    /// The MAG index, in `[0, 1]`.
    pub mag: f64,
    /// The C-index: mean grasp isotropy, in `[0, 1]`.
    pub c: f64,
    /// The D-index: mean normalised dexterity, in `[0, 1]`.
    pub d: f64,
    /// The R-index: mean `1 - P / P_max`, in `[0, 1]`.
    pub r: f64,
    /// The largest `|thetadot_j| / velocity_limit_j` over the samples and
    /// the joints that have a velocity limit, dimensionless, at least 0 (at
    /// most 1 while the check runs); null when no joint has one.
    pub peak_velocity_ratio: Option<f64>,
    /// The largest `|tau_j| / torque_limit_j` over the samples and the
    /// joints that have a torque limit, dimensionless, at least 0 (at most 1
    /// while the check runs); null when no joint has one.
    pub peak_torque_ratio: Option<f64>,
}

/// An infeasible configuration: why, and when first.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct InfeasibleOut {
    /// Always `false`.
    pub feasible: bool,
    pub reason: WireReason,
    /// The first failing sample's time, s.
    pub at: f64,
}

impl Outcome {
    /// The outcome of a one-arm configuration with its actuator peaks.
    fn of(r: &Result<Scores, Infeasible>, peaks: Peaks) -> Self {
        match r {
            Ok(s) => Self::feasible(s, peaks),
            Err(e) => Self::infeasible(e),
        }
    }

    /// A feasible configuration's scores and actuator peaks.
    pub fn feasible(s: &Scores, peaks: Peaks) -> Self {
        Outcome::Feasible(FeasibleOut {
            feasible: true,
            mag: s.mag,
            c: s.c,
            d: s.d,
            r: s.r,
            peak_velocity_ratio: peaks.velocity,
            peak_torque_ratio: peaks.torque,
        })
    }

    /// An infeasible configuration's reason and time.
    pub fn infeasible(e: &Infeasible) -> Self {
        Outcome::Infeasible(InfeasibleOut {
            feasible: false,
            reason: e.reason.into(),
            at: e.at,
        })
    }
}

/// Per requested branch (an absent key: not requested).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, ToSchema)]
pub struct BranchesOut {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub positive: Option<Outcome>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub negative: Option<Outcome>,
}

/// One candidate's results.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct CandidateOut {
    pub id: String,
    /// The contact point `[x, y]` in the object frame, m.
    pub point: Pair,
    pub branches: BranchesOut,
    /// The feasible branch with the higher `mag` (positive on a tie within
    /// 1e-12); null when none is feasible.
    pub best_branch: Option<WireBranch>,
}

/// The best configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct BestOut {
    pub id: String,
    /// The candidate's contact point `[x, y]` in the object frame, m.
    pub point: Pair,
    pub branch: WireBranch,
    pub mag: f64,
}

/// One branch's summary over the candidates feasible on it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct SummaryOut {
    pub feasible: usize,
    /// Mean `mag`; null when no candidate is feasible.
    pub mean_mag: Option<f64>,
    /// Highest `mag`; null when no candidate is feasible.
    pub best_mag: Option<f64>,
}

/// Per requested branch.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, ToSchema)]
pub struct SummariesOut {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub positive: Option<SummaryOut>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub negative: Option<SummaryOut>,
}

/// The answer of `POST /v1/evaluate` (docs/scenario.md).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct EvaluateResponse {
    /// The evaluated arm's name.
    pub manipulator: String,
    /// Per candidate, in the request's order.
    pub results: Vec<CandidateOut>,
    /// The best feasible configuration; null when none is feasible.
    pub best: Option<BestOut>,
    /// The branch with the higher mean `mag` over the candidates feasible on
    /// every requested branch; null when there is no such candidate.
    pub recommended_branch: Option<WireBranch>,
    pub branch_summary: SummariesOut,
    pub settings: SettingsOut,
    /// With `"pareto": true`: the feasible configurations that no other
    /// beats on all of `c`, `d`, `r` (at least as good on all three and
    /// better on one), `mag` descending.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pareto: Option<Vec<ParetoOut>>,
    /// With `series`: the requested configurations' time series.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub series: Option<Vec<SeriesOut>>,
    /// The request's values that are valid but probably not what was meant,
    /// each at its pointer (docs/scenario.md, *Warnings*); absent when there
    /// are none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<Warning>,
}

/// A configuration on the Pareto front of a one-arm evaluation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct ParetoOut {
    pub id: String,
    /// The candidate's contact point `[x, y]` in the object frame, m.
    pub point: Pair,
    pub branch: WireBranch,
    /// The MAG index, in `[0, 1]`.
    pub mag: f64,
    /// The C-index, in `[0, 1]`.
    pub c: f64,
    /// The D-index, in `[0, 1]`.
    pub d: f64,
    /// The R-index, in `[0, 1]`.
    pub r: f64,
    /// As in the configuration's result: the largest joint rate over its
    /// velocity limit; null when no joint has one.
    pub peak_velocity_ratio: Option<f64>,
    /// As in the configuration's result: the largest joint torque over its
    /// torque limit; null when no joint has one.
    pub peak_torque_ratio: Option<f64>,
}

/// One configuration's time series, one entry per sample (columns).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct SeriesOut {
    pub id: String,
    pub branch: WireBranch,
    /// Whether the configuration follows the whole task; when not, `reason`
    /// and `at` say why and the columns are empty arrays.
    pub feasible: bool,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<WireReason>,
    /// The first failing sample's time, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub at: Option<f64>,
    /// Sample times, s.
    pub t: Vec<f64>,
    /// Joint angles `[q1, q2, q3]` wrapped into `(-pi, pi]`, rad.
    pub q: Vec<[f64; 3]>,
    /// Joint rates, rad/s.
    pub qdot: Vec<[f64; 3]>,
    /// Joint accelerations, rad/s².
    pub qddot: Vec<[f64; 3]>,
    /// Joint torques, N·m.
    pub tau: Vec<[f64; 3]>,
    /// The arm's power `P` (net or absolute, as requested), W.
    pub power: Vec<f64>,
    /// The C term at each sample, in `[0, 1]`.
    pub c: Vec<f64>,
    /// The normalised dexterity `D / D_max` at each sample, in `[0, 1]`.
    pub d: Vec<f64>,
    /// `1 - P / P_max` at each sample, in `[0, 1]`.
    pub r: Vec<f64>,
}

impl SeriesOut {
    /// The series of candidate `id` on `branch`, or why it has none.
    pub fn new(
        id: &str,
        branch: Branch,
        series: Result<Vec<graspmap_engine::mag::SeriesSample>, Infeasible>,
    ) -> Self {
        let mut out = Self {
            id: id.to_owned(),
            branch: branch.into(),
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
        };
        match series {
            Err(e) => {
                out.reason = Some(e.reason.into());
                out.at = Some(e.at);
            }
            Ok(samples) => {
                let v3 = |v: &nalgebra::Vector3<f64>| [v.x, v.y, v.z];
                for s in samples {
                    out.t.push(s.t);
                    out.q.push(v3(&s.state.q));
                    out.qdot.push(v3(&s.state.qdot));
                    out.qddot.push(v3(&s.state.qddot));
                    out.tau.push(v3(&s.state.tau));
                    out.power.push(s.state.power);
                    out.c.push(s.c);
                    out.d.push(s.d);
                    out.r.push(s.r);
                }
            }
        }
        out
    }
}

fn slot<'a, T>(
    positive: &'a mut Option<T>,
    negative: &'a mut Option<T>,
    b: Branch,
) -> &'a mut Option<T> {
    match b {
        Branch::Positive => positive,
        Branch::Negative => negative,
    }
}

/// The actuator peaks of slot `slot`'s arm configuration (candidate,
/// branch) in `set` (none for an infeasible one, which reports no peaks).
pub fn arm_peaks(set: &ConfigSet, slot: usize, cand: usize, branch: Branch) -> Peaks {
    let b = set.branches().iter().position(|x| *x == branch);
    b.and_then(|b| set.arm_terms(slot, cand, b).as_ref().ok())
        .map_or_else(Peaks::default, |t| t.peaks)
}

impl EvaluateResponse {
    /// The answer for arm `arm` of the one-slot set `set`, evaluated as `ev`.
    pub fn new(set: &ConfigSet, arm: usize, ev: &Evaluation) -> Self {
        let scenario = set.scenario();
        let cands = scenario.candidates();
        let results = cands
            .iter()
            .zip(&ev.results)
            .enumerate()
            .map(|(i, (c, r))| {
                let mut br = BranchesOut::default();
                for (b, o) in &r.branches {
                    *slot(&mut br.positive, &mut br.negative, *b) =
                        Some(Outcome::of(o, arm_peaks(set, 0, i, *b)));
                }
                CandidateOut {
                    id: c.id().to_owned(),
                    point: Pair::from(c.point_in_object()),
                    branches: br,
                    best_branch: r.best_branch.map(Into::into),
                }
            })
            .collect();
        let mut summary = SummariesOut::default();
        for s in &ev.branch_summary {
            *slot(&mut summary.positive, &mut summary.negative, s.branch) = Some(SummaryOut {
                feasible: s.feasible,
                mean_mag: s.mean_mag,
                best_mag: s.best_mag,
            });
        }
        Self {
            manipulator: scenario.arms()[arm].name().to_owned(),
            results,
            best: ev.best.map(|b| BestOut {
                id: cands[b.candidate].id().to_owned(),
                point: Pair::from(cands[b.candidate].point_in_object()),
                branch: b.branch.into(),
                mag: b.scores.mag,
            }),
            recommended_branch: ev.recommended_branch.map(Into::into),
            branch_summary: summary,
            settings: scenario.settings().into(),
            pareto: None,
            series: None,
            warnings: Vec::new(),
        }
    }

    /// The answer with the scenario's `warnings` and, when no candidate is
    /// feasible on any branch, one more at `{base}/candidates` saying why.
    pub fn warned(mut self, warnings: &[Warning], base: &str) -> Self {
        self.warnings = warnings.to_vec();
        if self.best.is_none() {
            let reasons = self.results.iter().flat_map(|r| {
                [&r.branches.positive, &r.branches.negative]
                    .into_iter()
                    .flatten()
                    .filter_map(|o| match o {
                        Outcome::Infeasible(i) => Some(i.reason),
                        Outcome::Feasible(_) => None,
                    })
            });
            let warning = no_feasible_candidate(base, &self.manipulator, reasons);
            self.warnings.push(warning);
        }
        self
    }
}

/// The warning at `{base}/candidates` of a one-arm answer in which no
/// candidate is feasible, with the infeasible configurations' reasons.
pub(crate) fn no_feasible_candidate(
    base: &str,
    manipulator: &str,
    reasons: impl Iterator<Item = WireReason>,
) -> Warning {
    Warning {
        pointer: format!("{base}/candidates"),
        detail: format!(
            "has no feasible candidate for arm {manipulator:?} on any evaluated branch \
             (infeasible: {}); see each candidate's reason and time in `results`",
            tally(reasons)
        ),
    }
}

/// The warning at `{base}/candidates` of a ranking in which no configuration
/// of the `evaluated` is feasible, with the infeasible arm configurations'
/// reasons.
pub(crate) fn no_feasible_configuration(
    base: &str,
    arms: &[String],
    evaluated: u64,
    reasons: impl Iterator<Item = WireReason>,
) -> Warning {
    let arms: Vec<String> = arms.iter().map(|a| format!("{a:?}")).collect();
    let reasons = tally(reasons);
    let why = if reasons.is_empty() {
        String::new()
    } else {
        format!(
            " (arm configurations infeasible: {reasons}; see `infeasible` for each one's reason \
             and time)"
        )
    };
    Warning {
        pointer: format!("{base}/candidates"),
        detail: format!(
            "has no feasible configuration of the {evaluated} evaluated for arms {}{why}",
            arms.join(" and "),
        ),
    }
}

/// The infeasible configurations counted by reason, most first (`30
/// unreachable, 2 joint_limit`); empty for none.
pub(crate) fn tally(reasons: impl Iterator<Item = WireReason>) -> String {
    let mut counts: Vec<(WireReason, usize)> = Vec::new();
    for reason in reasons {
        match counts.iter_mut().find(|(r, _)| *r == reason) {
            Some((_, n)) => *n += 1,
            None => counts.push((reason, 1)),
        }
    }
    counts.sort_by_key(|&(_, n)| std::cmp::Reverse(n));
    let words: Vec<String> = counts
        .iter()
        .map(|(reason, n)| format!("{n} {}", reason.as_str()))
        .collect();
    words.join(", ")
}

/// One ranked configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct RankOut {
    /// 1-based position in the ranking.
    pub rank: u64,
    /// Candidate ids, one per arm in the order of `arms`.
    pub ids: Vec<String>,
    /// The candidates' contact points `[x, y]` in the object frame, m, one
    /// per arm in the order of `arms` (the points of `ids`).
    pub points: Vec<Pair>,
    /// Branches, one per arm in the order of `arms`.
    pub branches: Vec<WireBranch>,
    /// The MAG index, in `[0, 1]`.
    pub mag: f64,
    /// The C-index of the grasp, in `[0, 1]`.
    pub c: f64,
    /// The mean over the arms of their D-index, in `[0, 1]`.
    pub d: f64,
    /// The mean over the arms of their R-index, in `[0, 1]`.
    pub r: f64,
    /// Per arm in the order of `arms`: the largest `|thetadot_j| /
    /// velocity_limit_j` of its configuration over the samples and the
    /// joints that have a velocity limit, dimensionless, at least 0 (at most
    /// 1 while the check runs); null for an arm with no such limit.
    pub peak_velocity_ratio: Vec<Option<f64>>,
    /// Per arm in the order of `arms`: the largest `|tau_j| /
    /// torque_limit_j` (the object's share `m/n` of the cooperating arms),
    /// dimensionless, at least 0 (at most 1 while the check runs); null for
    /// an arm with no such limit.
    pub peak_torque_ratio: Vec<Option<f64>>,
}

/// An infeasible arm configuration, listed once.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct InfeasibleArmOut {
    pub arm: String,
    pub id: String,
    pub branch: WireBranch,
    pub reason: WireReason,
    /// The first failing sample's time, s.
    pub at: f64,
}

/// The answer of `POST /v1/pairs` (and of a `pairs` or `cooperate` job).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct RankingResponse {
    /// The cooperating arms, in the order of the ranking's `ids`.
    pub arms: Vec<String>,
    /// Configurations in the set: `k!/(k-n)!` × branch combinations.
    pub evaluated: u64,
    /// Of them, feasible (and so ranked).
    pub feasible: u64,
    /// The best configurations, best first.
    pub ranking: Vec<RankOut>,
    /// Every infeasible arm configuration once.
    pub infeasible: Vec<InfeasibleArmOut>,
    pub settings: SettingsOut,
    /// With `"pareto": true`: the feasible configurations that no other
    /// beats on all of `c`, `d`, `r`, `mag` descending (`rank` is the
    /// position in this list).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pareto: Option<Vec<RankOut>>,
    /// The request's values that are valid but probably not what was meant,
    /// each at its pointer (docs/scenario.md, *Warnings*); absent when there
    /// are none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<Warning>,
}

impl RankingResponse {
    /// The answer from a finished sweep: `rows` in ranking order.
    pub fn new(sweep: &Sweep, arms: &[usize], evaluated: u64, feasible: u64, rows: &[Row]) -> Self {
        let sc = sweep.set().scenario();
        let cands = sc.candidates();
        let names: Vec<String> = arms
            .iter()
            .map(|&a| sc.arms()[a].name().to_owned())
            .collect();
        let ranking = rank_rows(sweep, rows);
        let infeasible = sweep
            .infeasible()
            .into_iter()
            .map(|x| InfeasibleArmOut {
                arm: names[x.slot].clone(),
                id: cands[x.candidate].id().to_owned(),
                branch: x.branch.into(),
                reason: x.why.reason.into(),
                at: x.why.at,
            })
            .collect();
        Self {
            arms: names,
            evaluated,
            feasible,
            ranking,
            infeasible,
            settings: sc.settings().into(),
            pareto: None,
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

    /// The same answer with the Pareto front `front` (in ranking order).
    pub fn with_pareto(self, sweep: &Sweep, front: &[Row]) -> Self {
        Self {
            pareto: Some(rank_rows(sweep, front)),
            ..self
        }
    }
}

/// Rows as the wire's ranking entries, ranked in the order given.
fn rank_rows(sweep: &Sweep, rows: &[Row]) -> Vec<RankOut> {
    let set = sweep.set();
    let cands = set.scenario().candidates();
    rows.iter()
        .enumerate()
        .map(|(i, row)| {
            let (c, b) = sweep.decode(row);
            // A ranked row is feasible, so is each of its arm configurations.
            let peaks: Vec<Peaks> = c
                .iter()
                .zip(&b)
                .enumerate()
                .map(|(slot, (&cand, &branch))| arm_peaks(set, slot, cand, branch))
                .collect();
            RankOut {
                peak_velocity_ratio: peaks.iter().map(|p| p.velocity).collect(),
                peak_torque_ratio: peaks.iter().map(|p| p.torque).collect(),
                rank: i as u64 + 1,
                ids: c.iter().map(|&j| cands[j].id().to_owned()).collect(),
                points: c
                    .iter()
                    .map(|&j| Pair::from(cands[j].point_in_object()))
                    .collect(),
                branches: b.into_iter().map(Into::into).collect(),
                mag: row.scores.mag,
                c: row.scores.c,
                d: row.scores.d,
                r: row.scores.r,
            }
        })
        .collect()
}
