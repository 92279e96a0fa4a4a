//! The paper's example end to end (SPEC §4), through the same path as the
//! command line and the service: parse, validate, evaluate, rank.
//!
//! Expected values come from the paper's trends and from hand derivations
//! of the C term (SPEC §2's closed form for one contact, the SVD of the
//! literal grasp matrix for pairs), never from the code's own output.

use std::sync::atomic::AtomicBool;

use graspmap::api::answer::{EvaluateResponse, Outcome, RankingResponse};
use graspmap::api::scenario::{parse_json, Limits, PairsRequest, WireBranch};
use graspmap::api::work;
use graspmap::compute::Pool;
use nalgebra::{DMatrix, Vector2};

const PAPER: &str = include_str!("../examples/paper.json");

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
    let key = |r: &graspmap::api::answer::RankOut| (r.ids.clone(), r.branches.clone());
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
