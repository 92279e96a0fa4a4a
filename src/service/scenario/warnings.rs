//! Warnings: values of a valid scenario that are probably not what was
//! meant (docs/scenario.md, *Warnings*). They do not stop the work; the
//! answers carry them, each at its JSON pointer, with a sentence.
//!
//! - **An angle beyond ±2π** ([`MAX_PLAUSIBLE_ANGLE`]): most likely degrees
//!   written as radians. Every angle of the planar form (`grasp_angle`,
//!   `joint_limits`, the trajectory's `psi`) and of the spatial form
//!   (the trajectory's `roll`, `pitch`, `yaw`, a listed candidate's `rpy`,
//!   an arm's `base_pose` and `tool` `rpy`). An axis is looked at where it
//!   is given: a constant, a rest-to-rest quintic's two ends (it moves
//!   monotonically between them), a quintic's values at the samples.
//! - **A trajectory out of every arm's reach at every sample**, decided by
//!   a sufficient condition that costs arms × samples: an arm can hold a
//!   candidate only if the candidate is within the arm's reach `ρ` of its
//!   first joint (planar: `L1 + L2 + L3`, the wrist point being `L3` from
//!   the contact and at most `L1 + L2` from the base; spatial: the
//!   distances between successive active joints' frames, each prismatic
//!   joint's largest travel and the tool's offset, summed), and every
//!   candidate is within `r` of the CoM (`r`: the farthest candidate's
//!   distance from it). So when the CoM is farther than `ρ + r` from every
//!   arm's first joint at every sample, no candidate is reachable by any arm
//!   at any sample (the triangle inequality); this is warned at
//!   `/trajectory`. It never warns of a reachable trajectory; a trajectory
//!   it does not warn of may still be unreachable, which the answer says
//!   configuration by configuration and, when nothing is feasible, with the
//!   warning of the answer itself (`service::answer`).

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use super::body::{Fields, WireScenario};
use super::candidates::WireCandidates;
use super::spatial::{SpatialScenario, WirePose};
use super::validate::show;
use super::wire::{Pair, WireAxis};
use graspmap_engine::model::{Axis, Scenario};
use graspmap_engine::spatial::chain::Motion;
use graspmap_engine::trajectory::axis_state;

/// A value that is valid but probably not what was meant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct Warning {
    /// JSON pointer to the value in the request body, e.g.
    /// `/trajectory/psi/constant` (`/scenario/…` in a job).
    pub pointer: String,
    /// What is implausible about it, and what was probably meant.
    pub detail: String,
}

/// The largest angle magnitude that is not warned of, rad: one turn. Every
/// angle of a scenario is in radians; a value beyond one turn is far more
/// often degrees than a meant rotation.
pub const MAX_PLAUSIBLE_ANGLE: f64 = std::f64::consts::TAU;

/// The relative margin by which the CoM must be beyond an arm's reach
/// before the reach warning is given: the reach and the distances are sums
/// of a few rounded terms, so a CoM at the edge within rounding is not
/// warned of.
const REACH_MARGIN: f64 = 1e-9;

/// The uniform sampling of a trajectory: `t0`, `tf`, samples.
#[derive(Clone, Copy)]
struct Sampling {
    t0: f64,
    tf: f64,
    samples: usize,
}

impl Sampling {
    /// `t_k = t0 + k (tf − t0)/(N − 1)`, landing exactly on `tf` (as the
    /// engine's trajectories sample).
    fn time(self, k: usize) -> f64 {
        let n = self.samples - 1;
        if k == n {
            self.tf
        } else {
            self.t0 + (k as f64) * (self.tf - self.t0) / (n as f64)
        }
    }
}

impl WireScenario {
    /// The warnings of this scenario, valid as the planar `scenario`
    /// (pointers under `base`, `"/scenario"` in a job).
    pub fn warnings(&self, scenario: &Scenario, base: &str) -> Vec<Warning> {
        planar(&self.fields(), scenario, base)
    }

    /// The warnings of this scenario, valid as the spatial `scenario`
    /// (pointers under `base`).
    pub fn spatial_warnings(&self, scenario: &SpatialScenario, base: &str) -> Vec<Warning> {
        spatial(&self.fields(), scenario, base)
    }
}

/// The warnings of the valid planar `scenario` built from `fields`
/// (pointers under `base`).
pub(super) fn planar(fields: &Fields<'_>, scenario: &Scenario, base: &str) -> Vec<Warning> {
    let mut out = Vec::new();
    for (i, arm) in fields.manipulators.iter().enumerate() {
        let at = format!("{base}/manipulators/{i}");
        if let Some(angle) = arm.grasp_angle {
            angle_value(&mut out, &format!("{at}/grasp_angle"), angle);
        }
        for (j, Pair([min, max])) in arm.joint_limits.iter().flatten().enumerate() {
            angle_value(&mut out, &format!("{at}/joint_limits/{j}/0"), *min);
            angle_value(&mut out, &format!("{at}/joint_limits/{j}/1"), *max);
        }
    }
    let trajectory = scenario.trajectory();
    let (t0, tf) = trajectory.span();
    let sampling = Sampling {
        t0,
        tf,
        samples: trajectory.samples(),
    };
    if let Some(psi) = &fields.trajectory.psi {
        let [_, _, axis] = trajectory.axes();
        angle_axis(
            &mut out,
            &format!("{base}/trajectory/psi"),
            psi,
            &axis,
            sampling,
        );
    }
    let radius = scenario
        .candidates()
        .iter()
        .map(|c| c.point_in_object().norm())
        .fold(0.0, f64::max);
    let arms: Vec<Reach> = scenario
        .arms()
        .iter()
        .map(|arm| Reach {
            name: arm.name(),
            first_joint: Vector3::new(arm.base_in_world().x, arm.base_in_world().y, 0.0),
            reach: arm.links().iter().map(|l| l.length()).sum(),
        })
        .collect();
    let com = (0..sampling.samples).map(|k| {
        let s = trajectory.sample(k);
        (s.t, Vector3::new(s.pos.x, s.pos.y, 0.0))
    });
    out.extend(out_of_reach(&arms, radius, com, base));
    out
}

/// The warnings of the valid spatial `scenario` built from `fields`
/// (pointers under `base`).
pub(super) fn spatial(fields: &Fields<'_>, scenario: &SpatialScenario, base: &str) -> Vec<Warning> {
    let mut out = Vec::new();
    for (i, arm) in fields.manipulators.iter().enumerate() {
        let at = format!("{base}/manipulators/{i}");
        for (field, pose) in [("base_pose", &arm.base_pose), ("tool", &arm.tool)] {
            if let Some(WirePose { rpy: Some(rpy), .. }) = pose {
                angle_triple(&mut out, &format!("{at}/{field}/rpy"), rpy.0);
            }
        }
    }
    if let WireCandidates::List(list) = fields.candidates {
        for (i, candidate) in list.iter().enumerate() {
            if let Some(rpy) = candidate.rpy {
                angle_triple(&mut out, &format!("{base}/candidates/{i}/rpy"), rpy.0);
            }
        }
    }
    let trajectory = &scenario.trajectory;
    let sampling = Sampling {
        t0: trajectory.t0,
        tf: trajectory.tf,
        samples: trajectory.samples,
    };
    let wire = fields.trajectory;
    for (name, given, axis) in [
        ("roll", &wire.roll, &trajectory.axes[3]),
        ("pitch", &wire.pitch, &trajectory.axes[4]),
        ("yaw", &wire.yaw, &trajectory.axes[5]),
    ] {
        if let Some(given) = given {
            let pointer = format!("{base}/trajectory/{name}");
            angle_axis(&mut out, &pointer, given, axis, sampling);
        }
    }
    let radius = scenario
        .candidates
        .iter()
        .map(|c| c.point.norm())
        .fold(0.0, f64::max);
    let arms: Vec<Reach> = scenario
        .arms
        .iter()
        .map(|arm| {
            let joints = arm.chain.joints();
            let between: f64 = joints[1..]
                .iter()
                .map(|j| j.prev_from_joint.translation.vector.norm())
                .sum();
            let travel: f64 = joints
                .iter()
                .map(|j| match j.motion {
                    Motion::Prismatic { lower, upper } => lower.abs().max(upper.abs()),
                    Motion::Revolute { .. } | Motion::Continuous => 0.0,
                })
                .sum();
            let tool = arm.chain.last_from_tool().translation.vector.norm();
            Reach {
                name: &arm.name,
                first_joint: joints[0].prev_from_joint.translation.vector,
                reach: between + travel + tool,
            }
        })
        .collect();
    let com = (0..sampling.samples).map(|k| {
        let t = sampling.time(k);
        (
            t,
            trajectory.state_at(t).world_from_object.translation.vector,
        )
    });
    out.extend(out_of_reach(&arms, radius, com, base));
    out
}

/// An arm's first joint in the world, m, and the farthest a held point can
/// be from it, m.
struct Reach<'a> {
    name: &'a str,
    first_joint: Vector3<f64>,
    reach: f64,
}

/// The warning at `{base}/trajectory` when the CoM (at each time `com`
/// gives) is farther than every arm's reach plus `radius` from its first
/// joint at every sample; with the sample that comes nearest.
fn out_of_reach(
    arms: &[Reach<'_>],
    radius: f64,
    com: impl Iterator<Item = (f64, Vector3<f64>)>,
    base: &str,
) -> Option<Warning> {
    // The nearest approach: (distance beyond the reach, arm, t, distance).
    let mut nearest: Option<(f64, usize, f64, f64)> = None;
    for (t, at) in com {
        for (a, arm) in arms.iter().enumerate() {
            let distance = (at - arm.first_joint).norm();
            let within = arm.reach + radius;
            if distance <= within * (1.0 + REACH_MARGIN) {
                return None;
            }
            let beyond = distance - within;
            if nearest.is_none_or(|(b, ..)| beyond < b) {
                nearest = Some((beyond, a, t, distance));
            }
        }
    }
    let (_, a, t, distance) = nearest?;
    let arm = &arms[a];
    Some(Warning {
        pointer: format!("{base}/trajectory"),
        detail: format!(
            "keeps the object out of every arm's reach at every sample: its CoM comes no nearer \
             to an arm's first joint than {} m (arm {:?}, at t = {} s), more than that arm's \
             reach, {} m, plus the farthest candidate's distance from the CoM, {} m, so no arm \
             can hold any candidate; lengths are in metres",
            rounded(distance),
            arm.name,
            show(t),
            rounded(arm.reach),
            rounded(radius)
        ),
    })
}

/// A length for a sentence: to the micrometre from 1 mm to 10⁷ m (sums of
/// link lengths end in rounding noise), else as [`show`] writes it.
fn rounded(metres: f64) -> String {
    if (1e-3..1e7).contains(&metres.abs()) {
        let fixed = format!("{metres:.6}");
        fixed.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        show(metres)
    }
}

/// The warning of an angle `value` (rad) beyond ±2π.
fn angle_value(out: &mut Vec<Warning>, pointer: &str, value: f64) {
    if value.abs() > MAX_PLAUSIBLE_ANGLE {
        out.push(Warning {
            pointer: pointer.to_owned(),
            detail: format!(
                "is {} rad, more than one turn (2π = 6.283 rad) from 0: angles are in radians; \
                 if {} degrees was meant, write {} rad",
                show(value),
                show(value),
                show(value.to_radians())
            ),
        });
    }
}

/// The warnings of the angles `[roll, pitch, yaw]` at `{pointer}/k`.
fn angle_triple(out: &mut Vec<Warning>, pointer: &str, rpy: [f64; 3]) {
    for (k, value) in rpy.into_iter().enumerate() {
        angle_value(out, &format!("{pointer}/{k}"), value);
    }
}

/// The warnings of an angle axis given as `wire` (at `pointer`, the axis),
/// built as `axis`: its constant, its rest-to-rest ends, or a quintic's
/// largest value at the samples.
fn angle_axis(
    out: &mut Vec<Warning>,
    pointer: &str,
    wire: &WireAxis,
    axis: &Axis,
    sampling: Sampling,
) {
    match wire {
        WireAxis::Constant(value) => angle_value(out, &format!("{pointer}/constant"), *value),
        WireAxis::RestToRest(rest) => {
            angle_value(out, &format!("{pointer}/rest_to_rest/from"), rest.from);
            angle_value(out, &format!("{pointer}/rest_to_rest/to"), rest.to);
        }
        WireAxis::Quintic(_) => {
            let span = sampling.tf - sampling.t0;
            let (t, value) = (0..sampling.samples)
                .map(|k| {
                    let t = sampling.time(k);
                    (t, axis_state(axis, t - sampling.t0, span).pos)
                })
                .fold((sampling.t0, 0.0_f64), |far, (t, v)| {
                    if v.abs() > far.1.abs() {
                        (t, v)
                    } else {
                        far
                    }
                });
            if value.abs() > MAX_PLAUSIBLE_ANGLE {
                out.push(Warning {
                    pointer: format!("{pointer}/quintic"),
                    detail: format!(
                        "reaches {} rad at t = {} s, more than one turn (2π = 6.283 rad) from \
                         0: angles are in radians (and the coefficients in rad/s^k); a \
                         quintic written in degrees is 180/π times too large",
                        show(value),
                        show(t)
                    ),
                });
            }
        }
    }
}
