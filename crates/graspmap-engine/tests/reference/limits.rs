//! Actuator limits against the direct evaluation: the literal reference
//! checks `|thetadot_j| > velocity_limit_j` and `|tau_j| > torque_limit_j`
//! (its torques from the model's closed-form mass matrix) and normalises over its
//! own list of feasible configurations; the engine must agree on which
//! configurations fail, on every score and on the actuator peaks.

use nalgebra::{Matrix3, Vector2, Vector3};

use graspmap_engine::evaluate::evaluation;
use graspmap_engine::mag::ConfigSet;
use graspmap_engine::model::{
    Arm, ArmSpec, Axis, Branch, Candidate, Dexterity, LimitChecks, Link, LinkSpec, Normalization,
    Object, ObjectSpec, Power, Scenario, Settings, SettingsSpec, Trajectory, TrajectorySpec,
    Weights,
};
use graspmap_engine::track::{Peaks, Reason};

use super::direct::{all_scores, direct, Direct};
use super::sweeps::{assert_sweep_equals_direct, engine_scores};
use super::{paper_links, scenario_with_actuators, Modes};

/// The reference scenario with actuator limits that fail some arm
/// configurations of A and B for each reason (each limit at least 1 % away
/// from the peaks it separates, so that the reference's finite-difference
/// torques cannot tip a case).
fn limited(normalization: Normalization, checks: LimitChecks) -> Scenario {
    let modes = Modes {
        normalization,
        dexterity: Dexterity::Contact,
        power: Power::Net,
        weights: Weights::EQUAL,
    };
    let a = [(Some(1.0), Some(35.0)), (None, None), (Some(0.75), None)];
    let b = [
        (None, Some(75.0)),
        (Some(1.0), Some(40.0)),
        (Some(2.0), None),
    ];
    scenario_with_actuators(&modes, &super::ALL, &[a, b], checks)
}

const ALL: LimitChecks = LimitChecks::ALL;

fn reasons(set: &ConfigSet) -> Vec<Reason> {
    let k = set.scenario().candidates().len();
    let nb = set.branches().len();
    (0..set.slots())
        .flat_map(|s| (0..k).flat_map(move |c| (0..nb).map(move |b| (s, c, b))))
        .filter_map(|(s, c, b)| set.arm_terms(s, c, b).as_ref().err().map(|e| e.reason))
        .collect()
}

#[test]
fn sweeps_with_actuator_limits_equal_the_direct_evaluation_with_every_switch() {
    let off = |velocity, torque| LimitChecks {
        position: true,
        velocity,
        torque,
    };
    for norm in [Normalization::Global, Normalization::PerInstant] {
        for checks in [ALL, off(false, true), off(true, false), off(false, false)] {
            let sc = limited(norm, checks);
            assert_sweep_equals_direct(&sc, &[0, 1]);
            let alone = reasons(&ConfigSet::new(&sc, &[0]));
            let both = reasons(&ConfigSet::new(&sc, &[0, 1]));
            for (reason, on) in [
                (Reason::VelocityLimit, checks.velocity),
                (Reason::TorqueLimit, checks.torque),
            ] {
                assert_eq!(alone.contains(&reason), on, "{checks:?} {reason:?}");
                assert_eq!(both.contains(&reason), on, "{checks:?} {reason:?}");
            }
        }
    }
    // Without the position check, arm B's joint limits fail nothing.
    let sc = limited(
        Normalization::Global,
        LimitChecks {
            position: false,
            ..ALL
        },
    );
    assert!(!reasons(&ConfigSet::new(&sc, &[0, 1])).contains(&Reason::JointLimit));
    assert_sweep_equals_direct(&sc, &[0, 1]);
}

#[test]
fn one_arm_scores_with_actuator_limits_equal_the_direct_evaluation() {
    let sc = limited(Normalization::Global, ALL);
    for arm in [0, 1] {
        let ev = evaluation(&ConfigSet::new(&sc, &[arm]));
        let mut failed = 0;
        for ((cands, branches), expected) in all_scores(&sc, &[arm]) {
            let b = sc
                .settings()
                .branches()
                .iter()
                .position(|x| *x == branches[0]);
            match (
                expected,
                ev.results[cands[0]].branches[b.expect("requested")].1,
            ) {
                (None, Err(_)) => failed += 1,
                (Some(e), Ok(s)) => {
                    for (x, y) in e.iter().zip([s.mag, s.c, s.d, s.r]) {
                        assert!((x - y).abs() < 1e-9);
                    }
                }
                (e, f) => panic!("{cands:?} {branches:?}: {e:?} vs {f:?}"),
            }
        }
        assert!(failed >= 2, "arm {arm}");
    }
}

fn close(a: Option<f64>, b: Option<f64>, tol: f64) -> bool {
    match (a, b) {
        (Some(a), Some(b)) => (a - b).abs() <= tol * b.abs(),
        (a, b) => a == b,
    }
}

#[test]
fn the_peaks_equal_the_direct_ones_alone_and_in_a_pair_and_above_one_when_unchecked() {
    let unchecked = LimitChecks {
        position: true,
        velocity: false,
        torque: false,
    };
    let mut above_one = 0;
    for checks in [ALL, unchecked] {
        let sc = limited(Normalization::Global, checks);
        let k = sc.candidates().len();
        let br = sc.settings().branches().to_vec();
        for arms in [vec![0], vec![1], vec![0, 1]] {
            let set = ConfigSet::new(&sc, &arms);
            for slot in 0..arms.len() {
                for c in 0..k {
                    for (b, &branch) in br.iter().enumerate() {
                        let Ok(terms) = set.arm_terms(slot, c, b) else {
                            continue;
                        };
                        // The peaks of one arm do not depend on its partner:
                        // take the first feasible one on another candidate.
                        let mut cands = vec![c; arms.len()];
                        if arms.len() == 2 {
                            let other = 1 - slot;
                            let Some(p) =
                                (0..k).find(|&p| p != c && set.arm_terms(other, p, b).is_ok())
                            else {
                                continue;
                            };
                            cands[other] = p;
                        }
                        let d = direct(&sc, &arms, &cands, &vec![branch; arms.len()])
                            .expect("feasible on both arms");
                        let [v, t] = d.peaks[slot];
                        assert!(close(terms.peaks.velocity, v, 1e-12), "{arms:?} {c} {b}");
                        assert!(close(terms.peaks.torque, t, 1e-8), "{arms:?} {c} {b}");
                        above_one += usize::from(terms.peaks.torque.is_some_and(|p| p > 1.0));
                        above_one += usize::from(terms.peaks.velocity.is_some_and(|p| p > 1.0));
                    }
                }
            }
        }
    }
    assert!(above_one >= 4, "{above_one}");
}

#[test]
fn the_peaks_are_the_maxima_read_from_the_time_series() {
    let sc = limited(Normalization::PerInstant, ALL);
    let mut checked = 0;
    for arm in [0, 1] {
        let set = ConfigSet::new(&sc, &[arm]);
        let links = sc.arms()[arm].links();
        for c in 0..sc.candidates().len() {
            for b in 0..2 {
                let (Ok(terms), Ok(series)) = (set.arm_terms(0, c, b), set.series(c, b)) else {
                    continue;
                };
                let mut peaks = Peaks::default();
                for s in &series {
                    for (j, link) in links.iter().enumerate() {
                        let up = |p: &mut Option<f64>, v: f64, l: Option<f64>| {
                            if let Some(l) = l {
                                *p = Some(p.map_or(v.abs() / l, |p: f64| p.max(v.abs() / l)));
                            }
                        };
                        up(&mut peaks.velocity, s.state.qdot[j], link.velocity_limit());
                        up(&mut peaks.torque, s.state.tau[j], link.torque_limit());
                    }
                }
                assert_eq!(terms.peaks, peaks, "arm {arm} candidate {c} branch {b}");
                assert!(peaks.velocity.is_some() && peaks.torque.is_some());
                checked += 1;
            }
        }
    }
    assert!(checked >= 10, "{checked}");
}

/// One arm (the paper's links at the origin) and an object sliding along
/// `x` at 0.1 m/s for 2 s. Candidate 1 puts the wrist on the `x` axis and
/// moving outwards, `1e-15` m short of full reach (1.4 m) at `tf`: there
/// `theta2` is about `8e-8` rad, `sigma_min / sigma_max` of `J` about
/// `8e-9` (just above the singularity threshold) and the joint rates about
/// 4e6 rad/s. The other candidates stay well inside the workspace.
fn near_singular(velocity_limit: Option<f64>) -> Scenario {
    let links: Vec<Link> = paper_links()
        .iter()
        .map(|l| {
            Link::new(LinkSpec {
                length: l.length(),
                mass: l.mass(),
                com: l.com(),
                inertia: l.inertia(),
                velocity_limit,
                torque_limit: None,
            })
            .expect("a valid link")
        })
        .collect();
    let arm = Arm::new(ArmSpec {
        name: "A".into(),
        base_in_world: Vector2::zeros(),
        grasp_angle: 0.0,
        links,
        joint_limits: None,
    })
    .expect("valid");
    let points = [
        (0.7 - 1e-15, -0.3),
        (0.0, -0.3),
        (-0.2, -0.1),
        (0.2, 0.1),
        (0.3, -0.3),
        (-0.3, 0.2),
    ];
    let candidates = points
        .iter()
        .enumerate()
        .map(|(i, &(x, y))| Candidate::new((i + 1).to_string(), Vector2::new(x, y)))
        .collect::<Result<_, _>>()
        .expect("valid");
    let trajectory = Trajectory::new(TrajectorySpec {
        t0: 0.0,
        tf: 2.0,
        samples: 41,
        x: Axis::Quintic([0.9, 0.1, 0.0, 0.0, 0.0, 0.0]),
        y: Axis::Constant(0.3),
        psi: Axis::Constant(0.0),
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
    let settings = Settings::new(SettingsSpec::default()).expect("valid");
    Scenario::new(object, vec![arm], trajectory, candidates, settings).expect("valid")
}

/// `sigma_min / sigma_max` of the 3R Jacobian (docs/model.md §2, eq. 11) at `q`.
fn sigma_ratio(arm: &Arm, q: &Vector3<f64>) -> f64 {
    let l: Vec<f64> = arm.links().iter().map(|l| l.length()).collect();
    let (a1, a12, a123) = (q[0], q[0] + q[1], q[0] + q[1] + q[2]);
    let j = Matrix3::new(
        -(l[0] * a1.sin() + l[1] * a12.sin() + l[2] * a123.sin()),
        -(l[1] * a12.sin() + l[2] * a123.sin()),
        -l[2] * a123.sin(),
        l[0] * a1.cos() + l[1] * a12.cos() + l[2] * a123.cos(),
        l[1] * a12.cos() + l[2] * a123.cos(),
        l[2] * a123.cos(),
        1.0,
        1.0,
        1.0,
    );
    let sv = j.svd(false, false).singular_values;
    sv.min() / sv.max()
}

#[test]
fn a_realistic_velocity_limit_rejects_a_near_singular_grasp_and_renormalises_the_others() {
    let free = near_singular(None);
    let capped = near_singular(Some(3.0));
    let (tf, last) = (2.0, 40);
    // Without a limit the near-singular grasp passes: its Jacobian's ratio at
    // tf is just above 1e-9, its rates enormous, its power the set's maximum.
    let free_set = ConfigSet::new(&free, &[0]);
    let (mut worst_ratio, mut top_power) = (f64::INFINITY, 0.0_f64);
    for b in 0..2 {
        let series = free_set.series(0, b).expect("feasible without a limit");
        let end = &series[last];
        worst_ratio = worst_ratio.min(sigma_ratio(&free.arms()[0], &end.state.q));
        assert!(end.state.qdot.amax() > 1e6, "{:?}", end.state.qdot);
        top_power = top_power.max(end.state.power);
    }
    assert!(
        worst_ratio > 1e-9 && worst_ratio < 1e-8,
        "sigma ratio {worst_ratio}"
    );
    // With 3 rad/s on every joint it fails velocity_limit, first at tf.
    let capped_ev = evaluation(&ConfigSet::new(&capped, &[0]));
    for (_, outcome) in &capped_ev.results[0].branches {
        let e = outcome.expect_err("too fast");
        assert_eq!((e.reason, e.at), (Reason::VelocityLimit, tf));
    }
    // The others: feasible both ways, their rates within 3 rad/s. Their
    // expected scores follow from the old ones and the maxima taken
    // directly over the feasible set, with and without the rejected grasp:
    // `1 - r = mean(P) / P_max` and `d = mean(D) / D_max` (global).
    let directs: Vec<Vec<Direct>> = (0..free.candidates().len())
        .map(|c| {
            [Branch::Positive, Branch::Negative]
                .iter()
                .map(|&b| direct(&free, &[0], &[c], &[b]).expect("feasible without a limit"))
                .collect()
        })
        .collect();
    // The maxima over the candidates from `from` on, of power (`pow`) or
    // `det(J)²` (`dex`).
    let max_over = |from: usize, power: bool| {
        directs[from..]
            .iter()
            .flatten()
            .flat_map(|d| if power { &d.pow[0] } else { &d.dex[0] }.iter().copied())
            .fold(0.0, f64::max)
    };
    let (p_old, p_new) = (max_over(0, true), max_over(1, true));
    let (d_old, d_new) = (max_over(0, false), max_over(1, false));
    assert!(p_old > 1e6 * p_new, "{p_old} vs {p_new}");
    assert!((top_power - p_old).abs() < 1e-9 * p_old, "held at tf");
    let free_ev = evaluation(&free_set);
    let w = free.settings().weights();
    let t = free.trajectory().samples();
    let mean = |v: &[f64]| -> f64 {
        let h = 1.0 / (t - 1) as f64;
        v.iter()
            .enumerate()
            .map(|(k, x)| h * if k == 0 || k == t - 1 { 0.5 } else { 1.0 } * x)
            .sum()
    };
    for (c, per_branch) in directs.iter().enumerate().skip(1) {
        for (b, d) in per_branch.iter().enumerate() {
            let old = free_ev.results[c].branches[b].1.expect("feasible");
            let new = capped_ev.results[c].branches[b].1.expect("feasible");
            let (p, q) = (mean(&d.pow[0]), mean(&d.dex[0]));
            assert!(
                (old.r - (1.0 - p / p_old)).abs() < 1e-9,
                "pressed towards 1"
            );
            assert!(old.r > 1.0 - 1e-6, "{}", old.r);
            let (r, dd) = (1.0 - p / p_new, q / d_new);
            assert!((new.r - r).abs() < 1e-9, "r of {c}/{b}: {} vs {r}", new.r);
            assert!((new.d - dd).abs() < 1e-9, "d of {c}/{b}: {} vs {dd}", new.d);
            assert!((old.d - q / d_old).abs() < 1e-9);
            assert_eq!(new.c, old.c);
            assert!((new.mag - (w.c() * new.c + w.d() * dd + w.r() * r)).abs() < 1e-9);
            assert!(new.r < old.r - 0.03, "r drops: {} -> {}", old.r, new.r);
        }
    }
    // And the literal reference agrees with every new score.
    let (fast, _) = engine_scores(&capped, &[0]);
    for (key, expected) in all_scores(&capped, &[0]) {
        match (expected, fast.get(&key)) {
            (None, None) => assert_eq!(key.0, vec![0]),
            (Some(e), Some(f)) => {
                assert!(
                    e.iter().zip(f).all(|(x, y)| (x - y).abs() < 1e-9),
                    "{key:?}"
                )
            }
            (e, f) => panic!("{key:?}: {e:?} vs {f:?}"),
        }
    }
}
