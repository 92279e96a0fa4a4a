//! The engine's fast path against a literal reference, through the public
//! API only: `direct.rs` evaluates every configuration straight from the model's
//! formulas; `sweeps.rs` compares the one-arm evaluation, the pair and
//! three-arm sweeps and the time series with it in every mode, and checks
//! chunking and candidate order; `limits.rs` does the same with actuator
//! limits and checks their peaks; `dynamics.rs` checks the mass matrix
//! against the model's closed form; `pairs.rs` compares the two-arm sweep
//! that skips what cannot rank with the one that scores everything.

mod direct;
mod dynamics;
mod limits;
mod pairs;
mod sweeps;

use nalgebra::Vector2;

use graspmap_engine::model::{
    Arm, ArmSpec, Axis, Branch, Candidate, Dexterity, JointLimit, LimitChecks, Link, LinkSpec,
    Normalization, Object, ObjectSpec, Power, Scenario, Settings, SettingsSpec, Trajectory,
    TrajectorySpec, Weights,
};

/// The paper scenario's links: 0.8, 0.6 and 0.4 m uniform rods of 3, 2 and
/// 1 kg (`I = m L² / 12`).
pub fn paper_links() -> Vec<Link> {
    [
        (0.8, 3.0, 0.4, 0.16),
        (0.6, 2.0, 0.3, 0.06),
        (0.4, 1.0, 0.2, 0.4 / 30.0),
    ]
    .iter()
    .map(|&(length, mass, com, inertia)| {
        Link::new(LinkSpec {
            length,
            mass,
            com,
            inertia,
            velocity_limit: None,
            torque_limit: None,
        })
        .expect("a valid link")
    })
    .collect()
}

/// The settings of a case: its modes and weights, a length scale of 0.7 m,
/// gravity `(0, -9.81)` m/s², both branches.
#[derive(Debug, Clone, Copy)]
pub struct Modes {
    pub normalization: Normalization,
    pub dexterity: Dexterity,
    pub power: Power,
    pub weights: Weights,
}

/// The candidates of [`scenario`], in the object frame, m: some out of an
/// arm's reach or limits, the last out of every arm's reach.
pub const POINTS: [(f64, f64); 7] = [
    (-0.44, -0.18),
    (-0.065, 0.02),
    (0.06, 0.02),
    (0.31, 0.02),
    (0.185, -0.18),
    (-0.44, 0.02),
    (0.9, 0.0),
];

/// Two arms facing each other (B with joint limits), a third one below; a
/// moving and turning object; the candidates `POINTS[i]` for `i` in
/// `which`, with ids `"1"`, `"2"`, … in that order. No actuator limits.
pub fn scenario(modes: &Modes, which: &[usize]) -> Scenario {
    scenario_with_actuators(modes, which, &[], LimitChecks::ALL)
}

/// One arm's actuator limits: `(velocity_limit, torque_limit)` per link
/// (rad/s, N·m).
pub type Actuators = [(Option<f64>, Option<f64>); 3];

/// [`scenario`] with `actuators[i]` on arm `i` (none on the arms past the
/// list) and the limit checks `checks`.
pub fn scenario_with_actuators(
    modes: &Modes,
    which: &[usize],
    actuators: &[Actuators],
    checks: LimitChecks,
) -> Scenario {
    let points: Vec<(f64, f64)> = which.iter().map(|&j| POINTS[j]).collect();
    let both = [Branch::Positive, Branch::Negative];
    scenario_at(modes, &points, &both, actuators, checks)
}

/// [`scenario_with_actuators`] with the candidates at `points` (object
/// frame, m) and the branches `branches`.
pub fn scenario_at(
    modes: &Modes,
    points: &[(f64, f64)],
    branches: &[Branch],
    actuators: &[Actuators],
    checks: LimitChecks,
) -> Scenario {
    let limit = |min: f64, max: f64| JointLimit::new(min..=max).expect("a valid limit");
    let links = |i: usize| -> Vec<Link> {
        let Some(limits) = actuators.get(i) else {
            return paper_links();
        };
        paper_links()
            .iter()
            .zip(limits)
            .map(|(l, &(velocity_limit, torque_limit))| {
                Link::new(LinkSpec {
                    length: l.length(),
                    mass: l.mass(),
                    com: l.com(),
                    inertia: l.inertia(),
                    velocity_limit,
                    torque_limit,
                })
                .expect("a valid link")
            })
            .collect()
    };
    let arm = |i: usize, name: &str, base: Vector2<f64>, grasp_angle, joint_limits| {
        Arm::new(ArmSpec {
            name: name.into(),
            base_in_world: base,
            grasp_angle,
            links: links(i),
            joint_limits,
        })
        .expect("a valid arm")
    };
    let b_limits = vec![limit(0.9, 3.1), limit(-3.1, 3.1), limit(-3.1, 3.1)];
    let arms = vec![
        arm(0, "A", Vector2::new(0.0, 0.0), 0.0, None),
        arm(
            1,
            "B",
            Vector2::new(0.85, 0.0),
            std::f64::consts::PI,
            Some(b_limits),
        ),
        arm(
            2,
            "C",
            Vector2::new(0.3, -0.2),
            std::f64::consts::FRAC_PI_2,
            None,
        ),
    ];
    let candidates = points
        .iter()
        .enumerate()
        .map(|(i, &(x, y))| {
            Candidate::new((i + 1).to_string(), Vector2::new(x, y)).expect("a valid candidate")
        })
        .collect();
    let trajectory = Trajectory::new(TrajectorySpec {
        t0: 0.5,
        tf: 2.5,
        samples: 21,
        x: Axis::RestToRest { from: 0.0, to: 0.3 },
        y: Axis::Quintic([1.0, 0.05, 0.0, 0.0, 0.0, 0.0]),
        psi: Axis::RestToRest {
            from: 0.17,
            to: 0.4,
        },
    })
    .expect("a valid trajectory");
    let object = Object::new(ObjectSpec {
        mass: 5.0,
        ixx: 0.04,
        iyy: 0.25,
        izz: 0.3,
        outline: None,
        holes: vec![],
    })
    .expect("a valid object");
    let settings = Settings::new(SettingsSpec {
        weights: modes.weights,
        normalization: modes.normalization,
        dexterity: modes.dexterity,
        power: modes.power,
        length_scale: 0.7,
        gravity: Vector2::new(0.0, -9.81),
        branches: branches.to_vec(),
        limits: checks,
    })
    .expect("valid settings");
    Scenario::new(object, arms, trajectory, candidates, settings).expect("a valid scenario")
}

/// Every candidate of `POINTS`, in order.
pub const ALL: [usize; 7] = [0, 1, 2, 3, 4, 5, 6];
