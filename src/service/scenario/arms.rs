//! The manipulators' rules: how many, their names, their links (with their
//! joints' actuator limits) and joint limits (the list is in `validate.rs`).
//! Lengths m, masses kg, inertias kg·m², angles rad, rates rad/s, torques
//! N·m, in the world frame.

use std::collections::HashMap;

use super::validate::{id_text, show, Report, MAX_NAME_CHARS};
use super::wire::{Pair, WireArm, WireLink};
use super::Limits;
use graspmap_engine::model::{Arm, ArmSpec, JointLimit, Link, LinkSpec, RRR_LINKS};

/// The planar manipulators: their number, their names, and each arm.
pub(super) fn arms(
    report: &mut Report,
    manipulators: &[WireArm],
    base: &str,
    limits: &Limits,
) -> Option<Vec<Arm>> {
    each(report, manipulators, base, limits, arm)
}

/// The manipulators' number and names, and each one built by `build` from
/// its wire form at its pointer (`…/manipulators/i`).
pub(super) fn each<T>(
    report: &mut Report,
    manipulators: &[WireArm],
    base: &str,
    limits: &Limits,
    mut build: impl FnMut(&mut Report, &WireArm, &str) -> Option<T>,
) -> Option<Vec<T>> {
    let pointer = format!("{base}/manipulators");
    if manipulators.is_empty() {
        report.push(&pointer, "must list at least one manipulator");
        return None;
    }
    let mut count_ok = true;
    if manipulators.len() > limits.max_arms {
        report.push(
            &pointer,
            format!(
                "must list at most {} manipulators, the service's limit (got {})",
                limits.max_arms,
                manipulators.len()
            ),
        );
        count_ok = false;
    }
    let mut first_with_name: HashMap<&str, usize> = HashMap::new();
    let mut arms = Vec::with_capacity(manipulators.len());
    for (i, wire) in manipulators.iter().enumerate() {
        let arm_pointer = format!("{pointer}/{i}");
        arms.push(build(report, wire, &arm_pointer));
        if wire.name.is_empty() || wire.name.chars().count() > MAX_NAME_CHARS {
            continue;
        }
        if let Some(first) = first_with_name.get(wire.name.as_str()) {
            report.push(
                &format!("{arm_pointer}/name"),
                format!(
                    "repeats the name {:?} of {pointer}/{first}; manipulator names must be unique",
                    wire.name
                ),
            );
            arms[i] = None;
        } else {
            first_with_name.insert(&wire.name, i);
        }
    }
    let arms: Option<Vec<T>> = arms.into_iter().collect();
    arms.filter(|_| count_ok)
}

/// One arm, at `pointer` (`…/manipulators/i`).
fn arm(report: &mut Report, wire: &WireArm, pointer: &str) -> Option<Arm> {
    let name = id_text(report, &format!("{pointer}/name"), &wire.name);
    let base_pointer = format!("{pointer}/base");
    let base_in_world = match &wire.base {
        Some(base) => report.pair(&base_pointer, base),
        None => report.required(&base_pointer),
    };
    let grasp_angle = match wire.grasp_angle {
        Some(angle) => report.number(&format!("{pointer}/grasp_angle"), angle),
        None => Some(0.0),
    };
    let links_pointer = format!("{pointer}/links");
    let links_wire: &[WireLink] = match &wire.links {
        Some(links) => links,
        None => report.required(&links_pointer).unwrap_or_default(),
    };
    let count_ok = links_wire.len() == RRR_LINKS;
    if !count_ok && wire.links.is_some() {
        report.push(
            &links_pointer,
            format!(
                "graspmap solves inverse kinematics in closed form for three links (RRR); \
                 this arm has {}",
                links_wire.len()
            ),
        );
    }
    let links: Vec<Option<Link>> = links_wire
        .iter()
        .enumerate()
        .map(|(j, link_wire)| link(report, link_wire, &format!("{links_pointer}/{j}")))
        .collect();
    let links: Option<Vec<Link>> = links.into_iter().collect();
    let joint_limits = match &wire.joint_limits {
        None => Some(None),
        Some(pairs) => joint_limits(report, pairs, links_wire.len(), pointer).map(Some),
    };
    let spec = ArmSpec {
        name: name?,
        base_in_world: base_in_world?,
        grasp_angle: grasp_angle?,
        links: links.filter(|_| count_ok)?,
        joint_limits: joint_limits?,
    };
    report.built(pointer, Arm::new(spec))
}

/// One link, at `pointer` (`…/links/j`).
fn link(report: &mut Report, wire: &WireLink, pointer: &str) -> Option<Link> {
    let length = report.positive(&format!("{pointer}/length"), wire.length);
    let mass = report.positive(&format!("{pointer}/mass"), wire.mass);
    let com = report.number(&format!("{pointer}/com"), wire.com);
    let inertia = report.non_negative(&format!("{pointer}/inertia"), wire.inertia);
    let mut actuator = |field: &str, limit: Option<f64>| match limit {
        None => Some(None),
        Some(value) => report
            .greater_than_zero(&format!("{pointer}/{field}"), value)
            .map(Some),
    };
    let velocity_limit = actuator("velocity_limit", wire.velocity_limit);
    let torque_limit = actuator("torque_limit", wire.torque_limit);
    let spec = LinkSpec {
        length: length?,
        mass: mass?,
        com: com?,
        inertia: inertia?,
        velocity_limit: velocity_limit?,
        torque_limit: torque_limit?,
    };
    report.built(pointer, Link::new(spec))
}

/// An arm's joint limits, one `[min, max]` per link.
fn joint_limits(
    report: &mut Report,
    pairs: &[Pair],
    links: usize,
    arm_pointer: &str,
) -> Option<Vec<JointLimit>> {
    let pointer = format!("{arm_pointer}/joint_limits");
    let count_ok = pairs.len() == links;
    if !count_ok {
        report.push(
            &pointer,
            format!(
                "must give one [min, max] pair per link, {links} for this arm (got {})",
                pairs.len()
            ),
        );
    }
    let limits: Vec<Option<JointLimit>> = pairs
        .iter()
        .enumerate()
        .map(|(j, pair)| {
            let pair_pointer = format!("{pointer}/{j}");
            let range = report.pair(&pair_pointer, pair)?;
            if range.x > range.y {
                report.push(
                    &pair_pointer,
                    format!(
                        "min must not be greater than max (got [{}, {}])",
                        show(range.x),
                        show(range.y)
                    ),
                );
                return None;
            }
            report.built(&pair_pointer, JointLimit::new(range.x..=range.y))
        })
        .collect();
    let limits: Option<Vec<JointLimit>> = limits.into_iter().collect();
    limits.filter(|_| count_ok)
}
