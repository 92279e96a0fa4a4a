//! The command line prints the HTTP answers: `graspmap evaluate FILE` and
//! `graspmap pairs FILE` give the bodies of `POST /v1/evaluate` and
//! `POST /v1/pairs` for the same file, its `pareto` and `series` included.

use serde_json::{json, Value};

use crate::common::{graspmap, Scratch};
use crate::support::{paper, TestApp};

/// Runs the real binary on `scenario` written to a scratch file.
fn command_line(command: &str, scenario: &Value) -> Value {
    let scratch = Scratch::new("command-line");
    let file = scratch.path("scenario.json");
    std::fs::write(&file, scenario.to_string()).expect("a scratch file");
    let out = graspmap(&[command, file.to_str().expect("utf-8")]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON on stdout")
}

#[tokio::test]
async fn evaluate_on_the_command_line_answers_the_http_body_with_pareto_and_series() {
    let mut scenario = paper();
    scenario["pareto"] = true.into();
    scenario["series"] = json!([{ "id": "6", "branch": "negative" }]);
    let printed = command_line("evaluate", &scenario);
    let served = TestApp::new().evaluate(&scenario).await.json();
    assert!(printed["pareto"].as_array().is_some_and(|f| !f.is_empty()));
    assert_eq!(printed["series"][0]["id"], "6");
    assert_eq!(printed, served);
}

#[tokio::test]
async fn pairs_on_the_command_line_answers_the_http_body_with_pareto() {
    let mut scenario = paper();
    scenario["pareto"] = true.into();
    scenario["top"] = 5.into();
    let printed = command_line("pairs", &scenario);
    let served = TestApp::new().pairs(&scenario).await.json();
    assert!(printed["pareto"].as_array().is_some_and(|f| !f.is_empty()));
    assert_eq!(printed, served);
}
