//! A spatial arm: its URDF (bounded in size, read and checked by
//! `service::urdf`), its base pose and tool frame, its locked joints, and
//! its branch labels. Lengths m, angles rad.

use std::collections::HashSet;

use nalgebra::{Isometry3, Translation3, UnitQuaternion};

use super::super::validate::{id_text, Report};
use super::super::wire::WireArm;
use super::super::Limits;
use super::wire::{WireLocked, WirePose};
use super::SpatialArm;
use crate::service::urdf::{ArmField, ArmRequest, Urdf};

/// The label of every solution when `branch_signs` is empty.
pub const ALL: &str = "all";

/// The arm at `pointer` (`…/manipulators/i`).
pub(super) fn arm(
    report: &mut Report,
    wire: &WireArm,
    pointer: &str,
    limits: &Limits,
) -> Option<SpatialArm> {
    let name = id_text(report, &format!("{pointer}/name"), &wire.name);
    let urdf_pointer = format!("{pointer}/urdf");
    if wire.urdf_file.is_some() {
        report.push(
            &format!("{pointer}/urdf_file"),
            "is read by the command line only (relative to the scenario file); over HTTP give \
             the URDF's text in `urdf`",
        );
    }
    let text = match &wire.urdf {
        Some(text) => Some(text.as_str()),
        None if wire.urdf_file.is_some() => None,
        None => report.required(&urdf_pointer),
    };
    let tip_pointer = format!("{pointer}/tip_link");
    let tip = match &wire.tip_link {
        Some(tip) => Some(tip.as_str()),
        None => report.required(&tip_pointer),
    };
    let world_from_base = pose(
        report,
        wire.base_pose.as_ref(),
        &format!("{pointer}/base_pose"),
    );
    let tip_from_tool = pose(report, wire.tool.as_ref(), &format!("{pointer}/tool"));
    let locked = locked(
        report,
        wire.locked_joints.as_ref(),
        &format!("{pointer}/locked_joints"),
    );
    let signs = wire.branch_signs.as_deref().unwrap_or_default();
    let signs_ok = distinct_signs(report, signs, &format!("{pointer}/branch_signs"));
    let branches = branches(report, wire.branches.as_deref(), signs.len(), pointer);
    let urdf = text.and_then(|text| read(report, text, &urdf_pointer, limits));
    let (urdf, tip, world_from_base, tip_from_tool, locked) =
        (urdf?, tip?, world_from_base?, tip_from_tool?, locked?);
    let request = ArmRequest {
        base_link: wire.base_link.as_deref(),
        tip_link: tip,
        locked: &locked,
        world_from_base,
        tip_from_tool,
    };
    let arm = match urdf.arm(&request) {
        Ok(arm) => arm,
        Err(problems) => {
            for problem in problems {
                let field = match problem.field {
                    ArmField::Urdf => "urdf",
                    ArmField::BaseLink => "base_link",
                    ArmField::TipLink => "tip_link",
                    ArmField::LockedJoints => "locked_joints",
                };
                report.push(&format!("{pointer}/{field}"), problem.detail);
            }
            return None;
        }
    };
    let branch_signs = signs_ok.and_then(|()| {
        active_signs(
            report,
            signs,
            &arm.joints,
            &format!("{pointer}/branch_signs"),
        )
    });
    Some(SpatialArm {
        name: name?,
        base_in_world: world_from_base.translation.vector,
        chain: arm.chain,
        joints: arm.joints,
        branch_signs: branch_signs?,
        branches: branches?,
    })
}

/// The URDF text at `pointer`, bounded and read.
fn read(report: &mut Report, text: &str, pointer: &str, limits: &Limits) -> Option<Urdf> {
    if text.len() > limits.urdf.max_bytes {
        report.push(
            pointer,
            format!(
                "is {} bytes of URDF; the service's limit is {} bytes per manipulator",
                text.len(),
                limits.urdf.max_bytes
            ),
        );
        return None;
    }
    match Urdf::parse(text, &limits.urdf) {
        Ok(urdf) => Some(urdf),
        Err(problems) => {
            for problem in problems {
                report.push(pointer, problem.to_string());
            }
            None
        }
    }
}

/// A pose at `pointer`: `xyz`, then `rpy` with `R = Rz(yaw) Ry(pitch)
/// Rx(roll)`; the identity when absent.
fn pose(report: &mut Report, wire: Option<&WirePose>, pointer: &str) -> Option<Isometry3<f64>> {
    let Some(wire) = wire else {
        return Some(Isometry3::identity());
    };
    let xyz = triple(report, wire.xyz.map(|t| t.0), &format!("{pointer}/xyz"));
    let rpy = triple(report, wire.rpy.map(|t| t.0), &format!("{pointer}/rpy"));
    let (xyz, rpy) = (xyz?, rpy?);
    Some(Isometry3::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    ))
}

/// Three numbers at `pointer`, zero when absent.
pub(super) fn triple(
    report: &mut Report,
    wire: Option<[f64; 3]>,
    pointer: &str,
) -> Option<[f64; 3]> {
    let Some(values) = wire else {
        return Some([0.0; 3]);
    };
    let checked: Vec<Option<f64>> = values
        .iter()
        .enumerate()
        .map(|(k, &v)| report.number(&format!("{pointer}/{k}"), v))
        .collect();
    Some([checked[0]?, checked[1]?, checked[2]?])
}

/// The locked joints' values, each a number (at `{pointer}/{name}`).
fn locked(
    report: &mut Report,
    wire: Option<&WireLocked>,
    pointer: &str,
) -> Option<Vec<(String, f64)>> {
    let Some(WireLocked(entries)) = wire else {
        return Some(Vec::new());
    };
    let checked: Vec<Option<(String, f64)>> = entries
        .iter()
        .map(|(name, value)| {
            let at = format!("{pointer}/{}", name.replace('~', "~0").replace('/', "~1"));
            report.number(&at, *value).map(|v| (name.clone(), v))
        })
        .collect();
    checked.into_iter().collect()
}

/// `Some(())` when no joint is named twice in `branch_signs`.
fn distinct_signs(report: &mut Report, signs: &[String], pointer: &str) -> Option<()> {
    let mut seen = HashSet::new();
    let mut ok = true;
    for (k, name) in signs.iter().enumerate() {
        if !seen.insert(name.as_str()) {
            report.push(
                &format!("{pointer}/{k}"),
                format!("repeats the joint {name:?}; each joint may be listed once"),
            );
            ok = false;
        }
    }
    ok.then_some(())
}

/// The active joints `branch_signs` names, as indices into `joints`.
fn active_signs(
    report: &mut Report,
    signs: &[String],
    joints: &[String],
    pointer: &str,
) -> Option<Vec<usize>> {
    let found: Vec<Option<usize>> = signs
        .iter()
        .enumerate()
        .map(|(k, name)| {
            let index = joints.iter().position(|j| j == name);
            if index.is_none() {
                report.push(
                    &format!("{pointer}/{k}"),
                    format!(
                        "names no active joint of this arm: {name:?} is not among {}",
                        joints
                            .iter()
                            .map(|j| format!("{j:?}"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                );
            }
            index
        })
        .collect();
    found.into_iter().collect()
}

/// The requested branch labels, in code-point order: each `+`/`-` per
/// `branch_signs` entry (or `"all"` without any), each once.
fn branches(
    report: &mut Report,
    wire: Option<&[String]>,
    signs: usize,
    arm_pointer: &str,
) -> Option<Option<Vec<String>>> {
    let Some(listed) = wire else {
        return Some(None);
    };
    let pointer = format!("{arm_pointer}/branches");
    if listed.is_empty() {
        report.push(&pointer, "must list at least one branch label");
        return None;
    }
    let expected = if signs == 0 {
        format!("\"{ALL}\" (branch_signs is empty)")
    } else {
        format!(
            "{signs} of `+` and `-`, one per branch_signs entry, such as {:?}",
            "+".repeat(signs)
        )
    };
    let mut ok = true;
    let mut seen = HashSet::new();
    for (k, label) in listed.iter().enumerate() {
        let well_formed = if signs == 0 {
            label == ALL
        } else {
            label.chars().count() == signs && label.chars().all(|c| c == '+' || c == '-')
        };
        if !well_formed {
            report.push(
                &format!("{pointer}/{k}"),
                format!("must be {expected} (got {label:?})"),
            );
            ok = false;
        } else if !seen.insert(label.as_str()) {
            report.push(
                &format!("{pointer}/{k}"),
                format!("repeats {label:?}; each branch may be listed once"),
            );
            ok = false;
        }
    }
    let mut sorted = listed.to_vec();
    sorted.sort();
    ok.then_some(Some(sorted))
}
