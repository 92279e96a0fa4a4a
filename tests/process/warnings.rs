//! Warnings through the real binary: the server's answers (evaluate, pairs,
//! jobs) and the command line's (stdout and one stderr line each), for
//! each kind of warning (docs/scenario.md, *Warnings*), and none for the
//! paper's plausible scenario. The expected numbers are the paper's (its
//! arms are 0.8 + 0.6 + 0.4 = 1.8 m long, with bases at (0, 0) and
//! (0.85, 0); its farthest candidate, (−0.44, −0.18), is
//! 0.4753945729601885 m from the CoM; the CoM runs from x = 0 to 0.5 m at
//! y = 1 m; lengths are written to the micrometre).

use serde_json::{json, Value};

use crate::common::{graspmap, Scratch, Server};

/// The paper's example.
fn paper() -> Value {
    serde_json::from_str(include_str!("../../examples/paper.json")).expect("the example")
}

/// The paper's example with `change` made to it.
fn paper_with(change: impl FnOnce(&mut Value)) -> Value {
    let mut v = paper();
    change(&mut v);
    v
}

/// The pointers of an answer's warnings, in order; empty without the field.
fn pointers(answer: &Value) -> Vec<String> {
    answer["warnings"]
        .as_array()
        .map(|w| {
            w.iter()
                .map(|w| w["pointer"].as_str().unwrap_or("?").to_owned())
                .collect()
        })
        .unwrap_or_default()
}

/// The detail of the warning at `pointer`.
fn detail(answer: &Value, pointer: &str) -> String {
    answer["warnings"]
        .as_array()
        .and_then(|w| w.iter().find(|w| w["pointer"] == pointer))
        .and_then(|w| w["detail"].as_str())
        .unwrap_or_else(|| panic!("no warning at {pointer}: {answer}"))
        .to_owned()
}

/// A server of the real binary, started once per test.
fn server(name: &str) -> (Scratch, Server) {
    let scratch = Scratch::new(name);
    let server = Server::start(&scratch.path("jobs.db"), scratch.path("server.log"), &[]);
    (scratch, server)
}

/// `POST path` with `body`: the 200's JSON.
fn answer(server: &Server, path: &str, body: &Value) -> Value {
    let reply = server.call("POST", path, Some(&body.to_string()));
    assert_eq!(reply.status, 200, "{path}: {}", reply.text());
    reply.json()
}

/// The result of a job of `kind` on `scenario`, once it succeeded.
fn job_result(server: &Server, kind: &str, scenario: &Value) -> Value {
    let id = server.submit(&json!({ "kind": kind, "scenario": scenario }).to_string());
    let (view, _) = server.job_until(&id, |v| v["status"] != "queued" && v["status"] != "running");
    assert_eq!(view["status"], "succeeded", "{view}");
    view["result"].clone()
}

#[test]
fn a_plausible_scenario_is_answered_without_a_warnings_field() {
    let (_scratch, server) = server("warnings-none");
    let paper = paper();
    for path in ["/v1/evaluate", "/v1/pairs"] {
        let reply = server.call("POST", path, Some(&paper.to_string()));
        assert_eq!(reply.status, 200);
        assert!(!reply.text().contains("warnings"), "{path}");
    }
    for kind in ["evaluate", "pairs"] {
        let result = job_result(&server, kind, &paper);
        assert!(result.get("warnings").is_none(), "{kind} job: {result}");
    }
    let scratch = Scratch::new("warnings-cli-none");
    let file = scratch.path("paper.json");
    std::fs::write(&file, paper.to_string()).expect("a scratch file");
    for command in ["evaluate", "pairs"] {
        let out = graspmap(&[command, file.to_str().expect("utf-8")]);
        assert!(out.status.success());
        assert!(
            out.stderr.is_empty(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(!String::from_utf8_lossy(&out.stdout).contains("warnings"));
    }
}

#[test]
fn an_angle_beyond_one_turn_is_warned_of_at_its_pointer_and_still_computed() {
    let (_scratch, server) = server("warnings-angles");
    // Degrees written as radians, in every angle field of the planar form.
    let degrees = paper_with(|v| {
        v["trajectory"]["psi"] = json!({ "constant": 10 });
        v["manipulators"][1]["grasp_angle"] = json!(180);
        v["manipulators"][0]["joint_limits"] = json!([[-170, 170], [-3.0, 3.0], [-7, 7]]);
    });
    let expected = [
        "/manipulators/0/joint_limits/0/0",
        "/manipulators/0/joint_limits/0/1",
        "/manipulators/0/joint_limits/2/0",
        "/manipulators/0/joint_limits/2/1",
        "/manipulators/1/grasp_angle",
        "/trajectory/psi/constant",
    ];
    let evaluation = answer(&server, "/v1/evaluate", &degrees);
    assert_eq!(pointers(&evaluation), expected);
    let psi = detail(&evaluation, "/trajectory/psi/constant");
    // 10° = 10 π / 180 = 0.174532… rad.
    assert!(
        psi.contains("is 10 rad") && psi.contains("0.174532"),
        "{psi}"
    );
    assert!(detail(&evaluation, "/manipulators/1/grasp_angle").contains("3.14159"));
    // Computed as given: 16 candidates, each answered.
    assert_eq!(evaluation["results"].as_array().map(Vec::len), Some(16));
    let ranking = answer(&server, "/v1/pairs", &degrees);
    assert_eq!(pointers(&ranking), expected);
    // At the edge: exactly ±2π passes, a value just beyond does not.
    let edge = paper_with(|v| {
        v["manipulators"][0]["joint_limits"] = json!([
            [-std::f64::consts::TAU, std::f64::consts::TAU],
            [-7, 7],
            [-3, 3]
        ]);
    });
    assert_eq!(
        pointers(&answer(&server, "/v1/evaluate", &edge)),
        [
            "/manipulators/0/joint_limits/1/0",
            "/manipulators/0/joint_limits/1/1"
        ]
    );
    // A rest-to-rest quintic by its ends; a quintic by its largest sample:
    // psi = 0.17 + 5 s reaches 0.17 + 5 × 2 = 10.17 rad at tf = 2 s, and
    // psi = 0.17 + 2 s stays within 4.17 rad.
    for (psi, warned) in [
        (
            json!({ "rest_to_rest": { "from": 0, "to": 90 } }),
            vec!["/trajectory/psi/rest_to_rest/to"],
        ),
        (
            json!({ "quintic": [0.17, 5, 0, 0, 0, 0] }),
            vec!["/trajectory/psi/quintic"],
        ),
        (json!({ "quintic": [0.17, 2, 0, 0, 0, 0] }), vec![]),
    ] {
        let body = paper_with(|v| v["trajectory"]["psi"] = psi.clone());
        let got = answer(&server, "/v1/evaluate", &body);
        let got: Vec<String> = pointers(&got)
            .into_iter()
            .filter(|p| p != "/candidates")
            .collect();
        assert_eq!(got, warned, "{psi}");
    }
    let quintic =
        paper_with(|v| v["trajectory"]["psi"] = json!({ "quintic": [0.17, 5, 0, 0, 0, 0] }));
    let quintic = detail(
        &answer(&server, "/v1/evaluate", &quintic),
        "/trajectory/psi/quintic",
    );
    assert!(quintic.contains("10.17 rad at t = 2 s"), "{quintic}");
    // In a job, under /scenario.
    let result = job_result(&server, "evaluate", &degrees);
    assert_eq!(pointers(&result), expected.map(|p| format!("/scenario{p}")));
}

#[test]
fn a_trajectory_out_of_every_arms_reach_is_warned_of_exactly_past_the_bound() {
    let (_scratch, server) = server("warnings-reach");
    // y in millimetres: the CoM is 1000 m from arm A's base at t = 0, its
    // nearest approach (B is farther: sqrt(0.35² + 1000²) at t = 2 s).
    let far = paper_with(|v| v["trajectory"]["y"] = json!({ "constant": 1000 }));
    let evaluation = answer(&server, "/v1/evaluate", &far);
    assert_eq!(pointers(&evaluation), ["/trajectory", "/candidates"]);
    let reach = detail(&evaluation, "/trajectory");
    assert!(
        reach.contains("1000 m (arm \"A\", at t = 0 s)")
            && reach.contains("reach, 1.8 m")
            && reach.contains("CoM, 0.475395 m"),
        "{reach}"
    );
    // The bound is 1.8 + 0.4753945729601885 = 2.2753945729601885 m from A
    // at t = 0 (x = 0): y = 2.28 is beyond it at every sample for both arms
    // (B's nearest: sqrt(0.35² + 2.28²) = 2.3067 m); y = 2.27 is within it
    // at t = 0, so not warned of, though nothing there is reachable either.
    let beyond = paper_with(|v| v["trajectory"]["y"] = json!({ "constant": 2.28 }));
    let within = paper_with(|v| v["trajectory"]["y"] = json!({ "constant": 2.27 }));
    assert_eq!(
        pointers(&answer(&server, "/v1/evaluate", &beyond)),
        ["/trajectory", "/candidates"]
    );
    let within = pointers(&answer(&server, "/v1/evaluate", &within));
    assert!(!within.contains(&"/trajectory".to_owned()), "{within:?}");
    let ranking = answer(&server, "/v1/pairs", &far);
    assert_eq!(pointers(&ranking), ["/trajectory", "/candidates"]);
    let result = job_result(&server, "pairs", &far);
    assert_eq!(
        pointers(&result),
        ["/scenario/trajectory", "/scenario/candidates"]
    );
}

#[test]
fn nothing_feasible_is_warned_of_with_the_reasons_counted() {
    let (_scratch, server) = server("warnings-infeasible");
    // Arm A's joints held at 0: every configuration of A fails its joint
    // limits (the paper's trajectory is within reach), and so does every
    // pair with A.
    let held = paper_with(|v| {
        v["manipulators"][0]["joint_limits"] = json!([[0, 0], [0, 0], [0, 0]]);
    });
    let evaluation = answer(&server, "/v1/evaluate", &held);
    assert_eq!(evaluation["best"], Value::Null);
    assert_eq!(pointers(&evaluation), ["/candidates"]);
    let infeasible = evaluation["results"]
        .as_array()
        .expect("results")
        .iter()
        .flat_map(|r| ["positive", "negative"].map(|b| r["branches"][b]["reason"].clone()))
        .filter(|r| r == "joint_limit")
        .count();
    let said = detail(&evaluation, "/candidates");
    assert!(
        said.contains("arm \"A\"") && said.contains(&format!("{infeasible} joint_limit")),
        "{said}"
    );
    let ranking = answer(&server, "/v1/pairs", &held);
    assert_eq!(ranking["feasible"], 0);
    assert_eq!(pointers(&ranking), ["/candidates"]);
    let said = detail(&ranking, "/candidates");
    assert!(
        said.contains("960 evaluated") && said.contains("\"A\" and \"B\""),
        "{said}"
    );
    // Arm B alone is unaffected: no warning.
    let mut b = held.clone();
    b["manipulator"] = "B".into();
    assert_eq!(
        pointers(&answer(&server, "/v1/evaluate", &b)),
        Vec::<String>::new()
    );
    let result = job_result(&server, "pairs", &held);
    assert_eq!(pointers(&result), ["/scenario/candidates"]);
}

#[test]
fn the_command_line_prints_each_warning_on_stderr_and_in_its_answer() {
    let scratch = Scratch::new("warnings-cli");
    let file = scratch.path("degrees.json");
    let degrees = paper_with(|v| {
        v["trajectory"]["psi"] = json!({ "constant": 10 });
        v["manipulators"][1]["grasp_angle"] = json!(180);
    });
    std::fs::write(&file, degrees.to_string()).expect("a scratch file");
    for command in ["evaluate", "pairs"] {
        let out = graspmap(&[command, file.to_str().expect("utf-8")]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let answer: Value = serde_json::from_slice(&out.stdout).expect("JSON on stdout");
        let listed = pointers(&answer);
        assert_eq!(
            listed,
            ["/manipulators/1/grasp_angle", "/trajectory/psi/constant"]
        );
        let stderr = String::from_utf8_lossy(&out.stderr);
        let lines: Vec<&str> = stderr.lines().collect();
        assert_eq!(lines.len(), 2, "{stderr}");
        for (line, pointer) in lines.iter().zip(&listed) {
            let expected = format!("graspmap: warning: {pointer}: {}", detail(&answer, pointer));
            assert_eq!(*line, expected);
        }
    }
    // Out of reach (y in millimetres), so nothing is feasible either: both
    // are said on stderr, in the answer's order.
    let far = scratch.path("far.json");
    let y = paper_with(|v| v["trajectory"]["y"] = json!({ "constant": 1000 }));
    std::fs::write(&far, y.to_string()).expect("a scratch file");
    for command in ["evaluate", "pairs"] {
        let out = graspmap(&[command, far.to_str().expect("utf-8")]);
        assert!(out.status.success());
        let answer: Value = serde_json::from_slice(&out.stdout).expect("JSON on stdout");
        assert_eq!(pointers(&answer), ["/trajectory", "/candidates"]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        let starts: Vec<&str> = stderr
            .lines()
            .map(|l| l.split(": ").take(3).last().unwrap_or(""))
            .collect();
        assert_eq!(starts, ["/trajectory", "/candidates"], "{stderr}");
    }
}
