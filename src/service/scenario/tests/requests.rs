//! The endpoints' bodies: their own fields beside the scenario's.

use serde_json::{json, Value};

use super::{paper_with, pointers, PAPER};
use crate::service::scenario::{
    parse_json, select_arms, select_manipulator, select_top, EvaluateRequest, FieldError, Limits,
    PairsRequest, ParseError, WireScenario, DEFAULT_TOP,
};

fn evaluate(doc: &Value) -> EvaluateRequest {
    parse_json(&serde_json::to_vec(doc).expect("serializes")).expect("an evaluate request parses")
}

fn pairs(doc: &Value) -> PairsRequest {
    parse_json(&serde_json::to_vec(doc).expect("serializes")).expect("a pairs request parses")
}

#[test]
fn an_evaluate_request_defaults_to_the_first_manipulator() {
    let request: EvaluateRequest = parse_json(PAPER.as_bytes()).expect("parses");
    let work = request.validate(&Limits::default()).expect("valid");
    assert_eq!(work.arm, 0);
    assert_eq!(work.scenario.arms().len(), 2);
}

#[test]
fn an_evaluate_request_picks_the_named_manipulator() {
    let work = evaluate(&paper_with(&[("/manipulator", json!("B"))]))
        .validate(&Limits::default())
        .expect("valid");
    assert_eq!(work.scenario.arms()[work.arm].name(), "B");
}

#[test]
fn an_unknown_manipulator_is_reported_with_the_scenarios_own_errors() {
    let doc = paper_with(&[("/manipulator", json!("C")), ("/object/mass", json!(0))]);
    let errors = evaluate(&doc)
        .validate(&Limits::default())
        .expect_err("invalid");
    assert_eq!(
        errors,
        vec![
            FieldError {
                pointer: "/object/mass".into(),
                detail: "must be greater than 0 (got 0)".into()
            },
            FieldError {
                pointer: "/manipulator".into(),
                detail: "names no manipulator: \"C\" is not among \"A\", \"B\"".into(),
            },
        ]
    );
}

#[test]
fn each_request_rejects_the_other_endpoints_fields() {
    let doc = paper_with(&[("/top", json!(5))]);
    match parse_json::<EvaluateRequest>(&serde_json::to_vec(&doc).expect("serializes")) {
        Err(ParseError::Data(errors)) => assert_eq!(pointers(&errors), ["/top"]),
        other => panic!("got {other:?}"),
    }
    let doc = paper_with(&[("/manipulator", json!("A"))]);
    match parse_json::<PairsRequest>(&serde_json::to_vec(&doc).expect("serializes")) {
        Err(ParseError::Data(errors)) => assert_eq!(pointers(&errors), ["/manipulator"]),
        other => panic!("got {other:?}"),
    }
}

#[test]
fn a_pairs_request_defaults_to_the_first_two_arms_and_twenty_rows() {
    let request: PairsRequest = parse_json(PAPER.as_bytes()).expect("parses");
    let work = request.validate(&Limits::default(), 1000).expect("valid");
    assert_eq!((work.arms, work.top), (vec![0, 1], DEFAULT_TOP));
}

#[test]
fn a_pairs_request_keeps_the_named_arms_in_order() {
    let doc = paper_with(&[("/arms", json!(["B", "A"])), ("/top", json!(3))]);
    let work = pairs(&doc)
        .validate(&Limits::default(), 1000)
        .expect("valid");
    assert_eq!((work.arms, work.top), (vec![1, 0], 3));
}

#[test]
fn a_pairs_request_reports_every_problem_of_its_own_fields() {
    let doc = paper_with(&[("/arms", json!(["A", "A", "Z"])), ("/top", json!(0))]);
    let errors = pairs(&doc)
        .validate(&Limits::default(), 1000)
        .expect_err("invalid");
    assert_eq!(
        errors,
        vec![
            FieldError {
                pointer: "/arms/1".into(),
                detail: "repeats \"A\"; each arm may be named once".into()
            },
            FieldError {
                pointer: "/arms/2".into(),
                detail: "names no manipulator: \"Z\" is not among \"A\", \"B\"".into(),
            },
            FieldError {
                pointer: "/top".into(),
                detail: "must be at least 1 (got 0)".into()
            },
        ]
    );
}

#[test]
fn cooperation_needs_two_arms() {
    let doc = paper_with(&[("/arms", json!(["A"]))]);
    let errors = pairs(&doc)
        .validate(&Limits::default(), 1000)
        .expect_err("invalid");
    assert_eq!(
        errors,
        vec![FieldError {
            pointer: "/arms".into(),
            detail: "must name at least two arms to cooperate (got 1)".into()
        }]
    );
    let wire: WireScenario = parse_json(PAPER.as_bytes()).expect("parses");
    let got = select_arms(&wire.manipulators[..1], None, "/arms").expect_err("one arm");
    assert_eq!(pointers(&got), ["/arms"]);
    assert!(got[0].detail.contains("only one"), "{}", got[0].detail);
}

#[test]
fn top_is_at_most_the_limit_and_defaults_to_twenty_within_it() {
    assert_eq!(select_top(None, 1000, "/top"), Ok(20));
    assert_eq!(select_top(None, 5, "/top"), Ok(5));
    assert_eq!(select_top(Some(1000), 1000, "/top"), Ok(1000));
    assert_eq!(
        select_top(Some(1001), 1000, "/top"),
        Err(FieldError {
            pointer: "/top".into(),
            detail: "must be at most 1000, the service's limit (got 1001)".into()
        })
    );
}

#[test]
fn a_job_can_select_with_its_own_pointers() {
    let wire: WireScenario = parse_json(PAPER.as_bytes()).expect("parses");
    assert_eq!(
        select_manipulator(&wire.manipulators, Some("B"), "/manipulator"),
        Ok(1)
    );
    let got = select_manipulator(&wire.manipulators, Some("b"), "/manipulator").expect_err("no b");
    assert_eq!(got.pointer, "/manipulator");
    assert_eq!(
        select_arms(&wire.manipulators, Some(&["A".into(), "B".into()]), "/arms"),
        Ok(vec![0, 1])
    );
}

#[test]
fn a_request_splits_into_its_scenario_and_its_own_fields() {
    let doc = paper_with(&[("/arms", json!(["B", "A"])), ("/top", json!(7))]);
    let (scenario, arms, top, _) = pairs(&doc).into_parts();
    let bare: WireScenario = parse_json(PAPER.as_bytes()).expect("parses");
    assert_eq!(scenario, bare);
    assert_eq!(arms, Some(vec!["B".to_owned(), "A".to_owned()]));
    assert_eq!(top, Some(7));
    let (_, manipulator, _, _) =
        evaluate(&paper_with(&[("/manipulator", json!("A"))])).into_parts();
    assert_eq!(manipulator.as_deref(), Some("A"));
}
