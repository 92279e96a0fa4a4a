//! One arm from a URDF tree: the chain of joints from `base_link` down to
//! `tip_link`, its active and locked joints, the joints held off the chain,
//! the bodies that ride on each chain link, and the engine's checked chain.
//!
//! The rules (units: m, rad, kg):
//! - `base_link` (default: the root) and `tip_link` name links, and
//!   `tip_link` lies strictly below `base_link`;
//! - chain joints are revolute, continuous, prismatic or fixed, without
//!   `<mimic>` (floating and planar joints and mimic joints are refused on
//!   the chain, wherever else they are);
//! - `locked_joints` names revolute, continuous or prismatic joints, each at
//!   a value within its limits (continuous joints have none);
//! - exactly six chain joints are movable and not locked (the active joints);
//! - a movable joint off the chain below `base_link` is held at its locked
//!   value, else (a `<mimic>`) at `multiplier · master + offset` of its
//!   master's held value (a master that is active is refused: lock the
//!   mimic joint; a master the URDF lacks is refused here, where it
//!   matters), else at 0, which must lie within its limits;
//! - each link below `base_link` rides on the chain link it hangs from.
//!
//! Every walk (up from the tip, down from the base, along mimic masters) is
//! linear in the number of links and joints.

use std::collections::HashMap;

use nalgebra::{Isometry3, Translation3, UnitQuaternion};

use graspmap_engine::spatial::chain::{
    AttachedBody, Chain, ChainError, ChainSpec, JointKind, JointLimits, JointSpec,
};
use graspmap_engine::spatial::inertia::Inertia;

use super::read::{Joint, Kind};
use super::tree::{listed, Urdf};
use graspmap_engine::spatial::chain::ACTIVE_JOINTS;

/// What the scenario asks of one arm's URDF.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmRequest<'a> {
    /// The link the arm is mounted by; `None`: the URDF's root.
    pub base_link: Option<&'a str>,
    /// The last link of the chain.
    pub tip_link: &'a str,
    /// Joints held at a value (rad or m) for the whole task, as listed.
    pub locked: &'a [(String, f64)],
    /// `base_link` in the world.
    pub world_from_base: Isometry3<f64>,
    /// The tool frame (welded to the object) in `tip_link`'s frame.
    pub tip_from_tool: Isometry3<f64>,
}

/// Which field of the arm a problem is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ArmField {
    Urdf,
    BaseLink,
    TipLink,
    LockedJoints,
}

/// One problem with an arm: the field and what is wrong (with the URDF
/// line where there is one).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ArmProblem {
    pub field: ArmField,
    pub detail: String,
}

/// An arm ready for the engine.
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfArm {
    /// The checked, folded chain.
    pub chain: Chain,
    /// The active joints' names, in chain order (the engine's joint order).
    pub joints: Vec<String>,
}

/// The problems found so far.
#[derive(Default)]
struct Problems(Vec<ArmProblem>);

impl Problems {
    fn push(&mut self, field: ArmField, detail: String) {
        self.0.push(ArmProblem { field, detail });
    }
}

impl Urdf {
    /// The arm `request` describes, or every problem with it.
    pub fn arm(&self, request: &ArmRequest) -> Result<UrdfArm, Vec<ArmProblem>> {
        let mut problems = Problems::default();
        let link = |name: &str, field: ArmField, problems: &mut Problems| {
            let found = self.link_by_name.get(name).copied();
            if found.is_none() {
                problems.push(
                    field,
                    format!(
                        "names no link of the URDF: {name:?} is not among {}",
                        listed(self.links())
                    ),
                );
            }
            found
        };
        let base = match request.base_link {
            Some(name) => link(name, ArmField::BaseLink, &mut problems),
            None => Some(self.root),
        };
        let tip = link(request.tip_link, ArmField::TipLink, &mut problems);
        let locked = self.locked(request.locked, &mut problems);
        let (Some(base), Some(tip)) = (base, tip) else {
            return Err(problems.0);
        };
        let Some(path) = self.path(base, tip, &mut problems) else {
            return Err(problems.0);
        };
        for &j in &path {
            let joint = &self.joints[j];
            let refused = match (joint.kind, &joint.mimic) {
                (Kind::Floating | Kind::Planar, _) => {
                    Some(format!("a {} joint", joint.kind.as_str()))
                }
                (_, Some(_)) => Some("a <mimic> joint".to_owned()),
                _ => None,
            };
            if let Some(what) = refused {
                problems.push(
                    ArmField::Urdf,
                    format!(
                        "line {}: joint {:?} on the chain from {:?} to {:?} is {what}; chain \
                         joints are revolute, continuous, prismatic or fixed, without <mimic>",
                        joint.line, joint.name, self.links[base].name, self.links[tip].name
                    ),
                );
            }
        }
        let movable: Vec<usize> = path
            .iter()
            .copied()
            .filter(|&j| self.joints[j].kind.is_one_axis())
            .collect();
        let active: Vec<usize> = movable
            .iter()
            .copied()
            .filter(|j| !locked.contains_key(j))
            .collect();
        if active.len() != ACTIVE_JOINTS {
            problems.push(
                ArmField::LockedJoints,
                self.active_count(&movable, &active, base, tip),
            );
        }
        if !problems.0.is_empty() {
            return Err(problems.0);
        }
        let spec = self.spec(request, base, &path, &locked, &mut problems);
        let Some(spec) = spec.filter(|_| problems.0.is_empty()) else {
            return Err(problems.0);
        };
        match Chain::new(&spec) {
            Ok(chain) => Ok(UrdfArm {
                chain,
                joints: active
                    .iter()
                    .map(|&j| self.joints[j].name.clone())
                    .collect(),
            }),
            Err(error) => Err(vec![self.chain_error(error, &path)]),
        }
    }

    /// The locked joints by index, each checked.
    fn locked(&self, listed: &[(String, f64)], problems: &mut Problems) -> HashMap<usize, f64> {
        let mut locked = HashMap::with_capacity(listed.len());
        for (name, value) in listed {
            let Some(&j) = self.joint_by_name.get(name) else {
                problems.push(
                    ArmField::LockedJoints,
                    format!("{name:?} names no joint of the URDF"),
                );
                continue;
            };
            let joint = &self.joints[j];
            if !joint.kind.is_one_axis() {
                problems.push(
                    ArmField::LockedJoints,
                    format!(
                        "{name:?} (line {}) is a {} joint; only revolute, continuous and \
                         prismatic joints can be locked",
                        joint.line,
                        joint.kind.as_str()
                    ),
                );
                continue;
            }
            if joint.kind.is_bounded() && !(joint.lower..=joint.upper).contains(value) {
                problems.push(
                    ArmField::LockedJoints,
                    format!(
                        "locks {name:?} at {value}, outside its limits [{}, {}] (line {})",
                        joint.lower, joint.upper, joint.line
                    ),
                );
                continue;
            }
            locked.insert(j, *value);
        }
        locked
    }

    /// The joints from `base` down to `tip`, in chain order.
    fn path(&self, base: usize, tip: usize, problems: &mut Problems) -> Option<Vec<usize>> {
        let (base_name, tip_name) = (&self.links[base].name, &self.links[tip].name);
        if base == tip {
            problems.push(
                ArmField::TipLink,
                format!("is base_link {base_name:?} itself; tip_link must lie below base_link"),
            );
            return None;
        }
        let mut path = Vec::new();
        let mut at = tip;
        while at != base {
            let Some(j) = self.parent[at] else {
                problems.push(
                    ArmField::TipLink,
                    format!(
                        "{tip_name:?} does not descend from base_link {base_name:?}; tip_link \
                         must lie below base_link"
                    ),
                );
                return None;
            };
            path.push(j);
            at = self.ends[j].0;
        }
        path.reverse();
        Some(path)
    }

    /// The 422's detail for a chain without six active joints.
    fn active_count(&self, movable: &[usize], active: &[usize], base: usize, tip: usize) -> String {
        let names = |js: &[usize]| listed(js.iter().map(|&j| self.joints[j].name.as_str()));
        let locked = movable.len() - active.len();
        let mut text = format!(
            "the chain from {:?} to {:?} has {} movable joints",
            self.links[base].name,
            self.links[tip].name,
            movable.len()
        );
        if !movable.is_empty() {
            text.push_str(&format!(" ({})", names(movable)));
        }
        text.push_str(&format!(
            ", {locked} of them locked, so {} active; exactly {ACTIVE_JOINTS} must be active",
            active.len()
        ));
        if active.len() > ACTIVE_JOINTS {
            text.push_str(&format!(
                ": lock {} more in locked_joints",
                active.len() - ACTIVE_JOINTS
            ));
        } else {
            text.push_str(": unlock joints in locked_joints or choose other base and tip links");
        }
        text
    }

    /// The engine's spec: the chain's joints, the chain links' bodies and
    /// the bodies riding on them.
    fn spec(
        &self,
        request: &ArmRequest,
        base: usize,
        path: &[usize],
        locked: &HashMap<usize, f64>,
        problems: &mut Problems,
    ) -> Option<ChainSpec> {
        // Per link below base: the chain link it rides on (0 for base, i + 1
        // for the child of path[i]) and its frame in that link's frame.
        let mut on_chain = vec![false; self.joints.len()];
        let mut anchor: Vec<Option<(usize, Isometry3<f64>)>> = vec![None; self.links.len()];
        anchor[base] = Some((0, Isometry3::identity()));
        for (i, &j) in path.iter().enumerate() {
            on_chain[j] = true;
            anchor[self.ends[j].1] = Some((i + 1, Isometry3::identity()));
        }
        let active =
            |j: usize| on_chain[j] && self.joints[j].kind.is_one_axis() && !locked.contains_key(&j);
        let mut held = Held::new(self.joints.len());
        let mut order = Vec::new();
        let mut stack = vec![base];
        let mut ok = true;
        while let Some(l) = stack.pop() {
            order.push(l);
            // Every link is placed before it is pushed (chain links above).
            let Some((k, frame)) = anchor[l] else {
                continue;
            };
            for &j in &self.children[l] {
                let child = self.ends[j].1;
                if !on_chain[j] {
                    let value = match held.value(self, j, locked, &active, problems) {
                        Some(v) => v,
                        None => {
                            ok = false;
                            0.0
                        }
                    };
                    anchor[child] = Some((k, frame * self.joint_motion(&self.joints[j], value)));
                }
                stack.push(child);
            }
        }
        if !ok {
            return None;
        }
        let links = std::iter::once(base)
            .chain(path.iter().map(|&j| self.ends[j].1))
            .map(|l| self.links[l].body.unwrap_or_else(Inertia::zero))
            .collect();
        let chain_links: Vec<bool> = {
            let mut v = vec![false; self.links.len()];
            v[base] = true;
            for &j in path {
                v[self.ends[j].1] = true;
            }
            v
        };
        let attached = order
            .iter()
            .filter(|&&l| !chain_links[l])
            .filter_map(|&l| {
                let body = self.links[l].body?;
                let (link, link_from_body) = anchor[l]?;
                Some(AttachedBody {
                    link,
                    link_from_body,
                    inertia: body,
                })
            })
            .collect();
        let joints = path
            .iter()
            .map(|&j| {
                let joint = &self.joints[j];
                JointSpec {
                    kind: match joint.kind {
                        Kind::Revolute => JointKind::Revolute,
                        Kind::Continuous => JointKind::Continuous,
                        Kind::Prismatic => JointKind::Prismatic,
                        // Floating and planar joints were refused on the chain.
                        Kind::Fixed | Kind::Floating | Kind::Planar => JointKind::Fixed,
                    },
                    parent_from_joint: joint.parent_from_joint,
                    axis: joint.axis,
                    limits: JointLimits {
                        lower: joint.lower,
                        upper: joint.upper,
                        velocity: joint.velocity,
                        effort: joint.effort,
                    },
                    locked: locked.get(&j).copied(),
                }
            })
            .collect();
        Some(ChainSpec {
            world_from_base: request.world_from_base,
            joints,
            links,
            attached,
            tip_from_tool: request.tip_from_tool,
        })
    }

    /// The child link's frame in the parent link's frame, the joint at `q`.
    fn joint_motion(&self, joint: &Joint, q: f64) -> Isometry3<f64> {
        let turn = match joint.kind {
            Kind::Revolute | Kind::Continuous => Isometry3::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_scaled_axis(joint.axis * q),
            ),
            Kind::Prismatic => Isometry3::from_parts(
                Translation3::from(joint.axis * q),
                UnitQuaternion::identity(),
            ),
            // Held at their origin.
            Kind::Fixed | Kind::Floating | Kind::Planar => Isometry3::identity(),
        };
        joint.parent_from_joint * turn
    }

    /// A chain the engine refused, which the checks above should have
    /// caught: the engine's words, with the joint's name.
    fn chain_error(&self, error: ChainError, path: &[usize]) -> ArmProblem {
        let joint = |i: usize| {
            path.get(i).map_or_else(String::new, |&j| {
                format!(" (joint {:?})", self.joints[j].name)
            })
        };
        let (field, named) = match error {
            ChainError::ActiveJoints { .. } | ChainError::LockedFixed { .. } => {
                (ArmField::LockedJoints, String::new())
            }
            ChainError::LockedOutsideLimits { joint: i } => (ArmField::LockedJoints, joint(i)),
            ChainError::NotFinite { joint: i }
            | ChainError::ZeroAxis { joint: i }
            | ChainError::Limits { joint: i }
            | ChainError::ActuatorLimit { joint: i } => (ArmField::Urdf, joint(i)),
            ChainError::LinkCount { .. }
            | ChainError::AttachedLink { .. }
            | ChainError::AttachedPose { .. }
            | ChainError::Pose => (ArmField::Urdf, String::new()),
        };
        ArmProblem {
            field,
            detail: format!("the chain is refused: {error}{named}"),
        }
    }
}

/// The held values of joints off the chain, each found once.
struct Held {
    /// Per joint: not yet found, being found (on the current mimic path), or found.
    state: Vec<State>,
}

#[derive(Clone, Copy, PartialEq)]
enum State {
    Unknown,
    Visiting,
    Known(Option<f64>),
}

impl Held {
    fn new(joints: usize) -> Self {
        Self {
            state: vec![State::Unknown; joints],
        }
    }

    /// The value joint `j` (off the chain) is held at, or `None` after
    /// reporting why it cannot be held. Follows mimic masters iteratively
    /// (a long mimic chain cannot exhaust the stack), each joint once.
    fn value(
        &mut self,
        urdf: &Urdf,
        j: usize,
        locked: &HashMap<usize, f64>,
        active: &dyn Fn(usize) -> bool,
        problems: &mut Problems,
    ) -> Option<f64> {
        // Walk to the first joint whose value is known without its master.
        let mut path = vec![j];
        let mut at = j;
        let root_value = loop {
            match self.state[at] {
                State::Known(v) => break v,
                State::Visiting => {
                    let cycle: Vec<&str> =
                        path.iter().map(|&k| urdf.joints[k].name.as_str()).collect();
                    problems.push(
                        ArmField::Urdf,
                        format!(
                            "line {}: the <mimic> joints {} follow each other in a cycle",
                            urdf.joints[at].line,
                            listed(cycle.into_iter())
                        ),
                    );
                    break None;
                }
                State::Unknown => {}
            }
            self.state[at] = State::Visiting;
            let joint = &urdf.joints[at];
            if let Some(&v) = locked.get(&at) {
                break Some(v);
            }
            // Only a master can be active (`j` is off the chain).
            if let (true, Some(&follower)) = (
                active(at),
                path.len().checked_sub(2).and_then(|i| path.get(i)),
            ) {
                let follower = &urdf.joints[follower];
                problems.push(
                    ArmField::LockedJoints,
                    format!(
                        "joint {:?} (line {}) mimics {:?}, an active joint of the chain; lock {:?} \
                         in locked_joints",
                        follower.name, follower.line, joint.name, follower.name
                    ),
                );
                break None;
            }
            match (urdf.master[at], joint.kind.is_one_axis()) {
                (Some(master), true) => {
                    path.push(master);
                    at = master;
                }
                (None, true) if joint.mimic.is_some() => {
                    let master = joint.mimic.as_ref().map_or("", |m| m.master.as_str());
                    problems.push(
                        ArmField::Urdf,
                        format!(
                            "line {}: joint {:?} rides on the arm and mimics {master:?}, which \
                             is not a joint of the URDF",
                            joint.line, joint.name
                        ),
                    );
                    break None;
                }
                (_, one_axis) => {
                    if one_axis
                        && joint.kind.is_bounded()
                        && !(joint.lower..=joint.upper).contains(&0.0)
                    {
                        problems.push(
                            ArmField::LockedJoints,
                            format!(
                                "joint {:?} (line {}) is off the chain and held at 0, outside its \
                                 limits [{}, {}]; lock it in locked_joints at a value within them",
                                joint.name, joint.line, joint.lower, joint.upper
                            ),
                        );
                        break None;
                    }
                    break Some(0.0);
                }
            }
        };
        // Unwind: each follower from its master's value.
        let mut value = root_value;
        let last = path.len() - 1;
        self.state[path[last]] = State::Known(value);
        for &k in path[..last].iter().rev() {
            value = value.and_then(|v| {
                let m = urdf.joints[k].mimic.as_ref()?;
                Some(m.multiplier * v + m.offset)
            });
            self.state[k] = State::Known(value);
        }
        value
    }
}
