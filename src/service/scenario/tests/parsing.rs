//! From bytes to wire types: syntax versus data errors, and their pointers.

use serde_json::json;

use super::{paper, paper_with, parse_error, remove, set, valid, PAPER};
use crate::service::scenario::{parse_json, FieldError, ParseError, WireAxis, WireScenario};

fn bytes(doc: &serde_json::Value) -> Vec<u8> {
    serde_json::to_vec(doc).expect("a value serializes")
}

#[test]
fn malformed_json_is_a_syntax_error() {
    let trailing = format!("{PAPER} trailing");
    for body in [
        &b"{\"object\": "[..],
        b"{]",
        b"",
        b"not json",
        trailing.as_bytes(),
    ] {
        match parse_json::<WireScenario>(body) {
            Err(ParseError::Syntax { detail }) => assert!(!detail.is_empty()),
            other => panic!("{:?} gave {other:?}", String::from_utf8_lossy(body)),
        }
    }
}

#[test]
fn a_truncated_body_is_a_syntax_error_naming_the_place() {
    let truncated = &PAPER.as_bytes()[..PAPER.len() / 2];
    match parse_json::<WireScenario>(truncated) {
        Err(ParseError::Syntax { detail }) => assert!(detail.contains("EOF"), "{detail}"),
        other => panic!("got {other:?}"),
    }
}

#[test]
fn an_unknown_field_is_reported_at_the_field_itself() {
    let mut doc = paper();
    set(&mut doc, "/object/colour", json!("red"));
    let error = parse_error(&bytes(&doc));
    assert_eq!(error.pointer, "/object/colour");
    assert!(
        error
            .detail
            .starts_with("unknown field `colour`, expected one of"),
        "{}",
        error.detail
    );
}

#[test]
fn an_unknown_top_level_field_and_one_deep_in_an_arm_are_both_named() {
    let doc = paper_with(&[("/speed", json!(3))]);
    assert_eq!(parse_error(&bytes(&doc)).pointer, "/speed");
    let doc = paper_with(&[("/manipulators/1/links/2/colour", json!("red"))]);
    assert_eq!(
        parse_error(&bytes(&doc)).pointer,
        "/manipulators/1/links/2/colour"
    );
}

#[test]
fn a_request_only_field_is_unknown_in_a_bare_scenario() {
    let doc = paper_with(&[("/manipulator", json!("A"))]);
    assert_eq!(parse_error(&bytes(&doc)).pointer, "/manipulator");
}

#[test]
fn pointer_tokens_escape_tilde_and_slash() {
    let doc = paper_with(&[("/a~b", json!(1))]);
    let mut text = String::from_utf8(bytes(&doc)).expect("utf-8");
    text = text.replace("\"a~b\"", "\"a/b~c\"");
    assert_eq!(parse_error(text.as_bytes()).pointer, "/a~1b~0c");
}

#[test]
fn a_wrong_type_names_the_field_and_the_expected_type() {
    let doc = paper_with(&[("/object/mass", json!("heavy"))]);
    assert_eq!(
        parse_error(&bytes(&doc)),
        FieldError {
            pointer: "/object/mass".into(),
            detail: "invalid type: string \"heavy\", expected a number".into(),
        }
    );
    let doc = paper_with(&[("/trajectory/samples", json!(-1))]);
    assert_eq!(
        parse_error(&bytes(&doc)).detail,
        "invalid value: integer `-1`, expected a non-negative integer"
    );
    let doc = paper_with(&[("/candidates/3/id", json!(4))]);
    assert_eq!(parse_error(&bytes(&doc)).pointer, "/candidates/3/id");
}

#[test]
fn a_required_field_given_as_null_is_a_wrong_type() {
    let doc = paper_with(&[("/object/mass", json!(null))]);
    assert_eq!(
        parse_error(&bytes(&doc)).detail,
        "invalid type: null, expected a number"
    );
}

#[test]
fn a_missing_field_is_reported_at_the_field() {
    let mut doc = paper();
    remove(&mut doc, "/trajectory/samples");
    assert_eq!(
        parse_error(&bytes(&doc)),
        FieldError {
            pointer: "/trajectory/samples".into(),
            detail: "is required but missing".into(),
        }
    );
    let mut doc = paper();
    remove(&mut doc, "/candidates");
    assert_eq!(parse_error(&bytes(&doc)).pointer, "/candidates");
}

#[test]
fn a_duplicate_key_is_rejected_at_the_repeated_field() {
    let text = PAPER.replacen("\"mass\": 5.0,", "\"mass\": 5.0, \"mass\": 6.0,", 1);
    assert_ne!(text, PAPER, "the edit applied");
    assert_eq!(
        parse_error(text.as_bytes()),
        FieldError {
            pointer: "/object/mass".into(),
            detail: "appears more than once; each field may be given only once".into(),
        }
    );
    let text = PAPER.replacen("\"samples\": 101", "\"samples\": 101, \"samples\": 11", 1);
    assert_eq!(parse_error(text.as_bytes()).pointer, "/trajectory/samples");
}

#[test]
fn null_is_the_same_as_absent_for_every_optional_field() {
    let optional = [
        "/object/outline",
        "/object/holes",
        "/manipulators/0/grasp_angle",
        "/manipulators/0/joint_limits",
        "/candidates/0/id",
        "/weights",
        "/normalization",
        "/dexterity",
        "/power",
        "/length_scale",
        "/gravity",
        "/branches",
        "/notes",
    ];
    let mut nulls = paper();
    let mut absent = paper();
    for pointer in optional {
        set(&mut nulls, pointer, json!(null));
        if absent.pointer(pointer).is_some() {
            remove(&mut absent, pointer);
        }
    }
    let from_nulls: WireScenario = parse_json(&bytes(&nulls)).expect("nulls parse");
    let from_absent: WireScenario = parse_json(&bytes(&absent)).expect("absent parses");
    assert_eq!(from_nulls, from_absent);
    assert!(from_nulls.weights.is_none() && from_nulls.object.outline.is_none());
    assert_eq!(valid(&nulls), valid(&absent));
}

#[test]
fn a_number_beyond_f64_is_a_data_error_at_its_field() {
    // JSON allows 1e400; serde_json cannot hold it (NaN and infinities cannot
    // be written in JSON at all).
    let text = PAPER.replacen("\"mass\": 5.0", "\"mass\": 1e400", 1);
    let error = parse_error(text.as_bytes());
    assert_eq!(error.pointer, "/object/mass");
    assert!(error.detail.contains("too large"), "{}", error.detail);
    let text = PAPER.replacen("-0.315", "-1e400", 1);
    assert_eq!(
        parse_error(text.as_bytes()).pointer,
        "/candidates/0/point/0"
    );
}

#[test]
fn a_pair_of_the_wrong_length_is_a_data_error_at_the_pair() {
    // A candidate's point has two numbers (planar) or three (spatial; in a
    // planar scenario a 422 of the validation, tests/forms.rs).
    for (point, length) in [
        (json!([0.1, 0.2, 0.3, 0.4]), 4),
        (json!([0.1]), 1),
        (json!([]), 0),
    ] {
        let doc = paper_with(&[("/candidates/2/point", point)]);
        assert_eq!(
            parse_error(&bytes(&doc)),
            FieldError {
                pointer: "/candidates/2/point".into(),
                detail: format!(
                    "invalid length {length}, expected an array of two numbers (planar) or \
                     three (spatial)"
                ),
            }
        );
    }
    let doc = paper_with(&[("/object/outline/1", json!([1, 2, 3]))]);
    assert_eq!(parse_error(&bytes(&doc)).pointer, "/object/outline/1");
}

#[test]
fn a_struct_written_as_an_array_is_rejected() {
    let doc = paper_with(&[("/object/inertia", json!([0.04, 0.25, 0.3]))]);
    assert_eq!(
        parse_error(&bytes(&doc)),
        FieldError {
            pointer: "/object/inertia".into(),
            detail: "invalid type: array, expected an object".into(),
        }
    );
    let doc = paper_with(&[("/weights", json!([0.2, 0.3, 0.5]))]);
    assert_eq!(parse_error(&bytes(&doc)).pointer, "/weights");
    let doc = paper_with(&[("/manipulators/0/links/0", json!([0.8, 3.0, 0.4, 0.16]))]);
    assert_eq!(parse_error(&bytes(&doc)).pointer, "/manipulators/0/links/0");
    let doc = paper_with(&[("/candidates/0", json!([null, [0.0, 0.0]]))]);
    assert_eq!(parse_error(&bytes(&doc)).pointer, "/candidates/0");
    let doc = paper_with(&[("/trajectory/x", json!([[0.0]]))]);
    assert_eq!(parse_error(&bytes(&doc)).pointer, "/trajectory/x");
    let doc = paper_with(&[("/trajectory/x", json!({"rest_to_rest": [0.0, 0.5]}))]);
    assert_eq!(
        parse_error(&bytes(&doc)).pointer,
        "/trajectory/x/rest_to_rest"
    );
    // The whole body too.
    let error = parse_error(b"[{}]");
    assert_eq!(
        (error.pointer.as_str(), error.detail.as_str()),
        ("", "invalid type: array, expected an object")
    );
}

#[test]
fn each_axis_form_parses() {
    let doc = paper_with(&[
        (
            "/trajectory/x",
            json!({"rest_to_rest": {"from": 0.0, "to": 0.5}}),
        ),
        ("/trajectory/y", json!({"constant": 1.0})),
        ("/trajectory/psi", json!({"quintic": [0.1, 0, 0, 0, 0, 0]})),
    ]);
    let wire: WireScenario = parse_json(&bytes(&doc)).expect("parses");
    assert!(
        matches!(wire.trajectory.x, WireAxis::RestToRest(ref r) if r.from == 0.0 && r.to == 0.5)
    );
    assert_eq!(wire.trajectory.y, WireAxis::Constant(1.0));
    assert_eq!(
        wire.trajectory.psi,
        Some(WireAxis::Quintic(vec![0.1, 0.0, 0.0, 0.0, 0.0, 0.0]))
    );
}

#[test]
fn an_axis_must_give_exactly_one_form() {
    let doc = paper_with(&[(
        "/trajectory/x",
        json!({"constant": 1.0, "quintic": [0, 0, 0, 0, 0, 0]}),
    )]);
    assert_eq!(
        parse_error(&bytes(&doc)),
        FieldError {
            pointer: "/trajectory/x".into(),
            detail: "must give exactly one of `constant`, `quintic` or `rest_to_rest` \
                     (got `constant` and `quintic`)"
                .into(),
        }
    );
    let doc = paper_with(&[("/trajectory/y", json!({}))]);
    let error = parse_error(&bytes(&doc));
    assert_eq!(error.pointer, "/trajectory/y");
    assert!(error.detail.ends_with("(got none)"), "{}", error.detail);
    let doc = paper_with(&[("/trajectory/psi", json!({"linear": 1.0}))]);
    assert_eq!(parse_error(&bytes(&doc)).pointer, "/trajectory/psi/linear");
    let doc = paper_with(&[(
        "/trajectory/x",
        json!({"rest_to_rest": {"from": 0, "too": 1}}),
    )]);
    assert_eq!(
        parse_error(&bytes(&doc)).pointer,
        "/trajectory/x/rest_to_rest/too"
    );
}

#[test]
fn an_unknown_setting_names_the_allowed_values() {
    let doc = paper_with(&[("/normalization", json!("local"))]);
    assert_eq!(
        parse_error(&bytes(&doc)),
        FieldError {
            pointer: "/normalization".into(),
            detail: "unknown variant `local`, expected `global` or `per_instant`".into(),
        }
    );
    let doc = paper_with(&[("/branches", json!(["positive", "sideways"]))]);
    assert_eq!(parse_error(&bytes(&doc)).pointer, "/branches/1");
}

#[test]
fn a_parsed_scenario_serializes_back_to_the_same_scenario() {
    let wire: WireScenario = parse_json(PAPER.as_bytes()).expect("parses");
    let again: WireScenario =
        parse_json(&serde_json::to_vec(&wire).expect("serializes")).expect("parses again");
    assert_eq!(wire, again);
}

#[test]
fn numbers_are_read_as_the_nearest_f64_to_the_decimal_written() {
    // std's `str::parse::<f64>` rounds correctly (to the nearest f64); the
    // request's numbers must be the same values, bit for bit, or the answer
    // is computed for a scenario one ulp away from the one sent. 17
    // significant digits, drawn by a fixed linear congruential generator.
    let mut state: u64 = 20_091_012;
    let mut texts = Vec::new();
    for _ in 0..2_000 {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        let digits = 10_000_000_000_000_000 + (state >> 1) % 90_000_000_000_000_000;
        let (lead, rest) = (
            digits / 10_000_000_000_000_000,
            digits % 10_000_000_000_000_000,
        );
        let exponent = (state >> 3) % 9;
        texts.push(format!("-{lead}.{rest:016}e-{exponent}"));
    }
    texts.push("-0.00225631317769115".into());
    let body = format!("[{}]", texts.join(","));
    let parsed: Vec<f64> = parse_json(body.as_bytes()).expect("numbers parse");
    let wrong: Vec<&String> = texts
        .iter()
        .zip(&parsed)
        .filter(|(text, value)| {
            text.parse::<f64>().expect("std parses").to_bits() != value.to_bits()
        })
        .map(|(text, _)| text)
        .collect();
    assert!(
        wrong.is_empty(),
        "{} of {} misread, e.g. {:?}",
        wrong.len(),
        texts.len(),
        wrong.first()
    );
}
