//! The rules of single values: numbers, the object, the trajectory, the
//! settings; and many violations at once.

use nalgebra::Vector2;
use serde_json::json;

use super::{errors, only_error, paper, paper_with, pointers, remove, valid, validate, PAPER};
use crate::service::scenario::{parse_json, FieldError, Limits, WireScenario};
use graspmap_engine::model::{Axis, Branch, Dexterity, Normalization, Power};

fn error(pointer: &str, detail: &str) -> FieldError {
    FieldError {
        pointer: pointer.into(),
        detail: detail.into(),
    }
}

#[test]
fn the_paper_scenario_validates_with_two_arms_sixteen_candidates_and_101_samples() {
    let scenario = valid(&paper());
    assert_eq!(scenario.arms().len(), 2);
    assert_eq!(scenario.arms()[1].name(), "B");
    assert_eq!(scenario.arms()[1].base_in_world(), Vector2::new(0.85, 0.0));
    assert_eq!(scenario.arms()[1].links()[0].length(), 0.8);
    assert_eq!(scenario.candidates().len(), 16);
    assert_eq!(scenario.candidates()[5].id(), "6");
    assert_eq!(
        scenario.candidates()[5].point_in_object(),
        Vector2::new(-0.065, 0.02)
    );
    assert_eq!(scenario.trajectory().samples(), 101);
    assert_eq!(scenario.trajectory().span(), (0.0, 2.0));
    assert_eq!(
        scenario.trajectory().axes()[0],
        Axis::Quintic([0.0, 0.0, 0.0, 0.625, -0.46875, 0.09375])
    );
    assert_eq!(scenario.object().mass(), 5.0);
    assert_eq!(scenario.object().outline().map(<[_]>::len), Some(6));
    let settings = scenario.settings();
    assert_eq!(settings.branches(), [Branch::Positive, Branch::Negative]);
    assert_eq!(settings.normalization(), Normalization::Global);
    assert_eq!(settings.dexterity(), Dexterity::Contact);
    assert_eq!(settings.power(), Power::Net);
    assert_eq!(settings.gravity(), Vector2::new(0.0, -9.81));
}

#[test]
fn many_problems_at_once_are_all_reported_in_document_order() {
    let doc = paper_with(&[
        ("/object/mass", json!(-3)),
        ("/object/inertia/izz", json!(-0.3)),
        ("/manipulators/0/links/1/length", json!(0)),
        ("/manipulators/1/name", json!("A")),
        ("/trajectory/samples", json!(1)),
        ("/trajectory/tf", json!(0)),
        ("/trajectory/x", json!({"quintic": [0, 1]})),
        ("/candidates/4/id", json!("1")),
        ("/candidates/7/point", json!([2.0, 0.0])),
        ("/weights", json!({"c": 0.5, "d": 0.5, "r": 0.5})),
        ("/length_scale", json!(1e7)),
        ("/branches", json!([])),
    ]);
    assert_eq!(
        errors(&doc),
        vec![
            error("/object/mass", "must be greater than 0 (got -3)"),
            error("/object/inertia/izz", "must be at least 0 (got -0.3)"),
            error(
                "/manipulators/0/links/1/length",
                "must be greater than 0 (got 0)"
            ),
            error(
                "/manipulators/1/name",
                "repeats the name \"A\" of /manipulators/0; manipulator names must be unique"
            ),
            error(
                "/trajectory/tf",
                "must be greater than t0 (got tf = 0 and t0 = 0)"
            ),
            error("/trajectory/samples", "must be at least 2 (got 1)"),
            error(
                "/trajectory/x/quintic",
                "must have exactly 6 coefficients a0..a5 (got 2)"
            ),
            error(
                "/candidates/4/id",
                "repeats the id \"1\" of /candidates/0; ids must be unique"
            ),
            error(
                "/candidates/7/point",
                "lies outside the object's outline (1.69 m from it); candidates must lie \
                 inside the outline or on its boundary (within 1e-9 m)"
            ),
            error(
                "/weights",
                "must sum to 1 within 1e-6 (got c + d + r = 1.5)"
            ),
            error(
                "/length_scale",
                "has an absurd magnitude: must be at most 1e6 in absolute value (got 1e7)"
            ),
            error("/branches", "must list at least one branch"),
        ]
    );
}

#[test]
fn pointers_start_with_the_base_given() {
    let doc = paper_with(&[("/object/mass", json!(0)), ("/weights/c", json!(-1))]);
    let wire: WireScenario =
        parse_json(&serde_json::to_vec(&doc).expect("serializes")).expect("parses");
    let errors = wire
        .validate(&Limits::default(), "/scenario")
        .expect_err("invalid");
    assert_eq!(
        pointers(&errors),
        ["/scenario/object/mass", "/scenario/weights/c"]
    );
}

#[test]
fn masses_and_lengths_must_be_positive_and_not_vanishingly_small() {
    assert_eq!(
        only_error(&paper_with(&[("/object/mass", json!(1e-12))])),
        error("/object/mass", "must be at least 1e-9 (got 1e-12)")
    );
    for field in ["length", "mass"] {
        let pointer = format!("/manipulators/1/links/2/{field}");
        let got = only_error(&paper_with(&[(&pointer, json!(-0.5))]));
        assert_eq!(got, error(&pointer, "must be greater than 0 (got -0.5)"));
    }
    let got = only_error(&paper_with(&[("/length_scale", json!(0.0))]));
    assert_eq!(
        got,
        error("/length_scale", "must be greater than 0 (got 0)")
    );
}

#[test]
fn inertias_must_not_be_negative_but_may_be_zero() {
    for pointer in [
        "/object/inertia/ixx",
        "/object/inertia/iyy",
        "/manipulators/0/links/0/inertia",
    ] {
        assert_eq!(
            only_error(&paper_with(&[(pointer, json!(-1))])),
            error(pointer, "must be at least 0 (got -1)")
        );
        valid(&paper_with(&[(pointer, json!(0))]));
    }
}

#[test]
fn every_number_must_have_a_sane_magnitude() {
    for pointer in [
        "/object/inertia/izz",
        "/manipulators/0/base/1",
        "/manipulators/0/grasp_angle",
        "/manipulators/1/links/0/com",
        "/trajectory/t0",
        "/trajectory/y/constant",
        "/candidates/0/point/0",
        "/gravity/1",
    ] {
        let got = only_error(&paper_with(&[(pointer, json!(-2.5e6))]));
        assert_eq!(
            got,
            error(
                pointer,
                "has an absurd magnitude: must be at most 1e6 in absolute value (got -2500000)"
            )
        );
    }
}

#[test]
fn a_link_com_may_be_any_sane_number() {
    valid(&paper_with(&[("/manipulators/0/links/0/com", json!(-0.1))]));
    valid(&paper_with(&[("/manipulators/0/links/0/com", json!(1.5))]));
}

#[test]
fn a_nan_built_in_code_is_reported_as_not_finite() {
    let mut wire: WireScenario = parse_json(PAPER.as_bytes()).expect("parses");
    wire.object.mass = f64::NAN;
    wire.trajectory.tf = f64::INFINITY;
    let errors = wire.validate(&Limits::default(), "").expect_err("invalid");
    assert_eq!(
        errors,
        vec![
            error("/object/mass", "must be a finite number (got NaN)"),
            error("/trajectory/tf", "must be a finite number (got inf)"),
        ]
    );
}

#[test]
fn weights_must_be_non_negative_and_sum_to_one() {
    let doc = paper_with(&[("/weights", json!({"c": 1.2, "d": -0.2, "r": 0.0}))]);
    assert_eq!(
        only_error(&doc),
        error("/weights/d", "must be at least 0 (got -0.2)")
    );
    let doc = paper_with(&[("/weights", json!({"c": 0.5, "d": 0.5, "r": 1e-5}))]);
    assert_eq!(
        only_error(&doc),
        error(
            "/weights",
            "must sum to 1 within 1e-6 (got c + d + r = 1.00001)"
        )
    );
    let scenario = valid(&paper_with(&[(
        "/weights",
        json!({"c": 0.5, "d": 0.5, "r": 5e-7}),
    )]));
    assert_eq!(scenario.settings().weights().r(), 5e-7);
}

#[test]
fn absent_settings_take_their_documented_defaults() {
    let mut doc = paper();
    for pointer in [
        "/weights",
        "/normalization",
        "/dexterity",
        "/power",
        "/gravity",
        "/branches",
    ] {
        remove(&mut doc, pointer);
    }
    remove(&mut doc, "/manipulators/1/grasp_angle");
    let scenario = valid(&doc);
    let settings = scenario.settings();
    let third = 1.0 / 3.0;
    assert_eq!(
        (
            settings.weights().c(),
            settings.weights().d(),
            settings.weights().r()
        ),
        (third, third, third)
    );
    assert_eq!(settings.normalization(), Normalization::Global);
    assert_eq!(settings.dexterity(), Dexterity::Contact);
    assert_eq!(settings.power(), Power::Net);
    assert_eq!(settings.length_scale(), 1.0);
    assert_eq!(settings.gravity(), Vector2::new(0.0, -9.81));
    assert_eq!(settings.branches(), [Branch::Positive, Branch::Negative]);
    assert_eq!(scenario.arms()[1].grasp_angle(), 0.0);
}

#[test]
fn given_settings_are_kept() {
    let doc = paper_with(&[
        ("/normalization", json!("per_instant")),
        ("/dexterity", json!("grasp")),
        ("/power", json!("absolute")),
        ("/length_scale", json!(0.5)),
        ("/gravity", json!([0.0, 0.0])),
    ]);
    let settings = valid(&doc).settings().clone();
    assert_eq!(settings.normalization(), Normalization::PerInstant);
    assert_eq!(settings.dexterity(), Dexterity::Grasp);
    assert_eq!(settings.power(), Power::Absolute);
    assert_eq!(settings.length_scale(), 0.5);
    assert_eq!(settings.gravity(), Vector2::zeros());
}

#[test]
fn samples_must_be_at_least_two_and_within_the_limit() {
    let got = only_error(&paper_with(&[("/trajectory/samples", json!(0))]));
    assert_eq!(
        got,
        error("/trajectory/samples", "must be at least 2 (got 0)")
    );
    let limits = Limits {
        max_samples: 50,
        ..Limits::default()
    };
    let got = validate(&paper(), &limits).expect_err("too many samples");
    assert_eq!(
        got,
        vec![error(
            "/trajectory/samples",
            "must be at most 50, the service's limit (got 101)"
        )]
    );
    assert_eq!(
        valid(&paper_with(&[("/trajectory/samples", json!(2))]))
            .trajectory()
            .samples(),
        2
    );
}

#[test]
fn tf_must_come_after_t0() {
    let got = only_error(&paper_with(&[("/trajectory/t0", json!(3.0))]));
    assert_eq!(
        got,
        error(
            "/trajectory/tf",
            "must be greater than t0 (got tf = 2 and t0 = 3)"
        )
    );
}

#[test]
fn a_task_shorter_than_a_nanosecond_is_refused_at_tf() {
    // A rest-to-rest axis over 1e-300 s has coefficients 10 h / T³ = inf:
    // its positions would be NaN, silently "unreachable".
    let got = only_error(&paper_with(&[("/trajectory/tf", json!(1e-300))]));
    assert_eq!(
        got,
        error(
            "/trajectory/tf",
            "must be at least 1e-9 s after t0 (got tf - t0 = 1e-300 s)"
        )
    );
    let short = paper_with(&[("/trajectory/tf", json!(0.999e-9))]);
    assert_eq!(only_error(&short).pointer, "/trajectory/tf");
    // Exactly 1e-9 s is allowed.
    let shortest = paper_with(&[("/trajectory/tf", json!(1e-9))]);
    let wire: WireScenario = parse_json(shortest.to_string().as_bytes()).expect("parses");
    assert!(wire.validate(&Limits::default(), "").is_ok());
}

#[test]
fn a_quintic_has_exactly_six_coefficients_each_checked() {
    let doc = paper_with(&[("/trajectory/psi", json!({"quintic": [0, 0, 0, 0, 0, 0, 0]}))]);
    assert_eq!(only_error(&doc).pointer, "/trajectory/psi/quintic");
    let doc = paper_with(&[("/trajectory/x/quintic/3", json!(2e6))]);
    assert_eq!(only_error(&doc).pointer, "/trajectory/x/quintic/3");
    let doc = paper_with(&[(
        "/trajectory/y",
        json!({"rest_to_rest": {"from": 1.0, "to": 3e6}}),
    )]);
    assert_eq!(only_error(&doc).pointer, "/trajectory/y/rest_to_rest/to");
}
