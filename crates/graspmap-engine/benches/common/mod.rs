//! The paper's set-up built with the engine's own constructors, for the
//! benchmarks and the example: the numbers of `examples/paper.json` at the
//! repository's top (two RRR arms facing each other across the object, the
//! rest-to-rest quintic over 2 s, equal weights, both branches), with the
//! candidates, the samples and the arms as the caller asks.

use nalgebra::Vector2;

use graspmap_engine::geometry::{contains, distance_to_boundary};
use graspmap_engine::model::{
    Arm, ArmSpec, Axis, Candidate, Dexterity, Link, LinkSpec, Object, ObjectSpec, Scenario,
    Settings, SettingsSpec, Trajectory, TrajectorySpec,
};

/// The object's outline in the object frame, m: an L-shaped block.
pub const OUTLINE: [(f64, f64); 6] = [
    (-0.44, -0.18),
    (0.31, -0.18),
    (0.31, 0.22),
    (0.06, 0.22),
    (0.06, 0.02),
    (-0.44, 0.02),
];

/// The paper's 16 candidates (its Fig. 3), m.
pub const PAPER_POINTS: [(f64, f64); 16] = [
    (-0.315, -0.18),
    (-0.44, -0.18),
    (-0.44, 0.02),
    (-0.315, 0.02),
    (-0.19, 0.02),
    (-0.065, 0.02),
    (0.06, 0.02),
    (0.06, 0.22),
    (0.185, 0.22),
    (0.31, 0.22),
    (0.31, 0.02),
    (0.31, -0.18),
    (0.185, -0.18),
    (0.06, -0.18),
    (-0.065, -0.18),
    (-0.19, -0.18),
];

fn outline() -> Vec<Vector2<f64>> {
    OUTLINE.iter().map(|&(x, y)| Vector2::new(x, y)).collect()
}

/// A small deterministic generator (SplitMix64), uniform in `[0, 1)`.
fn uniform(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
}

/// The paper's 16 points for `k = 16`, else `k` points drawn uniformly
/// (seed 1) inside the outline.
pub fn points(k: usize) -> Vec<Vector2<f64>> {
    if k == 16 {
        return PAPER_POINTS
            .iter()
            .map(|&(x, y)| Vector2::new(x, y))
            .collect();
    }
    let outline = outline();
    let mut seed = 1u64;
    let mut pts = Vec::with_capacity(k);
    while pts.len() < k {
        let p = Vector2::new(
            -0.44 + 0.75 * uniform(&mut seed),
            -0.18 + 0.40 * uniform(&mut seed),
        );
        if contains(&outline, p) {
            pts.push(p);
        }
    }
    pts
}

/// The candidates of `"candidates": {"grid": {"spacing": spacing}}` on the
/// paper's object, as the service places them: the points `lo + (i s, j s)`
/// from the outline's lower-left corner, row by row, inside the outline or
/// within 1e-9 m of it (545 points at 2 cm).
pub fn grid(spacing: f64) -> Vec<Vector2<f64>> {
    let outline = outline();
    let steps = |width: f64| (width / spacing + 1e-9).floor() as usize + 1;
    let (lo, hi) = (Vector2::new(-0.44, -0.18), Vector2::new(0.31, 0.22));
    let (nx, ny) = (steps(hi.x - lo.x), steps(hi.y - lo.y));
    let xs: Vec<f64> = (0..nx).map(|i| lo.x + i as f64 * spacing).collect();
    (0..ny)
        .map(|j| lo.y + j as f64 * spacing)
        .flat_map(|y| xs.iter().map(move |&x| Vector2::new(x, y)))
        .filter(|&p| contains(&outline, p) || distance_to_boundary(p, &outline) <= 1e-9)
        .collect()
}

fn arm(name: &str, base: (f64, f64), grasp_angle: f64) -> Arm {
    let links = [
        (0.8, 3.0, 0.4, 0.16000000000000003),
        (0.6, 2.0, 0.3, 0.06),
        (0.4, 1.0, 0.2, 0.013333333333333336),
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
    .collect();
    Arm::new(ArmSpec {
        name: name.into(),
        base_in_world: Vector2::new(base.0, base.1),
        grasp_angle,
        links,
        joint_limits: None,
    })
    .expect("a valid arm")
}

/// The paper's scenario with these candidate points, `samples` samples,
/// the dexterity `dexterity`, and a third arm "C" (the paper's arm at
/// (0.2, −0.4)) when `third_arm`.
pub fn paper(
    points: &[Vector2<f64>],
    samples: usize,
    dexterity: Dexterity,
    third_arm: bool,
) -> Scenario {
    let object = Object::new(ObjectSpec {
        mass: 5.0,
        ixx: 0.04,
        iyy: 0.25,
        izz: 0.3,
        outline: Some(outline()),
        holes: vec![],
    })
    .expect("a valid object");
    let mut arms = vec![
        arm("A", (0.0, 0.0), 0.0),
        arm("B", (0.85, 0.0), std::f64::consts::PI),
    ];
    if third_arm {
        arms.push(arm("C", (0.2, -0.4), 0.0));
    }
    let trajectory = Trajectory::new(TrajectorySpec {
        t0: 0.0,
        tf: 2.0,
        samples,
        x: Axis::Quintic([0.0, 0.0, 0.0, 0.625, -0.46875, 0.09375]),
        y: Axis::Constant(1.0),
        psi: Axis::Constant(0.17453292519943295),
    })
    .expect("a valid trajectory");
    let candidates = points
        .iter()
        .enumerate()
        .map(|(i, p)| Candidate::new((i + 1).to_string(), *p).expect("a valid candidate"))
        .collect();
    let settings = Settings::new(SettingsSpec {
        dexterity,
        ..SettingsSpec::default()
    })
    .expect("valid settings");
    Scenario::new(object, arms, trajectory, candidates, settings).expect("a valid scenario")
}
