//! Every arm configuration of a spatial set: for each arm slot and
//! candidate, every IK solution at t0 on the arm's requested branches, each
//! followed along the task with its share of the object (`m/n`, `n` the
//! number of slots). This is the work before normalisation
//! ([`super::set`]); it runs on the current rayon pool, polls the stop flag
//! before each (slot, candidate) (and the IK search polls it within) and
//! reports each (slot, candidate) done.
//!
//! Frames and units: as [`super::track`]; candidates are contact frames
//! `object_from_contact` (m, rad).

use std::sync::atomic::{AtomicBool, Ordering};

use nalgebra::{IsometryMatrix3, Vector3};
use rayon::prelude::*;

use super::chain::Chain;
use super::ik::{Solution, Solutions, Solver};
use super::inertia::Inertia;
use super::motion::{Sample, Trajectory};
use super::track::{follow, AngularRates, ArmConfig, LimitChecks};
use crate::model::{Dexterity, Normalization, Power, Weights};
use crate::track::{Infeasible, Reason, Track};
use crate::Error;

/// One spatial arm as a set uses it.
#[derive(Debug, Clone)]
pub struct SpatialArm {
    /// The arm's folded chain.
    pub chain: Chain,
    /// Active-joint indices whose signs make the branch label (empty: `"all"`).
    pub branch_joints: Vec<usize>,
    /// The labels evaluated; `None` is every label that occurs.
    pub branches: Option<Vec<String>>,
}

/// A spatial set of configurations: its arm slots, candidates, task and
/// settings. The service builds it from a validated scenario (the invariants
/// below are the validation's).
#[derive(Debug, Clone)]
pub struct SetSpec<'a> {
    /// The arm slots, in order (at least one).
    pub arms: &'a [&'a SpatialArm],
    /// The candidates' contact frames `object_from_contact` (m, rad).
    pub candidates: &'a [IsometryMatrix3<f64>],
    /// The object's inertia about its CoM, in the object frame.
    pub object: Inertia,
    /// The object's motion.
    pub trajectory: &'a Trajectory,
    /// World frame, m/s².
    pub gravity: Vector3<f64>,
    /// How an arm's power is summed over its joints.
    pub power: Power,
    /// How the object's angular rates enter `G` and `D`.
    pub angular_rates: AngularRates,
    /// Which limit checks run.
    pub limits: LimitChecks,
    /// `W1`, `W2`, `W3` of the index.
    pub weights: Weights,
    /// Whether the maxima are taken over the whole task or per sample.
    pub normalization: Normalization,
    /// Which `J*` the dexterity term takes (`contact` or `grasp`).
    pub dexterity: Dexterity,
    /// The grasp matrix takes the offsets divided by this (m, > 0).
    pub length_scale: f64,
}

impl<'a> SetSpec<'a> {
    /// Whether the tracks keep every sample's `D` and `P` (per-instant
    /// normalisation needs them).
    fn keep_series(&self) -> bool {
        self.normalization == Normalization::PerInstant
    }

    /// What arm slot `slot` at candidate `cand` follows its solutions with:
    /// its chain, the contact frame and its share `m/n` of the object.
    pub fn arm_config(&self, slot: usize, cand: usize) -> ArmConfig<'a> {
        ArmConfig::new(
            &self.arms[slot].chain,
            self.candidates[cand],
            &self.object,
            self.arms.len(),
            self.gravity,
            self.power,
            self.angular_rates,
            self.limits,
        )
    }
}

/// One listed solution and how it fares along the task.
#[derive(Debug, Clone, PartialEq)]
pub struct Configuration {
    /// Its number in the full order of the candidate's solutions.
    pub number: usize,
    /// The joint angles at t0.
    pub solution: Solution,
    /// Its track along the task, or why it fails.
    pub outcome: Result<Track, Infeasible>,
}

/// One arm at one candidate.
#[derive(Debug, Clone, PartialEq)]
pub enum ArmCandidate {
    /// The solutions on the requested branches (possibly none).
    Listed(Vec<Configuration>),
    /// No (non-singular) solution at t0: `unreachable` or `singular`, at t0.
    None(Infeasible),
}

/// Every arm configuration of the set, `[slot][candidate]`, calling `done`
/// (from any thread) after each (slot, candidate).
pub fn prepare(
    spec: &SetSpec,
    stop: &AtomicBool,
    done: &(dyn Fn() + Sync),
) -> Result<Vec<Vec<ArmCandidate>>, Error> {
    let work = Work {
        spec,
        solvers: spec.arms.iter().map(|a| Solver::new(&a.chain)).collect(),
        samples: spec.trajectory.all_samples(),
        weights: spec.trajectory.trapezoid_weights(),
    };
    let (slots, k) = (spec.arms.len(), spec.candidates.len());
    let cells: Vec<ArmCandidate> = (0..slots * k)
        .into_par_iter()
        .map(|cell| {
            if stop.load(Ordering::Relaxed) {
                return Err(Error::Cancelled);
            }
            let cell = work.cell(cell / k, cell % k, stop);
            done();
            cell
        })
        .collect::<Result<_, _>>()?;
    let mut cells = cells.into_iter();
    Ok((0..slots)
        .map(|_| cells.by_ref().take(k).collect())
        .collect())
}

/// What every (slot, candidate) of a preparation shares.
struct Work<'s, 'a> {
    spec: &'s SetSpec<'a>,
    solvers: Vec<Solver<'a>>,
    samples: Vec<Sample>,
    weights: Vec<f64>,
}

impl Work<'_, '_> {
    /// Every listed solution of arm slot `slot` at candidate `cand`, followed.
    fn cell(&self, slot: usize, cand: usize, stop: &AtomicBool) -> Result<ArmCandidate, Error> {
        let spec = self.spec;
        let arm = spec.arms[slot];
        let contact = spec.candidates[cand];
        let first = &self.samples[0];
        let none = |reason| {
            Ok(ArmCandidate::None(Infeasible {
                reason,
                at: first.t,
            }))
        };
        let target = first.contact(&contact).target;
        let found = match self.solvers[slot].solve(&target, &arm.branch_joints, stop)? {
            Solutions::Found(v) => v,
            Solutions::Unreachable => return none(Reason::Unreachable),
            Solutions::Singular => return none(Reason::Singular),
        };
        let cfg = spec.arm_config(slot, cand);
        let listed = found
            .into_iter()
            .enumerate()
            .filter(|(_, s)| arm.branches.as_ref().is_none_or(|b| b.contains(&s.branch)))
            .map(|(number, solution)| Configuration {
                number,
                outcome: follow(
                    &cfg,
                    &solution,
                    &self.samples,
                    &self.weights,
                    spec.keep_series(),
                    |_| (),
                ),
                solution,
            })
            .collect();
        Ok(ArmCandidate::Listed(listed))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Axis;
    use crate::spatial::fixtures;
    use nalgebra::{Matrix3, Rotation3, Translation3};

    fn ur5_at(x: f64, yaw: f64, branches: Option<Vec<String>>) -> SpatialArm {
        let mut spec = fixtures::ur5();
        spec.world_from_base = fixtures::pose([x, 0.0, 0.0], [0.0, 0.0, yaw]);
        SpatialArm {
            chain: Chain::new(&spec).expect("valid"),
            branch_joints: vec![2],
            branches,
        }
    }

    fn spec<'a>(
        arms: &'a [&'a SpatialArm],
        candidates: &'a [IsometryMatrix3<f64>],
        traj: &'a Trajectory,
    ) -> SetSpec<'a> {
        SetSpec {
            arms,
            candidates,
            object: Inertia::new(
                3.0,
                Vector3::zeros(),
                Matrix3::from_diagonal(&Vector3::new(0.02, 0.03, 0.04)),
            )
            .expect("valid"),
            trajectory: traj,
            gravity: Vector3::new(0.0, 0.0, -9.81),
            power: Power::Net,
            angular_rates: AngularRates::Velocity,
            limits: LimitChecks::ALL,
            weights: Weights::EQUAL,
            normalization: Normalization::Global,
            dexterity: Dexterity::Contact,
            length_scale: 1.0,
        }
    }

    fn task() -> Trajectory {
        Trajectory {
            t0: 0.0,
            tf: 2.0,
            samples: 21,
            axes: [
                Axis::Constant(0.0),
                Axis::Constant(0.0),
                Axis::RestToRest { from: 0.3, to: 0.4 },
                Axis::Constant(0.0),
                Axis::Constant(0.0),
                Axis::RestToRest { from: 0.0, to: 0.3 },
            ],
        }
    }

    /// Contacts on the ±x faces of a 0.2 m box, approach along ∓x, and one far away.
    fn candidates() -> Vec<IsometryMatrix3<f64>> {
        let face = |x: f64, yaw: f64| {
            IsometryMatrix3::from_parts(
                Translation3::new(x, 0.0, 0.0),
                Rotation3::from_euler_angles(0.0, std::f64::consts::FRAC_PI_2, yaw),
            )
        };
        vec![
            face(-0.1, 0.0),
            face(0.1, std::f64::consts::PI),
            face(5.0, 0.0),
        ]
    }

    #[test]
    fn each_slot_and_candidate_lists_its_solutions_on_the_requested_branches_tracked_with_its_share(
    ) {
        let a = ur5_at(-0.55, 0.0, None);
        let b = ur5_at(0.55, std::f64::consts::PI, Some(vec!["+".to_string()]));
        let arms = [&a, &b];
        let cands = candidates();
        let traj = task();
        let set = spec(&arms, &cands, &traj);
        let calls = std::sync::atomic::AtomicUsize::new(0);
        let done = || {
            calls.fetch_add(1, Ordering::Relaxed);
        };
        let cells = prepare(&set, &AtomicBool::new(false), &done).expect("not cancelled");
        assert_eq!(
            calls.load(Ordering::Relaxed),
            2 * 3,
            "one call per slot and candidate"
        );
        assert_eq!(cells.len(), 2);
        for (slot, row) in cells.iter().enumerate() {
            assert_eq!(row.len(), 3);
            // The far candidate is out of reach at t0.
            assert_eq!(
                row[2],
                ArmCandidate::None(Infeasible {
                    reason: Reason::Unreachable,
                    at: 0.0
                })
            );
            for (cand, cell) in row.iter().take(2).enumerate() {
                let ArmCandidate::Listed(list) = cell else {
                    panic!("reachable")
                };
                assert!(!list.is_empty());
                // Numbers ascend and, for arm B, only "+" solutions are listed.
                assert!(list.windows(2).all(|w| w[0].number < w[1].number));
                if slot == 1 {
                    assert!(list.iter().all(|c| c.solution.branch == "+"));
                }
                // Each outcome is the direct follow with a share of m/2.
                let arm = arms[slot];
                let cfg = ArmConfig::new(
                    &arm.chain,
                    cands[cand],
                    &set.object,
                    2,
                    set.gravity,
                    set.power,
                    set.angular_rates,
                    set.limits,
                );
                for c in list {
                    let direct = follow(
                        &cfg,
                        &c.solution,
                        &traj.all_samples(),
                        &traj.trapezoid_weights(),
                        false,
                        |_| (),
                    );
                    assert_eq!(c.outcome, direct);
                }
            }
        }
        // Arm A lists both labels at its reachable candidates.
        let ArmCandidate::Listed(list) = &cells[0][0] else {
            panic!()
        };
        assert!(
            list.iter().any(|c| c.solution.branch == "+")
                && list.iter().any(|c| c.solution.branch == "-")
        );
    }

    #[test]
    fn a_raised_stop_flag_cancels_the_preparation() {
        let a = ur5_at(-0.55, 0.0, None);
        let arms = [&a];
        let cands = candidates();
        let traj = task();
        assert_eq!(
            prepare(&spec(&arms, &cands, &traj), &AtomicBool::new(true), &|| ()),
            Err(Error::Cancelled)
        );
    }
}
