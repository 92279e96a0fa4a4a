//! The paper's example end to end (docs/paper.md), through the same path as the
//! command line and the service: parse, validate, evaluate, rank.
//!
//! Expected values come from the paper's trends and from hand derivations
//! of the C term (docs/model.md §2's closed form for one contact, the SVD of the
//! literal grasp matrix for pairs), never from the code's own output.

use std::sync::atomic::AtomicBool;

use graspmap::service::answer::{EvaluateResponse, Outcome, RankingResponse};
use graspmap::service::scenario::{parse_json, Limits, PairsRequest, WireBranch};
use graspmap::service::work;
use graspmap_engine::compute::Pool;
use nalgebra::{DMatrix, Vector2};

const PAPER: &str = include_str!("../../examples/paper.json");

/// The paper's 16 candidate points (Table II).
const POINTS: [(f64, f64); 16] = [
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

/// The paper's request with some JSON fields replaced.
fn paper_with(patch: &[(&str, serde_json::Value)]) -> PairsRequest {
    let mut v: serde_json::Value = serde_json::from_str(PAPER).expect("example is JSON");
    for (k, val) in patch {
        v[*k] = val.clone();
    }
    parse_json(v.to_string().as_bytes()).unwrap_or_else(|_| panic!("example parses"))
}

fn evaluate(req: &PairsRequest, arm: usize) -> EvaluateResponse {
    let w = req.validate(&Limits::default(), 1_000_000).expect("valid");
    work::evaluate(&Pool::new(2).expect("pool"), &w.scenario, arm)
}

fn rank(req: &PairsRequest) -> RankingResponse {
    let w = req.validate(&Limits::default(), 1_000_000).expect("valid");
    work::rank(
        &Pool::new(2).expect("pool"),
        &w.scenario,
        &w.arms,
        w.top,
        &AtomicBool::new(false),
        &|_| {},
    )
    .expect("not cancelled")
}

fn mags(ev: &EvaluateResponse, neg: bool) -> Vec<f64> {
    ev.results
        .iter()
        .map(|r| {
            let o = if neg {
                &r.branches.negative
            } else {
                &r.branches.positive
            };
            match o {
                Some(Outcome::Feasible(f)) => f.mag,
                other => panic!("{}: {other:?}", r.id),
            }
        })
        .collect()
}

#[test]
fn arm_a_alone_prefers_point_6_or_7_and_the_negative_branch() {
    let ev = evaluate(&paper_with(&[]), 0);
    let best = ev.best.as_ref().expect("some feasible");
    assert!(best.id == "6" || best.id == "7", "best {}", best.id);
    assert_eq!(best.branch, WireBranch::Negative);
    assert_eq!(ev.recommended_branch, Some(WireBranch::Negative));
    let (pos, neg) = (mags(&ev, false), mags(&ev, true));
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    assert!(mean(&neg) > mean(&pos));
    // The negative branch's top two are points 6 and 7, as in Table II.
    let mut order: Vec<usize> = (0..16).collect();
    order.sort_by(|&a, &b| neg[b].total_cmp(&neg[a]));
    let mut top2 = [order[0] + 1, order[1] + 1];
    top2.sort();
    assert_eq!(top2, [6, 7]);
}

#[test]
fn c_of_each_point_is_the_closed_form_for_one_contact() {
    let ev = evaluate(&paper_with(&[]), 0);
    for (r, (x, y)) in ev.results.iter().zip(POINTS) {
        let rho = f64::hypot(x, y);
        let s = (rho * rho + 4.0).sqrt();
        let expected = (s - rho) / (s + rho);
        for o in [&r.branches.positive, &r.branches.negative] {
            let Some(Outcome::Feasible(f)) = o else {
                panic!("feasible")
            };
            assert!(
                (f.c - expected).abs() < 1e-12,
                "point {}: {} vs {expected}",
                r.id,
                f.c
            );
        }
    }
}

/// `sigma_min / sigma_max` of the literal 3 × 6 grasp matrix.
fn pair_c(a: (f64, f64), b: (f64, f64)) -> f64 {
    let mut g = DMatrix::zeros(3, 6);
    for (j, p) in [a, b].iter().enumerate() {
        let r = Vector2::new(p.0, p.1);
        g[(0, 3 * j)] = 1.0;
        g[(1, 3 * j + 1)] = 1.0;
        g[(2, 3 * j)] = -r.y;
        g[(2, 3 * j + 1)] = r.x;
        g[(2, 3 * j + 2)] = 1.0;
    }
    let sv = g.svd(false, false).singular_values;
    sv.min() / sv.max()
}

#[test]
fn with_c_alone_the_pair_6_7_ranks_first() {
    let w = serde_json::json!({ "c": 1.0, "d": 0.0, "r": 0.0 });
    let ranking = rank(&paper_with(&[
        ("weights", w),
        ("top", serde_json::json!(8)),
    ]));
    // By hand: the best C over all pairs of distinct points.
    let mut best = (0.0, 0, 0);
    for (a, pa) in POINTS.iter().enumerate() {
        for (b, pb) in POINTS.iter().enumerate() {
            if a != b && pair_c(*pa, *pb) > best.0 + 1e-12 {
                best = (pair_c(*pa, *pb), a, b);
            }
        }
    }
    assert_eq!((best.1 + 1, best.2 + 1), (6, 7));
    let first = &ranking.ranking[0];
    assert_eq!(first.ids, vec!["6", "7"]);
    assert!((first.c - best.0).abs() < 1e-12);
    assert!((first.mag - first.c).abs() < 1e-15);
    // (6,7) and (7,6) in all four branch combinations share that C: the top 8.
    for row in &ranking.ranking {
        let mut ids = row.ids.clone();
        ids.sort();
        assert_eq!(ids, vec!["6", "7"], "rank {}", row.rank);
    }
}

#[test]
fn the_best_pair_grasps_around_the_centre_of_mass() {
    let ranking = rank(&paper_with(&[("top", serde_json::json!(3))]));
    assert_eq!(ranking.evaluated, 960);
    assert!(
        ranking.ranking.iter().any(|r| r.ids == ["6", "7"]),
        "(6,7) in the top 3"
    );
    let first = &ranking.ranking[0];
    // Both contacts within 0.15 m of the CoM.
    for id in &first.ids {
        let (x, y) = POINTS[id.parse::<usize>().expect("numeric id") - 1];
        assert!(f64::hypot(x, y) < 0.15, "point {id}");
    }
}

#[test]
fn each_weight_alone_gives_its_own_term() {
    let thirds = rank(&paper_with(&[("top", serde_json::json!(960))]));
    let key = |r: &graspmap::service::answer::RankOut| (r.ids.clone(), r.branches.clone());
    for (w, term) in [
        ((1.0, 0.0, 0.0), 0),
        ((0.0, 1.0, 0.0), 1),
        ((0.0, 0.0, 1.0), 2),
    ] {
        let weights = serde_json::json!({ "c": w.0, "d": w.1, "r": w.2 });
        let single = rank(&paper_with(&[
            ("weights", weights),
            ("top", serde_json::json!(960)),
        ]));
        assert_eq!(single.ranking.len(), thirds.ranking.len());
        for row in &single.ranking {
            let t = thirds
                .ranking
                .iter()
                .find(|x| key(x) == key(row))
                .expect("same configuration");
            let expected = [t.c, t.d, t.r][term];
            assert!((row.mag - expected).abs() < 1e-15, "{:?}", key(row));
            // and the three terms do not depend on the weights
            assert_eq!([row.c, row.d, row.r], [t.c, t.d, t.r]);
        }
        for t in &thirds.ranking {
            let expected = t.c / 3.0 + t.d / 3.0 + t.r / 3.0;
            assert!((t.mag - expected).abs() < 1e-15);
        }
    }
}

#[test]
fn per_instant_on_a_rest_to_rest_task_gives_finite_terms_in_the_unit_interval() {
    let req = paper_with(&[
        ("normalization", serde_json::json!("per_instant")),
        ("top", serde_json::json!(960)),
    ]);
    let ev = evaluate(&req, 0);
    let mut seen = 0;
    for r in &ev.results {
        for o in [&r.branches.positive, &r.branches.negative] {
            let Some(Outcome::Feasible(f)) = o else {
                panic!("feasible")
            };
            for v in [f.mag, f.c, f.d, f.r] {
                assert!(
                    v.is_finite() && (0.0..=1.0 + 1e-12).contains(&v),
                    "{} {v}",
                    r.id
                );
            }
            seen += 1;
        }
    }
    assert_eq!(seen, 32);
    for row in rank(&req).ranking {
        for v in [row.mag, row.c, row.d, row.r] {
            assert!(v.is_finite() && (0.0..=1.0 + 1e-12).contains(&v));
        }
    }
}

#[test]
fn d_is_identical_on_both_branches() {
    for arm in [0, 1] {
        let ev = evaluate(&paper_with(&[]), arm);
        for r in &ev.results {
            if let (Some(Outcome::Feasible(p)), Some(Outcome::Feasible(n))) =
                (&r.branches.positive, &r.branches.negative)
            {
                assert!((p.d - n.d).abs() < 1e-12, "{}: {} vs {}", r.id, p.d, n.d);
                assert_eq!(p.c, n.c);
            }
        }
    }
}

fn dominated(x: [f64; 3], all: &[[f64; 3]]) -> bool {
    all.iter()
        .any(|y| (0..3).all(|i| y[i] >= x[i]) && (0..3).any(|i| y[i] > x[i]))
}

#[test]
fn the_pareto_front_is_exactly_the_non_dominated_configurations() {
    let req = paper_with(&[("top", serde_json::json!(960))]);
    let w = req.validate(&Limits::default(), 1_000_000).expect("valid");
    let pool = Pool::new(2).expect("pool");
    let extras = work::Extras {
        pareto: true,
        series: vec![],
    };
    let ev = work::evaluate_with(&pool, &w.scenario, 0, &extras);
    let mut all = vec![];
    for r in &ev.results {
        for (b, o) in [
            ("positive", &r.branches.positive),
            ("negative", &r.branches.negative),
        ] {
            if let Some(Outcome::Feasible(f)) = o {
                all.push((r.id.clone(), b, [f.c, f.d, f.r]));
            }
        }
    }
    let terms: Vec<[f64; 3]> = all.iter().map(|x| x.2).collect();
    let mut expected: Vec<(String, &str)> = all
        .iter()
        .filter(|x| !dominated(x.2, &terms))
        .map(|x| (x.0.clone(), x.1))
        .collect();
    let front = ev.pareto.expect("asked for");
    let mut got: Vec<(String, &str)> = front
        .iter()
        .map(|p| {
            (
                p.id.clone(),
                if p.branch == WireBranch::Positive {
                    "positive"
                } else {
                    "negative"
                },
            )
        })
        .collect();
    expected.sort();
    got.sort();
    assert_eq!(got, expected);
    let best = ev.best.expect("feasible");
    assert!(front
        .iter()
        .any(|p| p.id == best.id && p.branch == best.branch));

    let stop = AtomicBool::new(false);
    let ranked =
        work::rank_with(&pool, &w.scenario, &w.arms, 960, true, &stop, &|_| {}).expect("runs");
    let terms: Vec<[f64; 3]> = ranked.ranking.iter().map(|r| [r.c, r.d, r.r]).collect();
    assert_eq!(terms.len(), 960);
    let mut expected: Vec<_> = ranked
        .ranking
        .iter()
        .filter(|r| !dominated([r.c, r.d, r.r], &terms))
        .map(|r| (r.ids.clone(), r.branches.clone()))
        .collect();
    let mut got: Vec<_> = ranked
        .pareto
        .as_ref()
        .expect("asked for")
        .iter()
        .map(|r| (r.ids.clone(), r.branches.clone()))
        .collect();
    expected.sort_by_key(|x| format!("{x:?}"));
    got.sort_by_key(|x| format!("{x:?}"));
    assert_eq!(got, expected);
    assert!(rank(&req).pareto.is_none());
}

#[test]
fn a_time_series_averages_to_the_configurations_terms() {
    let req = paper_with(&[]);
    let w = req.validate(&Limits::default(), 1_000_000).expect("valid");
    let pool = Pool::new(2).expect("pool");
    let branch = graspmap_engine::model::Branch::Negative;
    let extras = work::Extras {
        pareto: false,
        series: vec![(5, branch)],
    };
    let ev = work::evaluate_with(&pool, &w.scenario, 0, &extras);
    let s = &ev.series.as_ref().expect("asked for")[0];
    assert_eq!((s.id.as_str(), s.feasible), ("6", true));
    assert_eq!(s.t.len(), 101);
    assert_eq!((s.t[0], s.t[100]), (0.0, 2.0));
    let mean = |v: &[f64]| {
        (0..101)
            .map(|k| v[k] * if k == 0 || k == 100 { 0.5 } else { 1.0 } / 100.0)
            .sum::<f64>()
    };
    let Some(Outcome::Feasible(f)) = &ev.results[5].branches.negative else {
        panic!("feasible")
    };
    assert!((mean(&s.d) - f.d).abs() < 1e-12);
    assert!((mean(&s.r) - f.r).abs() < 1e-12);
    assert!((mean(&s.c) - f.c).abs() < 1e-12);
    // At rest at both ends: no joint motion, and the power is ~0.
    assert!(s.qdot[0]
        .iter()
        .chain(&s.qdot[100])
        .all(|v| v.abs() < 1e-12));
    assert!(s.power[0].abs() < 1e-9);
    // The wrapped angles stay in (-pi, pi].
    assert!(s
        .q
        .iter()
        .flatten()
        .all(|a| *a > -std::f64::consts::PI && *a <= std::f64::consts::PI));
}
