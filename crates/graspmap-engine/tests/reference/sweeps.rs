//! The fast path's answers against the direct evaluation of `direct.rs`:
//! every configuration's `(mag, c, d, r)` to 1e-9 for one, two and three
//! arms in every mode, the time series sample by sample, and the sweep's
//! invariance under chunking and under a reordering of the candidates.

use std::collections::HashMap;

use graspmap_engine::cooperate::{Partial, Sweep};
use graspmap_engine::evaluate::evaluation;
use graspmap_engine::mag::ConfigSet;
use graspmap_engine::model::{Dexterity, Normalization, Power, Scenario, Weights, WeightsSpec};

use super::direct::{all_scores, direct, Direct, Key};
use super::{scenario, Modes, ALL};

fn weights(c: f64, d: f64, r: f64) -> Weights {
    Weights::new(WeightsSpec { c, d, r }).expect("valid weights")
}

fn modes(normalization: Normalization, dexterity: Dexterity, power: Power) -> Modes {
    Modes {
        normalization,
        dexterity,
        power,
        weights: Weights::EQUAL,
    }
}

/// The engine's scores of every feasible configuration, by key.
pub type ScoreMap = HashMap<Key, [f64; 4]>;

pub fn engine_scores(sc: &Scenario, arms: &[usize]) -> (ScoreMap, u64) {
    let sweep = Sweep::new(ConfigSet::new(sc, arms)).expect("small");
    let all = sweep.chunk(0..sweep.assignments(), 1 << 20);
    let evaluated = all.evaluated;
    let map = all
        .into_ranking()
        .iter()
        .map(|row| {
            (
                sweep.decode(row),
                [row.scores.mag, row.scores.c, row.scores.d, row.scores.r],
            )
        })
        .collect();
    (map, evaluated)
}

pub fn assert_sweep_equals_direct(sc: &Scenario, arms: &[usize]) {
    let direct = all_scores(sc, arms);
    let (fast, evaluated) = engine_scores(sc, arms);
    assert_eq!(evaluated as usize, direct.len());
    let feasible = direct.iter().filter(|(_, s)| s.is_some()).count();
    assert!(
        feasible > 0 && feasible < direct.len(),
        "the case has both feasible and infeasible configurations: {feasible} of {}",
        direct.len()
    );
    assert_eq!(fast.len(), feasible);
    let w = sc.settings().weights();
    for (key, expected) in &direct {
        match (expected, fast.get(key)) {
            (None, None) => {}
            (Some(e), Some(f)) => {
                // The integral of the weighted integrand is the weighted sum of the terms.
                assert!((e[0] - (w.c() * e[1] + w.d() * e[2] + w.r() * e[3])).abs() < 1e-12);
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
}

#[test]
fn factorised_pair_sweep_equals_the_direct_evaluation_in_every_mode() {
    for normalization in [Normalization::Global, Normalization::PerInstant] {
        for dexterity in [Dexterity::Contact, Dexterity::Grasp] {
            for power in [Power::Net, Power::Absolute] {
                let modes = Modes {
                    weights: weights(0.2, 0.5, 0.3),
                    ..modes(normalization, dexterity, power)
                };
                assert_sweep_equals_direct(&scenario(&modes, &ALL), &[0, 1]);
            }
        }
    }
}

#[test]
fn three_arm_sweep_equals_the_direct_evaluation() {
    // Five candidates, the last out of some arm's reach.
    let five = [0, 1, 3, 4, 6];
    let grasp = modes(Normalization::Global, Dexterity::Grasp, Power::Net);
    assert_sweep_equals_direct(&scenario(&grasp, &five), &[0, 1, 2]);
    let contact = modes(Normalization::PerInstant, Dexterity::Contact, Power::Net);
    assert_sweep_equals_direct(&scenario(&contact, &five), &[2, 0, 1]);
}

#[test]
fn single_arm_evaluation_equals_the_direct_evaluation() {
    for normalization in [Normalization::Global, Normalization::PerInstant] {
        let sc = scenario(&modes(normalization, Dexterity::Contact, Power::Net), &ALL);
        for arm in [0, 1] {
            let ev = evaluation(&ConfigSet::new(&sc, &[arm]));
            for ((cands, branches), expected) in all_scores(&sc, &[arm]) {
                let b = sc
                    .settings()
                    .branches()
                    .iter()
                    .position(|x| *x == branches[0])
                    .expect("requested");
                match (expected, ev.results[cands[0]].branches[b].1) {
                    (None, Err(_)) => {}
                    (Some(e), Ok(s)) => {
                        for (x, y) in e.iter().zip([s.mag, s.c, s.d, s.r]) {
                            assert!((x - y).abs() < 1e-9);
                        }
                    }
                    (e, f) => panic!("{cands:?} {branches:?}: {e:?} vs {f:?}"),
                }
            }
        }
    }
}

#[test]
fn chunked_sweep_in_any_order_equals_the_whole() {
    let sc = scenario(
        &modes(Normalization::Global, Dexterity::Contact, Power::Net),
        &ALL,
    );
    let sweep = Sweep::new(ConfigSet::new(&sc, &[0, 1])).expect("small");
    let whole = sweep.chunk(0..sweep.assignments(), 5);
    for len in [1, 4, 7, 41] {
        let mut parts: Vec<Partial> = sweep.chunks(len).map(|r| sweep.chunk(r, 5)).collect();
        parts.reverse();
        parts.rotate_left(len as usize % 3);
        let merged = parts.into_iter().fold(Partial::new(5), Partial::merge);
        assert_eq!(merged.evaluated, whole.evaluated);
        assert_eq!(merged.feasible, whole.feasible);
        assert_eq!(merged.into_ranking(), whole.clone().into_ranking());
    }
}

#[test]
fn shuffling_the_candidates_changes_nothing_but_their_order() {
    let modes = modes(Normalization::PerInstant, Dexterity::Grasp, Power::Absolute);
    let perm = [4, 6, 0, 2, 5, 1, 3]; // new position i holds old candidate perm[i]
    let (a, _) = engine_scores(&scenario(&modes, &ALL), &[0, 1]);
    let (b, _) = engine_scores(&scenario(&modes, &perm), &[0, 1]);
    assert_eq!(a.len(), b.len());
    for ((cands, br), s) in &b {
        let original: Vec<usize> = cands.iter().map(|&c| perm[c]).collect();
        let t = a[&(original, br.clone())];
        for i in 0..4 {
            assert_eq!(s[i].to_bits(), t[i].to_bits());
        }
    }
}

#[test]
fn time_series_terms_are_the_direct_per_sample_ratios_and_average_to_the_scores() {
    for normalization in [Normalization::Global, Normalization::PerInstant] {
        let modes = Modes {
            weights: weights(0.2, 0.3, 0.5),
            ..modes(normalization, Dexterity::Contact, Power::Absolute)
        };
        let sc = scenario(&modes, &ALL);
        let set = ConfigSet::new(&sc, &[0]);
        let ev = evaluation(&set);
        let k = sc.candidates().len();
        let t = sc.trajectory().samples();
        // Direct maxima over the feasible configurations, per sample or global.
        let direct: Vec<Option<Direct>> = (0..k)
            .flat_map(|c| sc.settings().branches().iter().map(move |b| (c, *b)))
            .map(|(c, b)| direct(&sc, &[0], &[c], &[b]))
            .collect();
        let max = |f: &dyn Fn(&Direct, usize) -> f64, s: usize| {
            direct
                .iter()
                .flatten()
                .map(|d| match normalization {
                    Normalization::Global => (0..t).map(|j| f(d, j)).fold(0.0, f64::max),
                    Normalization::PerInstant => f(d, s),
                })
                .fold(0.0_f64, f64::max)
        };
        let mut checked = 0;
        for (i, d) in direct.iter().enumerate() {
            let (cand, b) = (i / 2, i % 2);
            let series = set.series(cand, b);
            let Some(d) = d else {
                assert!(series.is_err());
                continue;
            };
            let series = series.expect("feasible");
            assert_eq!(series.len(), t);
            let (mut dm, mut rm) = (0.0, 0.0);
            let dex = |d: &Direct, j: usize| d.dex[0][j];
            let pow = |d: &Direct, j: usize| d.pow[0][j];
            let top =
                |f: &dyn Fn(&Direct, usize) -> f64| (0..t).map(|j| max(f, j)).fold(0.0, f64::max);
            let (dtop, ptop) = (top(&dex), top(&pow));
            for (s, x) in series.iter().enumerate() {
                // docs/model.md §3: a maximum below 1e-12 of the largest counts as zero.
                let cut = |m: f64, top: f64| if m < 1e-12 * top { 0.0 } else { m };
                let dmax = cut(max(&dex, s), dtop);
                let pmax = cut(max(&pow, s), ptop);
                let dd = if dmax == 0.0 { 0.0 } else { d.dex[0][s] / dmax };
                let rr = if pmax == 0.0 {
                    1.0
                } else {
                    1.0 - d.pow[0][s] / pmax
                };
                assert!((x.d - dd).abs() < 1e-9, "d at {s}: {} vs {dd}", x.d);
                assert!((x.r - rr).abs() < 1e-9, "r at {s}: {} vs {rr}", x.r);
                let wk = if s == 0 || s == t - 1 { 0.5 } else { 1.0 } / (t - 1) as f64;
                dm += wk * x.d;
                rm += wk * x.r;
            }
            let scores = ev.results[cand].branches[b].1.expect("feasible");
            assert!((scores.d - dm).abs() < 1e-12 && (scores.r - rm).abs() < 1e-12);
            checked += 1;
        }
        assert!(checked > 4);
    }
}
