//! Properties of the spatial set against hand counts and the reference's
//! numbers: chunking, candidate order, `evaluated`, ties, the one-arm
//! selection rules, the Euler reading's quarter turn, the pool's progress
//! and stop flag.

use std::f64::consts::FRAC_PI_2;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use graspmap_engine::compute::{Pool, Prepared};
use graspmap_engine::cooperate::{Partial, RANK_TIE};
use graspmap_engine::model::{Axis, Dexterity, Normalization, Power, Weights, WeightsSpec};
use graspmap_engine::spatial::evaluate::{evaluation, CandidateResult};
use graspmap_engine::spatial::plan::{SetSpec, SpatialArm};
use graspmap_engine::spatial::set::SpatialSet;
use graspmap_engine::spatial::sweep::SpatialSweep;
use graspmap_engine::spatial::track::AngularRates;
use graspmap_engine::track::Reason;
use graspmap_engine::Error;

use super::direct::{evaluate as reference, Key};
use super::{arms, candidates, every_mode, fast, key, spec, task, tool, Mode};

fn mode(normalization: Normalization, dexterity: Dexterity, angular_rates: AngularRates) -> Mode {
    Mode {
        normalization,
        dexterity,
        power: Power::Net,
        angular_rates,
    }
}

#[test]
fn a_chunked_sweep_in_any_order_equals_the_whole() {
    let [a, b, _] = arms();
    let arms = [&a, &b];
    let (cands, traj) = (candidates(), task());
    let m = mode(
        Normalization::PerInstant,
        Dexterity::Grasp,
        AngularRates::Euler,
    );
    let sweep = SpatialSweep::new(SpatialSet::new(spec(&arms, &cands, &traj, &m))).expect("small");
    let whole = sweep.fill(0..sweep.assignments(), Partial::with_pareto(5));
    assert_eq!(whole.evaluated, sweep.evaluated());
    for len in [1, 3, 7, 19] {
        let mut parts: Vec<Partial> = sweep
            .chunks(len)
            .map(|r| sweep.fill(r, Partial::with_pareto(5)))
            .collect();
        parts.reverse();
        let turn = len as usize % parts.len();
        parts.rotate_left(turn);
        let merged = parts
            .into_iter()
            .fold(Partial::with_pareto(5), Partial::merge);
        assert_eq!(merged.evaluated, whole.evaluated);
        assert_eq!(merged.feasible, whole.feasible);
        assert_eq!(
            merged.into_ranking_and_front(),
            whole.clone().into_ranking_and_front(),
            "len {len}"
        );
    }
    // The pool's chunks too.
    let pool = Pool::new(2).expect("pool");
    let never = AtomicBool::new(false);
    let pooled = pool
        .sweep_into(&sweep, &Partial::with_pareto(5), &never, &|_| {})
        .expect("runs");
    assert_eq!(pooled.evaluated, whole.evaluated);
    assert_eq!(
        pooled.into_ranking_and_front(),
        whole.into_ranking_and_front()
    );
}

#[test]
fn listing_the_candidates_in_another_order_changes_only_their_order() {
    let [a, b, _] = arms();
    let arms = [&a, &b];
    let traj = task();
    let cands = candidates();
    // New position i holds old candidate perm[i].
    let perm = [3, 0, 4, 2, 1];
    let shuffled: Vec<_> = perm.iter().map(|&i| cands[i]).collect();
    for m in every_mode() {
        let (before, evaluated, _) = fast(spec(&arms, &cands, &traj, &m));
        let (after, again, _) = fast(spec(&arms, &shuffled, &traj, &m));
        assert_eq!(evaluated, again);
        assert_eq!(before.len(), after.len());
        for ((c, numbers), s) in &after {
            let original: Vec<usize> = c.iter().map(|&i| perm[i]).collect();
            let t = before[&(original, numbers.clone())];
            assert_eq!(s.map(f64::to_bits), t.map(f64::to_bits));
        }
    }
}

#[test]
fn evaluated_counts_every_listed_solution_combination_of_distinct_candidates() {
    // Arm A lists all 8 UR solutions where it reaches, arm B the 4 with a
    // positive elbow; A cannot reach the +x face (candidate 1), B neither
    // −x face (0), neither reaches the far one (3 here).
    let [a, b, _] = arms();
    let arms = [&a, &b];
    let all = candidates();
    let cands = [all[0], all[1], all[2], all[4]];
    let traj = task();
    let m = mode(
        Normalization::Global,
        Dexterity::Contact,
        AngularRates::Velocity,
    );
    let sweep = SpatialSweep::new(SpatialSet::new(spec(&arms, &cands, &traj, &m))).expect("small");
    let counts = |slot| {
        (0..4)
            .map(|c| sweep.set().listed(slot, c).len())
            .collect::<Vec<_>>()
    };
    assert_eq!(counts(0), [8, 0, 8, 0]);
    assert_eq!(counts(1), [0, 4, 4, 0]);
    // Σ_{a≠b} l_A(a) l_B(b) = 8 (4 + 4) + 8 · 4 (a = 0: b = 1, 2; a = 2: b = 1).
    assert_eq!(sweep.evaluated(), 96);
    assert_eq!(sweep.chunk(0..sweep.assignments(), 1).evaluated, 96);
    // The candidates with no listed solution are infeasible entries of their own.
    let unlisted: Vec<(usize, usize)> = sweep
        .infeasible()
        .iter()
        .filter(|i| i.position.is_none())
        .map(|i| (i.slot, i.candidate))
        .collect();
    assert_eq!(unlisted, [(0, 1), (0, 3), (1, 0), (1, 3)]);
}

/// Weights on `C` alone: every solution combination of an assignment ties.
fn c_only() -> Weights {
    Weights::new(WeightsSpec {
        c: 1.0,
        d: 0.0,
        r: 0.0,
    })
    .expect("valid")
}

#[test]
fn ties_go_by_candidates_then_solution_numbers_arm_a_first() {
    let [a, b, _] = arms();
    let arms = [&a, &b];
    let (cands, traj) = (candidates(), task());
    let m = mode(
        Normalization::Global,
        Dexterity::Contact,
        AngularRates::Velocity,
    );
    let sp = || SetSpec {
        weights: c_only(),
        ..spec(&arms, &cands, &traj, &m)
    };
    let direct = reference(&sp(), &[tool(), tool()]);
    let sweep = SpatialSweep::new(SpatialSet::new(sp())).expect("small");
    let got: Vec<Key> = sweep
        .chunk(0..sweep.assignments(), usize::MAX / 4)
        .into_ranking()
        .iter()
        .map(|r| key(&sweep, r))
        .collect();
    // By hand: C descending; equal C (the same candidates either way
    // round, every solution combination) by candidates, then numbers.
    let mut rows: Vec<(f64, Key)> = direct
        .configurations
        .iter()
        .filter_map(|(k, s)| Some((s.as_ref()?[0], k.clone())))
        .collect();
    rows.sort_by(|x, y| y.0.total_cmp(&x.0));
    let mut expected = vec![];
    let mut i = 0;
    while i < rows.len() {
        let end = i + rows[i..]
            .iter()
            .take_while(|r| rows[i].0 - r.0 < 1e-9)
            .count();
        if let Some(next) = rows.get(end) {
            assert!(rows[end - 1].0 - next.0 > 1e-6, "groups well apart");
        }
        let mut group: Vec<_> = rows[i..end].iter().map(|r| r.1.clone()).collect();
        group.sort();
        expected.extend(group);
        i = end;
    }
    assert!(expected.len() > 8, "{}", expected.len());
    assert_eq!(got, expected);
}

#[test]
fn the_one_arm_rules_pick_solutions_labels_and_the_best_as_the_reference_numbers_say() {
    let [_, _, c] = arms();
    let (cands, traj) = (candidates(), task());
    // Requested: two labels that occur and one that never does.
    let c = SpatialArm {
        branches: Some(vec![
            "--".into(),
            "+-".into(),
            "++".into(),
            "-+".into(),
            "+".into(),
        ]),
        ..c
    };
    let arms = [&c];
    for m in every_mode() {
        let direct = reference(&spec(&arms, &cands, &traj, &m), &[tool()]);
        let ev = evaluation(&SpatialSet::new(spec(&arms, &cands, &traj, &m)));
        let label = |cand: usize, number: usize| {
            let s = ev.results[cand]
                .solutions
                .iter()
                .find(|s| s.number == number);
            s.expect("listed").branch.clone()
        };
        let mag = |cand: usize, number: usize| {
            direct
                .configurations
                .iter()
                .find(|(k, _)| k.0[0] == cand && k.1[0] == number)
                .and_then(|(_, s)| s.map(|s| s[0]))
        };
        let labels = ["+", "++", "+-", "-+", "--"];
        // Per candidate: the best number, each label's best mag.
        let mut per_label: Vec<Vec<Option<f64>>> = vec![];
        for (cand, result) in ev.results.iter().enumerate() {
            let feasible: Vec<(usize, f64)> = result
                .solutions
                .iter()
                .filter_map(|s| Some((s.number, mag(cand, s.number)?)))
                .collect();
            let top = feasible
                .iter()
                .map(|f| f.1)
                .fold(f64::NEG_INFINITY, f64::max);
            let best = feasible.iter().find(|f| top - f.1 <= RANK_TIE).map(|f| f.0);
            assert_eq!(result.best_solution, best, "candidate {cand}");
            let mags: Vec<Option<f64>> = labels
                .iter()
                .map(|l| {
                    feasible
                        .iter()
                        .filter(|f| label(cand, f.0) == *l)
                        .map(|f| f.1)
                        .reduce(f64::max)
                })
                .collect();
            let top = mags
                .iter()
                .flatten()
                .copied()
                .fold(f64::NEG_INFINITY, f64::max);
            let best = (0..5).find(|&l| mags[l].is_some_and(|v| top - v <= RANK_TIE));
            assert_eq!(result.best_branch, best.map(|l| labels[l].to_string()));
            per_label.push(mags);
        }
        assert_eq!(
            ev.results[4].unlisted.map(|u| u.reason),
            Some(Reason::Unreachable)
        );
        assert!(ev.results[4].solutions.is_empty());
        // The summary, "+" never occurring.
        let summary: Vec<(String, usize)> = ev
            .branch_summary
            .iter()
            .map(|s| (s.branch.clone(), s.feasible))
            .collect();
        let want: Vec<(String, usize)> = (0..5)
            .map(|l| {
                (
                    labels[l].to_string(),
                    per_label.iter().filter(|m| m[l].is_some()).count(),
                )
            })
            .collect();
        assert_eq!(summary, want);
        assert_eq!(ev.branch_summary[0].mean_mag, None);
        assert_eq!(ev.branch_summary[0].best_mag, None);
        for (l, s) in ev.branch_summary.iter().enumerate().skip(1) {
            let mags: Vec<f64> = per_label.iter().filter_map(|m| m[l]).collect();
            let mean = mags.iter().sum::<f64>() / mags.len() as f64;
            assert!((s.mean_mag.expect("feasible") - mean).abs() < 1e-9);
        }
        // No candidate is feasible on "+": nothing to recommend.
        assert_eq!(ev.recommended_branch, None);
        // The best: the highest mag, then the earlier candidate, then the lower number.
        let mut all: Vec<(f64, usize, usize)> = direct
            .configurations
            .iter()
            .filter_map(|(k, s)| Some((s.as_ref()?[0], k.0[0], k.1[0])))
            .collect();
        let top = all.iter().map(|x| x.0).fold(f64::NEG_INFINITY, f64::max);
        all.retain(|x| top - x.0 <= RANK_TIE);
        all.sort_by_key(|x| (x.1, x.2));
        let best = ev.best.as_ref().expect("feasible");
        assert_eq!((best.candidate, best.solution), (all[0].1, all[0].2));
        assert_eq!(best.branch, label(all[0].1, all[0].2));
    }
}

#[test]
fn the_recommended_label_has_the_best_mean_over_the_candidates_feasible_on_every_label() {
    let [_, _, c] = arms();
    let (cands, traj) = (candidates(), task());
    let c = SpatialArm {
        branch_joints: vec![2],
        branches: None,
        ..c
    };
    let arms = [&c];
    let m = mode(
        Normalization::Global,
        Dexterity::Contact,
        AngularRates::Velocity,
    );
    let ev = evaluation(&SpatialSet::new(spec(&arms, &cands, &traj, &m)));
    let labels: Vec<&str> = ev
        .branch_summary
        .iter()
        .map(|s| s.branch.as_str())
        .collect();
    assert_eq!(labels, ["+", "-"]);
    let branch_mag = |r: &CandidateResult, l: &str| {
        r.solutions
            .iter()
            .filter(|s| s.branch == l)
            .filter_map(|s| s.outcome.as_ref().ok().map(|o| o.scores.mag))
            .reduce(f64::max)
    };
    let both: Vec<(f64, f64)> = ev
        .results
        .iter()
        .filter_map(|r| Some((branch_mag(r, "+")?, branch_mag(r, "-")?)))
        .collect();
    assert!(!both.is_empty());
    let (plus, minus) = both
        .iter()
        .fold((0.0, 0.0), |acc, m| (acc.0 + m.0, acc.1 + m.1));
    let want = if minus - plus > RANK_TIE * both.len() as f64 {
        "-"
    } else {
        "+"
    };
    assert_eq!(ev.recommended_branch.as_deref(), Some(want));
}

#[test]
fn the_euler_reading_at_a_quarter_turn_of_pitch_leaves_nothing_feasible() {
    let [_, _, c] = arms();
    let arms = [&c];
    let cands = candidates();
    let mut traj = task();
    traj.axes[3] = Axis::Constant(0.0);
    traj.axes[4] = Axis::Constant(FRAC_PI_2);
    let m = mode(Normalization::Global, Dexterity::Grasp, AngularRates::Euler);
    let ev = evaluation(&SpatialSet::new(spec(&arms, &cands, &traj, &m)));
    assert_eq!(ev.best, None);
    let mut listed = 0;
    for r in &ev.results {
        for s in &r.solutions {
            assert_eq!(
                s.outcome.as_ref().err().map(|e| (e.reason, e.at)),
                Some((Reason::Singular, 0.0))
            );
            listed += 1;
        }
    }
    assert!(listed > 0);
    assert!(ev.branch_summary.iter().all(|s| s.feasible == 0));
}

#[test]
fn the_pool_reports_progress_through_both_passes_and_stops_when_asked() {
    let [a, b, _] = arms();
    let arms = [&a, &b];
    let (cands, traj) = (candidates(), task());
    let m = mode(
        Normalization::Global,
        Dexterity::Grasp,
        AngularRates::Velocity,
    );
    let pool = Pool::new(2).expect("pool");
    let seen = AtomicU64::new(0);
    let last = AtomicU64::new(0);
    let progress = |p: Prepared| {
        assert_eq!(p.total, 2 * 2 * 5);
        seen.fetch_add(1, Ordering::Relaxed);
        last.fetch_max(p.done, Ordering::Relaxed);
    };
    let never = AtomicBool::new(false);
    let set = pool
        .prepare_spatial(spec(&arms, &cands, &traj, &m), &never, &progress)
        .expect("runs");
    assert_eq!(seen.load(Ordering::Relaxed), 20);
    assert_eq!(last.load(Ordering::Relaxed), 20);
    // The same set as on one thread, bit for bit.
    let (one, _, _) = fast(spec(&arms, &cands, &traj, &m));
    let sweep = SpatialSweep::new(set).expect("small");
    let rows = sweep
        .chunk(0..sweep.assignments(), usize::MAX / 4)
        .into_ranking();
    assert_eq!(rows.len(), one.len());
    for row in &rows {
        let s = row.scores;
        assert_eq!(one[&key(&sweep, row)], [s.mag, s.c, s.d, s.r]);
    }
    let stop = AtomicBool::new(true);
    let cancelled = pool.prepare_spatial(spec(&arms, &cands, &traj, &m), &stop, &|_| {});
    assert_eq!(cancelled.err(), Some(Error::Cancelled));
}
