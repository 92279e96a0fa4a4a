//! The command line as a user runs it: the real binary, real files.

use std::process::Command;

fn graspmap(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_graspmap"))
        .args(args)
        .output()
        .expect("runs")
}

#[test]
fn evaluate_prints_the_answer_for_the_paper_example() {
    let out = graspmap(&["evaluate", "examples/paper.json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON on stdout");
    assert_eq!(v["manipulator"], "A");
    assert_eq!(v["results"].as_array().map(Vec::len), Some(16));
    assert_eq!(v["best"]["id"], "6");
    assert_eq!(v["settings"]["normalization"], "global");
}

#[test]
fn pairs_prints_the_requested_number_of_rows() {
    let out = graspmap(&["pairs", "examples/paper.json", "--top", "3"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON on stdout");
    assert_eq!(v["ranking"].as_array().map(Vec::len), Some(3));
    assert_eq!(v["evaluated"], 960);
    assert_eq!(v["ranking"][0]["ids"], serde_json::json!(["6", "7"]));
}

#[test]
fn bad_input_names_the_field_and_exits_with_status_2() {
    let dir = std::env::temp_dir().join(format!("graspmap-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let file = dir.join("bad.json");
    let mut v: serde_json::Value =
        serde_json::from_str(include_str!("../examples/paper.json")).expect("json");
    v["trajectory"]["samples"] = 1.into();
    v["object"]["mass"] = (-5.0).into();
    std::fs::write(&file, v.to_string()).expect("write");
    let out = graspmap(&["evaluate", file.to_str().expect("utf-8 path")]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("/trajectory/samples"), "{err}");
    assert!(err.contains("/object/mass"), "{err}");
    assert!(out.stdout.is_empty());
    let missing = graspmap(&["evaluate", "no-such-file.json"]);
    assert_eq!(missing.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("no-such-file.json"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn an_unknown_manipulator_is_a_clear_error() {
    let out = graspmap(&["evaluate", "examples/paper.json", "--manipulator", "Z"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("/manipulator"));
}
