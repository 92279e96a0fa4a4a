//! The time series of a spatial evaluation (`series` naming IK solutions),
//! from the real binary.
//!
//! Nothing expected comes from the service's own output: the tool's pose
//! at each sample is the UR5's forward kinematics written out in
//! `spatial.rs` against the object's trajectory evaluated here from the
//! documented axes (a rest-to-rest axis is `v0 + (v1 − v0)(10u³ − 15u⁴ +
//! 6u⁵)`); the rates and accelerations are central differences of the
//! joints and the rates, to the truncation error `h² |f'''| / 6` of the
//! step; the power is `|q̇ · τ|`; one contact's `C` has its closed form;
//! the limits are the URDF's, as the file writes them; the peaks and the
//! terms are the series' maxima and trapezoid means, as docs/model.md
//! defines them. The torques are compared with Pinocchio's inverse
//! dynamics by scripts/mag_spatial_crosscheck.py.

use nalgebra::{Matrix4, Vector3};
use serde_json::{json, Value};

use crate::common::{graspmap, Scratch, Server};
use crate::spatial::{
    answer, example, gap, inline, numbers, one_contact_c, origin, triple, ur5_fk, write,
};

/// The UR5's active joints' velocity and effort limits, as
/// examples/urdf/ur5.urdf writes them, and the elbow's range (the other
/// joints' is ±6.28318530718).
const VELOCITY: [f64; 6] = [3.15, 3.15, 3.15, 3.2, 3.2, 3.2];
const EFFORT: [f64; 6] = [150.0, 150.0, 150.0, 28.0, 28.0, 28.0];
#[expect(clippy::approx_constant, reason = "the URDF's own digits, not 2π")]
const WIDE: f64 = 6.28318530718;
#[expect(clippy::approx_constant, reason = "the URDF's own digits, not π")]
const ELBOW: f64 = 3.14159265359;

/// The numbers of one spatial sample: `t`, `power`, `c`, `d`, `r`, and four
/// columns of six joints.
const SPATIAL_SAMPLE: u64 = 5 + 4 * 6;
/// Those of a planar one, the unit of `--max-series-samples`.
const PLANAR_SAMPLE: u64 = 5 + 4 * 3;

/// One axis of the trajectory at time `t` (absent: 0).
fn axis(spec: &Value, t: f64, t0: f64, tf: f64) -> f64 {
    if spec.is_null() {
        0.0
    } else if let Some(v) = spec.get("constant") {
        v.as_f64().expect("a number")
    } else if let Some(r) = spec.get("rest_to_rest") {
        let (from, to) = (
            r["from"].as_f64().expect("from"),
            r["to"].as_f64().expect("to"),
        );
        let u = (t - t0) / (tf - t0);
        from + (to - from) * u * u * u * (10.0 - 15.0 * u + 6.0 * u * u)
    } else {
        let s = t - t0;
        numbers(&spec["quintic"])
            .iter()
            .rev()
            .fold(0.0, |acc, a| acc * s + a)
    }
}

/// `world_from_object` of `trajectory` at `t`.
fn world_from_object(trajectory: &Value, t: f64) -> Matrix4<f64> {
    let t0 = trajectory["t0"].as_f64().expect("t0");
    let tf = trajectory["tf"].as_f64().expect("tf");
    let at = |name: &str| axis(&trajectory[name], t, t0, tf);
    origin(
        [at("x"), at("y"), at("z")],
        [at("roll"), at("pitch"), at("yaw")],
    )
}

/// The two-UR5 example with `samples` samples, the object also rolling and
/// pitching, and the left arm only.
fn moving(samples: u64) -> Value {
    let mut doc = example("ur5-pair.json");
    doc["trajectory"]["samples"] = json!(samples);
    doc["trajectory"]["roll"] = json!({ "rest_to_rest": { "from": 0.0, "to": 0.12 } });
    doc["trajectory"]["pitch"] = json!({ "quintic": [0.0, 0.04, -0.01, 0.0, 0.0, 0.0] });
    doc
}

/// Per sample `k` and joint, the rows of a column of joint vectors.
fn rows(column: &Value) -> Vec<Vec<f64>> {
    column
        .as_array()
        .expect("a column")
        .iter()
        .map(numbers)
        .collect()
}

/// The largest `|f'''|` over the samples of each joint of `f` (sampled at
/// step `h`), from its third central differences.
fn third_derivative(f: &[Vec<f64>], h: f64) -> Vec<f64> {
    let n = f[0].len();
    (0..n)
        .map(|j| {
            (2..f.len() - 2)
                .map(|k| {
                    let d = f[k + 2][j] - 2.0 * f[k + 1][j] + 2.0 * f[k - 1][j] - f[k - 2][j];
                    (d / (2.0 * h * h * h)).abs()
                })
                .fold(0.0, f64::max)
        })
        .collect()
}

/// Checks that `g` is the central difference of `f` at every inner sample:
/// within twice the truncation error `h² max|f'''| / 6`, plus what an error
/// of `noise` in each `f` makes of the difference.
fn is_derivative(f: &[Vec<f64>], g: &[Vec<f64>], h: f64, noise: f64, what: &str) {
    let third = third_derivative(f, h);
    for k in 1..f.len() - 1 {
        for j in 0..f[k].len() {
            let fd = (f[k + 1][j] - f[k - 1][j]) / (2.0 * h);
            let tol = 2.0 * h * h * third[j] / 6.0 + noise / h;
            assert!(
                (fd - g[k][j]).abs() <= tol,
                "{what} at sample {k}, joint {j}: {} vs the difference {fd} (tolerance {tol})",
                g[k][j]
            );
        }
    }
}

/// The trapezoid mean of `v` over uniform samples.
fn trapezoid_mean(v: &[f64]) -> f64 {
    let n = v.len() - 1;
    let inner: f64 = v[1..n].iter().sum();
    (inner + 0.5 * (v[0] + v[n])) / n as f64
}

/// The largest `|x_kj| / limit_j` over the samples and the joints.
fn peak(column: &[Vec<f64>], limits: &[f64]) -> f64 {
    column
        .iter()
        .flat_map(|row| row.iter().zip(limits).map(|(x, l)| x.abs() / l))
        .fold(0.0, f64::max)
}

#[test]
fn a_spatial_series_follows_the_contact_frame_its_rates_differentiate_its_joints_and_its_terms_average_to_the_results(
) {
    let scratch = Scratch::new("spatial-series");
    let samples = 401;
    let doc = moving(samples);
    let plain = answer(&["evaluate", &write(&scratch, "plain.json", doc.clone())]);
    // 15 feasible solutions spread over the candidates, and one infeasible.
    let mut feasible = vec![];
    let mut infeasible = None;
    for r in plain["results"].as_array().expect("results") {
        for s in r["solutions"].as_array().expect("solutions") {
            let entry = json!({ "id": r["id"], "solution": s["solution"] });
            if s["feasible"] == true {
                feasible.push(entry);
            } else if infeasible.is_none() {
                infeasible = Some((entry, s.clone()));
            }
        }
    }
    assert!(feasible.len() >= 15, "{}", feasible.len());
    let mut asked: Vec<Value> = (0..15)
        .map(|i| feasible[i * (feasible.len() - 1) / 14].clone())
        .collect();
    let (bad, why) = infeasible.expect("the limits fail some solution");
    asked.push(bad);
    let mut with = doc.clone();
    with["series"] = json!(asked);
    let v = answer(&["evaluate", &write(&scratch, "series.json", with)]);
    // The series change nothing else of the answer.
    let mut rest = v.clone();
    rest.as_object_mut().expect("an answer").remove("series");
    assert_eq!(rest, plain);
    let series = v["series"].as_array().expect("series");
    assert_eq!(series.len(), asked.len());

    let trajectory = &doc["trajectory"];
    let (t0, tf) = (0.0, 2.0);
    let h = (tf - t0) / (samples - 1) as f64;
    let arm = &doc["manipulators"][0];
    let base = origin(
        triple(&arm["base_pose"]["xyz"]),
        triple(&arm["base_pose"]["rpy"]),
    );
    let tool = origin([0.0, 0.0, 0.05], [0.0; 3]);
    let position: Vec<Value> = (0..6)
        .map(|j| {
            let m = if j == 2 { ELBOW } else { WIDE };
            json!([-m, m])
        })
        .collect();
    let limits = json!({ "position": position, "velocity": VELOCITY, "torque": EFFORT });
    for (s, req) in series.iter().zip(&asked) {
        assert_eq!((&s["id"], &s["solution"]), (&req["id"], &req["solution"]));
        let result = v["results"]
            .as_array()
            .expect("results")
            .iter()
            .find(|r| r["id"] == s["id"])
            .expect("the candidate");
        let solution = result["solutions"]
            .as_array()
            .expect("solutions")
            .iter()
            .find(|x| x["solution"] == s["solution"])
            .expect("the solution");
        assert_eq!(s["branch"], solution["branch"]);
        assert_eq!(s["feasible"], solution["feasible"]);
        assert_eq!(s["limits"], limits);
        if s["feasible"] == false {
            // As a planar series: the reason and its time, the columns empty.
            assert_eq!((&s["reason"], &s["at"]), (&why["reason"], &why["at"]));
            for column in ["t", "q", "qdot", "qddot", "tau", "power", "c", "d", "r"] {
                assert_eq!(s[column], json!([]), "{column}");
            }
            continue;
        }
        assert!(s.get("reason").is_none() && s.get("at").is_none());
        let t = numbers(&s["t"]);
        let (q, qdot, qddot, tau) = (
            rows(&s["q"]),
            rows(&s["qdot"]),
            rows(&s["qddot"]),
            rows(&s["tau"]),
        );
        let power = numbers(&s["power"]);
        assert_eq!(t.len(), samples as usize);
        for column in [&q, &qdot, &qddot, &tau] {
            assert_eq!(column.len(), t.len());
            assert!(column.iter().all(|row| row.len() == 6));
        }
        // The tracked joints start at the solution's representative.
        assert!(q[0]
            .iter()
            .zip(numbers(&solution["q0"]))
            .all(|(a, b)| (a - b).abs() < 1e-9));
        let contact = origin(triple(&result["point"]), triple(&result["rpy"]));
        for k in 0..t.len() {
            assert!((t[k] - (t0 + k as f64 * h)).abs() < 1e-14, "t at {k}");
            let target = world_from_object(trajectory, t[k]) * contact;
            let reached = base * ur5_fk(&q[k]) * tool;
            assert!(
                gap(&reached, &target) < 1e-9,
                "sample {k}: {}",
                gap(&reached, &target)
            );
            // Net power: |q̇ · τ|.
            let p: f64 = qdot[k].iter().zip(&tau[k]).map(|(a, b)| a * b).sum();
            assert!(
                (power[k] - p.abs()).abs() <= 1e-12 * (1.0 + p.abs()),
                "power at {k}"
            );
        }
        // The tracked joints are known to the tracking's tolerance (1e-11
        // m and rad, a few times that in the joints); the rates follow.
        is_derivative(&q, &qdot, h, 1e-9, "qdot");
        is_derivative(&qdot, &qddot, h, 1e-8, "qddot");
        // The peaks are the series' largest ratios to the URDF's limits.
        let vr = solution["peak_velocity_ratio"]
            .as_f64()
            .expect("a velocity peak");
        let tr = solution["peak_torque_ratio"]
            .as_f64()
            .expect("a torque peak");
        assert!((peak(&qdot, &VELOCITY) - vr).abs() <= 1e-12 * vr, "{vr}");
        assert!((peak(&tau, &EFFORT) - tr).abs() <= 1e-12 * tr, "{tr}");
        assert!(vr <= 1.0 && tr <= 1.0, "feasible under its checks");
        // One contact's C at every sample, and the terms are the means.
        let rho = Vector3::from(triple(&result["point"])).norm();
        let (c, d, r) = (numbers(&s["c"]), numbers(&s["d"]), numbers(&s["r"]));
        assert!(c.iter().all(|x| (x - one_contact_c(rho)).abs() < 1e-12));
        for (term, column) in [("c", &c), ("d", &d), ("r", &r)] {
            let mean = trapezoid_mean(column);
            let expected = solution[term].as_f64().expect("a term");
            assert!(
                (mean - expected).abs() < 1e-12,
                "{term}: {mean} vs {expected}"
            );
            assert!(
                column.iter().all(|x| (-1e-12..=1.0 + 1e-12).contains(x)),
                "{term}"
            );
        }
    }
}

/// The problem's pointers and details of a 422.
fn problems(reply: &crate::common::Reply) -> Vec<(String, String)> {
    assert_eq!(reply.status, 422, "{}", reply.text());
    reply.json()["errors"]
        .as_array()
        .expect("errors")
        .iter()
        .map(|e| {
            (
                e["pointer"].as_str().expect("p").to_owned(),
                e["detail"].as_str().expect("d").to_owned(),
            )
        })
        .collect()
}

#[test]
fn a_spatial_series_names_a_listed_solution_and_is_bounded_by_its_numbers() {
    let scratch = Scratch::new("spatial-series-422");
    // 17 samples: three series are 3 × 17 × 29 numbers, the size of 87
    // planar samples of 17 numbers.
    let mut doc = inline(moving(17));
    // No box: the far frame lies outside it.
    doc["object"]
        .as_object_mut()
        .expect("an object")
        .remove("box");
    doc["candidates"] = json!([
        { "id": "near", "point": [0.0, -0.1, 0.0], "rpy": [-std::f64::consts::FRAC_PI_2, 0.0, 0.0] },
        { "id": "far", "point": [0.0, -3.0, 0.0], "rpy": [-std::f64::consts::FRAC_PI_2, 0.0, 0.0] }
    ]);
    let edge = (3 * 17 * SPATIAL_SAMPLE) / PLANAR_SAMPLE;
    assert_eq!(
        edge * PLANAR_SAMPLE,
        3 * 17 * SPATIAL_SAMPLE,
        "the edge is exact"
    );
    let server = Server::start(
        &scratch.path("jobs.db"),
        scratch.path("log"),
        &["--max-series-samples", &edge.to_string()],
    );
    let post = |body: &Value| server.call("POST", "/v1/evaluate", Some(&body.to_string()));
    let plain = post(&doc);
    assert_eq!(plain.status, 200, "{}", plain.text());
    let plain = plain.json();
    assert_eq!(plain["results"][1]["reason"], "unreachable");
    let listed: Vec<u64> = plain["results"][0]["solutions"]
        .as_array()
        .expect("solutions")
        .iter()
        .map(|s| s["solution"].as_u64().expect("n"))
        .collect();
    assert!(!listed.is_empty());
    let with = |series: Value| {
        let mut body = doc.clone();
        body["series"] = series;
        body
    };
    // At the edge: answered.
    let three = Value::Array(vec![json!({ "id": "near", "solution": listed[0] }); 3]);
    let ok = post(&with(three.clone()));
    assert_eq!(ok.status, 200, "{}", ok.text());
    let answered = ok.json();
    assert_eq!(answered["series"].as_array().map(Vec::len), Some(3));
    assert_eq!(
        answered["series"][2]["t"].as_array().map(Vec::len),
        Some(17)
    );
    // One sample more is past it, before any work.
    let mut longer = with(three);
    longer["trajectory"]["samples"] = json!(18);
    let refused = problems(&post(&longer));
    assert_eq!(refused.len(), 1);
    assert_eq!(refused[0].0, "/series");
    let numbers = (3 * 18 * SPATIAL_SAMPLE).to_string();
    assert!(
        refused[0].1.contains(&numbers) && refused[0].1.contains(&format!("{edge} samples")),
        "{refused:?}"
    );
    // A planar branch, a missing solution, an unknown id.
    let refused = problems(&post(&with(json!([
        { "id": "near", "branch": "+-" },
        { "id": "nowhere", "solution": 0 }
    ]))));
    let pointers: Vec<&str> = refused.iter().map(|(p, _)| p.as_str()).collect();
    assert_eq!(
        pointers,
        ["/series/0/branch", "/series/0/solution", "/series/1/id"]
    );
    // Solutions the candidates do not list, after the IK: each names what exists.
    let unknown = (0..20)
        .find(|n| !listed.contains(n))
        .expect("a number not listed");
    let refused = problems(&post(&with(json!([
        { "id": "near", "solution": listed[0] },
        { "id": "near", "solution": unknown },
        { "id": "far", "solution": 0 }
    ]))));
    let pointers: Vec<&str> = refused.iter().map(|(p, _)| p.as_str()).collect();
    assert_eq!(pointers, ["/series/1/solution", "/series/2/solution"]);
    let names: Vec<String> = listed.iter().map(u64::to_string).collect();
    assert!(refused[0].1.contains(&names.join(", ")), "{}", refused[0].1);
    assert!(refused[1].1.contains("unreachable"), "{}", refused[1].1);
    // A solution on a branch the arm does not request.
    let label = plain["results"][0]["solutions"][0]["branch"]
        .as_str()
        .expect("a label");
    let other = plain["results"][0]["solutions"]
        .as_array()
        .expect("solutions")
        .iter()
        .find(|s| s["branch"] != label)
        .expect("a solution on another branch");
    let mut one_branch = with(json!([{ "id": "near", "solution": other["solution"] }]));
    one_branch["manipulators"][0]["branches"] = json!([label]);
    let refused = problems(&post(&one_branch));
    assert_eq!(refused.len(), 1);
    assert_eq!(refused[0].0, "/series/0/solution");
    // A planar scenario refuses a solution and still needs its branch.
    let mut paper = example("paper.json");
    paper["series"] = json!([{ "id": "6", "solution": 0 }]);
    let refused = problems(&post(&paper));
    let pointers: Vec<&str> = refused.iter().map(|(p, _)| p.as_str()).collect();
    assert_eq!(pointers, ["/series/0/solution", "/series/0/branch"]);
    // A check switched off has no limits in the series.
    let mut off = with(json!([{ "id": "near", "solution": listed[0] }]));
    off["limits"] = json!({ "torque": false });
    let reply = post(&off);
    assert_eq!(reply.status, 200, "{}", reply.text());
    let limits = &reply.json()["series"][0]["limits"];
    assert_eq!(
        limits["torque"],
        json!([null, null, null, null, null, null])
    );
    assert_eq!(limits["velocity"], json!(VELOCITY));
    // The command line refuses the same way.
    let mut cli = moving(17);
    cli["object"] = doc["object"].clone();
    cli["candidates"] = doc["candidates"].clone();
    cli["series"] = json!([{ "id": "near", "solution": unknown }]);
    let out = graspmap(&["evaluate", &write(&scratch, "cli-bad.json", cli)]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("/series/0/solution: names no solution"),
        "{stderr}"
    );
}
