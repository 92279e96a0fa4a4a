//! Planar or spatial scenarios through the service's validation: the
//! example of two UR5 arms (examples/ur5-pair.json, its `urdf_file` read as
//! the command line reads it) is a valid spatial scenario whose arms, box
//! and generated contact frames are checked against values worked out by
//! hand; every field of the other form, and every spatial rule, is refused
//! at its JSON pointer; and hostile URDFs and scenarios never panic.

use std::f64::consts::{FRAC_PI_2, PI};

use nalgebra::{Matrix3, Rotation3, Vector3};
use proptest::prelude::*;
use serde_json::{json, Value};

use graspmap::service::scenario::spatial::SpatialScenario;
use graspmap::service::scenario::{parse_json, FieldError, Limits, Validated, WireScenario};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// The text of an example URDF.
fn urdf(file: &str) -> String {
    std::fs::read_to_string(format!("{ROOT}/examples/urdf/{file}")).expect("an example URDF")
}

/// examples/ur5-pair.json with each `urdf_file` replaced by the file's text
/// (what the command line does; over HTTP the text is given).
fn ur5_pair() -> Value {
    example("ur5-pair.json")
}

/// An example scenario with each `urdf_file` replaced by the file's text.
fn example(name: &str) -> Value {
    let text = std::fs::read_to_string(format!("{ROOT}/examples/{name}")).unwrap();
    let mut doc: Value = serde_json::from_str(&text).expect("the example is JSON");
    for arm in doc["manipulators"].as_array_mut().unwrap() {
        let file = arm
            .as_object_mut()
            .unwrap()
            .remove("urdf_file")
            .expect("the example names its URDF file");
        let path = file.as_str().unwrap().strip_prefix("urdf/").unwrap();
        arm["urdf"] = Value::String(urdf(path));
    }
    doc
}

/// The paper's planar scenario.
fn paper() -> Value {
    let text = std::fs::read_to_string(format!("{ROOT}/examples/paper.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// Parses and validates `doc` with the default limits.
fn check(doc: &Value) -> Result<Validated, Vec<FieldError>> {
    check_with(doc, &Limits::DEFAULT)
}

fn check_with(doc: &Value, limits: &Limits) -> Result<Validated, Vec<FieldError>> {
    let bytes = serde_json::to_vec(doc).unwrap();
    let wire: WireScenario = parse_json(&bytes).expect("the document parses");
    wire.validate_form(limits, "")
}

/// The valid spatial scenario `doc` describes.
fn spatial(doc: &Value) -> SpatialScenario {
    match check(doc) {
        Ok(Validated::Spatial(s)) => *s,
        Ok(Validated::Planar(_)) => panic!("a planar scenario"),
        Err(errors) => panic!("refused: {errors:#?}"),
    }
}

/// The problems with `doc`, which must be refused.
fn errors(doc: &Value) -> Vec<FieldError> {
    match check(doc) {
        Ok(_) => panic!("accepted"),
        Err(errors) => errors,
    }
}

/// Asserts that `doc` is refused with a problem at `pointer` whose detail
/// holds `words`.
fn refused_at(doc: &Value, pointer: &str, words: &str) {
    let errors = errors(doc);
    assert!(
        errors
            .iter()
            .any(|e| e.pointer == pointer && e.detail.contains(words)),
        "no problem at {pointer} saying {words:?}: {errors:#?}"
    );
}

/// Sets `value` at `pointer` (the last key added if absent).
fn set(doc: &mut Value, pointer: &str, value: Value) {
    let (parent, last) = pointer.rsplit_once('/').unwrap();
    match doc.pointer_mut(parent).expect("the parent exists") {
        Value::Object(map) => {
            map.insert(last.to_owned(), value);
        }
        Value::Array(list) => list[last.parse::<usize>().unwrap()] = value,
        other => panic!("cannot set {pointer} in {other}"),
    }
}

/// Removes the key at `pointer`.
fn remove(doc: &mut Value, pointer: &str) {
    let (parent, last) = pointer.rsplit_once('/').unwrap();
    doc.pointer_mut(parent)
        .and_then(Value::as_object_mut)
        .unwrap()
        .remove(last);
}

/// `Rz(yaw) Ry(pitch) Rx(roll)`, from the elementary rotations.
fn zyx(rpy: &Vector3<f64>) -> Matrix3<f64> {
    let (r, p, y) = (rpy[0], rpy[1], rpy[2]);
    let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, r.cos(), -r.sin(), 0.0, r.sin(), r.cos());
    let ry = Matrix3::new(p.cos(), 0.0, p.sin(), 0.0, 1.0, 0.0, -p.sin(), 0.0, p.cos());
    let rz = Matrix3::new(y.cos(), -y.sin(), 0.0, y.sin(), y.cos(), 0.0, 0.0, 0.0, 1.0);
    rz * ry * rx
}

fn close(a: &Matrix3<f64>, b: &Matrix3<f64>) -> bool {
    (a - b).abs().max() < 1e-12
}

#[test]
fn the_ur5_pair_example_is_a_valid_spatial_scenario() {
    let s = spatial(&ur5_pair());
    let joints = [
        "shoulder_pan_joint",
        "shoulder_lift_joint",
        "elbow_joint",
        "wrist_1_joint",
        "wrist_2_joint",
        "wrist_3_joint",
    ];
    assert_eq!(s.arms.len(), 2);
    for (arm, name) in s.arms.iter().zip(["left", "right"]) {
        assert_eq!(arm.name, name);
        assert_eq!(arm.joints, joints);
        // elbow_joint and wrist_2_joint, in that order.
        assert_eq!(arm.branch_signs, [2, 4]);
        assert_eq!(arm.branches, None);
    }
    assert_eq!(s.object.size, Some(Vector3::new(0.3, 0.2, 0.15)));
    assert_eq!(s.settings.gravity, Vector3::new(0.0, 0.0, -9.81));
    // Spacing 0.1 on a 0.3 × 0.2 × 0.15 box: ±x faces (y, z) 2 × 1 points,
    // ±y faces (x, z) 3 × 1, ±z faces (x, y) 3 × 2; two rolls each.
    assert_eq!(s.candidates.len(), 2 * (2 + 3 + 6) * 2);
    let ids: Vec<String> = (1..=44).map(|i| i.to_string()).collect();
    let got: Vec<&str> = s.candidates.iter().map(|c| c.id.as_str()).collect();
    assert_eq!(got, ids);
}

#[test]
fn the_panda_xarm_example_locks_a_joint_of_each_arm() {
    let s = spatial(&example("panda-xarm.json"));
    let panda: Vec<String> = (1..=6).map(|k| format!("panda_joint{k}")).collect();
    let xarm: Vec<String> = (1..=6).map(|k| format!("joint{k}")).collect();
    assert_eq!(s.arms[0].joints, panda);
    assert_eq!(s.arms[1].joints, xarm);
    assert_eq!(s.arms[0].branch_signs, [3]);
    assert_eq!(s.arms[1].branch_signs, [3]);
    // Spacing 0.05 on 0.2 × 0.15 × 0.1: ±x faces 3 × 2, ±y 4 × 2, ±z 4 × 3.
    assert_eq!(s.candidates.len(), 2 * (6 + 8 + 12));
}

#[test]
fn box_faces_frames_are_the_documented_ones() {
    let s = spatial(&ur5_pair());
    let c = &s.candidates;
    // (index, point, the rotation's columns x, y, z) worked out by hand: on
    // +x the approach z is −x and x is +z, so y = z × x = +y; a roll of π/2
    // turns x to the old y and y to the old −x.
    let expect: [(usize, [f64; 3], [[f64; 3]; 3]); 7] = [
        (
            0,
            [0.15, -0.05, 0.0],
            [[0., 0., 1.], [0., 1., 0.], [-1., 0., 0.]],
        ),
        (
            1,
            [0.15, -0.05, 0.0],
            [[0., 1., 0.], [0., 0., -1.], [-1., 0., 0.]],
        ),
        (
            2,
            [0.15, 0.05, 0.0],
            [[0., 0., 1.], [0., 1., 0.], [-1., 0., 0.]],
        ),
        // −x: z = +x, x = +z, y = z × x = −y.
        (
            4,
            [-0.15, -0.05, 0.0],
            [[0., 0., 1.], [0., -1., 0.], [1., 0., 0.]],
        ),
        // +y: z = −y, x = +z, y = z × x = −x; x runs −0.1, 0, 0.1.
        (
            8,
            [-0.1, 0.1, 0.0],
            [[0., 0., 1.], [-1., 0., 0.], [0., -1., 0.]],
        ),
        // +z after 4 + 4 + 6 + 6 frames: z = −z, x = +x, y = −y; x outer.
        (
            20,
            [-0.1, -0.05, 0.075],
            [[1., 0., 0.], [0., -1., 0.], [0., 0., -1.]],
        ),
        (
            22,
            [-0.1, 0.05, 0.075],
            [[1., 0., 0.], [0., -1., 0.], [0., 0., -1.]],
        ),
    ];
    for (i, point, [x, y, z]) in expect {
        let frame = &c[i].object_from_contact;
        let p = frame.translation.vector;
        assert!((p - Vector3::from(point)).abs().max() < 1e-15, "{i}: {p}");
        let r = Matrix3::from_columns(&[x.into(), y.into(), z.into()]);
        assert!(
            close(frame.rotation.matrix(), &r),
            "{i}: {}",
            frame.rotation
        );
        assert_eq!(c[i].point, p);
        // The echoed rpy rebuilds the frame.
        assert!(close(&zyx(&c[i].rpy), &r), "{i}: rpy {}", c[i].rpy);
    }
    // By the ZYX extraction: +x at roll 0 has R31 = 1, so pitch = −π/2 and
    // (c = 0) yaw = 0, roll = atan2(−R23, R22) = 0; +z is Rx(π).
    assert!((c[0].rpy - Vector3::new(0.0, -FRAC_PI_2, 0.0)).abs().max() < 1e-15);
    assert!((c[20].rpy - Vector3::new(PI, 0.0, 0.0)).abs().max() < 1e-15);
    // −z (the last face): z = +z, x = +x, y = +z × +x = +y: the identity.
    let last = c.last().unwrap();
    assert!(
        (last.object_from_contact.translation.vector - Vector3::new(0.1, 0.05, -0.075)).norm()
            < 1e-15
    );
    let rolled = Rotation3::from_axis_angle(&Vector3::z_axis(), FRAC_PI_2);
    assert!(close(
        last.object_from_contact.rotation.matrix(),
        rolled.matrix()
    ));
}

#[test]
fn an_edge_of_whole_spacings_keeps_its_cells() {
    // 0.15 / 0.05 is 2.9999999999999996 in floating point: still 3 cells.
    let mut doc = ur5_pair();
    set(&mut doc, "/object/box/size", json!([0.15, 0.15, 0.15]));
    set(
        &mut doc,
        "/candidates",
        json!({"box_faces": {"spacing": 0.05}}),
    );
    let s = spatial(&doc);
    assert_eq!(s.candidates.len(), 6 * 3 * 3);
    // A spacing wider than the box still puts one point on each face, at
    // its centre.
    set(
        &mut doc,
        "/candidates",
        json!({"box_faces": {"spacing": 1.0}}),
    );
    let s = spatial(&doc);
    assert_eq!(s.candidates.len(), 6);
    assert_eq!(s.candidates[4].point, Vector3::new(0.0, 0.0, 0.075));
}

#[test]
fn an_edge_thinner_than_the_spacing_holds_one_row_at_its_middle() {
    // A 0.3 × 0.2 × 0.01 plate at spacing 0.05: across the 0.01 edge one
    // cell (its centre z = 0), along the others 6 and 4. ±x faces (y, z):
    // 4 × 1; ±y faces (x, z): 6 × 1; ±z faces (x, y): 6 × 4. In all
    // 2 · (4 + 6 + 24) = 68 frames.
    let mut doc = ur5_pair();
    set(&mut doc, "/object/box/size", json!([0.3, 0.2, 0.01]));
    set(
        &mut doc,
        "/candidates",
        json!({"box_faces": {"spacing": 0.05}}),
    );
    let s = spatial(&doc);
    assert_eq!(s.candidates.len(), 68);
    // The +x face: y at −0.1 + (i + ½) · 0.05, z at the middle.
    let ys: Vec<f64> = s.candidates[..4].iter().map(|c| c.point.y).collect();
    for (got, want) in ys.iter().zip([-0.075, -0.025, 0.025, 0.075]) {
        assert!((got - want).abs() < 1e-15, "{ys:?}");
    }
    assert!(s.candidates[..4]
        .iter()
        .all(|c| c.point.x == 0.15 && c.point.z == 0.0));
}

#[test]
fn too_many_generated_candidates_are_refused_before_they_are_made() {
    let mut doc = ur5_pair();
    set(&mut doc, "/object/box/size", json!([1.0, 1.0, 1.0]));
    // 6 faces × 10⁸ points × 2 rolls: counted, not made.
    set(
        &mut doc,
        "/candidates",
        json!({"box_faces": {"spacing": 1e-4, "rolls": [0.0, 1.0]}}),
    );
    // Made, they would not fit in memory: the refusal names the count.
    refused_at(&doc, "/candidates", "generates 1.2e9 candidates");
    // The limit itself: 44 frames pass with a limit of 44, not with 43.
    let doc = ur5_pair();
    let limits = |max_candidates| Limits {
        max_candidates,
        ..Limits::DEFAULT
    };
    assert!(check_with(&doc, &limits(44)).is_ok());
    let refused = check_with(&doc, &limits(43)).unwrap_err();
    assert_eq!(refused.len(), 1);
    assert_eq!(refused[0].pointer, "/candidates");
    assert!(
        refused[0].detail.contains("generates 44 candidates"),
        "{refused:?}"
    );
}

#[test]
fn box_faces_rules_are_refused_at_their_fields() {
    let mut doc = ur5_pair();
    set(
        &mut doc,
        "/candidates",
        json!({"box_faces": {"spacing": 0.0}}),
    );
    refused_at(&doc, "/candidates/box_faces/spacing", "");
    set(
        &mut doc,
        "/candidates",
        json!({"box_faces": {"spacing": 0.1, "rolls": []}}),
    );
    refused_at(&doc, "/candidates/box_faces/rolls", "at least one");
    remove(&mut doc, "/object/box");
    set(
        &mut doc,
        "/candidates",
        json!({"box_faces": {"spacing": 0.1}}),
    );
    refused_at(&doc, "/candidates", "object.box");
    set(&mut doc, "/object/box", json!({"size": [0.3, -0.2, 0.15]}));
    refused_at(&doc, "/object/box/size/1", "");
}

#[test]
fn listed_contact_frames_lie_in_the_box() {
    let mut doc = ur5_pair();
    set(
        &mut doc,
        "/candidates",
        json!([
            {"id": "side", "point": [0.15, 0.0, 0.0], "rpy": [0.0, -FRAC_PI_2, 0.0]},
            {"point": [0.0, 0.0, 0.075]},
            {"point": [0.0, 0.1 + 2e-9, 0.0]},
        ]),
    );
    let errors = errors(&doc);
    assert_eq!(errors.len(), 1, "{errors:#?}");
    assert_eq!(errors[0].pointer, "/candidates/2/point");
    assert!(errors[0].detail.contains("outside object.box"));
    set(
        &mut doc,
        "/candidates/2/point",
        json!([0.0, 0.1 + 5e-10, 0.0]),
    );
    let s = spatial(&doc);
    assert_eq!(s.candidates[0].id, "side");
    assert_eq!(s.candidates[1].id, "2");
    assert_eq!(s.candidates[1].rpy, Vector3::zeros());
    let r = s.candidates[0].object_from_contact.rotation;
    assert!(close(r.matrix(), &zyx(&Vector3::new(0.0, -FRAC_PI_2, 0.0))));
}

#[test]
fn planar_fields_in_a_spatial_scenario_are_refused_at_their_pointers() {
    let mut doc = ur5_pair();
    set(&mut doc, "/branches", json!(["positive"]));
    set(&mut doc, "/gravity", json!([0.0, -9.81]));
    set(&mut doc, "/manipulators/1/base", json!([0.0, 0.0]));
    set(&mut doc, "/manipulators/0/grasp_angle", json!(0.0));
    set(&mut doc, "/object/outline", json!([[0, 0], [1, 0], [0, 1]]));
    set(&mut doc, "/trajectory/psi", json!({"constant": 0.0}));
    let mut pointers: Vec<String> = errors(&doc).into_iter().map(|e| e.pointer).collect();
    pointers.sort();
    assert_eq!(
        pointers,
        [
            "/branches",
            "/gravity",
            "/manipulators/0/grasp_angle",
            "/manipulators/1/base",
            "/object/outline",
            "/trajectory/psi",
        ]
    );
    let mut doc = ur5_pair();
    set(&mut doc, "/candidates", json!({"grid": {"spacing": 0.1}}));
    refused_at(&doc, "/candidates/grid", "planar");
    set(&mut doc, "/candidates", json!([{"point": [0.0, 0.0]}]));
    refused_at(&doc, "/candidates/0/point", "has 2 numbers");
}

#[test]
fn spatial_fields_in_a_planar_scenario_are_refused_at_their_pointers() {
    let mut doc = paper();
    set(&mut doc, "/angular_rates", json!("euler"));
    set(&mut doc, "/manipulators/0/tip_link", json!("tool0"));
    set(&mut doc, "/object/box", json!({"size": [1.0, 1.0, 1.0]}));
    set(&mut doc, "/object/inertia/ixy", json!(0.0));
    set(&mut doc, "/trajectory/z", json!({"constant": 0.0}));
    set(&mut doc, "/candidates/1/rpy", json!([0.0, 0.0, 0.0]));
    set(&mut doc, "/candidates/2/point", json!([0.0, 0.0, 0.0]));
    let mut pointers: Vec<String> = errors(&doc).into_iter().map(|e| e.pointer).collect();
    pointers.sort();
    assert_eq!(
        pointers,
        [
            "/angular_rates",
            "/candidates/1/rpy",
            "/candidates/2/point",
            "/manipulators/0/tip_link",
            "/object/box",
            "/object/inertia/ixy",
            "/trajectory/z",
        ]
    );
    // The paper's scenario itself stays planar and valid.
    assert!(matches!(check(&paper()), Ok(Validated::Planar(_))));
}

#[test]
fn spatial_rules_are_refused_at_their_fields() {
    let ur5_at = |pointer: &str, value: Value, at: &str, words: &str| {
        let mut doc = ur5_pair();
        set(&mut doc, pointer, value);
        refused_at(&doc, at, words);
    };
    ur5_at(
        "/manipulators/0/tip_link",
        json!("no_such_link"),
        "/manipulators/0/tip_link",
        "no_such_link",
    );
    ur5_at(
        "/manipulators/0/base_link",
        json!("tool0"),
        "/manipulators/0/tip_link",
        "",
    );
    ur5_at(
        "/manipulators/0/locked_joints",
        json!({"no_such_joint": 0.0}),
        "/manipulators/0/locked_joints",
        "no_such_joint",
    );
    // Locking a UR5 joint leaves five active joints.
    ur5_at(
        "/manipulators/1/locked_joints",
        json!({"wrist_3_joint": 0.0}),
        "/manipulators/1/locked_joints",
        "5",
    );
    ur5_at(
        "/manipulators/0/urdf",
        json!("<robot name=\"x\"><link name=\"a\"></robot>"),
        "/manipulators/0/urdf",
        "line 1",
    );
    ur5_at(
        "/manipulators/0/urdf_file",
        json!("urdf/ur5.urdf"),
        "/manipulators/0/urdf_file",
        "command line",
    );
    ur5_at(
        "/manipulators/0/branch_signs",
        json!(["elbow_joint", "elbow_joint"]),
        "/manipulators/0/branch_signs/1",
        "repeats",
    );
    ur5_at(
        "/manipulators/0/branch_signs",
        json!(["base_link"]),
        "/manipulators/0/branch_signs/0",
        "no active joint",
    );
    ur5_at(
        "/manipulators/0/branches",
        json!(["+-", "+"]),
        "/manipulators/0/branches/1",
        "one per branch_signs",
    );
    ur5_at(
        "/manipulators/0/branches",
        json!(["++", "++"]),
        "/manipulators/0/branches/1",
        "repeats",
    );
    ur5_at(
        "/manipulators/0/branches",
        json!([]),
        "/manipulators/0/branches",
        "at least one",
    );
    ur5_at(
        "/manipulators/0/base_pose/xyz",
        json!([0.0, 2e6, 0.0]),
        "/manipulators/0/base_pose/xyz/1",
        "",
    );
    ur5_at(
        "/object/inertia/ixy",
        json!(0.05),
        "/object/inertia",
        "positive definite",
    );
    ur5_at("/object/mass", json!(0.0), "/object/mass", "");
    ur5_at("/gravity", json!([0.0, 0.0, 2e6]), "/gravity/2", "");
    let mut doc = ur5_pair();
    remove(&mut doc, "/trajectory/z");
    refused_at(&doc, "/trajectory/z", "required");
    let mut doc = ur5_pair();
    remove(&mut doc, "/manipulators/1/tip_link");
    refused_at(&doc, "/manipulators/1/tip_link", "required");
    // Every problem at once, each at its own pointer.
    let mut doc = ur5_pair();
    set(&mut doc, "/object/inertia/ixy", json!(0.05));
    set(&mut doc, "/manipulators/1/tip_link", json!("nowhere"));
    set(&mut doc, "/trajectory/samples", json!(1));
    let mut pointers: Vec<String> = errors(&doc).into_iter().map(|e| e.pointer).collect();
    pointers.sort();
    assert_eq!(
        pointers,
        [
            "/manipulators/1/tip_link",
            "/object/inertia",
            "/trajectory/samples"
        ]
    );
}

#[test]
fn a_seven_joint_arm_locks_one() {
    let mut doc = ur5_pair();
    set(&mut doc, "/manipulators/0/urdf", json!(urdf("panda.urdf")));
    set(&mut doc, "/manipulators/0/base_link", json!("panda_link0"));
    set(&mut doc, "/manipulators/0/tip_link", json!("panda_link8"));
    set(
        &mut doc,
        "/manipulators/0/branch_signs",
        json!(["panda_joint4"]),
    );
    refused_at(&doc, "/manipulators/0/locked_joints", "7");
    set(
        &mut doc,
        "/manipulators/0/locked_joints",
        json!({"panda_joint7": 0.785}),
    );
    let s = spatial(&doc);
    let joints: Vec<String> = (1..=6).map(|k| format!("panda_joint{k}")).collect();
    assert_eq!(s.arms[0].joints, joints);
    assert_eq!(s.arms[0].branch_signs, [3]);
    // Beyond its limits (panda_joint7: ±2.8973 rad).
    set(
        &mut doc,
        "/manipulators/0/locked_joints",
        json!({"panda_joint7": 3.0}),
    );
    refused_at(&doc, "/manipulators/0/locked_joints", "panda_joint7");
    // A locked joint is no active joint to sign a branch.
    set(
        &mut doc,
        "/manipulators/0/locked_joints",
        json!({"panda_joint7": 0.785}),
    );
    set(
        &mut doc,
        "/manipulators/0/branch_signs",
        json!(["panda_joint7"]),
    );
    refused_at(&doc, "/manipulators/0/branch_signs/0", "no active joint");
}

#[test]
fn a_urdf_beyond_the_limits_is_refused_before_it_is_read() {
    let mut doc = ur5_pair();
    let limits = Limits {
        urdf: graspmap::service::urdf::UrdfLimits {
            max_bytes: 4096,
            ..Limits::DEFAULT.urdf
        },
        ..Limits::DEFAULT
    };
    let refused = check_with(&doc, &limits).unwrap_err();
    assert_eq!(refused.len(), 2, "{refused:#?}");
    assert!(refused[0].detail.contains("limit is 4096 bytes"));
    // Ten thousand links: refused quickly, by the count.
    let mut big = String::from("<robot name=\"big\">");
    for k in 0..10_000 {
        big.push_str(&format!("<link name=\"l{k}\"/>"));
    }
    big.push_str("</robot>");
    set(&mut doc, "/manipulators/0/urdf", json!(big));
    refused_at(&doc, "/manipulators/0/urdf", "1000");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// A UR5 URDF cut short, with bytes replaced or with a stretch doubled:
    /// an answer (valid, or problems each at a pointer), never a panic.
    #[test]
    fn hostile_urdf_text_never_panics(
        cut in 0usize..20_000,
        replace in prop::collection::vec((0usize..20_000, any::<char>()), 0..8),
        doubled in (0usize..20_000, 0usize..400),
    ) {
        let text = urdf("ur5.urdf");
        let mut chars: Vec<char> = text.chars().collect();
        for (at, c) in replace {
            if !chars.is_empty() {
                let k = at % chars.len();
                chars[k] = c;
            }
        }
        let (from, len) = doubled;
        let from = from % chars.len();
        let stretch: Vec<char> = chars[from..(from + len).min(chars.len())].to_vec();
        chars.splice(from..from, stretch);
        if cut % 2 == 1 {
            chars.truncate(cut % chars.len());
        }
        let mut doc = ur5_pair();
        set(&mut doc, "/manipulators/0/urdf", json!(chars.into_iter().collect::<String>()));
        if let Err(errors) = check(&doc) {
            for e in errors {
                prop_assert!(e.pointer.starts_with("/manipulators/0/"), "{e:?}");
                prop_assert!(!e.detail.is_empty());
            }
        }
    }

    /// Random values at the spatial fields: an answer, never a panic.
    #[test]
    fn hostile_spatial_fields_never_panic(
        which in 0usize..10,
        x in prop_oneof![Just(0.0), Just(-1.0), Just(1e7), -10.0f64..10.0],
        text in "[a-z_0-9+-]{0,12}",
    ) {
        let mut doc = ur5_pair();
        let (pointer, value) = match which {
            0 => ("/object/box/size", json!([x, 0.2, 0.15])),
            1 => ("/candidates", json!({"box_faces": {"spacing": x, "rolls": [x]}})),
            2 => ("/manipulators/0/locked_joints", json!({ text.clone(): x })),
            3 => ("/manipulators/0/branch_signs", json!([text.clone()])),
            4 => ("/manipulators/1/branches", json!([text.clone()])),
            5 => ("/manipulators/0/tool", json!({"xyz": [x, x, x], "rpy": [x, 0, 0]})),
            6 => ("/object/inertia/iyz", json!(x)),
            7 => ("/manipulators/1/base_link", json!(text.clone())),
            8 => ("/trajectory/pitch", json!({"constant": x})),
            _ => ("/candidates", json!([{"point": [x, 0.0, 0.0], "rpy": [0.0, x, 0.0]}])),
        };
        set(&mut doc, pointer, value);
        let _ = check(&doc);
    }
}

/// The warnings of the valid spatial scenario `doc`: (pointer, detail).
fn spatial_warnings(doc: &Value) -> Vec<(String, String)> {
    let bytes = serde_json::to_vec(doc).unwrap();
    let wire: WireScenario = parse_json(&bytes).expect("the document parses");
    let scenario = spatial(doc);
    wire.spatial_warnings(&scenario, "")
        .into_iter()
        .map(|w| (w.pointer, w.detail))
        .collect()
}

#[test]
fn a_plausible_spatial_scenario_has_no_warnings() {
    assert_eq!(spatial_warnings(&ur5_pair()), vec![]);
    assert_eq!(spatial_warnings(&example("panda-xarm.json")), vec![]);
}

#[test]
fn spatial_angles_beyond_one_turn_are_warned_of_at_their_pointers() {
    let mut doc = ur5_pair();
    // Degrees written as radians: the base's yaw, the tool's roll, the
    // trajectory's yaw (its rest-to-rest end) and a listed frame's pitch.
    set(
        &mut doc,
        "/manipulators/0/base_pose/rpy",
        json!([0.0, 0.0, 90.0]),
    );
    set(
        &mut doc,
        "/manipulators/1/tool/rpy",
        json!([180.0, 0.0, 0.0]),
    );
    set(
        &mut doc,
        "/trajectory/yaw",
        json!({ "rest_to_rest": { "from": 0, "to": 30 } }),
    );
    set(
        &mut doc,
        "/candidates",
        json!([{ "point": [0.15, 0.0, 0.0], "rpy": [0.0, 90.0, 0.0] }, { "point": [-0.15, 0.0, 0.0] }]),
    );
    let warned: Vec<String> = spatial_warnings(&doc).into_iter().map(|(p, _)| p).collect();
    assert_eq!(
        warned,
        [
            "/manipulators/0/base_pose/rpy/2",
            "/manipulators/1/tool/rpy/0",
            "/candidates/0/rpy/1",
            "/trajectory/yaw/rest_to_rest/to",
        ]
    );
}

#[test]
fn a_spatial_trajectory_out_of_every_arms_reach_is_warned_of() {
    // z in millimetres: the CoM starts 1000.3 m up, and the arms' first
    // joints are at (0, ±0.6, 0.089159) (base_pose, then the shoulder's
    // origin): the nearest approach is sqrt(0.6² + 1000.210841²) =
    // 1000.211021 m, at t = 0, for either arm (left first).
    let mut doc = ur5_pair();
    set(
        &mut doc,
        "/trajectory/z",
        json!({ "rest_to_rest": { "from": 1000.3, "to": 1000.5 } }),
    );
    let warnings = spatial_warnings(&doc);
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    let (pointer, detail) = &warnings[0];
    assert_eq!(pointer, "/trajectory");
    assert!(
        detail.contains("1000.211021 m (arm \"left\", at t = 0 s)"),
        "{detail}"
    );
}
