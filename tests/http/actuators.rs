//! Actuator limits through HTTP: the links' `velocity_limit` and
//! `torque_limit`, the `limits` switches, their validation, the echo in
//! `settings`, the reasons with their first failing sample and the peaks on
//! one-arm results, Pareto entries, pair rows and jobs.
//!
//! The closed form is the engine's turning wrist: the object (1 kg,
//! `Izz` 0.2 kg·m²) turns about its CoM, which sits on arm A's wrist point
//! (1, 0.5) m, and is held one `L3` = 0.25 m away on link 3's axis. Joints
//! 1 and 2 stay still (negative branch: `theta1 = 0`, `theta2 = pi/2`), and
//! `thetadot3 = psidot`, `tau3 = (I3 + m3 r3² + Izz/n) psiddot +
//! m3 g r3 cos psi` with `psi` the rest-to-rest turn from 0 to 1 rad in 1 s.

use serde_json::{json, Value};

use crate::support::{paper, TestApp};

const G: f64 = 9.81;
const SAMPLES: usize = 21;
/// `(L, m, r, I)` of the three links.
const LINKS: [(f64, f64, f64, f64); 3] = [
    (1.0, 2.0, 0.5, 0.1),
    (0.5, 1.0, 0.25, 0.05),
    (0.25, 0.5, 0.125, 0.01),
];
const IZZ: f64 = 0.2;

fn time(k: usize) -> f64 {
    k as f64 / (SAMPLES - 1) as f64
}

/// `psi, psidot, psiddot` of the rest-to-rest turn at `t`.
fn turn(t: f64) -> (f64, f64, f64) {
    (
        10.0 * t.powi(3) - 15.0 * t.powi(4) + 6.0 * t.powi(5),
        30.0 * t * t - 60.0 * t.powi(3) + 30.0 * t.powi(4),
        60.0 * t - 180.0 * t * t + 120.0 * t.powi(3),
    )
}

/// `|tau3|` at sample `k` with the object shared by `n` arms.
fn tau3(k: usize, n: f64) -> f64 {
    let (_, m3, r3, i3) = LINKS[2];
    let (psi, _, psiddot) = turn(time(k));
    ((i3 + m3 * r3 * r3 + IZZ / n) * psiddot + m3 * G * r3 * psi.cos()).abs()
}

fn links(velocity3: Value, torque3: Value) -> Value {
    let mut links: Vec<Value> = LINKS
        .iter()
        .map(|&(length, mass, com, inertia)| {
            json!({"length": length, "mass": mass, "com": com, "inertia": inertia})
        })
        .collect();
    links[2]["velocity_limit"] = velocity3;
    links[2]["torque_limit"] = torque3;
    Value::Array(links)
}

/// The turning wrist with joint 3's limits on arm A; arm B holds the object
/// from the other side (its wrist on the CoM too), without limits.
fn wrist(velocity3: Value, torque3: Value) -> Value {
    json!({
        "object": {"mass": 1.0, "inertia": {"ixx": 0.0, "iyy": 0.0, "izz": IZZ}},
        "manipulators": [
            {"name": "A", "base": [0.0, 0.0], "links": links(velocity3, torque3)},
            {"name": "B", "base": [2.0, 0.0], "grasp_angle": std::f64::consts::PI,
             "links": links(Value::Null, Value::Null)}
        ],
        "trajectory": {"t0": 0.0, "tf": 1.0, "samples": SAMPLES,
                       "x": {"constant": 1.0}, "y": {"constant": 0.5},
                       "psi": {"rest_to_rest": {"from": 0.0, "to": 1.0}}},
        "candidates": [{"id": "a", "point": [0.25, 0.0]}, {"id": "b", "point": [-0.25, 0.0]}],
        "branches": ["negative"]
    })
}

/// The negative branch of candidate `a` in a one-arm answer.
fn outcome(answer: &Value) -> &Value {
    &answer["results"][0]["branches"]["negative"]
}

async fn evaluate(app: &TestApp, body: &Value) -> Value {
    let reply = app.evaluate(body).await;
    assert_eq!(reply.status, 200, "{:?}", reply.body);
    reply.json()
}

fn close(a: &Value, b: f64, tol: f64) -> bool {
    a.as_f64().is_some_and(|a| (a - b).abs() <= tol * b.abs())
}

#[tokio::test]
async fn a_joint_just_within_its_velocity_limit_passes_and_just_above_fails_at_its_sample() {
    let app = TestApp::new();
    // The peak rate is 1.875 rad/s at t = 0.5 s (sample 10), a clear peak.
    let peak = turn(0.5).1;
    assert_eq!(peak, 1.875);
    assert!(turn(time(9)).1 < 1.84 && turn(time(11)).1 < 1.84);
    let within = evaluate(&app, &wrist(json!(peak * (1.0 + 1e-9)), Value::Null)).await;
    let o = outcome(&within);
    assert_eq!(o["feasible"], true, "{o}");
    assert!(
        close(&o["peak_velocity_ratio"], 1.0 / (1.0 + 1e-9), 1e-12),
        "{o}"
    );
    assert_eq!(o["peak_torque_ratio"], Value::Null);
    let above = evaluate(&app, &wrist(json!(peak * (1.0 - 1e-9)), Value::Null)).await;
    let o = outcome(&above);
    assert_eq!(
        (&o["feasible"], &o["reason"], &o["at"]),
        (&json!(false), &json!("velocity_limit"), &json!(0.5)),
        "{o}"
    );
    // 1.5 rad/s: the first sample whose closed-form rate exceeds it.
    let first = (0..SAMPLES).find(|&k| turn(time(k)).1 > 1.5).expect("some");
    let lower = evaluate(&app, &wrist(json!(1.5), Value::Null)).await;
    assert_eq!(outcome(&lower)["at"], json!(time(first)));
}

#[tokio::test]
async fn a_joint_just_within_its_torque_limit_passes_and_just_above_fails_at_its_sample() {
    let app = TestApp::new();
    let hand: Vec<f64> = (0..SAMPLES).map(|k| tau3(k, 1.0)).collect();
    let top = (0..SAMPLES)
        .max_by(|&a, &b| hand[a].total_cmp(&hand[b]))
        .expect("samples");
    let peak = hand[top];
    assert!(hand
        .iter()
        .enumerate()
        .all(|(k, &v)| k == top || v < peak * (1.0 - 1e-6)));
    let within = evaluate(&app, &wrist(Value::Null, json!(peak * (1.0 + 1e-9)))).await;
    let o = outcome(&within);
    assert!(
        close(&o["peak_torque_ratio"], 1.0 / (1.0 + 1e-9), 1e-11),
        "{o}"
    );
    assert_eq!(o["peak_velocity_ratio"], Value::Null);
    let above = evaluate(&app, &wrist(Value::Null, json!(peak * (1.0 - 1e-9)))).await;
    let o = outcome(&above);
    assert_eq!(
        (&o["reason"], &o["at"]),
        (&json!("torque_limit"), &json!(time(top))),
        "{o}"
    );
}

#[tokio::test]
async fn the_earliest_sample_decides_and_at_one_sample_the_order_is_joint_velocity_torque() {
    let app = TestApp::new();
    // The torque passes 0.9 N·m before the rate passes 1.5 rad/s.
    let first_torque = (0..SAMPLES).find(|&k| tau3(k, 1.0) > 0.9).expect("some");
    let first_rate = (0..SAMPLES).find(|&k| turn(time(k)).1 > 1.5).expect("some");
    assert!(first_torque < first_rate);
    let both = evaluate(&app, &wrist(json!(1.5), json!(0.9))).await;
    assert_eq!(
        (&outcome(&both)["reason"], &outcome(&both)["at"]),
        (&json!("torque_limit"), &json!(time(first_torque)))
    );
    // The object turning at a constant 1 rad/s: at t0 joint 3 is at -pi/2
    // (outside [-1, 1]), turns at 1 rad/s (above 0.5) and needs
    // m3 g r3 = 0.613 N·m (above 0.3): every check fails at the first sample.
    let mut steady = wrist(json!(0.5), json!(0.3));
    steady["trajectory"]["psi"] = json!({"quintic": [0.0, 1.0, 0.0, 0.0, 0.0, 0.0]});
    let pi = std::f64::consts::PI;
    steady["manipulators"][0]["joint_limits"] = json!([[-pi, pi], [-pi, pi], [-1.0, 1.0]]);
    for (switches, reason) in [
        (json!(null), "joint_limit"),
        (json!({"position": false}), "velocity_limit"),
        (
            json!({"position": false, "velocity": false}),
            "torque_limit",
        ),
        (json!({"velocity": false, "torque": false}), "joint_limit"),
        (
            json!({"position": false, "torque": false}),
            "velocity_limit",
        ),
    ] {
        steady["limits"] = switches.clone();
        let answer = evaluate(&app, &steady).await;
        let o = outcome(&answer);
        assert_eq!(
            (&o["reason"], &o["at"]),
            (&json!(reason), &json!(0.0)),
            "{switches}"
        );
    }
    // Everything off: feasible, the peaks above 1 (1 rad/s over 0.5 rad/s;
    // |tau3| is largest at psi = 0, t0).
    steady["limits"] = json!({"position": false, "velocity": false, "torque": false});
    let answer = evaluate(&app, &steady).await;
    let o = outcome(&answer);
    assert_eq!(o["feasible"], true, "{o}");
    assert!(close(&o["peak_velocity_ratio"], 2.0, 1e-12), "{o}");
    let (_, m3, r3, _) = LINKS[2];
    assert!(
        close(&o["peak_torque_ratio"], m3 * G * r3 / 0.3, 1e-12),
        "{o}"
    );
    assert_eq!(
        answer["settings"]["limits"],
        json!({"position": false, "velocity": false, "torque": false})
    );
}

#[tokio::test]
async fn the_switches_are_echoed_with_their_defaults() {
    let app = TestApp::new();
    let mut body = paper();
    let all = json!({"position": true, "velocity": true, "torque": true});
    assert_eq!(evaluate(&app, &body).await["settings"]["limits"], all);
    body["limits"] = Value::Null;
    assert_eq!(evaluate(&app, &body).await["settings"]["limits"], all);
    body["limits"] = json!({"velocity": false, "torque": null});
    let echoed = json!({"position": true, "velocity": false, "torque": true});
    assert_eq!(evaluate(&app, &body).await["settings"]["limits"], echoed);
    let reply = app.pairs(&body).await;
    assert_eq!(reply.json()["settings"]["limits"], echoed);
}

#[tokio::test]
async fn a_torque_limit_fails_an_arm_alone_and_passes_it_as_one_of_a_pair() {
    let app = TestApp::new();
    let peak = |n: f64| (0..SAMPLES).map(|k| tau3(k, n)).fold(0.0, f64::max);
    let (alone, shared) = (peak(1.0), peak(2.0));
    assert!(shared < 0.9 * alone);
    let limit = 0.5 * (alone + shared);
    let mut body = wrist(Value::Null, json!(limit));
    let one = evaluate(&app, &body).await;
    assert_eq!(outcome(&one)["reason"], "torque_limit");
    body["top"] = json!(10);
    body["pareto"] = json!(true);
    let reply = app.pairs(&body).await;
    assert_eq!(reply.status, 200, "{:?}", reply.body);
    let pairs = reply.json();
    let row = pairs["ranking"]
        .as_array()
        .expect("a ranking")
        .iter()
        .find(|r| r["ids"] == json!(["a", "b"]))
        .expect("A on a, B on b is feasible")
        .clone();
    // Per arm, in arm order: A's torque ratio by the closed form with the
    // object's half, B without limits.
    assert_eq!(row["peak_velocity_ratio"], json!([null, null]), "{row}");
    let ratios = row["peak_torque_ratio"].as_array().expect("per arm");
    assert!(close(&ratios[0], shared / limit, 1e-12), "{row}");
    assert_eq!(ratios[1], Value::Null);
    // Arm A on candidate a is not listed infeasible (A on b is another
    // arm configuration, whose wrist moves).
    assert!(!pairs["infeasible"]
        .as_array()
        .expect("a list")
        .iter()
        .any(|x| x["arm"] == "A" && x["id"] == "a"));
    // Pareto rows carry the peaks too.
    let front = pairs["pareto"].as_array().expect("a front");
    assert!(front.iter().all(|r| r["peak_torque_ratio"][1].is_null()
        && r["peak_torque_ratio"]
            .as_array()
            .is_some_and(|a| a.len() == 2)));
}

#[tokio::test]
async fn every_bad_limit_is_a_422_at_its_pointer() {
    let app = TestApp::new();
    let mut body = paper();
    let link = |j: usize, field: &str| format!("/manipulators/0/links/{j}/{field}");
    body["manipulators"][0]["links"][0]["velocity_limit"] = json!(0.0);
    body["manipulators"][0]["links"][1]["velocity_limit"] = json!(-1.5);
    body["manipulators"][0]["links"][2]["torque_limit"] = json!(-0.0);
    body["manipulators"][0]["links"][0]["torque_limit"] = json!(2e6);
    body["manipulators"][1]["links"][1]["torque_limit"] = json!(1e-300);
    let reply = app.evaluate(&body).await;
    assert_eq!(reply.status, 422, "{:?}", reply.body);
    let mut pointers = reply.pointers();
    pointers.sort();
    let mut expected = vec![
        link(0, "velocity_limit"),
        link(1, "velocity_limit"),
        link(2, "torque_limit"),
        link(0, "torque_limit"),
    ];
    expected.sort();
    assert_eq!(pointers, expected, "{}", reply.problem());
    let details = reply.problem()["errors"].to_string();
    assert!(
        details.contains("must be greater than 0 (got 0)"),
        "{details}"
    );
    assert!(details.contains("(got -1.5)"), "{details}");
    // Not numbers (JSON has no NaN: a client's NaN arrives as text), and
    // switches that are not booleans or not known.
    for (field, value, pointer) in [
        ("velocity_limit", json!("NaN"), link(2, "velocity_limit")),
        ("torque_limit", json!(true), link(2, "torque_limit")),
        ("velocity_limit", json!([1.0]), link(2, "velocity_limit")),
    ] {
        let mut body = paper();
        body["manipulators"][0]["links"][2][field] = value;
        let reply = app.evaluate(&body).await;
        assert_eq!(reply.status, 422, "{field}");
        assert_eq!(reply.pointers(), [pointer], "{}", reply.problem());
    }
    for (limits, pointer) in [
        (json!({"velocity": "no"}), "/limits/velocity"),
        (json!({"torque": 0}), "/limits/torque"),
        (json!({"speed": false}), "/limits/speed"),
        (json!([true, true, true]), "/limits"),
        (json!(false), "/limits"),
    ] {
        let mut body = paper();
        body["limits"] = limits.clone();
        let reply = app.pairs(&body).await;
        assert_eq!(reply.status, 422, "{limits}");
        assert_eq!(reply.pointers(), [pointer], "{}", reply.problem());
    }
    // A job's scenario is reported under /scenario.
    let mut scenario = paper();
    scenario["manipulators"][1]["links"][0]["torque_limit"] = json!(0);
    let app = TestApp::with_jobs(graspmap::jobs::JobSettings::default(), false).await;
    let reply = app
        .submit(&json!({"kind": "pairs", "scenario": scenario}), None)
        .await;
    assert_eq!(reply.status, 422);
    assert_eq!(
        reply.pointers(),
        ["/scenario/manipulators/1/links/0/torque_limit"]
    );
}

/// `examples/paper-limits.json`.
fn paper_limits() -> Value {
    serde_json::from_str(include_str!("../../examples/paper-limits.json"))
        .expect("examples/paper-limits.json is JSON")
}

#[tokio::test]
async fn under_the_paper_motors_some_grasps_fail_each_new_reason_and_the_peaks_stay_within() {
    let app = TestApp::new();
    let mut reasons = Vec::new();
    for arm in ["A", "B"] {
        let mut body = paper_limits();
        body["manipulator"] = json!(arm);
        let answer = evaluate(&app, &body).await;
        for result in answer["results"].as_array().expect("results") {
            for o in result["branches"].as_object().expect("branches").values() {
                if o["feasible"] == true {
                    for peak in ["peak_velocity_ratio", "peak_torque_ratio"] {
                        let p = o[peak].as_f64().expect("every joint is limited");
                        assert!(p > 0.0 && p <= 1.0, "{o}");
                    }
                } else {
                    reasons.push(o["reason"].as_str().expect("a reason").to_owned());
                }
            }
        }
    }
    assert!(reasons.iter().any(|r| r == "velocity_limit"));
    assert!(reasons.iter().any(|r| r == "torque_limit"));
    let pairs = app.pairs(&paper_limits()).await.json();
    let first = &pairs["ranking"][0];
    for peak in ["peak_velocity_ratio", "peak_torque_ratio"] {
        let per_arm = first[peak].as_array().expect("per arm");
        assert_eq!(per_arm.len(), 2);
        assert!(per_arm.iter().all(|p| p.as_f64().is_some_and(|p| p <= 1.0)));
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_chunked_job_under_actuator_limits_answers_the_synchronous_bytes() {
    let settings = graspmap::jobs::JobSettings {
        chunk_configurations: 64,
        ..graspmap::jobs::JobSettings::default()
    };
    let app = TestApp::with_jobs(settings, true).await;
    let body = json!({"kind": "pairs", "scenario": paper_limits(), "top": 50});
    let reply = app.submit(&body, None).await;
    assert_eq!(reply.status, 202, "{:?}", reply.body);
    let id = reply.json()["id"].as_str().expect("an id").to_owned();
    let last = app.until_ended(&id).await.pop().expect("a view");
    assert_eq!(last["status"], "succeeded", "{last}");
    let mut sync = paper_limits();
    sync["top"] = json!(50);
    let sync = app.pairs(&sync).await.json();
    assert_eq!(last["result"], sync);
    assert!(sync["infeasible"]
        .as_array()
        .expect("a list")
        .iter()
        .any(|x| x["reason"] == "torque_limit"));
}
