//! The links and joints as one tree: unique names, every joint between two
//! links, every link the child of at most one joint, one root, no cycle.
//! Every check is one pass over the links or joints (hash maps by name).

use std::collections::HashMap;

use super::read::{self, Joint, Link};
use super::{Problem, UrdfLimits};

/// A URDF document read and checked as a tree of links. Links and joints
/// are numbered in file order.
#[derive(Debug, Clone, PartialEq)]
pub struct Urdf {
    pub(super) links: Vec<Link>,
    pub(super) joints: Vec<Joint>,
    pub(super) link_by_name: HashMap<String, usize>,
    pub(super) joint_by_name: HashMap<String, usize>,
    /// Per joint: its parent and child links.
    pub(super) ends: Vec<(usize, usize)>,
    /// Per joint with `<mimic>`: its master joint, if the URDF has it.
    pub(super) master: Vec<Option<usize>>,
    /// Per link: the joint it is the child of (`None` for the root).
    pub(super) parent: Vec<Option<usize>>,
    /// Per link: the joints it is the parent of, in file order.
    pub(super) children: Vec<Vec<usize>>,
    /// The root link.
    pub(super) root: usize,
}

/// How many names a message lists before it says "and N more".
const NAMES_SHOWN: usize = 8;

/// `"a", "b", … and N more`.
pub(super) fn listed<'a>(names: impl ExactSizeIterator<Item = &'a str>) -> String {
    let total = names.len();
    let mut text: Vec<String> = names.take(NAMES_SHOWN).map(|n| format!("{n:?}")).collect();
    if total > NAMES_SHOWN {
        text.push(format!("and {} more", total - NAMES_SHOWN));
    }
    text.join(", ")
}

/// Each name's index (its first definition); a repeated name is a problem
/// on the line of its second definition.
fn by_name<'a>(
    named: impl Iterator<Item = (&'a str, u32)>,
    what: &str,
    problems: &mut Vec<Problem>,
) -> HashMap<String, usize> {
    let mut index: HashMap<String, usize> = HashMap::new();
    let mut lines = Vec::new();
    for (i, (name, line)) in named.enumerate() {
        lines.push(line);
        if let Some(&first) = index.get(name) {
            problems.push(Problem::new(
                line,
                format!(
                    "{what} {name:?} is defined twice (first on line {}); {what} names must be \
                     unique",
                    lines[first]
                ),
            ));
        } else {
            index.insert(name.to_owned(), i);
        }
    }
    index
}

impl Urdf {
    /// Reads and checks `text` (whose size the caller has bounded by
    /// [`UrdfLimits::max_bytes`]), reporting every problem.
    pub fn parse(text: &str, limits: &UrdfLimits) -> Result<Self, Vec<Problem>> {
        let read::Elements { links, joints } = read::elements(text, limits)?;
        let mut problems = Vec::new();
        if links.is_empty() {
            return Err(vec![Problem::new(1, "has no <link>".to_owned())]);
        }
        let link_by_name = by_name(
            links.iter().map(|l| (l.name.as_str(), l.line)),
            "link",
            &mut problems,
        );
        let joint_by_name = by_name(
            joints.iter().map(|j| (j.name.as_str(), j.line)),
            "joint",
            &mut problems,
        );
        let mut parent: Vec<Option<usize>> = vec![None; links.len()];
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); links.len()];
        let mut ends = Vec::with_capacity(joints.len());
        let mut master = Vec::with_capacity(joints.len());
        for (j, joint) in joints.iter().enumerate() {
            let find = |role: &str, name: &str, problems: &mut Vec<Problem>| {
                let found = link_by_name.get(name).copied();
                if found.is_none() {
                    problems.push(Problem::new(
                        joint.line,
                        format!(
                            "joint {:?}: its {role} link {name:?} is not a link of the URDF",
                            joint.name
                        ),
                    ));
                }
                found
            };
            let p = find("parent", &joint.parent, &mut problems);
            let c = find("child", &joint.child, &mut problems);
            // A master that is not a joint matters only where the mimic
            // joint is held (`arm.rs` refuses it there).
            master.push(
                joint
                    .mimic
                    .as_ref()
                    .and_then(|m| joint_by_name.get(&m.master).copied()),
            );
            let (Some(p), Some(c)) = (p, c) else {
                ends.push((0, 0));
                continue;
            };
            ends.push((p, c));
            if p == c {
                problems.push(Problem::new(
                    joint.line,
                    format!(
                        "joint {:?} joins link {:?} to itself",
                        joint.name, joint.parent
                    ),
                ));
                continue;
            }
            if let Some(other) = parent[c] {
                problems.push(Problem::new(
                    joint.line,
                    format!(
                        "link {:?} is the child of joint {:?} (line {}) and of joint {:?}; a \
                         link has one parent joint",
                        joint.child, joints[other].name, joints[other].line, joint.name
                    ),
                ));
                continue;
            }
            parent[c] = Some(j);
            children[p].push(j);
        }
        if !problems.is_empty() {
            return Err(problems);
        }
        let roots: Vec<usize> = (0..links.len()).filter(|&l| parent[l].is_none()).collect();
        let root = match roots.as_slice() {
            [root] => *root,
            [] => {
                return Err(vec![Problem::new(
                    links[0].line,
                    "has no root link: every link is the child of a joint, so the joints form a \
                     cycle"
                        .to_owned(),
                )])
            }
            [_, second, ..] => {
                return Err(vec![Problem::new(
                    links[*second].line,
                    format!(
                        "has {} root links ({}); a URDF is one tree with one root",
                        roots.len(),
                        listed(roots.iter().map(|&l| links[l].name.as_str()))
                    ),
                )])
            }
        };
        // Every link reachable from the root, else the others form a cycle.
        let mut reached = vec![false; links.len()];
        let mut stack = vec![root];
        reached[root] = true;
        while let Some(l) = stack.pop() {
            for &j in &children[l] {
                let c = ends[j].1;
                if !reached[c] {
                    reached[c] = true;
                    stack.push(c);
                }
            }
        }
        if let Some(lost) = (0..links.len()).find(|&l| !reached[l]) {
            return Err(vec![Problem::new(
                links[lost].line,
                format!(
                    "link {:?} does not descend from the root link {:?}: its joints form a cycle",
                    links[lost].name, links[root].name
                ),
            )]);
        }
        Ok(Self {
            links,
            joints,
            link_by_name,
            joint_by_name,
            ends,
            master,
            parent,
            children,
            root,
        })
    }

    /// The root link's name (the default `base_link`).
    pub fn root(&self) -> &str {
        &self.links[self.root].name
    }

    /// The links' names, in file order.
    pub fn links(&self) -> impl ExactSizeIterator<Item = &str> {
        self.links.iter().map(|l| l.name.as_str())
    }
}
