//! The set of configurations evaluated together, its normalisation and the
//! MAG index (docs/model.md §3, eq. 7).
//!
//! A set has `n` arm slots. Each slot's arm configurations (candidate ×
//! branch) are followed along the task once ([`Plan`]); the maxima `D_i,max`
//! and `P_i,max` are taken over the arm configurations that take part in at
//! least one feasible configuration of the set ([`crate::participation`]),
//! and each arm configuration's time-averaged terms are then fixed
//! ([`ConfigSet`]). A configuration's
//! score combines its arms' terms with the grasp's `C`:
//! `mag = W1 c + W2 d + W3 r`, `d = (1/n) Σ_i g(σ) Q_i`, `r = (1/n) Σ_i R_i`,
//! where `g(σ) = 1` (`contact`) or `1 / det(G G^T)^2` (`grasp`).
//!
//! Units: the terms are dimensionless, in `[0, 1]`.

use std::sync::atomic::AtomicBool;

use nalgebra::Vector2;

use super::grasp::{invariants_in_place, GraspInvariants};
use super::model::{Branch, Dexterity, Normalization, Scenario, Weights};
use super::participation::Participation;
use super::track::{follow, ArmConfig, ArmConfigSpec, Infeasible, Peaks, Profile, Track};
use super::trajectory::Sample;

/// With `per_instant`, a maximum below this fraction of the largest maximum
/// over the trajectory counts as zero: rounding leaves about 1e-14 m/s of
/// motion at the end of a rest-to-rest quintic (docs/model.md §3).
pub const PER_INSTANT_ZERO: f64 = 1e-12;

/// A configuration's time-averaged terms and index.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scores {
    /// The index, `W1 c + W2 d + W3 r`.
    pub mag: f64,
    /// The grasp term.
    pub c: f64,
    /// The dexterity term, the mean over the arms.
    pub d: f64,
    /// The power term, the mean over the arms.
    pub r: f64,
}

impl Scores {
    /// The scores of a configuration of `n` arms from `c` and the sums over
    /// its arms of the dexterity (grasp factor included) and power terms:
    /// `d = Σ/n`, `r = Σ/n`, `mag = W1 c + W2 d + W3 r`.
    pub(crate) fn combine(w: Weights, c: f64, d_sum: f64, r_sum: f64, n: f64) -> Self {
        let (d, r) = (d_sum / n, r_sum / n);
        Scores {
            mag: w.c * c + w.d * d + w.r * r,
            c,
            d,
            r,
        }
    }
}

/// The arm configurations of a set, ready to be followed (possibly in
/// parallel, by index).
#[derive(Debug)]
pub struct Plan<'s> {
    scenario: &'s Scenario,
    /// Scenario arm index of each slot.
    arms: Vec<usize>,
    samples: Vec<Sample>,
    weights: Vec<f64>,
}

impl<'s> Plan<'s> {
    /// The set of `scenario` with these arms (scenario indices, distinct,
    /// at least one) in slot order.
    pub fn new(scenario: &'s Scenario, arms: &[usize]) -> Self {
        Self {
            scenario,
            arms: arms.to_vec(),
            samples: scenario.trajectory.all_samples(),
            weights: scenario.trajectory.trapezoid_weights(),
        }
    }

    /// The number of arm configurations: slots × candidates × branches.
    pub fn len(&self) -> usize {
        self.arms.len() * self.scenario.candidates.len() * self.scenario.settings.branches.len()
    }

    /// Whether there is nothing to follow (never, for a valid scenario).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// (slot, candidate, branch index) of arm configuration `index`.
    fn split(&self, index: usize) -> (usize, usize, usize) {
        let nb = self.scenario.settings.branches.len();
        let k = self.scenario.candidates.len();
        (index / (k * nb), (index / nb) % k, index % nb)
    }

    /// The arm configuration `index` as the engine's input.
    pub fn config(&self, index: usize) -> ArmConfig<'s> {
        let (slot, cand, b) = self.split(index);
        let sc = self.scenario;
        ArmConfig::new(ArmConfigSpec {
            arm: &sc.arms[self.arms[slot]],
            p_contact_obj: sc.candidates[cand].point_in_object,
            branch: sc.settings.branches[b],
            object: &sc.object,
            arms_sharing: self.arms.len(),
            gravity: sc.settings.gravity,
            power: sc.settings.power,
            limits: sc.settings.limits,
        })
    }

    /// Follows arm configuration `index` along the task.
    pub fn follow(&self, index: usize) -> Result<Track, Infeasible> {
        let keep = self.scenario.settings.normalization == Normalization::PerInstant;
        follow(&self.config(index), &self.samples, &self.weights, keep)
    }

    /// Follows every arm configuration on this thread.
    pub fn follow_all(&self) -> Vec<Result<Track, Infeasible>> {
        (0..self.len()).map(|i| self.follow(i)).collect()
    }

    /// The samples of the task.
    pub fn samples(&self) -> &[Sample] {
        &self.samples
    }

    /// The number of arm slots `n`.
    pub fn slots(&self) -> usize {
        self.arms.len()
    }

    /// The candidates' offsets divided by the length scale (docs/model.md §2).
    fn offsets(&self) -> Vec<Vector2<f64>> {
        let sc = self.scenario;
        sc.candidates
            .iter()
            .map(|c| c.point_in_object / sc.settings.length_scale)
            .collect()
    }

    /// Which (slot, candidate) pairs take part in a feasible configuration,
    /// and with which grasp factor ([`crate::participation`]), given the
    /// followed arm configurations `tracks` (in plan order).
    pub fn participation(&self, tracks: &[Result<Track, Infeasible>]) -> Participation {
        let sc = self.scenario;
        let nb = sc.settings.branches.len();
        let live = (0..self.slots() * sc.candidates.len())
            .map(|ac| (0..nb).any(|b| tracks[ac * nb + b].is_ok()))
            .collect();
        Participation::new(sc.settings.dexterity, self.slots(), self.offsets(), live)
    }
}

/// One arm configuration's fixed terms after normalisation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmTerms {
    /// `∫ det(J)^2 / D_max` (mean over the task), before the grasp factor `g(σ)`.
    pub dexterity: f64,
    /// `∫ (1 - P / P_max)` (mean over the task).
    pub power: f64,
    /// The actuator peaks (not normalised: they depend on the arm
    /// configuration alone).
    pub peaks: Peaks,
}

/// A set of configurations with its normalisation fixed.
#[derive(Debug)]
pub struct ConfigSet<'s> {
    pub(crate) scenario: &'s Scenario,
    /// The arm configurations and the task's samples.
    pub(crate) plan: Plan<'s>,
    /// Each slot's maxima.
    norms: Vec<SlotNorm>,
    /// Candidate offsets divided by the length scale.
    pub(crate) offsets: Vec<Vector2<f64>>,
    /// `Σ_k w_k`: the trapezoid mean of a constant 1.
    pub(crate) weight_sum: f64,
    /// Per arm configuration (slot, candidate, branch), in [`Plan`] order.
    pub(crate) terms: Vec<Result<ArmTerms, Infeasible>>,
}

impl<'s> ConfigSet<'s> {
    /// Follows every arm configuration on this thread and normalises.
    pub fn new(scenario: &'s Scenario, arms: &[usize]) -> Self {
        let plan = Plan::new(scenario, arms);
        let tracks = plan.follow_all();
        let never = AtomicBool::new(false);
        let factors = plan
            .participation(&tracks)
            .factors(&never)
            .expect("a stop flag that is never raised does not stop");
        Self::from_parts(plan, tracks, factors)
    }

    /// Normalises the followed arm configurations of `plan` (docs/model.md §3):
    /// `tracks` in plan order, `factors` those of
    /// [`Plan::participation`] for every (slot, candidate).
    pub fn from_parts(
        plan: Plan<'s>,
        tracks: Vec<Result<Track, Infeasible>>,
        factors: Vec<Option<f64>>,
    ) -> Self {
        let sc = plan.scenario;
        let n = plan.arms.len();
        let k = sc.candidates.len();
        let nb = sc.settings.branches.len();
        let offsets = plan.offsets();
        let weight_sum: f64 = plan.weights.iter().sum();
        let mut terms = Vec::with_capacity(tracks.len());
        let mut norms = Vec::with_capacity(n);
        for slot in 0..n {
            let range = slot * k * nb..(slot + 1) * k * nb;
            // The arm configurations that take part in a feasible configuration.
            let members: Vec<(&Track, f64)> = range
                .clone()
                .filter_map(|i| Some((tracks[i].as_ref().ok()?, factors[i / nb]?)))
                .collect();
            let norm = SlotNorm::new(sc.settings.normalization, &members, plan.samples.len());
            for track in &tracks[range] {
                terms.push(
                    track
                        .as_ref()
                        .map(|t| norm.terms(t, &plan.weights, weight_sum))
                        .map_err(|e| *e),
                );
            }
            norms.push(norm);
        }
        Self {
            scenario: sc,
            plan,
            norms,
            offsets,
            weight_sum,
            terms,
        }
    }

    /// The scenario.
    pub fn scenario(&self) -> &'s Scenario {
        self.scenario
    }

    /// The number of arm slots `n`.
    pub fn slots(&self) -> usize {
        self.plan.arms.len()
    }

    /// The requested branches, in canonical order.
    pub fn branches(&self) -> &[Branch] {
        &self.scenario.settings.branches
    }

    /// The terms of the arm configuration (slot, candidate, branch index).
    pub fn arm_terms(
        &self,
        slot: usize,
        cand: usize,
        branch: usize,
    ) -> &Result<ArmTerms, Infeasible> {
        let k = self.scenario.candidates.len();
        let nb = self.branches().len();
        &self.terms[(slot * k + cand) * nb + branch]
    }

    /// The terms of every branch of the arm configurations (slot,
    /// candidate), in branch-index order.
    pub(crate) fn branch_terms(&self, slot: usize, cand: usize) -> &[Result<ArmTerms, Infeasible>] {
        let k = self.scenario.candidates.len();
        let nb = self.branches().len();
        let start = (slot * k + cand) * nb;
        &self.terms[start..start + nb]
    }

    /// The grasp invariants of candidates `cands` (one per slot).
    pub fn grasp(&self, cands: &[usize]) -> GraspInvariants {
        self.grasp_with(cands, &mut Vec::with_capacity(cands.len()))
    }

    /// [`ConfigSet::grasp`] with `buffer` for the offsets (a sweep reuses
    /// one for every assignment).
    pub(crate) fn grasp_with(
        &self,
        cands: &[usize],
        buffer: &mut Vec<Vector2<f64>>,
    ) -> GraspInvariants {
        buffer.clear();
        buffer.extend(cands.iter().map(|&c| self.offsets[c]));
        invariants_in_place(buffer)
    }

    /// What every configuration of an assignment takes from its grasp:
    /// the grasp factor and the `C` term.
    pub(crate) fn grasp_terms(&self, grasp: &GraspInvariants) -> GraspTerms {
        GraspTerms {
            factor: grasp_factor(self.scenario.settings.dexterity, grasp.gram_determinant),
            c: grasp.inverse_condition * self.weight_sum,
        }
    }

    /// The scores of the configuration with candidate `cands[i]` and branch
    /// index `branches[i]` for slot `i`, or the first infeasible arm
    /// configuration's failure.
    pub fn score(
        &self,
        cands: &[usize],
        branches: &[usize],
        grasp: &GraspInvariants,
    ) -> Result<Scores, Infeasible> {
        let arms = cands
            .iter()
            .zip(branches)
            .enumerate()
            .map(|(slot, (&c, &b))| self.arm_terms(slot, c, b));
        self.score_terms(&self.grasp_terms(grasp), cands.len(), arms)
    }

    /// [`ConfigSet::score`] of the `n` arm configurations `arms` (in slot
    /// order) of an assignment whose grasp gives `grasp`.
    #[inline]
    pub(crate) fn score_terms<'t>(
        &self,
        grasp: &GraspTerms,
        n: usize,
        arms: impl IntoIterator<Item = &'t Result<ArmTerms, Infeasible>>,
    ) -> Result<Scores, Infeasible> {
        let (mut d, mut r) = (0.0, 0.0);
        for t in arms {
            let t = t.as_ref().map_err(|e| *e)?;
            d += grasp.factor * t.dexterity;
            r += t.power;
        }
        Ok(Scores::combine(
            self.scenario.settings.weights,
            grasp.c,
            d,
            r,
            n as f64,
        ))
    }
}

/// See [`ConfigSet::grasp_terms`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct GraspTerms {
    /// The grasp factor `g` (1 with `dexterity: contact`).
    pub(crate) factor: f64,
    /// The `C` term (`C` times the weights' sum).
    pub(crate) c: f64,
}

/// One sample of a configuration's time series.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeriesSample {
    /// Time, s.
    pub t: f64,
    /// The arm's state (angles, rates, accelerations, torques, power).
    pub state: super::track::SampleState,
    /// The integrand's grasp term at this sample, in `[0, 1]`.
    pub c: f64,
    /// The arm's dexterity term `d_i` at this sample, in `[0, 1]`.
    pub d: f64,
    /// The arm's power term `r_i` at this sample, in `[0, 1]`.
    pub r: f64,
}

impl ConfigSet<'_> {
    /// The time series of the one-arm configuration (candidate, branch
    /// index) of slot 0 of a one-slot set: every sample's state and terms
    /// under this set's normalisation.
    pub fn series(&self, cand: usize, branch: usize) -> Result<Vec<SeriesSample>, Infeasible> {
        let nb = self.branches().len();
        let cfg = self.plan.config(cand * nb + branch);
        let c = self.grasp(&[cand]).inverse_condition;
        let norm = &self.norms[0];
        self.plan
            .samples
            .iter()
            .enumerate()
            .map(|(k, s)| {
                let state = cfg
                    .state(s)
                    .map_err(|reason| Infeasible { reason, at: s.t })?;
                let (dmax, pmax) = norm.maxima_at(k);
                let det2 = state.det_jacobian * state.det_jacobian;
                Ok(SeriesSample {
                    t: s.t,
                    state,
                    c,
                    d: ratio(det2, dmax),
                    r: 1.0 - ratio(state.power, pmax),
                })
            })
            .collect()
    }
}

/// `g(σ)`: the factor by which the `grasp` dexterity mode divides
/// `det(J)^2`, `1 / det(G Gᵀ)²` (1 in the `contact` mode).
pub(crate) fn grasp_factor(mode: Dexterity, gram_determinant: f64) -> f64 {
    match mode {
        Dexterity::Contact => 1.0,
        Dexterity::Grasp => 1.0 / (gram_determinant * gram_determinant),
    }
}

/// A slot's maxima, global or per sample.
#[derive(Debug)]
enum Maxima {
    Global { dex: f64, pow: f64 },
    PerInstant { dex: Vec<f64>, pow: Vec<f64> },
}

/// A slot's normalisation: its maxima `D_max` and `P_max` (docs/model.md §3).
#[derive(Debug)]
pub(crate) struct SlotNorm {
    maxima: Maxima,
}

/// `x / max`, zero when the maximum is zero (docs/model.md §3).
pub(crate) fn ratio(x: f64, max: f64) -> f64 {
    if max > 0.0 {
        x / max
    } else {
        0.0
    }
}

fn series(p: &Profile) -> &[f64] {
    p.series.as_deref().unwrap_or(&[])
}

impl SlotNorm {
    /// Maxima over the taking-part arm configurations (`members`: track and
    /// best grasp factor).
    pub(crate) fn new(mode: Normalization, members: &[(&Track, f64)], samples: usize) -> Self {
        let maxima = match mode {
            Normalization::Global => Maxima::Global {
                dex: members
                    .iter()
                    .map(|(t, g)| t.dexterity.max * g)
                    .fold(0.0, f64::max),
                pow: members.iter().map(|(t, _)| t.power.max).fold(0.0, f64::max),
            },
            Normalization::PerInstant => {
                let mut dex = vec![0.0_f64; samples];
                let mut pow = vec![0.0_f64; samples];
                for (t, g) in members {
                    for (m, v) in dex.iter_mut().zip(series(&t.dexterity)) {
                        *m = m.max(v * g);
                    }
                    for (m, v) in pow.iter_mut().zip(series(&t.power)) {
                        *m = m.max(*v);
                    }
                }
                for m in [&mut dex, &mut pow] {
                    let top = m.iter().copied().fold(0.0, f64::max);
                    for v in m.iter_mut() {
                        if *v < PER_INSTANT_ZERO * top {
                            *v = 0.0;
                        }
                    }
                }
                Maxima::PerInstant { dex, pow }
            }
        };
        Self { maxima }
    }

    /// `(D_max, P_max)` in force at sample `k`.
    pub(crate) fn maxima_at(&self, k: usize) -> (f64, f64) {
        match &self.maxima {
            Maxima::Global { dex, pow } => (*dex, *pow),
            Maxima::PerInstant { dex, pow } => (dex[k], pow[k]),
        }
    }

    /// The fixed terms of an arm configuration followed as `t`, `weights`
    /// the samples' trapezoid weights and `weight_sum` their sum.
    pub(crate) fn terms(&self, t: &Track, weights: &[f64], weight_sum: f64) -> ArmTerms {
        match &self.maxima {
            Maxima::Global { dex, pow } => ArmTerms {
                dexterity: ratio(t.dexterity.mean, *dex),
                power: weight_sum - ratio(t.power.mean, *pow),
                peaks: t.peaks,
            },
            Maxima::PerInstant { dex, pow } => {
                let d = series(&t.dexterity);
                let p = series(&t.power);
                let mut out = ArmTerms {
                    dexterity: 0.0,
                    power: 0.0,
                    peaks: t.peaks,
                };
                for k in 0..weights.len() {
                    out.dexterity += weights[k] * ratio(d[k], dex[k]);
                    out.power += weights[k] * (1.0 - ratio(p[k], pow[k]));
                }
                out
            }
        }
    }
}
