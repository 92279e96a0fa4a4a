//! The spatial engine's fast path against a literal reference, through the
//! public API: `direct.rs` evaluates every configuration of a set straight
//! from the model's formulas; `sweeps.rs` compares the one-arm evaluation
//! and the pair and three-arm sweeps with it in every mode; `properties.rs`
//! checks chunking, candidate order, `evaluated`, ties and the one-arm rules
//! against hand counts and the direct numbers, the Euler reading's quarter
//! turn, and the pool's progress and stop flag. The arms are UR5s typed from
//! example-robot-data's URDF (the engine's fixtures, included by path).

mod direct;
mod properties;
mod sweeps;

/// The engine's test fixtures (real arms typed from example-robot-data).
#[path = "../../src/spatial"]
#[expect(dead_code, reason = "the tests take some of the shared fixtures")]
mod spatial {
    pub use graspmap_engine::spatial::{chain, inertia};
    pub mod fixtures;
    pub mod fixtures_data;
}

use std::collections::HashMap;
use std::f64::consts::{FRAC_PI_2, PI};

use nalgebra::{Isometry3, IsometryMatrix3, Matrix3, Rotation3, Translation3, Vector3};

use graspmap_engine::cooperate::Row;
use graspmap_engine::model::{Axis, Dexterity, Normalization, Power, Weights, WeightsSpec};
use graspmap_engine::spatial::chain::Chain;
use graspmap_engine::spatial::inertia::Inertia;
use graspmap_engine::spatial::motion::Trajectory;
use graspmap_engine::spatial::plan::{SetSpec, SpatialArm};
use graspmap_engine::spatial::set::SpatialSet;
use graspmap_engine::spatial::sweep::SpatialSweep;
use graspmap_engine::spatial::track::{AngularRates, LimitChecks};

use direct::Key;
use spatial::fixtures;

/// The tool flange offset of every test arm (tip_from_tool).
pub fn tool() -> Isometry3<f64> {
    fixtures::pose([0.0, 0.01, 0.05], [0.0, 0.0, 0.3])
}

/// A UR5 at `xyz` turned by `yaw`, with its tool, labels from
/// `branch_joints`, and, when `narrow`, wrist 1 limited to [−π, 0].
pub fn ur5(
    xyz: [f64; 3],
    yaw: f64,
    branch_joints: Vec<usize>,
    branches: Option<&[&str]>,
    narrow: bool,
) -> SpatialArm {
    let mut spec = fixtures::ur5();
    spec.world_from_base = fixtures::pose(xyz, [0.0, 0.0, yaw]);
    spec.tip_from_tool = tool();
    if narrow {
        spec.joints[3].limits.lower = -PI;
        spec.joints[3].limits.upper = 0.0;
    }
    SpatialArm {
        chain: Chain::new(&spec).expect("valid"),
        branch_joints,
        branches: branches.map(|b| b.iter().map(|s| s.to_string()).collect()),
    }
}

/// Arm A left of the box, B right of it (elbow labels, "+" only, wrist 1
/// narrowed), C in front of it (elbow and wrist 2 labels).
pub fn arms() -> [SpatialArm; 3] {
    [
        ur5([-0.62, 0.0, 0.0], 0.0, vec![], None, false),
        ur5([0.62, 0.0, 0.0], PI, vec![2], Some(&["+"]), true),
        ur5([0.0, -0.62, 0.0], FRAC_PI_2, vec![2, 4], None, false),
    ]
}

/// A contact at `p` on the box whose approach (z) axis is `rot`'s.
fn contact(p: [f64; 3], rot: Rotation3<f64>) -> IsometryMatrix3<f64> {
    IsometryMatrix3::from_parts(Translation3::new(p[0], p[1], p[2]), rot)
}

/// Contacts on the −x, +x and −y faces of a 0.2 m box (approach into the
/// box), one rolled, and one out of every arm's reach.
pub fn candidates() -> Vec<IsometryMatrix3<f64>> {
    let into_x = Rotation3::from_euler_angles(0.0, FRAC_PI_2, 0.0);
    let into_minus_x = Rotation3::from_euler_angles(0.0, FRAC_PI_2, PI);
    let into_y = Rotation3::from_euler_angles(-FRAC_PI_2, 0.0, 0.0);
    vec![
        contact([-0.1, 0.0, 0.0], into_x),
        contact([0.1, 0.02, 0.0], into_minus_x),
        contact([0.0, -0.1, 0.03], into_y),
        contact(
            [-0.1, 0.04, -0.03],
            into_x * Rotation3::from_euler_angles(0.0, 0.0, FRAC_PI_2),
        ),
        contact([5.0, 0.0, 0.0], into_x),
    ]
}

/// The box lifts, slides and turns, rolling and pitching a little.
pub fn task() -> Trajectory {
    Trajectory {
        t0: 0.0,
        tf: 2.0,
        samples: 21,
        axes: [
            Axis::RestToRest {
                from: 0.0,
                to: 0.04,
            },
            Axis::Constant(0.0),
            Axis::RestToRest { from: 0.3, to: 0.4 },
            Axis::Quintic([0.0, 0.08, -0.02, 0.0, 0.0, 0.0]),
            Axis::Quintic([0.05, -0.06, 0.01, 0.0, 0.0, 0.0]),
            Axis::RestToRest { from: 0.0, to: 0.3 },
        ],
    }
}

pub fn object() -> Inertia {
    Inertia::new(
        3.0,
        Vector3::zeros(),
        Matrix3::new(0.03, 0.002, 0.0, 0.002, 0.04, 0.001, 0.0, 0.001, 0.05),
    )
    .expect("valid")
}

pub struct Mode {
    pub normalization: Normalization,
    pub dexterity: Dexterity,
    pub power: Power,
    pub angular_rates: AngularRates,
}

pub fn every_mode() -> Vec<Mode> {
    let mut out = vec![];
    for normalization in [Normalization::Global, Normalization::PerInstant] {
        for dexterity in [Dexterity::Contact, Dexterity::Grasp] {
            for power in [Power::Net, Power::Absolute] {
                for angular_rates in [AngularRates::Velocity, AngularRates::Euler] {
                    out.push(Mode {
                        normalization,
                        dexterity,
                        power,
                        angular_rates,
                    });
                }
            }
        }
    }
    out
}

pub fn weights() -> Weights {
    Weights::new(WeightsSpec {
        c: 0.2,
        d: 0.5,
        r: 0.3,
    })
    .expect("valid")
}

pub fn spec<'a>(
    arms: &'a [&'a SpatialArm],
    candidates: &'a [IsometryMatrix3<f64>],
    traj: &'a Trajectory,
    mode: &Mode,
) -> SetSpec<'a> {
    SetSpec {
        arms,
        candidates,
        object: object(),
        trajectory: traj,
        gravity: Vector3::new(0.0, 0.0, -9.81),
        power: mode.power,
        angular_rates: mode.angular_rates,
        limits: LimitChecks::ALL,
        weights: weights(),
        normalization: mode.normalization,
        dexterity: mode.dexterity,
        length_scale: 0.7,
    }
}

/// The fast path's scores of every feasible configuration, keyed by
/// (candidates, solution numbers), and its `evaluated`.
pub type ScoreMap = HashMap<Key, [f64; 4]>;

pub fn key(sweep: &SpatialSweep, row: &Row) -> Key {
    let picks = sweep.decode(row);
    let cands = picks.iter().map(|p| p.candidate).collect();
    let numbers = picks
        .iter()
        .enumerate()
        .map(|(s, p)| sweep.set().listed(s, p.candidate)[p.position].number)
        .collect();
    (cands, numbers)
}

pub fn fast(spec: SetSpec) -> (ScoreMap, u64, SpatialSweep) {
    let sweep = SpatialSweep::new(SpatialSet::new(spec)).expect("small");
    let all = sweep.chunk(0..sweep.assignments(), 1 << 20);
    assert_eq!(all.evaluated, sweep.evaluated());
    let evaluated = all.evaluated;
    let map = all
        .into_ranking()
        .iter()
        .map(|row| {
            let s = row.scores;
            (key(&sweep, row), [s.mag, s.c, s.d, s.r])
        })
        .collect();
    (map, evaluated, sweep)
}
