//! Real robots' URDFs through the service's reader: the five example arms
//! (examples/urdf/, from example-robot-data) fold into the same chains as
//! the engine's fixtures, which a separate script typed from the original
//! files with its own XML reader and trigonometry; and every URDF of the
//! installed example-robot-data package is read (its directory in
//! `GRASPMAP_EXAMPLE_ROBOT_DATA`; required when `CI=true`).

use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, IsometryMatrix3};

use graspmap::service::urdf::{ArmRequest, Urdf, UrdfLimits};
use graspmap_engine::spatial::chain::Chain;
use graspmap_engine::spatial::kinematics::{world_from_tool, Joints};

/// One example arm, as scripts/urdf_fixture.py typed its fixture.
struct Example {
    fixture: &'static str,
    file: &'static str,
    base: &'static str,
    tip: &'static str,
    locked: &'static [(&'static str, f64)],
    active: [&'static str; 6],
}

/// The five example arms.
const ARMS: &[Example] = &[
    Example {
        fixture: "ur5",
        file: "ur5.urdf",
        base: "base_link",
        tip: "tool0",
        locked: &[],
        active: [
            "shoulder_pan_joint",
            "shoulder_lift_joint",
            "elbow_joint",
            "wrist_1_joint",
            "wrist_2_joint",
            "wrist_3_joint",
        ],
    },
    Example {
        fixture: "panda",
        file: "panda.urdf",
        base: "panda_link0",
        tip: "panda_link8",
        locked: &[("panda_joint7", 0.785)],
        active: [
            "panda_joint1",
            "panda_joint2",
            "panda_joint3",
            "panda_joint4",
            "panda_joint5",
            "panda_joint6",
        ],
    },
    Example {
        fixture: "xarm7",
        file: "xarm7.urdf",
        base: "link_base",
        tip: "link_eef",
        locked: &[("joint7", 0.0)],
        active: ["joint1", "joint2", "joint3", "joint4", "joint5", "joint6"],
    },
    Example {
        fixture: "z1",
        file: "z1.urdf",
        base: "link00",
        tip: "gripperStator",
        locked: &[],
        active: ["joint1", "joint2", "joint3", "joint4", "joint5", "joint6"],
    },
    Example {
        fixture: "kinova",
        file: "kinova.urdf",
        base: "j2s6s200_link_base",
        tip: "j2s6s200_end_effector",
        locked: &[],
        active: [
            "j2s6s200_joint_1",
            "j2s6s200_joint_2",
            "j2s6s200_joint_3",
            "j2s6s200_joint_4",
            "j2s6s200_joint_5",
            "j2s6s200_joint_6",
        ],
    },
];

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn poses_close(a: &IsometryMatrix3<f64>, b: &IsometryMatrix3<f64>, tolerance: f64) -> bool {
    (a.to_homogeneous() - b.to_homogeneous()).abs().max() <= tolerance
}

/// Differences of the same numbers through two roundings: the URDF's rpy
/// turned into a quaternion here and by the script's matrices there.
const SAME: f64 = 1e-12;

#[test]
fn the_example_urdfs_fold_into_the_engines_fixture_chains() {
    for &Example {
        fixture,
        file,
        base,
        tip,
        locked,
        active,
    } in ARMS
    {
        let text = std::fs::read_to_string(root().join("examples/urdf").join(file))
            .unwrap_or_else(|e| panic!("examples/urdf/{file}: {e}"));
        let urdf =
            Urdf::parse(&text, &UrdfLimits::DEFAULT).unwrap_or_else(|p| panic!("{file}: {p:?}"));
        let locked: Vec<(String, f64)> =
            locked.iter().map(|(n, v)| ((*n).to_owned(), *v)).collect();
        let arm = urdf
            .arm(&ArmRequest {
                base_link: Some(base),
                tip_link: tip,
                locked: &locked,
                world_from_base: Isometry3::identity(),
                tip_from_tool: Isometry3::identity(),
            })
            .unwrap_or_else(|p| panic!("{file}: {p:?}"));
        assert_eq!(arm.joints, active, "{file}");
        let expected =
            Chain::new(&crate::spatial::fixtures::by_name(fixture)).expect("a valid fixture");
        for (k, (got, want)) in arm.chain.joints().iter().zip(expected.joints()).enumerate() {
            assert!(
                poses_close(&got.prev_from_joint, &want.prev_from_joint, SAME),
                "{file} joint {k}: {} against {}",
                got.prev_from_joint,
                want.prev_from_joint
            );
            assert!(
                (got.axis.into_inner() - want.axis.into_inner()).norm() <= SAME,
                "{file} joint {k} axis"
            );
            assert_eq!(got.motion, want.motion, "{file} joint {k}");
            assert_eq!(
                (got.velocity_limit, got.torque_limit, got.chain_index),
                (want.velocity_limit, want.torque_limit, want.chain_index),
                "{file} joint {k}"
            );
        }
        for (k, (got, want)) in arm.chain.bodies().iter().zip(expected.bodies()).enumerate() {
            let scale = want.about_com().abs().max().max(1.0);
            assert!(
                (got.mass() - want.mass()).abs() <= SAME * want.mass().max(1.0),
                "{file} body {k} mass"
            );
            assert!(
                (got.com() - want.com()).norm() <= SAME,
                "{file} body {k} com"
            );
            assert!(
                (got.about_com() - want.about_com()).abs().max() <= SAME * scale,
                "{file} body {k}: {} against {}",
                got.about_com(),
                want.about_com()
            );
        }
        assert!(
            poses_close(arm.chain.last_from_tool(), expected.last_from_tool(), SAME),
            "{file} tool"
        );
        // And so the same forward kinematics anywhere.
        for q in [
            [0.0; 6],
            [0.3, -0.7, 1.1, 0.2, -0.4, 2.0],
            [-2.5, 1.0, -0.1, 0.45, 1.3, -1.7],
        ] {
            let q = Joints::from(q);
            assert!(
                poses_close(
                    &world_from_tool(&arm.chain, &q),
                    &world_from_tool(&expected, &q),
                    1e-12
                ),
                "{file} at {q}"
            );
        }
    }
}

/// Every `*.urdf` below `dir`.
fn urdfs(dir: &Path, found: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            urdfs(&path, found);
        } else if path.extension().is_some_and(|e| e == "urdf") {
            found.push(path);
        }
    }
}

#[test]
fn every_urdf_of_example_robot_data_is_read() {
    let Ok(dir) = std::env::var("GRASPMAP_EXAMPLE_ROBOT_DATA") else {
        assert!(
            !std::env::var("CI").is_ok_and(|ci| ci == "true"),
            "GRASPMAP_EXAMPLE_ROBOT_DATA is not set, and CI=true requires this test to run \
             (scripts/urdf-check.sh sets it)"
        );
        eprintln!("GRASPMAP_EXAMPLE_ROBOT_DATA is not set: example-robot-data's URDFs not read");
        return;
    };
    let mut files = Vec::new();
    urdfs(Path::new(&dir), &mut files);
    files.sort();
    assert!(files.len() > 50, "only {} URDFs under {dir}", files.len());
    // The files refused, each for what the rules say: an inertia tensor with
    // an eigenvalue below −1e-12 × its largest entry (icub's head is all
    // zeros but `ixz = 2.4e-35`: eigenvalues ±2.4e-35), or no link at all
    // (ur3.urdf is an empty xacro wrapper).
    const REFUSED: &[(&str, &str)] = &[
        ("icub.urdf", "not positive semidefinite"),
        ("icub_reduced.urdf", "not positive semidefinite"),
        ("romeo_laas_small.urdf", "not positive semidefinite"),
        ("tiago.urdf", "not positive semidefinite"),
        ("tiago_dual.urdf", "not positive semidefinite"),
        ("tiago_no_hand.urdf", "not positive semidefinite"),
        ("ur3.urdf", "has no <link>"),
    ];
    let mut unexpected = Vec::new();
    for file in &files {
        let text = std::fs::read_to_string(file).expect("readable");
        let name = file
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or_default();
        let expected = REFUSED
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, why)| *why);
        match (Urdf::parse(&text, &UrdfLimits::DEFAULT), expected) {
            (Ok(_), None) => {}
            (Err(problems), Some(why)) if problems.iter().all(|p| p.detail.contains(why)) => {}
            (Ok(_), Some(why)) => {
                unexpected.push(format!("{}: read, expected {why:?}", file.display()))
            }
            (Err(problems), _) => unexpected.push(format!("{}: {problems:?}", file.display())),
        }
    }
    assert!(
        unexpected.is_empty(),
        "of {} files:\n{}",
        files.len(),
        unexpected.join("\n")
    );
}
