//! The fast path's answers against the direct evaluation of `direct.rs`:
//! every configuration's `(mag, c, d, r)` to 1e-9 and every infeasible arm
//! configuration with its reason, for one, two and three UR5 arms in every
//! mode.

use graspmap_engine::spatial::evaluate::evaluation;
use graspmap_engine::spatial::plan::SpatialArm;
use graspmap_engine::spatial::set::SpatialSet;

use super::direct::evaluate as reference;
use super::{arms, candidates, every_mode, fast, spec, task, tool, Mode};

fn assert_sweep_equals_reference(arms: &[&SpatialArm], mode: &Mode) {
    let cands = candidates();
    let traj = task();
    let spec = spec(arms, &cands, &traj, mode);
    let tools = vec![tool(); arms.len()];
    let direct = reference(&spec, &tools);
    let (scores, evaluated, sweep) = fast(spec);
    assert_eq!(evaluated as usize, direct.configurations.len());
    let feasible = direct
        .configurations
        .iter()
        .filter(|(_, s)| s.is_some())
        .count();
    assert!(
        feasible > 0 && feasible < direct.configurations.len(),
        "both kinds: {feasible} of {}",
        direct.configurations.len()
    );
    assert_eq!(scores.len(), feasible);
    for (key, expected) in &direct.configurations {
        match (expected, scores.get(key)) {
            (None, None) => {}
            (Some(e), Some(f)) => {
                assert!(
                    f.iter().all(|v| (0.0..=1.0 + 1e-12).contains(v)),
                    "{key:?} {f:?}"
                );
                for i in 0..4 {
                    assert!(
                        (e[i] - f[i]).abs() < 1e-9,
                        "{key:?} term {i}: direct {} fast {}",
                        e[i],
                        f[i]
                    );
                }
            }
            (e, f) => panic!("{key:?}: direct {e:?} fast {f:?}"),
        }
    }
    // Each infeasible arm configuration once, in order, with its reason.
    let got: Vec<(
        usize,
        usize,
        Option<usize>,
        graspmap_engine::track::Reason,
        f64,
    )> = sweep
        .infeasible()
        .iter()
        .map(|i| {
            let number = i
                .position
                .map(|p| sweep.set().listed(i.slot, i.candidate)[p].number);
            (i.slot, i.candidate, number, i.why.reason, i.why.at)
        })
        .collect();
    assert_eq!(got.len(), direct.infeasible.len());
    for (g, d) in got.iter().zip(&direct.infeasible) {
        assert_eq!((g.0, g.1, g.2, g.3), (d.0, d.1, d.2, d.3));
        assert!((g.4 - d.4).abs() < 1e-12, "{g:?} vs {d:?}");
    }
    // Every feasible arm configuration's actuator peaks.
    assert!(!direct.peaks.is_empty());
    for &((slot, cand, number), expected) in &direct.peaks {
        let listed = sweep.set().listed(slot, cand);
        let position = listed
            .iter()
            .position(|c| c.number == number)
            .expect("listed");
        let got = sweep.set().peaks(slot, cand, position).expect("feasible");
        for (g, e) in [got.velocity, got.torque].into_iter().zip(expected) {
            let (g, e) = (g.expect("limited joints"), e.expect("limited joints"));
            assert!(
                (g - e).abs() < 1e-9 * e.max(1.0),
                "{slot} {cand} {number}: {g} vs {e}"
            );
        }
    }
}

#[test]
fn a_pair_sweep_equals_the_direct_evaluation_in_every_mode() {
    let [a, b, _] = arms();
    for mode in every_mode() {
        assert_sweep_equals_reference(&[&a, &b], &mode);
    }
}

#[test]
fn a_three_arm_sweep_equals_the_direct_evaluation_in_every_mode() {
    let [a, b, c] = arms();
    // Fewer solutions per arm and candidate keep the reference quick.
    let a = SpatialArm {
        branch_joints: vec![2],
        branches: Some(vec!["-".into()]),
        ..a
    };
    let c = SpatialArm {
        branches: Some(vec!["++".into(), "-+".into()]),
        ..c
    };
    for mode in every_mode() {
        assert_sweep_equals_reference(&[&c, &a, &b], &mode);
    }
}

#[test]
fn a_one_arm_evaluation_equals_the_direct_evaluation_in_every_mode() {
    let [_, _, c] = arms();
    let cands = candidates();
    let traj = task();
    let arms = [&c];
    for mode in every_mode() {
        let spec = spec(&arms, &cands, &traj, &mode);
        let direct = reference(&spec, &[tool()]);
        let ev = evaluation(&SpatialSet::new(spec));
        let mut checked = 0;
        for ((cand, number), expected) in &direct.configurations {
            let result = ev.results[cand[0]]
                .solutions
                .iter()
                .find(|s| s.number == number[0])
                .expect("listed");
            match (expected, &result.outcome) {
                (None, Err(_)) => {}
                (Some(e), Ok(s)) => {
                    let f = [s.scores.mag, s.scores.c, s.scores.d, s.scores.r];
                    for i in 0..4 {
                        assert!((e[i] - f[i]).abs() < 1e-9, "{cand:?} {number:?} term {i}");
                    }
                    checked += 1;
                }
                (e, f) => panic!("{cand:?} {number:?}: {e:?} vs {f:?}"),
            }
        }
        assert!(checked > 4, "{checked}");
        // Every configuration the reference lists is listed, and no other.
        let listed: usize = ev.results.iter().map(|r| r.solutions.len()).sum();
        assert_eq!(listed, direct.configurations.len());
    }
}
