//! The URDF reader on small hand-written documents: a toy chain whose
//! forward kinematics is written out by hand, fixed-joint merging and held
//! joints against hand-computed bodies, URDF's defaults, the elements it
//! ignores, and every refusal with its field and line.

use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};

use super::{ArmField, ArmProblem, ArmRequest, Urdf, UrdfArm, UrdfLimits};
use graspmap_engine::spatial::chain::Motion;
use graspmap_engine::spatial::kinematics::{world_from_tool, Joints};

/// A planar toy: five joints about z and one prismatic along z, a fixed
/// joint that turns the chain by 0.5 rad, then a tip link with two fingers.
/// Segment lengths along each link's x axis: 0.5, 0.25 (to the bend),
/// 0.25, 0.3, 0.2, 0.1.
const TOY: &str = r#"<?xml version="1.0"?>
<robot name="toy" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <link name="base"/>
  <link name="l1"/>
  <link name="l2"><inertial><mass value="1"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <link name="l2b"><inertial><origin xyz="0.1 0 0"/><mass value="2"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <link name="l3"/>
  <link name="l4"/>
  <link name="l5"/>
  <link name="tip"/>
  <link name="finger_a"><inertial><mass value="0.5"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <link name="finger_b"><inertial><mass value="0.5"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="2" effort="0"/></joint>
  <joint name="j2" type="continuous"><parent link="l1"/><child link="l2"/><origin xyz="0.5 0 0"/><axis xyz="0 0 2"/></joint>
  <joint name="bend" type="fixed"><parent link="l2"/><child link="l2b"/><origin xyz="0.25 0 0" rpy="0 0 0.5"/></joint>
  <joint name="j3" type="revolute"><parent link="l2b"/><child link="l3"/><origin xyz="0.25 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="-1" effort="40"/></joint>
  <joint name="j4" type="prismatic"><parent link="l3"/><child link="l4"/><origin xyz="0.3 0 0"/><axis xyz="0 0 1"/><limit upper="0.5"/></joint>
  <joint name="j5" type="revolute"><parent link="l4"/><child link="l5"/><origin xyz="0.2 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3"/></joint>
  <joint name="j6" type="revolute"><parent link="l5"/><child link="tip"/><origin xyz="0.1 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3"/></joint>
  <joint name="finger_a_joint" type="prismatic"><parent link="tip"/><child link="finger_a"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04"/></joint>
  <joint name="finger_b_joint" type="prismatic"><parent link="tip"/><child link="finger_b"/><axis xyz="0 -1 0"/><limit lower="0" upper="0.04"/><mimic joint="finger_a_joint"/></joint>
  <transmission name="t1"><joint name="j1"><hardwareInterface>x</hardwareInterface></joint></transmission>
  <ros2_control name="arm" type="system"><joint name="j1"><command_interface name="position"/></joint></ros2_control>
  <gazebo reference="l1"><link name="not_a_link"/></gazebo>
  <xacro:macro name="m"><link name="not_a_link_either"/></xacro:macro>
</robot>
"#;

fn parse(text: &str) -> Urdf {
    Urdf::parse(text, &UrdfLimits::DEFAULT).expect("a valid URDF")
}

fn request<'a>(tip: &'a str, locked: &'a [(String, f64)]) -> ArmRequest<'a> {
    ArmRequest {
        base_link: None,
        tip_link: tip,
        locked,
        world_from_base: Isometry3::identity(),
        tip_from_tool: Isometry3::identity(),
    }
}

fn locked(pairs: &[(&str, f64)]) -> Vec<(String, f64)> {
    pairs.iter().map(|(n, v)| ((*n).to_owned(), *v)).collect()
}

fn toy_arm(req: &ArmRequest) -> UrdfArm {
    parse(TOY).arm(req).expect("a valid arm")
}

/// The toy's tool pose by hand: in the plane, each segment adds
/// `L (cos φ, sin φ)` at the heading `φ` it starts with; the prismatic joint
/// lifts everything after it by `d`.
fn toy_by_hand(q: &[f64; 6], base: (f64, f64, f64, f64), tool_x: f64) -> (Vector3<f64>, f64) {
    let [t1, t2, t3, d, t5, t6] = *q;
    let mut phi = t1;
    let mut p = (0.0, 0.0);
    let mut go = |length: f64, phi: f64| {
        p.0 += length * phi.cos();
        p.1 += length * phi.sin();
    };
    go(0.5, phi);
    phi += t2;
    go(0.25, phi);
    phi += 0.5;
    go(0.25, phi);
    phi += t3;
    go(0.3, phi);
    go(0.2, phi);
    phi += t5;
    go(0.1, phi);
    phi += t6;
    go(tool_x, phi);
    // The base: a turn by `yaw` about z, then a shift.
    let (bx, by, bz, yaw) = base;
    let (s, c) = yaw.sin_cos();
    (
        Vector3::new(bx + c * p.0 - s * p.1, by + s * p.0 + c * p.1, bz + d),
        phi + yaw,
    )
}

#[test]
fn the_toy_chain_has_the_forward_kinematics_worked_out_by_hand() {
    let base = (1.0, -2.0, 0.75, std::f64::consts::FRAC_PI_2);
    let req = ArmRequest {
        world_from_base: Isometry3::from_parts(
            Translation3::new(base.0, base.1, base.2),
            UnitQuaternion::from_euler_angles(0.0, 0.0, base.3),
        ),
        tip_from_tool: Isometry3::from_parts(
            Translation3::new(0.05, 0.0, 0.0),
            UnitQuaternion::identity(),
        ),
        ..request("tip", &[])
    };
    let arm = toy_arm(&req);
    assert_eq!(arm.joints, ["j1", "j2", "j3", "j4", "j5", "j6"]);
    for q in [
        [0.0; 6],
        [0.3, -0.7, 1.1, 0.2, -0.4, 2.0],
        [-2.5, 3.0, -0.1, 0.45, 1.3, -1.7],
    ] {
        let (p, phi) = toy_by_hand(&q, base, 0.05);
        let pose = world_from_tool(&arm.chain, &Joints::from(q));
        assert!(
            (pose.translation.vector - p).norm() < 1e-14,
            "{q:?}: {} against {p}",
            pose.translation.vector
        );
        let expected = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), phi);
        assert!((pose.rotation.matrix() - expected.matrix()).abs().max() < 1e-14);
    }
}

#[test]
fn limits_follow_urdf_defaults_and_a_non_positive_rate_or_effort_is_no_limit() {
    let arm = toy_arm(&request("tip", &[]));
    let joints = arm.chain.joints();
    assert_eq!(
        joints[0].motion,
        Motion::Revolute {
            lower: -3.0,
            upper: 3.0
        }
    );
    assert_eq!(
        (joints[0].velocity_limit, joints[0].torque_limit),
        (Some(2.0), None)
    );
    assert_eq!(joints[1].motion, Motion::Continuous);
    assert_eq!(
        (joints[1].velocity_limit, joints[1].torque_limit),
        (None, None)
    );
    assert_eq!(
        (joints[2].velocity_limit, joints[2].torque_limit),
        (None, Some(40.0))
    );
    // `lower` absent: 0.
    assert_eq!(
        joints[3].motion,
        Motion::Prismatic {
            lower: 0.0,
            upper: 0.5
        }
    );
    // A given axis is normalised; `(0, 0, 2)` is z.
    assert_eq!(joints[1].axis.into_inner(), Vector3::z());
}

#[test]
fn an_absent_axis_is_x_and_an_absent_origin_is_the_identity() {
    let text = TOY
        .replace(r#"<origin xyz="0.5 0 0"/><axis xyz="0 0 2"/>"#, "")
        .replace(
            r#"<axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="2""#,
            r#"<limit lower="-3" upper="3" velocity="2""#,
        );
    let arm = parse(&text).arm(&request("tip", &[])).expect("valid");
    let j = arm.chain.joints();
    assert_eq!(j[0].axis.into_inner(), Vector3::x());
    assert_eq!(j[1].axis.into_inner(), Vector3::x());
    // j2's frame is j1's child frame: no offset.
    assert_eq!(j[1].prev_from_joint, nalgebra::IsometryMatrix3::identity());
}

#[test]
fn a_fixed_joint_merges_its_child_into_the_moving_link_by_the_parallel_axis_theorem() {
    let arm = toy_arm(&request("tip", &[]));
    // Active frame 1 (after j2) carries l2 (1 kg at its origin) and l2b
    // (2 kg at 0.1 m along l2b's x, which is turned by 0.5 rad and sits
    // 0.25 m along l2's x). Two point masses about their common centre:
    // I = mu (|d|² E − d dᵀ), mu = m1 m2 / (m1 + m2).
    let b = Vector3::new(0.25 + 0.1 * 0.5f64.cos(), 0.1 * 0.5f64.sin(), 0.0);
    let body = arm.chain.bodies()[1];
    assert!((body.mass() - 3.0).abs() < 1e-15);
    assert!((body.com() - b * (2.0 / 3.0)).norm() < 1e-15);
    let mu = 2.0 / 3.0;
    let expected = (Matrix3::identity() * b.norm_squared() - b * b.transpose()) * mu;
    assert!((body.about_com() - expected).abs().max() < 1e-15);
    // Nothing rides on frames 0, 2, 3, 4.
    for k in [0, 2, 3, 4] {
        assert_eq!(arm.chain.bodies()[k].mass(), 0.0, "frame {k}");
    }
}

#[test]
fn off_chain_joints_are_held_locked_mimicked_or_at_zero() {
    // Locked at 0.02: finger a at +0.02 along y; finger b mimics it (1 × 0.02
    // + 0) along −y. Two 0.5 kg points at (0, ±0.02, 0) of the tip frame:
    // centre 0, Ixx = Izz = 2 · 0.5 · 0.02², Iyy = 0.
    let held = locked(&[("finger_a_joint", 0.02)]);
    let arm = toy_arm(&request("tip", &held));
    let tip = arm.chain.bodies()[5];
    assert!((tip.mass() - 1.0).abs() < 1e-15);
    assert!(tip.com().norm() < 1e-15);
    let i = 2.0 * 0.5 * 0.02 * 0.02;
    let expected = Matrix3::from_diagonal(&Vector3::new(i, 0.0, i));
    assert!((tip.about_com() - expected).abs().max() < 1e-15);
    // A mimic with its own multiplier and offset: b at 2 · 0.01 + 0.005.
    let text = TOY.replace(
        r#"<mimic joint="finger_a_joint"/>"#,
        r#"<mimic joint="finger_a_joint" multiplier="2" offset="0.005"/>"#,
    );
    let held = locked(&[("finger_a_joint", 0.01)]);
    let arm = parse(&text).arm(&request("tip", &held)).expect("valid");
    let tip = arm.chain.bodies()[5];
    // Points at y = +0.01 and y = −0.025: centre −0.0075.
    assert!((tip.com() - Vector3::new(0.0, -0.0075, 0.0)).norm() < 1e-15);
    // Nothing locked: both fingers at 0, on the tip's origin.
    let arm = toy_arm(&request("tip", &[]));
    assert!(arm.chain.bodies()[5].com().norm() < 1e-15);
    assert!(arm.chain.bodies()[5].about_com().abs().max() < 1e-18);
}

#[test]
fn a_locked_chain_joint_folds_into_the_chain_as_the_turn_it_holds() {
    // Insert a seventh movable joint between j5 and j6 and lock it at 0.3:
    // the hand FK gains 0.3 of heading before the last segment.
    let text = TOY
        .replace(
            r#"<joint name="j6" type="revolute"><parent link="l5"/>"#,
            r#"<joint name="extra" type="revolute"><parent link="l5"/><child link="l5b"/><axis xyz="0 0 1"/><limit lower="-1" upper="1"/></joint>
  <joint name="j6" type="revolute"><parent link="l5b"/>"#,
        )
        .replace(r#"<link name="tip"/>"#, r#"<link name="tip"/><link name="l5b"/>"#);
    let seven = parse(&text);
    let problems = seven
        .arm(&request("tip", &[]))
        .expect_err("seven active joints");
    assert_eq!(problems.len(), 1);
    assert_eq!(problems[0].field, ArmField::LockedJoints);
    assert!(
        problems[0].detail.contains("7 movable joints"),
        "{}",
        problems[0].detail
    );
    assert!(
        problems[0].detail.contains("lock 1 more"),
        "{}",
        problems[0].detail
    );
    let held = locked(&[("extra", 0.3)]);
    let arm = seven.arm(&request("tip", &held)).expect("six active");
    assert_eq!(arm.joints, ["j1", "j2", "j3", "j4", "j5", "j6"]);
    let q = [0.3, -0.7, 1.1, 0.2, -0.4, 2.0];
    let (p, phi) = toy_by_hand(
        &[q[0], q[1], q[2], q[3], q[4] + 0.3, q[5]],
        (0.0, 0.0, 0.0, 0.0),
        0.0,
    );
    let pose = world_from_tool(&arm.chain, &Joints::from(q));
    assert!((pose.translation.vector - p).norm() < 1e-14);
    let expected = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), phi);
    assert!((pose.rotation.matrix() - expected.matrix()).abs().max() < 1e-14);
}

#[test]
fn a_base_link_below_the_root_takes_the_chain_from_there() {
    // From l1: five movable joints only.
    let req = ArmRequest {
        base_link: Some("l1"),
        ..request("tip", &[])
    };
    let problems = parse(TOY).arm(&req).expect_err("five active");
    assert!(
        problems[0].detail.contains("5 active"),
        "{}",
        problems[0].detail
    );
}

/// The 1-based line of the first line of `text` holding `marker`.
fn line_of(text: &str, marker: &str) -> u32 {
    let index = text
        .lines()
        .position(|l| l.contains(marker))
        .unwrap_or_else(|| panic!("{marker:?} is in the text"));
    u32::try_from(index + 1).expect("small")
}

/// `text` refused by the parser: the problems' lines and details.
fn refused(text: &str) -> Vec<(u32, String)> {
    match Urdf::parse(text, &UrdfLimits::DEFAULT) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(problems) => problems.into_iter().map(|p| (p.line, p.detail)).collect(),
    }
}

/// The toy with `from` replaced by `to` (which must occur).
fn toy_with(from: &str, to: &str) -> String {
    assert!(TOY.contains(from), "{from:?} is in the toy");
    TOY.replacen(from, to, 1)
}

#[test]
fn every_refused_document_names_the_element_and_its_line() {
    let cases: Vec<(String, &str, &str)> = vec![
        (
            toy_with(r#"<link name="l3"/>"#, r#"<link name="l3">"#),
            "</robot>",
            "is not well-formed XML",
        ),
        (
            "<!DOCTYPE robot [<!ENTITY a \"b\">]><robot/>".to_owned(),
            "DOCTYPE",
            "holds a DTD",
        ),
        (
            "<model name=\"x\"><link name=\"a\"/></model>".to_owned(),
            "<model",
            "root element <model>",
        ),
        ("<robot name=\"x\"/>".to_owned(), "<robot", "has no <link>"),
        (
            toy_with(r#"<link name="l3"/>"#, "<link/>"),
            "<link/>",
            "needs the attribute `name`",
        ),
        (
            toy_with(r#"<mass value="2"/>"#, r#"<mass value="-2"/>"#),
            r#"value="-2""#,
            "link \"l2b\" has a negative mass",
        ),
        (
            toy_with(
                r#"<mass value="1"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>"#,
                r#"<mass value="1"/><inertia ixx="1" ixy="2" ixz="0" iyy="1" iyz="0" izz="1"/>"#,
            ),
            r#"ixy="2""#,
            "link \"l2\" has an inertia tensor that is not positive semidefinite",
        ),
        (
            toy_with(
                r#"<inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <link name="l3"/>"#,
                r#"<inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0"/></inertial></link>
  <link name="l3"/>"#,
            ),
            r#"iyz="0"/></inertial></link>"#,
            "needs the attribute `izz`",
        ),
        (
            toy_with(r#"<origin xyz="0.1 0 0"/>"#, r#"<origin xyz="0.1 abc 0"/>"#),
            "abc",
            "has a value that is not a number",
        ),
        (
            toy_with(r#"<origin xyz="0.1 0 0"/>"#, r#"<origin xyz="0.1 0"/>"#),
            r#"xyz="0.1 0""#,
            "must be three numbers (got 2",
        ),
        (
            toy_with(r#"<origin xyz="0.1 0 0"/>"#, r#"<origin xyz="1e7 0 0"/>"#),
            "1e7",
            "must be at most 1e6",
        ),
        (
            toy_with(
                r#"<limit lower="-3" upper="3" velocity="-1" effort="40"/>"#,
                "",
            ),
            "name=\"j3\"",
            "a revolute joint needs <limit",
        ),
        (
            toy_with(
                r#"<limit upper="0.5"/>"#,
                r#"<limit lower="0.6" upper="0.5"/>"#,
            ),
            "lower=\"0.6\"",
            "lower limit 0.6 is above the upper limit 0.5",
        ),
        (
            toy_with(
                r#"<limit lower="-3" upper="3" velocity="-1" effort="40"/>"#,
                r#"<limit lower="-3" upper="3" velocity="fast"/>"#,
            ),
            "fast",
            "`velocity` of <limit> is not a number",
        ),
        (
            toy_with(r#"<axis xyz="0 0 2"/>"#, r#"<axis xyz="0 0 0"/>"#),
            r#"<axis xyz="0 0 0"/>"#,
            "joint \"j2\": the axis is zero",
        ),
        (
            toy_with(r#"type="continuous""#, r#"type="hinge""#),
            "hinge",
            "the type \"hinge\" is not a URDF joint type",
        ),
        (
            toy_with(r#"<parent link="l3"/>"#, r#"<parent link="nowhere"/>"#),
            "nowhere",
            "parent link \"nowhere\" is not a link",
        ),
        (
            toy_with(r#"<child link="finger_b"/>"#, r#"<child link="finger_a"/>"#),
            "name=\"finger_b_joint\"",
            "link \"finger_a\" is the child of joint \"finger_a_joint\"",
        ),
        (
            toy_with(
                r#"<inertial><mass value="1"/>"#,
                r#"<inertial><mass value="1"/><mass value="1"/>"#,
            ),
            "<mass value=\"1\"/><mass",
            "has a second <mass>",
        ),
    ];
    for (text, marker, detail) in cases {
        let problems = refused(&text);
        let line = line_of(&text, marker);
        assert!(
            problems
                .iter()
                .any(|(l, d)| *l == line && d.contains(detail)),
            "expected {detail:?} on line {line}, got {problems:?}"
        );
    }
}

#[test]
fn a_repeated_name_is_refused_on_its_second_definition() {
    let text = toy_with(r#"<link name="l4"/>"#, r#"<link name="l3"/>"#);
    let problems = refused(&text);
    let line = line_of(&text, r#"<link name="l3"/>"#) + 1;
    assert!(
        problems
            .iter()
            .any(|(l, d)| *l == line && d.contains("link \"l3\" is defined twice (first on line")),
        "{problems:?}"
    );
}

#[test]
fn a_document_that_is_not_one_tree_is_refused() {
    // Two roots: finger_b's joint removed.
    let two_roots = toy_with(
        r#"<joint name="finger_b_joint" type="prismatic"><parent link="tip"/><child link="finger_b"/><axis xyz="0 -1 0"/><limit lower="0" upper="0.04"/><mimic joint="finger_a_joint"/></joint>"#,
        "",
    );
    let problems = refused(&two_roots);
    assert_eq!(problems.len(), 1);
    assert!(
        problems[0]
            .1
            .contains("2 root links (\"base\", \"finger_b\")"),
        "{problems:?}"
    );
    assert_eq!(
        problems[0].0,
        line_of(&two_roots, r#"<link name="finger_b">"#)
    );
    // A cycle beside the tree: a → b → a.
    let cycle = TOY.replace(
        "</robot>",
        r#"<link name="a"/><link name="b"/>
  <joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>
  <joint name="ba" type="fixed"><parent link="b"/><child link="a"/></joint>
</robot>"#,
    );
    let problems = refused(&cycle);
    assert!(problems[0].1.contains("form a cycle"), "{problems:?}");
}

#[test]
fn the_elements_urdf_does_not_define_are_ignored_at_any_depth() {
    // The toy holds a transmission and a ros2_control block naming j1, a
    // gazebo block and a xacro macro each holding a <link>: none is read.
    let urdf = parse(TOY);
    assert_eq!(urdf.links().len(), 10);
    assert!(urdf.links().all(|l| !l.starts_with("not_a_link")));
    assert_eq!(urdf.root(), "base");
}

/// The toy's arm refused: each problem's field and detail.
fn arm_refused(text: &str, req: &ArmRequest) -> Vec<ArmProblem> {
    parse(text).arm(req).expect_err("refused")
}

fn has(problems: &[ArmProblem], field: ArmField, detail: &str) -> bool {
    problems
        .iter()
        .any(|p| p.field == field && p.detail.contains(detail))
}

#[test]
fn every_refused_arm_names_its_field_and_the_joint() {
    let none: Vec<(String, f64)> = vec![];
    let cases: Vec<(String, ArmRequest, ArmField, String)> = vec![
        (TOY.to_owned(), ArmRequest { base_link: Some("nowhere"), ..request("tip", &none) }, ArmField::BaseLink, "names no link of the URDF: \"nowhere\"".to_owned()),
        (TOY.to_owned(), request("hand", &none), ArmField::TipLink, "names no link of the URDF: \"hand\"".to_owned()),
        (TOY.to_owned(), ArmRequest { base_link: Some("l3"), ..request("l2", &none) }, ArmField::TipLink, "\"l2\" does not descend from base_link \"l3\"".to_owned()),
        (TOY.to_owned(), request("base", &none), ArmField::TipLink, "is base_link \"base\" itself".to_owned()),
        (TOY.to_owned(), request("l5", &none), ArmField::LockedJoints, "has 5 movable joints (\"j1\", \"j2\", \"j3\", \"j4\", \"j5\"), 0 of them locked, so 5 active".to_owned()),
        (
            toy_with(r#"name="j2" type="continuous""#, r#"name="j2" type="floating""#),
            request("tip", &none),
            ArmField::Urdf,
            format!("line {}: joint \"j2\" on the chain from \"base\" to \"tip\" is a floating joint", line_of(TOY, r#"name="j2""#)),
        ),
        (
            toy_with(r#"name="j2" type="continuous""#, r#"name="j2" type="planar""#),
            request("tip", &none),
            ArmField::Urdf,
            "joint \"j2\" on the chain from \"base\" to \"tip\" is a planar joint".to_owned(),
        ),
        (
            toy_with(r#"<axis xyz="0 0 2"/>"#, r#"<axis xyz="0 0 2"/><mimic joint="j1"/>"#),
            request("tip", &none),
            ArmField::Urdf,
            format!("line {}: joint \"j2\" on the chain from \"base\" to \"tip\" is a <mimic> joint", line_of(TOY, r#"name="j2""#)),
        ),
    ];
    for (text, req, field, detail) in cases {
        let problems = arm_refused(&text, &req);
        assert!(
            has(&problems, field, &detail),
            "expected {field:?} {detail:?}, got {problems:?}"
        );
    }
}

#[test]
fn every_refused_locked_joint_is_named() {
    let cases = [
        (locked(&[("j9", 0.0)]), "\"j9\" names no joint of the URDF"),
        (locked(&[("bend", 0.0)]), "\"bend\" (line"),
        (
            locked(&[("j1", 3.5)]),
            "locks \"j1\" at 3.5, outside its limits [-3, 3]",
        ),
        (
            locked(&[("finger_a_joint", -0.01)]),
            "locks \"finger_a_joint\" at -0.01, outside its limits [0, 0.04]",
        ),
    ];
    for (held, detail) in cases {
        let problems = arm_refused(TOY, &request("tip", &held));
        assert!(
            has(&problems, ArmField::LockedJoints, detail),
            "{detail:?}: {problems:?}"
        );
    }
    // A continuous joint can be locked at any value; locking it leaves five.
    let problems = arm_refused(TOY, &request("tip", &locked(&[("j2", 12.0)])));
    assert!(
        has(
            &problems,
            ArmField::LockedJoints,
            "1 of them locked, so 5 active"
        ),
        "{problems:?}"
    );
}

#[test]
fn an_off_chain_joint_that_cannot_be_held_is_refused() {
    // Held at 0 outside [0.01, 0.04].
    let text = toy_with(
        r#"<axis xyz="0 1 0"/><limit lower="0""#,
        r#"<axis xyz="0 1 0"/><limit lower="0.01""#,
    );
    let problems = arm_refused(&text, &request("tip", &[]));
    assert!(
        has(
            &problems,
            ArmField::LockedJoints,
            "joint \"finger_a_joint\" (line"
        ),
        "{problems:?}"
    );
    assert!(
        has(
            &problems,
            ArmField::LockedJoints,
            "held at 0, outside its limits [0.01, 0.04]"
        ),
        "{problems:?}"
    );
    // Locking it there is the cure.
    assert!(parse(&text)
        .arm(&request("tip", &locked(&[("finger_a_joint", 0.02)])))
        .is_ok());
    // A finger that mimics an active joint.
    let text = toy_with(
        r#"<mimic joint="finger_a_joint"/>"#,
        r#"<mimic joint="j6"/>"#,
    );
    let problems = arm_refused(&text, &request("tip", &[]));
    assert!(
        has(
            &problems,
            ArmField::LockedJoints,
            "joint \"finger_b_joint\" (line"
        ),
        "{problems:?}"
    );
    assert!(
        has(
            &problems,
            ArmField::LockedJoints,
            "mimics \"j6\", an active joint of the chain; lock \"finger_b_joint\""
        ),
        "{problems:?}"
    );
    // A finger that mimics a joint the URDF lacks (harmless where it does
    // not ride on the arm).
    let text = toy_with(
        r#"<mimic joint="finger_a_joint"/>"#,
        r#"<mimic joint="nobody"/>"#,
    );
    let problems = arm_refused(&text, &request("tip", &[]));
    let line = line_of(&text, "nobody");
    assert!(has(&problems, ArmField::Urdf, &format!("line {line}: joint \"finger_b_joint\" rides on the arm and mimics \"nobody\", which is not a joint of the URDF")), "{problems:?}");
    let short = ArmRequest {
        base_link: Some("l1"),
        ..request("l5", &[])
    };
    assert!(!has(&arm_refused(&text, &short), ArmField::Urdf, "nobody"));
    // Two fingers that mimic each other.
    let text = toy_with(
        r#"<axis xyz="0 1 0"/><limit lower="0" upper="0.04"/>"#,
        r#"<axis xyz="0 1 0"/><limit lower="0" upper="0.04"/><mimic joint="finger_b_joint"/>"#,
    );
    let problems = arm_refused(&text, &request("tip", &[]));
    assert!(
        has(&problems, ArmField::Urdf, "follow each other in a cycle"),
        "{problems:?}"
    );
}

#[test]
fn a_document_of_too_many_links_is_refused_before_its_links_are_read() {
    // 10,000 links in a line: counted, not read.
    let mut text = String::from("<robot name=\"long\">\n");
    for i in 0..10_000 {
        text.push_str(&format!("<link name=\"l{i}\"/>\n"));
    }
    for i in 1..10_000 {
        text.push_str(&format!(
            "<joint name=\"j{i}\" type=\"fixed\"><parent link=\"l{}\"/><child link=\"l{i}\"/></joint>\n",
            i - 1
        ));
    }
    text.push_str("</robot>\n");
    let problems = refused(&text);
    assert_eq!(
        problems,
        [(
            1,
            "has 10000 links and 9999 joints; the service's limit is 1000 of each".to_owned()
        )]
    );
    // With a higher limit the same document is read, and a chain through all
    // of it without six active joints is refused with the count.
    let limits = UrdfLimits {
        max_links: 20_000,
        ..UrdfLimits::DEFAULT
    };
    let urdf = Urdf::parse(&text, &limits).expect("one long tree");
    let problems = urdf
        .arm(&request("l9999", &[]))
        .expect_err("no movable joint");
    assert!(
        has(
            &problems,
            ArmField::LockedJoints,
            "has 0 movable joints, 0 of them locked, so 0 active"
        ),
        "{problems:?}"
    );
}

#[test]
fn a_long_mimic_chain_is_followed_without_recursion() {
    // 5,000 off-chain joints in a line below the tip, each mimicking the
    // next one (the last locked at 0): joint i is held at (n − 1 − i) · 1e-4,
    // found by one walk down the whole mimic chain.
    let mut text = TOY.replace("</robot>", "");
    let n: usize = 5_000;
    for i in 0..n {
        let parent = if i == 0 {
            "tip".to_owned()
        } else {
            format!("m{}", i - 1)
        };
        let mimic = if i + 1 == n {
            String::new()
        } else {
            format!("<mimic joint=\"mj{}\" offset=\"0.0001\"/>", i + 1)
        };
        text.push_str(&format!(
            "<link name=\"m{i}\"/><joint name=\"mj{i}\" type=\"prismatic\"><parent link=\"{parent}\"/><child link=\"m{i}\"/><limit lower=\"-1\" upper=\"1\"/>{mimic}</joint>\n"
        ));
    }
    text.push_str(&format!(
        "<link name=\"weight\"><inertial><mass value=\"1\"/><inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"/></inertial></link><joint name=\"w\" type=\"fixed\"><parent link=\"m{}\"/><child link=\"weight\"/></joint>\n</robot>\n",
        n - 1
    ));
    let limits = UrdfLimits {
        max_links: 10_000,
        ..UrdfLimits::DEFAULT
    };
    let urdf = Urdf::parse(&text, &limits).expect("valid");
    let last = format!("mj{}", n - 1);
    let arm = urdf
        .arm(&request("tip", &locked(&[(&last, 0.0)])))
        .expect("valid");
    // The weight sits at sum_i (n − 1 − i) · 1e-4 along the tip's x; with the
    // two 0.5 kg fingers at the tip's origin the tip's centre is half way.
    let along = 1e-4 * (n * (n - 1) / 2) as f64;
    let tip = arm.chain.bodies()[5];
    assert!((tip.mass() - 2.0).abs() < 1e-15);
    assert!((tip.com().x - along / 2.0).abs() < 1e-9, "{}", tip.com().x);
}
