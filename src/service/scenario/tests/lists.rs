//! The rules of the lists: arms and their links, candidates and their ids,
//! branches.

use serde_json::json;

use super::{only_error, paper, paper_with, remove, set, valid, validate};
use crate::service::scenario::{FieldError, Limits};
use graspmap_engine::model::Branch;

fn error(pointer: &str, detail: &str) -> FieldError {
    FieldError {
        pointer: pointer.into(),
        detail: detail.into(),
    }
}

#[test]
fn every_arm_has_exactly_three_links() {
    let mut doc = paper();
    let third = doc
        .pointer("/manipulators/1/links/2")
        .expect("a link")
        .clone();
    let links = doc
        .pointer_mut("/manipulators/1/links")
        .and_then(|v| v.as_array_mut())
        .expect("links");
    links.push(third);
    assert_eq!(
        only_error(&doc),
        error(
            "/manipulators/1/links",
            "graspmap solves inverse kinematics in closed form for three links (RRR); this arm has 4"
        )
    );
    set(&mut doc, "/manipulators/1/links", json!([]));
    assert!(only_error(&doc).detail.ends_with("this arm has 0"));
}

#[test]
fn joint_limits_give_one_ordered_pair_per_link() {
    let limits = json!([[-3.0, 3.0], [-2.0, 2.0], [-1.0, 1.0]]);
    let scenario = valid(&paper_with(&[("/manipulators/0/joint_limits", limits)]));
    let arm_limits = scenario.arms()[0].joint_limits().expect("limits kept");
    assert!(arm_limits[1].contains(1.5) && !arm_limits[1].contains(2.5));
    assert!(scenario.arms()[1].joint_limits().is_none());
    let doc = paper_with(&[("/manipulators/0/joint_limits", json!([[-1, 1], [-1, 1]]))]);
    assert_eq!(
        only_error(&doc),
        error(
            "/manipulators/0/joint_limits",
            "must give one [min, max] pair per link, 3 for this arm (got 2)"
        )
    );
    let doc = paper_with(&[(
        "/manipulators/1/joint_limits",
        json!([[-1, 1], [1, 0], [0, 0]]),
    )]);
    assert_eq!(
        only_error(&doc),
        error(
            "/manipulators/1/joint_limits/1",
            "min must not be greater than max (got [1, 0])"
        )
    );
}

#[test]
fn manipulator_names_are_non_empty_short_and_unique() {
    let got = only_error(&paper_with(&[("/manipulators/1/name", json!(""))]));
    assert_eq!(got, error("/manipulators/1/name", "must not be empty"));
    let long = "x".repeat(65);
    let got = only_error(&paper_with(&[("/manipulators/0/name", json!(long))]));
    assert_eq!(
        got,
        error(
            "/manipulators/0/name",
            "must be at most 64 characters long (got 65)"
        )
    );
    valid(&paper_with(&[(
        "/manipulators/0/name",
        json!("é".repeat(64)),
    )]));
}

#[test]
fn there_is_at_least_one_manipulator_and_at_most_the_limit() {
    let got = only_error(&paper_with(&[("/manipulators", json!([]))]));
    assert_eq!(
        got,
        error("/manipulators", "must list at least one manipulator")
    );
    let limits = Limits {
        max_arms: 1,
        ..Limits::default()
    };
    let got = validate(&paper(), &limits).expect_err("too many arms");
    assert_eq!(
        got,
        vec![error(
            "/manipulators",
            "must list at most 1 manipulators, the service's limit (got 2)"
        )]
    );
}

#[test]
fn there_is_at_least_one_candidate_and_at_most_the_limit() {
    let got = only_error(&paper_with(&[("/candidates", json!([]))]));
    assert_eq!(
        got,
        error("/candidates", "must list at least one candidate")
    );
    let limits = Limits {
        max_candidates: 15,
        ..Limits::default()
    };
    let got = validate(&paper(), &limits).expect_err("too many candidates");
    assert_eq!(
        got,
        vec![error(
            "/candidates",
            "must list at most 15 candidates, the service's limit (got 16)"
        )]
    );
}

#[test]
fn candidate_ids_default_to_their_one_based_position() {
    let mut doc = paper();
    for i in 0..16 {
        remove(&mut doc, &format!("/candidates/{i}/id"));
    }
    set(&mut doc, "/candidates/2/id", json!("corner"));
    let scenario = valid(&doc);
    let ids: Vec<&str> = scenario.candidates().iter().map(|c| c.id()).collect();
    assert_eq!(&ids[..5], ["1", "2", "corner", "4", "5"]);
    assert_eq!(ids[15], "16");
}

#[test]
fn candidate_ids_are_non_empty_short_and_unique_after_defaulting() {
    let got = only_error(&paper_with(&[("/candidates/3/id", json!(""))]));
    assert_eq!(got, error("/candidates/3/id", "must not be empty"));
    let got = only_error(&paper_with(&[("/candidates/3/id", json!("i".repeat(65)))]));
    assert_eq!(
        got,
        error(
            "/candidates/3/id",
            "must be at most 64 characters long (got 65)"
        )
    );
    let got = only_error(&paper_with(&[("/candidates/9/id", json!("6"))]));
    assert_eq!(
        got,
        error(
            "/candidates/9/id",
            "repeats the id \"6\" of /candidates/5; ids must be unique"
        )
    );
    // The second candidate defaults to "2", which the first one already took.
    let mut doc = paper_with(&[("/candidates/0/id", json!("2"))]);
    remove(&mut doc, "/candidates/1/id");
    assert_eq!(
        only_error(&doc),
        error(
            "/candidates/1/id",
            "is absent, so it defaults to \"2\", the candidate's 1-based position, which repeats \
             the id of /candidates/0; ids must be unique"
        )
    );
}

#[test]
fn branches_are_non_empty_without_repeats_and_kept_in_canonical_order() {
    let scenario = valid(&paper_with(&[(
        "/branches",
        json!(["negative", "positive"]),
    )]));
    assert_eq!(
        scenario.settings().branches(),
        vec![Branch::Positive, Branch::Negative]
    );
    let scenario = valid(&paper_with(&[("/branches", json!(["negative"]))]));
    assert_eq!(scenario.settings().branches(), vec![Branch::Negative]);
    let got = only_error(&paper_with(&[(
        "/branches",
        json!(["negative", "positive", "negative"]),
    )]));
    assert_eq!(
        got,
        error(
            "/branches/2",
            "repeats \"negative\"; each branch may be listed once"
        )
    );
}
