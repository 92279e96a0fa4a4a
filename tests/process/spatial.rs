//! Spatial scenarios answered by the real binary, from the command line and
//! over HTTP: the example of two UR5 arms (examples/ur5-pair.json), the
//! Panda and the xArm (examples/panda-xarm.json), and a UR5 reaching a pose
//! well inside its workspace.
//!
//! Nothing expected here comes from the service's own output. A UR5's
//! forward kinematics is written out below from the joint origins of
//! examples/urdf/ur5.urdf, so every listed solution is checked against the
//! pose it must reach; a UR arm has 8 solutions at a generic pose well
//! inside its workspace (two shoulders × two elbows × two wrists); with one
//! contact `G Gᵀ` has the eigenvalues `1` and
//! `λ± = (2 + ρ² ± ρ √(ρ² + 4)) / 2` (each twice, `λ+ λ- = 1`), so
//! `C = λ-`; with two contacts `C` is computed here from the 6 × 6 `G Gᵀ`
//! by a symmetric eigen-decomposition; the counts follow from the one-arm
//! answers (`evaluated = Σ_{a≠b} l_A(a) l_B(b)`).

use std::collections::BTreeMap;

use nalgebra::{Matrix3, Matrix4, Matrix6, Vector3};
use serde_json::{json, Value};

use crate::common::{graspmap, Scratch, Server};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// The rank tie of the answers.
const TIE: f64 = 1e-12;

/// `Rz(yaw) Ry(pitch) Rx(roll)`, from the elementary rotations.
pub(crate) fn zyx(rpy: [f64; 3]) -> Matrix3<f64> {
    let [r, p, y] = rpy;
    let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, r.cos(), -r.sin(), 0.0, r.sin(), r.cos());
    let ry = Matrix3::new(p.cos(), 0.0, p.sin(), 0.0, 1.0, 0.0, -p.sin(), 0.0, p.cos());
    let rz = Matrix3::new(y.cos(), -y.sin(), 0.0, y.sin(), y.cos(), 0.0, 0.0, 0.0, 1.0);
    rz * ry * rx
}

/// The homogeneous transform of a URDF origin (xyz, then rpy).
pub(crate) fn origin(xyz: [f64; 3], rpy: [f64; 3]) -> Matrix4<f64> {
    let mut t = Matrix4::<f64>::identity();
    t.fixed_view_mut::<3, 3>(0, 0).copy_from(&zyx(rpy));
    t.fixed_view_mut::<3, 1>(0, 3)
        .copy_from(&Vector3::from(xyz));
    t
}

/// A rotation by `q` about the unit axis `z` (0, 0, 1) or `y` (0, 1, 0).
fn turn(axis: char, q: f64) -> Matrix4<f64> {
    match axis {
        'z' => origin([0.0; 3], [0.0, 0.0, q]),
        'y' => origin([0.0; 3], [0.0, q, 0.0]),
        _ => unreachable!(),
    }
}

/// `base_link_from_tool0` of examples/urdf/ur5.urdf at `q`: each joint's
/// origin then its rotation, the numbers as the file writes them.
pub(crate) fn ur5_fk(q: &[f64]) -> Matrix4<f64> {
    #[expect(clippy::approx_constant, reason = "the URDF's own digits, not π/2")]
    let h = 1.57079632679;
    let joints: [([f64; 3], [f64; 3], char); 6] = [
        ([0.0, 0.0, 0.089159], [0.0; 3], 'z'),
        ([0.0, 0.13585, 0.0], [0.0, h, 0.0], 'y'),
        ([0.0, -0.1197, 0.425], [0.0; 3], 'y'),
        ([0.0, 0.0, 0.39225], [0.0, h, 0.0], 'y'),
        ([0.0, 0.093, 0.0], [0.0; 3], 'z'),
        ([0.0, 0.0, 0.09465], [0.0; 3], 'y'),
    ];
    let mut t = Matrix4::<f64>::identity();
    for (k, (xyz, rpy, axis)) in joints.iter().enumerate() {
        t = t * origin(*xyz, *rpy) * turn(*axis, q[k]);
    }
    t * origin([0.0, 0.0823, 0.0], [-h, 0.0, 0.0])
}

pub(crate) fn triple(v: &Value) -> [f64; 3] {
    let a = v.as_array().expect("three numbers");
    [0, 1, 2].map(|k| a[k].as_f64().expect("a number"))
}

pub(crate) fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("numbers")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

/// The largest entry of `a - b` in magnitude.
pub(crate) fn gap(a: &Matrix4<f64>, b: &Matrix4<f64>) -> f64 {
    (a - b).abs().max()
}

/// A scenario file in `scratch` whose arms read `examples/urdf/...` by
/// absolute path (a path relative to the scenario file is tested in cli.rs).
pub(crate) fn write(scratch: &Scratch, name: &str, mut doc: Value) -> String {
    for arm in doc["manipulators"].as_array_mut().expect("arms") {
        if let Some(file) = arm.get("urdf_file").and_then(Value::as_str) {
            arm["urdf_file"] = json!(format!("{ROOT}/examples/{file}"));
        }
    }
    let path = scratch.path(name);
    std::fs::write(&path, doc.to_string()).expect("write");
    path.to_str().expect("utf-8").to_owned()
}

pub(crate) fn example(name: &str) -> Value {
    let text = std::fs::read_to_string(format!("{ROOT}/examples/{name}")).expect("example");
    serde_json::from_str(&text).expect("JSON")
}

/// The example with each `urdf_file` replaced by the file's text, as HTTP
/// takes it.
pub(crate) fn inline(mut doc: Value) -> Value {
    for arm in doc["manipulators"].as_array_mut().expect("arms") {
        let file = arm
            .as_object_mut()
            .expect("an arm")
            .remove("urdf_file")
            .expect("a URDF file");
        let path = format!("{ROOT}/examples/{}", file.as_str().expect("a path"));
        arm["urdf"] = json!(std::fs::read_to_string(path).expect("the URDF"));
    }
    doc
}

/// Runs `graspmap args`, which must succeed, and reads its JSON.
pub(crate) fn answer(args: &[&str]) -> Value {
    let out = graspmap(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON on stdout")
}

/// `problem` is the refusal of a synchronous request of `count`
/// configurations, counted with 16 solutions per arm and candidate, that
/// points to jobs.
pub(crate) fn too_large_for_sync(problem: &Value, count: u64) {
    assert_eq!(
        problem["type"]
            .as_str()
            .map(|t| t.ends_with("too-large-for-sync")),
        Some(true),
        "{problem}"
    );
    let detail = problem["errors"][0]["detail"].as_str().expect("detail");
    assert!(
        detail.contains(&count.to_string()) && detail.contains("16 solutions"),
        "{detail}"
    );
    assert!(problem["detail"]
        .as_str()
        .expect("d")
        .contains("POST /v1/jobs"));
}

/// `C` of a UR5 grasp with one contact at distance `rho` (m, length scale 1).
pub(crate) fn one_contact_c(rho: f64) -> f64 {
    (2.0 + rho * rho - rho * (rho * rho + 4.0).sqrt()) / 2.0
}

/// `C = sqrt(λmin / λmax)` of `G Gᵀ = Σ_j G_j G_jᵀ`, `G_j = [[I, 0], [[r]×, I]]`.
fn c_of(points: &[[f64; 3]]) -> f64 {
    let mut g = Matrix6::zeros();
    for p in points {
        let r = Vector3::from(*p);
        let mut gj = Matrix6::identity();
        gj.fixed_view_mut::<3, 3>(3, 0).copy_from(&r.cross_matrix());
        g += gj * gj.transpose();
    }
    let e = g.symmetric_eigen().eigenvalues;
    (e.min() / e.max()).sqrt()
}

/// The ZYX angles of `r` (docs/scenario.md's extraction, away from pitch ±π/2).
fn rpy_of(r: &Matrix3<f64>) -> [f64; 3] {
    let pitch = (-r[(2, 0)]).atan2(r[(0, 0)].hypot(r[(1, 0)]));
    [
        r[(2, 1)].atan2(r[(2, 2)]),
        pitch,
        r[(1, 0)].atan2(r[(0, 0)]),
    ]
}

/// One UR5 at the world's origin and a still object at the origin, so a
/// contact frame is the pose the tool must reach.
pub(crate) fn one_ur5(candidates: Value) -> Value {
    json!({
        "object": { "mass": 0.2, "inertia": { "ixx": 1e-4, "iyy": 1e-4, "izz": 1e-4 } },
        "manipulators": [{ "name": "ur5", "urdf_file": "urdf/ur5.urdf", "tip_link": "tool0",
                           "branch_signs": ["shoulder_pan_joint", "elbow_joint", "wrist_2_joint"] }],
        "trajectory": { "t0": 0.0, "tf": 1.0, "samples": 5,
                        "x": { "constant": 0.0 }, "y": { "constant": 0.0 }, "z": { "constant": 0.0 } },
        "candidates": candidates
    })
}

#[test]
fn a_ur5_has_eight_solutions_well_inside_its_workspace_each_reaching_the_pose() {
    let scratch = Scratch::new("spatial-ur5");
    let known = [0.3, -1.1, 1.4, -1.9, -1.2, 0.7];
    let pose = ur5_fk(&known);
    let r = pose.fixed_view::<3, 3>(0, 0).into_owned();
    let p = [pose[(0, 3)], pose[(1, 3)], pose[(2, 3)]];
    let doc = one_ur5(json!([
        { "id": "down", "point": [0.45, 0.15, 0.25], "rpy": [std::f64::consts::PI, 0.0, 0.0] },
        { "id": "known", "point": p, "rpy": rpy_of(&r) }
    ]));
    let file = write(&scratch, "ur5.json", doc);
    let v = answer(&["evaluate", &file]);
    assert_eq!(
        v["joints"],
        json!([
            "shoulder_pan_joint",
            "shoulder_lift_joint",
            "elbow_joint",
            "wrist_1_joint",
            "wrist_2_joint",
            "wrist_3_joint"
        ])
    );
    for result in v["results"].as_array().expect("results") {
        let solutions = result["solutions"].as_array().expect("solutions");
        assert_eq!(solutions.len(), 8, "{}", result["id"]);
        let target = origin(triple(&result["point"]), triple(&result["rpy"]));
        for (k, s) in solutions.iter().enumerate() {
            assert_eq!(s["solution"], k, "numbered from 0 in order");
            let q = numbers(&s["q0"]);
            assert!(gap(&ur5_fk(&q), &target) < 1e-9, "{q:?}");
            // Limits ±2π (±π at the elbow): mid 0, each angle in [−π, π).
            assert!(q
                .iter()
                .all(|a| (-std::f64::consts::PI..std::f64::consts::PI).contains(a)));
            let sign = |a: f64| if a > -1e-9 { '+' } else { '-' };
            let label: String = [q[0], q[2], q[4]].into_iter().map(sign).collect();
            assert_eq!(s["branch"], label.as_str());
        }
        // Numbered in ascending lexicographic order of q0.
        let qs: Vec<Vec<f64>> = solutions.iter().map(|s| numbers(&s["q0"])).collect();
        assert!(qs.windows(2).all(|w| w[0] < w[1]), "{qs:?}");
        // One contact: C is the closed form for its lever arm.
        let rho = Vector3::from(triple(&result["point"])).norm();
        for s in solutions.iter().filter(|s| s["feasible"] == true) {
            let c = s["c"].as_f64().expect("c");
            assert!((c - one_contact_c(rho)).abs() < 1e-12, "{c} vs {rho}");
        }
        assert!(solutions.iter().any(|s| s["feasible"] == true));
    }
    // The known joint vector is among the solutions of its own pose.
    let found = v["results"][1]["solutions"]
        .as_array()
        .expect("solutions")
        .iter()
        .map(|s| numbers(&s["q0"]))
        .any(|q| q.iter().zip(known).all(|(a, b)| (a - b).abs() < 1e-7));
    assert!(found, "{}", v["results"][1]);
}

/// Per candidate id, the number of listed solutions and of feasible ones.
fn counts(evaluation: &Value) -> Vec<(String, usize)> {
    evaluation["results"]
        .as_array()
        .expect("results")
        .iter()
        .map(|r| {
            let id = r["id"].as_str().expect("id").to_owned();
            (id, r["solutions"].as_array().expect("solutions").len())
        })
        .collect()
}

/// The checks every spatial one-arm answer passes, whatever the arm
/// (`t0`: the task's start, s).
fn check_evaluation(v: &Value, arm: &str, t0: f64) {
    assert_eq!(v["manipulator"], arm);
    let mut best: Option<(f64, String, u64)> = None;
    let mut by_label: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    for r in v["results"].as_array().expect("results") {
        let solutions = r["solutions"].as_array().expect("solutions");
        assert!(solutions.len() <= 16);
        if solutions.is_empty() {
            // Out of reach or singular at t0: the reason at t0.
            let reason = r["reason"].as_str().expect("a reason");
            assert!(["unreachable", "singular"].contains(&reason), "{reason}");
            assert_eq!(r["at"].as_f64(), Some(t0));
            assert!(r["best_solution"].is_null());
        }
        let numbers: Vec<u64> = solutions
            .iter()
            .map(|s| s["solution"].as_u64().expect("a number"))
            .collect();
        assert!(numbers.windows(2).all(|w| w[0] < w[1]));
        let mut labels: BTreeMap<String, f64> = BTreeMap::new();
        let mut here: Option<(f64, u64)> = None;
        for s in solutions {
            assert_eq!(s["q0"].as_array().map(Vec::len), Some(6));
            if s["feasible"] != true {
                assert!(s["reason"].is_string() && s["at"].is_number(), "{s}");
                continue;
            }
            let [mag, c, d, rr] = ["mag", "c", "d", "r"].map(|k| s[k].as_f64().expect(k));
            for x in [mag, c, d, rr] {
                assert!((0.0..=1.0).contains(&x), "{s}");
            }
            // Equal weights by default: mag = (c + d + r) / 3.
            assert!((mag - (c + d + rr) / 3.0).abs() < 1e-12, "{s}");
            let n = s["solution"].as_u64().expect("n");
            if here.is_none_or(|(m, _)| mag > m + TIE) {
                here = Some((mag, n));
            }
            let label = s["branch"].as_str().expect("label").to_owned();
            let e = labels.entry(label).or_insert(f64::NEG_INFINITY);
            *e = e.max(mag);
        }
        assert_eq!(r["best_solution"].as_u64(), here.map(|h| h.1));
        if let Some((mag, _)) = here {
            let id = r["id"].as_str().expect("id").to_owned();
            if best.as_ref().is_none_or(|(m, _, _)| mag > m + TIE) {
                best = Some((mag, id, here.expect("a best").1));
            }
        }
        for (label, mag) in labels {
            by_label.entry(label).or_default().push(mag);
        }
    }
    match best {
        Some((mag, id, solution)) => {
            assert_eq!(v["best"]["id"], id.as_str());
            assert_eq!(v["best"]["solution"], solution);
            assert_eq!(v["best"]["mag"].as_f64(), Some(mag));
        }
        None => assert!(v["best"].is_null()),
    }
    // Each label's summary over the candidates feasible on it.
    for (label, mags) in by_label {
        let s = &v["branch_summary"][&label];
        assert_eq!(s["feasible"], mags.len(), "{label}");
        let most = mags.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(s["best_mag"].as_f64(), Some(most), "{label}");
    }
}

/// The checks every spatial pair answer passes, given the arms' one-arm
/// answers (the same solutions are listed for one arm alone and in a pair).
fn check_pairs(v: &Value, a: &Value, b: &Value) {
    let (la, lb) = (counts(a), counts(b));
    let sum = |l: &[(String, usize)]| l.iter().map(|x| x.1).sum::<usize>();
    let same: usize = la.iter().zip(&lb).map(|(x, y)| x.1 * y.1).sum();
    assert_eq!(v["evaluated"], sum(&la) * sum(&lb) - same);
    let index: BTreeMap<&str, usize> = la
        .iter()
        .enumerate()
        .map(|(i, (id, _))| (id.as_str(), i))
        .collect();
    // Infeasible entries: arm by arm, candidate by candidate, solution by
    // solution; a candidate without solutions has one null entry.
    let infeasible = v["infeasible"].as_array().expect("infeasible");
    let key = |e: &Value| {
        let arm = usize::from(e["arm"] != v["arms"][0]);
        let cand = index[e["id"].as_str().expect("id")];
        (arm, cand, e["solution"].as_i64().unwrap_or(-1))
    };
    let keys: Vec<_> = infeasible.iter().map(key).collect();
    assert!(keys.windows(2).all(|w| w[0] < w[1]), "{keys:?}");
    for (arm, one) in [(0, a), (1, b)] {
        for (cand, r) in one["results"]
            .as_array()
            .expect("results")
            .iter()
            .enumerate()
        {
            let null = keys.contains(&(arm, cand, -1));
            assert_eq!(null, r["solutions"].as_array().expect("s").is_empty());
            if null {
                let e = infeasible
                    .iter()
                    .find(|e| key(e) == (arm, cand, -1))
                    .expect("the null entry");
                assert_eq!((&e["reason"], &e["at"]), (&r["reason"], &r["at"]));
                assert!(e["branch"].is_null());
            }
        }
    }
    // Feasible configurations: Σ_{a≠b} f_A(a) f_B(b), the arms' feasible
    // solutions read from the pair answer's own infeasible list.
    let feasible = |arm: usize, l: &[(String, usize)]| -> Vec<usize> {
        l.iter()
            .enumerate()
            .map(|(c, (_, n))| {
                n - keys
                    .iter()
                    .filter(|k| k.0 == arm && k.1 == c && k.2 >= 0)
                    .count()
            })
            .collect()
    };
    let (fa, fb) = (feasible(0, &la), feasible(1, &lb));
    let total: usize = fa.iter().sum::<usize>() * fb.iter().sum::<usize>()
        - fa.iter().zip(&fb).map(|(x, y)| x * y).sum::<usize>();
    assert_eq!(v["feasible"], total);
    // Rows: mag descending, ties by candidate indices then solution numbers.
    let ranking = v["ranking"].as_array().expect("ranking");
    let order = |r: &Value| {
        let ids = r["ids"].as_array().expect("ids");
        let s = r["solutions"].as_array().expect("solutions");
        (
            index[ids[0].as_str().expect("id")],
            index[ids[1].as_str().expect("id")],
            s[0].as_u64().expect("n"),
            s[1].as_u64().expect("n"),
        )
    };
    let mag = |r: &Value| r["mag"].as_f64().expect("mag");
    // The rule, applied again to the rows themselves (the whole ranking):
    // by mag descending; a tie group holds the rows within 1e-12 of its
    // first (highest) row, ordered by the candidate indices, then the
    // solution numbers.
    if ranking.len() as u64 == v["feasible"].as_u64().expect("feasible") {
        let mut expected: Vec<&Value> = ranking.iter().collect();
        expected.sort_by(|a, b| mag(b).total_cmp(&mag(a)).then(order(a).cmp(&order(b))));
        let mut i = 0;
        while i < expected.len() {
            let lead = mag(expected[i]);
            let end = i + expected[i..]
                .iter()
                .take_while(|r| lead - mag(r) <= TIE)
                .count();
            expected[i..end].sort_by_key(|r| order(r));
            i = end;
        }
        let got: Vec<_> = ranking.iter().map(order).collect();
        let want: Vec<_> = expected.into_iter().map(order).collect();
        assert_eq!(got, want);
    }
    assert!(ranking
        .windows(2)
        .all(|w| mag(&w[0]) >= mag(&w[1]) - 2.0 * TIE));
    for (i, r) in ranking.iter().enumerate() {
        assert_eq!(r["rank"], i + 1);
        let ids = r["ids"].as_array().expect("ids");
        assert_ne!(ids[0], ids[1]);
        let points: Vec<[f64; 3]> = r["points"]
            .as_array()
            .expect("points")
            .iter()
            .map(triple)
            .collect();
        let [mag, c, d, rr] = ["mag", "c", "d", "r"].map(|k| r[k].as_f64().expect(k));
        assert!((c - c_of(&points)).abs() < 1e-12, "row {i}: {c}");
        assert!((mag - (c + d + rr) / 3.0).abs() < 1e-12);
        for x in [c, d, rr] {
            assert!((0.0..=1.0).contains(&x));
        }
        assert_eq!(r["peak_torque_ratio"].as_array().map(Vec::len), Some(2));
        // Each arm's solution is one its one-arm answer lists, with its label.
        for (slot, one) in [a, b].into_iter().enumerate() {
            let cand = index[ids[slot].as_str().expect("id")];
            let n = &r["solutions"][slot];
            let listed = one["results"][cand]["solutions"]
                .as_array()
                .expect("s")
                .iter()
                .find(|s| &s["solution"] == n)
                .expect("a listed solution");
            assert_eq!(listed["branch"], r["branches"][slot]);
        }
    }
}

#[test]
fn the_ur5_pair_example_is_answered_by_the_command_line() {
    let scratch = Scratch::new("spatial-pair");
    let doc = example("ur5-pair.json");
    let file = write(&scratch, "pair.json", doc.clone());
    let left = answer(&["evaluate", &file]);
    let right = answer(&["evaluate", &file, "--manipulator", "right"]);
    check_evaluation(&left, "left", 0.0);
    check_evaluation(&right, "right", 0.0);
    // Every listed solution reaches its contact frame at t0: the box's CoM
    // at (0, 0, 0.3), unturned; each arm's base pose and its 5 cm tool.
    for (arm, v) in [(0, &left), (1, &right)] {
        let m = &doc["manipulators"][arm];
        let base = origin(
            triple(&m["base_pose"]["xyz"]),
            triple(&m["base_pose"]["rpy"]),
        );
        let tool = origin([0.0, 0.0, 0.05], [0.0; 3]);
        let object = origin([0.0, 0.0, 0.3], [0.0; 3]);
        let mut listed = 0;
        for r in v["results"].as_array().expect("results") {
            let target = object * origin(triple(&r["point"]), triple(&r["rpy"]));
            for s in r["solutions"].as_array().expect("solutions") {
                let q = numbers(&s["q0"]);
                assert!(gap(&(base * ur5_fk(&q) * tool), &target) < 1e-9);
                // The labels: elbow_joint's and wrist_2_joint's signs.
                let sign = |a: f64| if a > -1e-9 { '+' } else { '-' };
                let label: String = [q[2], q[4]].into_iter().map(sign).collect();
                assert_eq!(s["branch"], label.as_str());
                listed += 1;
            }
            assert!(
                r["solutions"].as_array().map_or(0, Vec::len) <= 8,
                "a UR arm"
            );
        }
        assert!(listed > 0);
        assert_eq!(v["settings"]["gravity"], json!([0.0, 0.0, -9.81]));
        assert_eq!(v["settings"]["angular_rates"], "velocity");
        let name = m["name"].as_str().expect("name");
        assert_eq!(
            v["settings"]["arm_settings"][name],
            json!({ "branch_signs": ["elbow_joint", "wrist_2_joint"], "branches": null })
        );
    }
    // The whole ranking, to check its order against the rule.
    let pairs = answer(&["pairs", &file, "--top", "1000000"]);
    assert_eq!(pairs["arms"], json!(["left", "right"]));
    assert_eq!(
        pairs["ranking"].as_array().map(Vec::len),
        pairs["feasible"].as_u64().map(|n| n as usize)
    );
    check_pairs(&pairs, &left, &right);
}

#[test]
fn the_panda_xarm_example_is_answered_by_the_command_line() {
    let scratch = Scratch::new("spatial-panda");
    let file = write(&scratch, "panda.json", example("panda-xarm.json"));
    let panda = answer(&["evaluate", &file]);
    let xarm = answer(&["evaluate", &file, "--manipulator", "xarm"]);
    check_evaluation(&panda, "panda", 0.0);
    check_evaluation(&xarm, "xarm", 0.0);
    assert_eq!(
        panda["joints"],
        json!((1..=6)
            .map(|k| format!("panda_joint{k}"))
            .collect::<Vec<_>>())
    );
    let pairs = answer(&["pairs", &file, "--top", "50"]);
    check_pairs(&pairs, &panda, &xarm);
}

#[test]
fn http_answers_spatial_scenarios_as_the_command_line_does() {
    let scratch = Scratch::new("spatial-http");
    let doc = example("ur5-pair.json");
    let file = write(&scratch, "pair.json", doc.clone());
    let body = inline(doc);
    // One arm: 1 × 44 candidates × 16 × 51 samples = 35,904 at most; a
    // pair: twice that, 71,808.
    let server = Server::start(
        &scratch.path("jobs.db"),
        scratch.path("log"),
        &["--max-sync-samples", "35904"],
    );
    let reply = server.call("POST", "/v1/evaluate", Some(&body.to_string()));
    assert_eq!(reply.status, 200, "{}", reply.text());
    assert_eq!(reply.json(), answer(&["evaluate", &file]));
    let mut pairs = body.clone();
    pairs["top"] = json!(30);
    let reply = server.call("POST", "/v1/pairs", Some(&pairs.to_string()));
    assert_eq!(reply.status, 422, "{}", reply.text());
    too_large_for_sync(&reply.json(), 71808);
    drop(server);
    let server = Server::start(&scratch.path("jobs2.db"), scratch.path("log2"), &[]);
    let reply = server.call("POST", "/v1/pairs", Some(&pairs.to_string()));
    assert_eq!(reply.status, 200, "{}", reply.text());
    assert_eq!(reply.json(), answer(&["pairs", &file, "--top", "30"]));
}

#[test]
fn a_spatial_job_is_cut_into_chunks_counts_its_solutions_and_answers_as_the_synchronous_call() {
    let scratch = Scratch::new("spatial-job");
    let doc = example("ur5-pair.json");
    let file = write(&scratch, "pair.json", doc.clone());
    // 256 configurations per assignment at most: 100 assignments a chunk,
    // so the 44 · 43 = 1,892 assignments make 19 chunks.
    let server = Server::start(
        &scratch.path("jobs.db"),
        scratch.path("log"),
        &["--job-chunk", "25600"],
    );
    let body = json!({ "kind": "pairs", "scenario": inline(doc.clone()), "top": 25 });
    let id = server.submit(&body.to_string());
    let (accepted, _) = server.job(&id);
    // Accepted with the bound: 1,892 assignments × 16² solution pairs.
    let bound = 1892 * 256;
    let total = accepted["progress"]["total"].as_u64().expect("a total");
    let synchronous = answer(&["pairs", &file, "--top", "25"]);
    let evaluated = synchronous["evaluated"].as_u64().expect("evaluated");
    assert!(total == bound || total == evaluated, "{accepted}");
    let (done, _) = server.job_until(&id, |v| v["status"] == "succeeded");
    // Once the IK has run the job holds the actual count, and did it all.
    assert_eq!(done["progress"]["total"], evaluated);
    assert_eq!(done["progress"]["done"], evaluated);
    assert_eq!(done["result"], synchronous);
    // One arm as a job: its solutions counted.
    let body = json!({ "kind": "evaluate", "scenario": inline(doc), "manipulator": "right" });
    let id = server.submit(&body.to_string());
    let (done, _) = server.job_until(&id, |v| v["status"] == "succeeded");
    let one = answer(&["evaluate", &file, "--manipulator", "right"]);
    let solutions: usize = counts(&one).iter().map(|c| c.1).sum();
    assert_eq!(done["progress"]["total"], solutions);
    assert_eq!(done["result"], one);
}

#[test]
fn a_client_that_leaves_during_the_ik_frees_its_pool_thread() {
    let scratch = Scratch::new("spatial-leave");
    let server = crate::one_thread_unlimited(&scratch, "log");
    // 1,300 contact frames (2 cm apart, two rolls) and 1,001 samples: the
    // IK and tracking alone take many seconds on one thread.
    let mut body = inline(example("ur5-pair.json"));
    body["candidates"]["box_faces"]["spacing"] = json!(0.02);
    body["trajectory"]["samples"] = json!(1001);
    for path in ["/v1/evaluate", "/v1/pairs", "/v1/map"] {
        let mut stream =
            std::net::TcpStream::connect(("127.0.0.1", server.port)).expect("connects");
        crate::common::send(&mut stream, "POST", path, Some(&body.to_string())).expect("sends");
        crate::common::poll(std::time::Duration::from_secs(60), "running", || {
            (server.metric("graspmap_pool_running") >= 1.0).then_some(())
        });
        drop(stream);
        crate::common::poll(std::time::Duration::from_secs(10), "freed", || {
            (server.metric("graspmap_pool_running") <= 0.0).then_some(())
        });
    }
}
