//! A spatial set of configurations, its normalisation and the index: the model
//! §3 with *solutions* where the plane has branches.
//!
//! Each arm slot at each candidate lists its IK solutions at t0 on the
//! requested branches ([`super::plan`]), each followed along the task once
//! with the share `m/n`. A *configuration* is an assignment of distinct
//! candidates to the slots and one listed solution per slot. The maxima
//! `D_i,max` and `P_i,max` are taken over the arm configurations (candidate,
//! solution) that take part in at least one feasible configuration: (s, c)
//! takes part when the matching argument of [`crate::participation`] finds a
//! feasible assignment through it, with `live(s, c)` = "feasible on some
//! listed solution" (the argument does not care how many solutions make a
//! pair live). In the `grasp` mode each takes part with its largest factor
//! `1/d*²`, `d*` the least `det(G Gᵀ)` over those assignments, found by the
//! same search in three dimensions (the centroidal-inertia bound proved
//! there). A configuration's score is
//! `mag = W1 c + W2 d + W3 r`, `d = (1/n) Σ_i g(σ) Q_i`, `r = (1/n) Σ_i R_i`,
//! with `Q_i`, `R_i` the arm configurations' fixed terms after normalisation
//! ([`crate::mag::ArmTerms`]) and `g(σ) = 1` (`contact`) or `1/det(G Gᵀ)²`
//! (`grasp`; `det(G Gᵀ)` is rotation invariant, so constant along the task).
//!
//! **The angular-rate readings.** With `velocity` (the default) `C` is
//! constant along the task and `c = C Σ_k w_k`, as in the plane. With
//! `euler` the grasp matrix is `diag(I3, (R S_obj)ᵀ) G`, whose singular
//! values are those of `diag(I3, S_objᵀ) G_obj`: `C` varies with roll and
//! pitch, so `c = Σ_k w_k C(t_k)` (the trapezoid rule), taken once per
//! distinct (roll, pitch) among the samples. The Euler reading's factor
//! `1/cos² pitch` of `D` is a per-sample factor of every configuration, so
//! it is already in each track's `D` ([`super::track`]), and a sample with
//! `|cos pitch| < 1e-6` makes every configuration singular there. (That
//! `det(G Gᵀ)` in `D_i = det(J_i)²/(det(G Gᵀ)² cos² pitch)` is the velocity
//! reading's follows from `(G_e G_eᵀ)⁻¹ G_e,i = D⁻ᵀ (G Gᵀ)⁻¹ G_i` with
//! `G_e = D G`, `det D = cos pitch`.)
//!
//! **Why a set of its own.** The planar [`crate::mag::ConfigSet`] has the
//! same number of branches at every (slot, candidate) and a closed-form `C`,
//! and its sweep's inner loop is a fixed product of branch combinations that
//! is to be vectorised; a spatial (slot, candidate) lists 0 to 16 solutions,
//! `C` needs a 6 × 6 eigen-decomposition (and a trapezoid sum in the Euler
//! reading), and the answers carry solution numbers, labels and actuator
//! peaks. A set generic over "arm configuration sources" would put the
//! variable counts and their indirection into the planar hot loop. So the
//! spatial set stands beside the planar one and shares what is the same:
//! the normalisation (`mag::SlotNorm`), the score's combination
//! ([`Scores`]), the participation and its search
//! ([`crate::participation::Participation`] in `D = 3`), the assignment
//! numbering, the top-K lists with their tie rule and the Pareto fronts
//! ([`crate::cooperate::Partial`]).
//!
//! Units: the terms are dimensionless, in `[0, 1]`; offsets enter `G`
//! divided by the length scale.

use nalgebra::Vector3;

use super::grasp::{euler_gram, gram, gram_determinant, inverse_condition};
use super::plan::{ArmCandidate, Configuration, SetSpec};
use super::track::{follow, AngularRates, SampleState};
use crate::mag::{grasp_factor, ratio, ArmTerms, Scores, SlotNorm};
use crate::participation::Participation;
use crate::track::{Infeasible, Peaks, Track};

/// What an assignment of candidates contributes to its configurations'
/// scores, whatever their solutions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GraspTerms {
    /// `c`: the trapezoid mean of `C` over the task (dimensionless).
    pub c: f64,
    /// `g(σ)`: 1, or `1/det(G Gᵀ)²` in the `grasp` mode.
    pub factor: f64,
}

/// One (slot, candidate) of the set: its listed solutions and their terms.
#[derive(Debug)]
struct Cell {
    candidate: ArmCandidate,
    /// Per listed solution, in listed order.
    terms: Vec<Result<ArmTerms, Infeasible>>,
    /// The positions (in listed order) of the feasible ones.
    feasible: Vec<usize>,
}

/// How `C` is averaged over the task.
#[derive(Debug)]
enum Attitudes {
    /// `C` is constant: `c = C Σ_k w_k`.
    Velocity,
    /// Each distinct (roll, pitch) of the samples with its weight sum.
    Euler(Vec<(f64, Vector3<f64>)>),
}

/// A spatial set of configurations with its normalisation fixed.
#[derive(Debug)]
pub struct SpatialSet<'a> {
    spec: SetSpec<'a>,
    /// `[slot * k + candidate]`.
    cells: Vec<Cell>,
    /// Each slot's maxima.
    norms: Vec<SlotNorm>,
    /// The candidates' positions in the object frame divided by the length
    /// scale.
    offsets: Vec<Vector3<f64>>,
    attitudes: Attitudes,
    /// `Σ_k w_k`: the trapezoid mean of a constant 1.
    weight_sum: f64,
}

fn listed(candidate: &ArmCandidate) -> &[Configuration] {
    match candidate {
        ArmCandidate::Listed(v) => v,
        ArmCandidate::None(_) => &[],
    }
}

fn track(c: &Configuration) -> Option<&Track> {
    c.outcome.as_ref().ok()
}

impl<'a> SpatialSet<'a> {
    /// Prepares the set on the current rayon pool (every IK solution,
    /// followed; the participation) and normalises. [`crate::compute::Pool`]
    /// does the same on its own threads, with a stop flag and progress.
    pub fn new(spec: SetSpec<'a>) -> Self {
        let never = std::sync::atomic::AtomicBool::new(false);
        let cells = super::plan::prepare(&spec, &never, &|| ()).expect("a stop flag never raised");
        let factors = Self::participation(&spec, &cells)
            .factors(&never)
            .expect("a stop flag never raised");
        Self::from_parts(spec, cells, factors)
    }

    /// The offsets of `spec`'s candidates divided by its length scale.
    fn offsets_of(spec: &SetSpec) -> Vec<Vector3<f64>> {
        spec.candidates
            .iter()
            .map(|c| c.translation.vector / spec.length_scale)
            .collect()
    }

    /// Which (slot, candidate) pairs of the prepared `cells` (as
    /// [`super::plan::prepare`] returns them) take part in a feasible
    /// configuration, and with which grasp factor.
    pub fn participation(spec: &SetSpec, cells: &[Vec<ArmCandidate>]) -> Participation<3> {
        let live = cells
            .iter()
            .flatten()
            .map(|c| listed(c).iter().any(|s| s.outcome.is_ok()))
            .collect();
        Participation::new(spec.dexterity, cells.len(), Self::offsets_of(spec), live)
    }

    /// Normalises the prepared `cells` (`[slot][candidate]`) with `factors`,
    /// those of [`SpatialSet::participation`] for every (slot, candidate)
    /// (`slot * k + candidate`).
    pub fn from_parts(
        spec: SetSpec<'a>,
        cells: Vec<Vec<ArmCandidate>>,
        factors: Vec<Option<f64>>,
    ) -> Self {
        let k = spec.candidates.len();
        let samples = spec.trajectory.all_samples();
        let weights = spec.trajectory.trapezoid_weights();
        let weight_sum: f64 = weights.iter().sum();
        let mut out = Vec::with_capacity(cells.len() * k);
        let mut norms = Vec::with_capacity(cells.len());
        for (slot, row) in cells.into_iter().enumerate() {
            // The arm configurations that take part, with their best factor.
            let members: Vec<(&Track, f64)> = row
                .iter()
                .enumerate()
                .filter_map(|(c, cell)| Some((cell, factors[slot * k + c]?)))
                .flat_map(|(cell, f)| {
                    listed(cell)
                        .iter()
                        .filter_map(move |s| Some((track(s)?, f)))
                })
                .collect();
            let norm = SlotNorm::new(spec.normalization, &members, samples.len());
            for candidate in row {
                let terms: Vec<Result<ArmTerms, Infeasible>> = listed(&candidate)
                    .iter()
                    .map(|s| match &s.outcome {
                        Ok(t) => Ok(norm.terms(t, &weights, weight_sum)),
                        Err(e) => Err(*e),
                    })
                    .collect();
                let feasible = (0..terms.len()).filter(|&p| terms[p].is_ok()).collect();
                out.push(Cell {
                    candidate,
                    terms,
                    feasible,
                });
            }
            norms.push(norm);
        }
        let attitudes = match spec.angular_rates {
            AngularRates::Velocity => Attitudes::Velocity,
            AngularRates::Euler => {
                let mut groups: Vec<(f64, Vector3<f64>)> = Vec::new();
                for (s, w) in samples.iter().zip(&weights) {
                    let same = |eta: &Vector3<f64>| {
                        eta.x.to_bits() == s.eta.x.to_bits() && eta.y.to_bits() == s.eta.y.to_bits()
                    };
                    match groups.iter_mut().find(|(_, eta)| same(eta)) {
                        Some(group) => group.0 += w,
                        None => groups.push((*w, Vector3::new(s.eta.x, s.eta.y, 0.0))),
                    }
                }
                Attitudes::Euler(groups)
            }
        };
        Self {
            offsets: Self::offsets_of(&spec),
            spec,
            cells: out,
            norms,
            attitudes,
            weight_sum,
        }
    }

    /// The set's specification.
    pub fn spec(&self) -> &SetSpec<'a> {
        &self.spec
    }

    /// The number of arm slots `n`.
    pub fn slots(&self) -> usize {
        self.spec.arms.len()
    }

    /// The number of candidates `k`.
    pub fn candidates(&self) -> usize {
        self.spec.candidates.len()
    }

    fn cell(&self, slot: usize, cand: usize) -> &Cell {
        &self.cells[slot * self.candidates() + cand]
    }

    /// The solutions listed for arm slot `slot` at candidate `cand` (on the
    /// requested branches, in number order), each with its outcome along
    /// the task; a solution's *position* below is its index here.
    pub fn listed(&self, slot: usize, cand: usize) -> &[Configuration] {
        listed(&self.cell(slot, cand).candidate)
    }

    /// Why slot `slot` lists no solution at candidate `cand` (`unreachable`
    /// or `singular` at t0), or `None` when it has solutions (possibly all
    /// on unrequested branches).
    pub fn unlisted(&self, slot: usize, cand: usize) -> Option<Infeasible> {
        match self.cell(slot, cand).candidate {
            ArmCandidate::None(why) => Some(why),
            ArmCandidate::Listed(_) => None,
        }
    }

    /// The fixed terms of the listed solution at `position`, or why it is
    /// infeasible.
    pub fn terms(
        &self,
        slot: usize,
        cand: usize,
        position: usize,
    ) -> &Result<ArmTerms, Infeasible> {
        &self.cell(slot, cand).terms[position]
    }

    /// The positions of the feasible listed solutions of (slot, candidate).
    pub(crate) fn feasible(&self, slot: usize, cand: usize) -> &[usize] {
        &self.cell(slot, cand).feasible
    }

    /// The actuator peaks of a feasible listed solution (docs/model.md:
    /// the largest `|qdot_j| / velocity_limit_j` and `|tau_j| /
    /// torque_limit_j` over the samples and the limited joints), `None`
    /// when it is infeasible.
    pub fn peaks(&self, slot: usize, cand: usize, position: usize) -> Option<Peaks> {
        Some(
            self.listed(slot, cand)[position]
                .outcome
                .as_ref()
                .ok()?
                .peaks,
        )
    }

    /// The grasp terms of candidates `cands` (one per slot, distinct).
    pub fn grasp(&self, cands: &[usize]) -> GraspTerms {
        let points: Vec<Vector3<f64>> = cands.iter().map(|&c| self.offsets[c]).collect();
        let g = gram(&points);
        let c = match &self.attitudes {
            Attitudes::Velocity => inverse_condition(&g) * self.weight_sum,
            Attitudes::Euler(groups) => groups
                .iter()
                .map(|(w, eta)| w * inverse_condition(&euler_gram(&g, eta)))
                .sum(),
        };
        let factor = match self.spec.dexterity {
            crate::model::Dexterity::Contact => 1.0,
            mode => grasp_factor(mode, gram_determinant(&points)),
        };
        GraspTerms { c, factor }
    }

    /// The scores of the configuration with candidate `cands[i]` and the
    /// listed solution at `positions[i]` for slot `i`, or the first
    /// infeasible arm configuration's failure; `grasp` is
    /// [`SpatialSet::grasp`]`(cands)`.
    pub fn score(
        &self,
        cands: &[usize],
        positions: &[usize],
        grasp: &GraspTerms,
    ) -> Result<Scores, Infeasible> {
        let n = cands.len() as f64;
        let (mut d, mut r) = (0.0, 0.0);
        for (slot, (&c, &p)) in cands.iter().zip(positions).enumerate() {
            let t = self.terms(slot, c, p).as_ref().map_err(|e| *e)?;
            d += grasp.factor * t.dexterity;
            r += t.power;
        }
        Ok(Scores::combine(self.spec.weights, grasp.c, d, r, n))
    }
}

/// One sample of a spatial arm configuration's time series.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpatialSeriesSample {
    /// Time, s.
    pub t: f64,
    /// The tracked joints, their rates, accelerations and torques (as the
    /// limit checks see them: the tracked values, not wrapped).
    pub state: SampleState,
    /// The arm's power `P`, W.
    pub power: f64,
    /// The grasp's `C` at this sample, in `[0, 1]`.
    pub c: f64,
    /// The dexterity term `g(σ) D / D_max` at this sample, in `[0, 1]`.
    pub d: f64,
    /// The power term `1 − P / P_max` at this sample, in `[0, 1]`.
    pub r: f64,
}

impl SpatialSet<'_> {
    /// The time series of the listed solution at `position` of candidate
    /// `cand` in a one-slot set (slot 0): every sample's state and terms
    /// under this set's normalisation, whose trapezoid means are the
    /// solution's `c`, `d` and `r`; or why it is infeasible. The solution
    /// is followed again by the same tracking, with its states observed
    /// (the set keeps only the sums the scores need).
    pub fn series(
        &self,
        cand: usize,
        position: usize,
    ) -> Result<Vec<SpatialSeriesSample>, Infeasible> {
        let listed = &self.listed(0, cand)[position];
        if let Err(why) = &listed.outcome {
            return Err(*why);
        }
        let spec = &self.spec;
        let samples = spec.trajectory.all_samples();
        let weights = spec.trajectory.trapezoid_weights();
        let cfg = spec.arm_config(0, cand);
        let mut states = Vec::with_capacity(samples.len());
        let track = follow(&cfg, &listed.solution, &samples, &weights, true, |s| {
            states.push(*s)
        })?;
        let grasp = self.grasp(&[cand]);
        let g = gram(&[self.offsets[cand]]);
        let dexterity = track.dexterity.series.unwrap_or_default();
        let power = track.power.series.unwrap_or_default();
        let norm = &self.norms[0];
        Ok(samples
            .iter()
            .zip(states)
            .enumerate()
            .map(|(k, (s, state))| {
                let (dmax, pmax) = norm.maxima_at(k);
                let c = match self.attitudes {
                    Attitudes::Velocity => inverse_condition(&g),
                    Attitudes::Euler(_) => inverse_condition(&euler_gram(&g, &s.eta)),
                };
                SpatialSeriesSample {
                    t: s.t,
                    state,
                    power: power[k],
                    c,
                    d: grasp.factor * ratio(dexterity[k], dmax),
                    r: 1.0 - ratio(power[k], pmax),
                }
            })
            .collect())
    }
}
