//! Numerical edge cases, handled on purpose (issue 6): a candidate exactly
//! at the workspace boundary, a configuration singular mid-trajectory,
//! nothing feasible, one candidate, two samples, a pair sweep of two
//! candidates. Expected values are derived by hand in each test.

use std::sync::atomic::AtomicBool;

use graspmap::service::answer::{EvaluateResponse, Outcome, RankingResponse, WireReason};
use graspmap::service::scenario::{parse_json, EvaluateRequest, Limits, PairsRequest};
use graspmap::service::work;
use graspmap_engine::compute::Pool;
use serde_json::{json, Value};

fn paper() -> Value {
    serde_json::from_str(include_str!("../../examples/paper.json")).expect("json")
}

fn work_of(v: &Value) -> graspmap::service::scenario::PairsWork {
    let req: PairsRequest =
        parse_json(v.to_string().as_bytes()).unwrap_or_else(|_| panic!("parses"));
    req.validate(&Limits::default(), 1000).expect("valid")
}

fn evaluate(v: &Value) -> EvaluateResponse {
    let req: EvaluateRequest =
        parse_json(v.to_string().as_bytes()).unwrap_or_else(|_| panic!("parses"));
    let w = req.validate(&Limits::default()).expect("valid");
    work::evaluate(&Pool::new(1).expect("pool"), &w.scenario, w.arm)
}

fn rank(v: &Value) -> RankingResponse {
    let w = work_of(v);
    work::rank(
        &Pool::new(1).expect("pool"),
        &w.scenario,
        &w.arms,
        50,
        &AtomicBool::new(false),
        &|_| {},
    )
    .expect("runs")
}

/// One arm of links 1, 0.5, 0.25 m at the origin, grasping at the CoM with
/// psi = 0 and y = 0, the CoM along x(t): the wrist is at x(t) - 0.25 and the
/// reach of links 1 and 2 is 1.5 m. Exact binary values throughout.
fn straight_arm(x: Value, samples: u64) -> Value {
    let mut v = paper();
    v["object"]
        .as_object_mut()
        .expect("object")
        .remove("outline");
    v["manipulators"] = json!([{
        "name": "A", "base": [0.0, 0.0],
        "links": [
            { "length": 1.0, "mass": 1.0, "com": 0.5, "inertia": 0.1 },
            { "length": 0.5, "mass": 1.0, "com": 0.25, "inertia": 0.1 },
            { "length": 0.25, "mass": 1.0, "com": 0.125, "inertia": 0.1 }
        ]
    }]);
    v["trajectory"] = json!({ "t0": 0.0, "tf": 1.0, "samples": samples, "x": x, "y": { "constant": 0.0 }, "psi": { "constant": 0.0 } });
    v["candidates"] =
        json!([{ "id": "centre", "point": [0.0, 0.0] }, { "id": "left", "point": [-0.25, 0.0] }]);
    v
}

fn reason(o: &Option<Outcome>) -> Option<(WireReason, f64)> {
    match o {
        Some(Outcome::Infeasible(i)) => Some((i.reason, i.at)),
        _ => None,
    }
}

#[test]
fn a_candidate_exactly_at_the_workspace_boundary_is_singular_not_a_crash() {
    // x = 1.75: the wrist at exactly 1.5 m, c = (2.25 + 1 - 0.25) / 2 = 1.5,
    // X² + Y² - c² = 0: reachable with q2 = 0, so det J = L1 L2 sin q2 = 0.
    let ev = evaluate(&straight_arm(json!({ "constant": 1.75 }), 2));
    let centre = &ev.results[0];
    assert_eq!(
        reason(&centre.branches.positive),
        Some((WireReason::Singular, 0.0))
    );
    assert_eq!(
        reason(&centre.branches.negative),
        Some((WireReason::Singular, 0.0))
    );
    // 0.25 m further left the wrist is at 1.25 m: feasible on both branches.
    let left = &ev.results[1];
    assert!(matches!(left.branches.positive, Some(Outcome::Feasible(_))));
    assert_eq!(ev.best.as_ref().map(|b| b.id.as_str()), Some("left"));
}

#[test]
fn a_configuration_singular_mid_trajectory_reports_that_sample() {
    // x(t) = 1.5 + t - t²: 1.5 at t = 0 and 1, 1.75 at t = 0.5, where the
    // wrist reaches exactly 1.5 m (see above). Samples at 0, 0.5, 1.
    let ev = evaluate(&straight_arm(
        json!({ "quintic": [1.5, 1.0, -1.0, 0.0, 0.0, 0.0] }),
        3,
    ));
    assert_eq!(
        reason(&ev.results[0].branches.negative),
        Some((WireReason::Singular, 0.5))
    );
}

#[test]
fn nothing_feasible_is_still_an_answer() {
    // x = 3: out of reach of a 1.75 m arm for both candidates, from t0 on.
    let v = straight_arm(json!({ "constant": 3.0 }), 5);
    let ev = evaluate(&v);
    assert!(ev.best.is_none() && ev.recommended_branch.is_none());
    for r in &ev.results {
        assert_eq!(
            reason(&r.branches.positive),
            Some((WireReason::Unreachable, 0.0))
        );
        assert!(r.best_branch.is_none());
    }
    let summary = ev.branch_summary.positive.expect("requested");
    assert_eq!(
        (summary.feasible, summary.mean_mag, summary.best_mag),
        (0, None, None)
    );
    // Two arms, nothing feasible: 200-shaped, every arm configuration listed once.
    let mut two = v.clone();
    let mut b = two["manipulators"][0].as_object().expect("arm").clone();
    b.insert("name".into(), "B".into());
    two["manipulators"]
        .as_array_mut()
        .expect("arms")
        .push(Value::Object(b));
    let r = rank(&two);
    assert_eq!((r.evaluated, r.feasible, r.ranking.len()), (8, 0, 0));
    assert_eq!(r.infeasible.len(), 2 * 2 * 2);
}

#[test]
fn two_samples_at_rest_spend_no_power_so_r_is_one() {
    // A rest-to-rest task sampled only at t0 and tf: qdot = 0 at both, so
    // P = 0 everywhere, P_max = 0 and every r is exactly 1 (docs/model.md §3).
    let mut v = paper();
    v["trajectory"]["samples"] = 2.into();
    let ev = evaluate(&v);
    for r in &ev.results {
        for o in [&r.branches.positive, &r.branches.negative] {
            let Some(Outcome::Feasible(f)) = o else {
                panic!("feasible")
            };
            assert_eq!(f.r, 1.0);
            assert!((f.mag - (f.c + f.d + f.r) / 3.0).abs() < 1e-15);
        }
    }
}

#[test]
fn one_candidate_evaluates_and_ranks_no_pair() {
    let mut v = paper();
    v["candidates"] = json!([{ "point": [-0.065, 0.02] }]);
    let ev = evaluate(&v);
    assert_eq!(ev.results.len(), 1);
    assert_eq!(ev.best.as_ref().map(|b| b.id.as_str()), Some("1"));
    // D is identical on both branches and is the set's only D: d = mean D / max D
    // on both; the same for C.
    let (Some(Outcome::Feasible(p)), Some(Outcome::Feasible(n))) = (
        &ev.results[0].branches.positive,
        &ev.results[0].branches.negative,
    ) else {
        panic!("feasible")
    };
    assert!((p.d - n.d).abs() < 1e-12 && p.d > 0.0 && p.d <= 1.0);
    let r = rank(&v);
    assert_eq!((r.evaluated, r.feasible, r.ranking.len()), (0, 0, 0));
}

#[test]
fn a_pair_sweep_of_two_candidates_has_eight_configurations() {
    let mut v = paper();
    v["candidates"] =
        json!([{ "id": "6", "point": [-0.065, 0.02] }, { "id": "7", "point": [0.06, 0.02] }]);
    let r = rank(&v);
    // 2 ordered pairs × 2 × 2 branch combinations.
    assert_eq!((r.evaluated, r.feasible, r.ranking.len()), (8, 8, 8));
    let mut keys: Vec<String> = r
        .ranking
        .iter()
        .map(|x| format!("{:?}{:?}", x.ids, x.branches))
        .collect();
    keys.sort();
    keys.dedup();
    assert_eq!(keys.len(), 8);
    // Both orders share one C (docs/model.md §2: {6,7} and {7,6}).
    assert!(r
        .ranking
        .iter()
        .all(|x| (x.c - r.ranking[0].c).abs() < 1e-15));
}

#[test]
fn just_past_the_boundary_is_unreachable_and_the_inner_boundary_is_singular() {
    // x = 1.75 + e, e = 3·2⁻⁴⁰ (exact in binary): the wrist at X = 1.5 + e,
    // X² - c² = -(X² - 2.25)/2 - (X² - 2.25)²/4 < 0: strictly outside.
    let e = 3.0 * 2f64.powi(-40);
    let ev = evaluate(&straight_arm(json!({ "constant": 1.75 + e }), 2));
    for o in [
        &ev.results[0].branches.positive,
        &ev.results[0].branches.negative,
    ] {
        assert_eq!(reason(o), Some((WireReason::Unreachable, 0.0)));
    }
    // x = 0.75: the wrist at X = 0.5 = L1 - L2, the arm folded (q2 = pi):
    // c = (0.25 + 1 - 0.25) / 2 = 0.5, X² - c² = 0 exactly, so reachable,
    // and sin q2 = 0, so singular, on both branches alike.
    let ev = evaluate(&straight_arm(json!({ "constant": 0.75 }), 2));
    let centre = &ev.results[0];
    assert_eq!(
        reason(&centre.branches.positive),
        Some((WireReason::Singular, 0.0))
    );
    assert_eq!(
        reason(&centre.branches.negative),
        Some((WireReason::Singular, 0.0))
    );
    // The other candidate puts the wrist at 0.25 m, inside the folded reach
    // 0.5 m: c = (0.0625 + 0.75) / 2 = 0.40625 > 0.25, unreachable.
    let left = &ev.results[1];
    assert_eq!(
        reason(&left.branches.positive),
        Some((WireReason::Unreachable, 0.0))
    );
    assert!(ev.best.is_none());
}

#[test]
fn at_the_boundary_mid_trajectory_both_branches_meet_and_fail_at_the_same_sample() {
    // See a_configuration_singular_mid_trajectory_reports_that_sample: at
    // t = 0.5 the two branches' theta1 = atan2(Y, X) ± atan2(0, c) coincide;
    // both are singular there, and only there.
    let ev = evaluate(&straight_arm(
        json!({ "quintic": [1.5, 1.0, -1.0, 0.0, 0.0, 0.0] }),
        3,
    ));
    let centre = &ev.results[0];
    assert_eq!(
        reason(&centre.branches.positive),
        reason(&centre.branches.negative)
    );
    assert_eq!(
        reason(&centre.branches.positive),
        Some((WireReason::Singular, 0.5))
    );
    // The candidate 0.25 m to the left never reaches the edge: feasible.
    assert!(matches!(
        ev.results[1].branches.positive,
        Some(Outcome::Feasible(_))
    ));
}

#[test]
fn the_two_candidate_pair_sweep_has_the_closed_form_c() {
    // Candidates 6 (-0.065, 0.02) and 7 (0.06, 0.02), length scale 1 m.
    // G Gᵀ = [[2, 0, -Σry], [0, 2, Σrx], [-Σry, Σrx, 2 + Σ|r|²]]: one
    // eigenvalue is 2 (eigenvector (Σrx, Σry, 0)), the other two those of
    // [[2, s], [s, d]] with s² = Σrx² + Σry², d = 2 + Σ|r|²; C is the square
    // root of the ratio of the least to the greatest. A rotation by psi
    // leaves it alone, so every row's time-averaged c is C.
    let mut v = paper();
    v["candidates"] =
        json!([{ "id": "6", "point": [-0.065, 0.02] }, { "id": "7", "point": [0.06, 0.02] }]);
    let (sx, sy) = (-0.065 + 0.06, 0.02 + 0.02);
    let s2: f64 = sx * sx + sy * sy;
    let d = 2.0 + (0.065f64.powi(2) + 0.02f64.powi(2) + 0.06f64.powi(2) + 0.02f64.powi(2));
    let root = ((2.0 - d).powi(2) + 4.0 * s2).sqrt();
    let (low, high) = ((2.0 + d - root) / 2.0, (2.0 + d + root) / 2.0);
    let eigenvalues = [low, 2.0, high];
    let least = eigenvalues.iter().copied().fold(f64::INFINITY, f64::min);
    let greatest = eigenvalues.iter().copied().fold(0.0, f64::max);
    let c = (least / greatest).sqrt();
    // the documented example answer has c = 0.9800 for (6, 7).
    assert!((c - 0.9800).abs() < 5e-5, "{c}");
    let r = rank(&v);
    for row in &r.ranking {
        assert!((row.c - c).abs() < 1e-12, "{} vs {c}", row.c);
    }
}
