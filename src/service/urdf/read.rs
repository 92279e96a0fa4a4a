//! URDF text to links and joints, each with the line it starts on.
//!
//! Read with `roxmltree` rather than the `urdf-rs` crate, for three things
//! a 422 needs and `urdf-rs` 0.10 does not give: the line of every refused
//! element; every problem at once rather than serde's first; and URDF's
//! defaults as they are written, where `urdf-rs` refuses a `<limit>` without
//! `velocity` (which means "no such limit"), takes a revolute joint without
//! `<limit>` as limited to `[0, 0]`, and reads `xyz="0 abc 1"` as two numbers
//! silently dropped into three (checked on example-robot-data's files and
//! small hand-written ones).
//!
//! What is read: the `<link>` and `<joint>` children of `<robot>`; in a link
//! its `<inertial>` (`<origin>`, `<mass value>`, `<inertia ixx … izz>`); in a
//! joint its `type`, `<origin xyz rpy>`, `<parent link>`, `<child link>`,
//! `<axis xyz>`, `<limit lower upper velocity effort>` and `<mimic joint
//! multiplier offset>`. Every other element, at any depth, is ignored
//! (visual, collision, transmission, `ros2_control`, gazebo, `<dynamics>`,
//! `<safety_controller>`, …), and so is any element with a namespace prefix
//! (`<xacro:…>`). Defaults: an absent `<origin>` (or attribute) is zero, an
//! absent `<axis>` is `(1, 0, 0)`, an absent `lower`/`upper` is 0, an absent
//! `velocity`/`effort` (or a value `<= 0`) is no limit, a `<mimic>` without
//! them has multiplier 1 and offset 0. A DTD is refused (no entity
//! expansion). Units: m, rad, kg, kg·m², rad/s (m/s), N·m (N).

use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};
use roxmltree::{Document, Node, ParsingOptions};

use graspmap_engine::spatial::inertia::{Inertia, InertiaProblem, INERTIA_EIGEN_TOLERANCE};

use super::{Problem, UrdfLimits};

/// The largest magnitude of a length, angle, mass or inertia entry in a
/// URDF (the scenario's own bound): beyond it products such as `m L² ω²`
/// approach overflow. Joint limits may be larger (`±1e16` is a common
/// "unbounded"); they need only be finite.
const MAX_MAGNITUDE: f64 = 1e6;

/// A joint's type as URDF names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Kind {
    Revolute,
    Continuous,
    Prismatic,
    Fixed,
    Floating,
    Planar,
}

impl Kind {
    fn parse(text: &str) -> Option<Self> {
        Some(match text {
            "revolute" => Kind::Revolute,
            "continuous" => Kind::Continuous,
            "prismatic" => Kind::Prismatic,
            "fixed" => Kind::Fixed,
            "floating" => Kind::Floating,
            "planar" => Kind::Planar,
            _ => return None,
        })
    }

    /// The name URDF gives it.
    pub(super) fn as_str(self) -> &'static str {
        match self {
            Kind::Revolute => "revolute",
            Kind::Continuous => "continuous",
            Kind::Prismatic => "prismatic",
            Kind::Fixed => "fixed",
            Kind::Floating => "floating",
            Kind::Planar => "planar",
        }
    }

    /// Whether the joint has position limits (`<limit>` required).
    pub(super) fn is_bounded(self) -> bool {
        matches!(self, Kind::Revolute | Kind::Prismatic)
    }

    /// Whether the joint has one value `q` (it can be active or locked).
    pub(super) fn is_one_axis(self) -> bool {
        matches!(self, Kind::Revolute | Kind::Continuous | Kind::Prismatic)
    }
}

/// A `<link>`.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Link {
    pub name: String,
    pub line: u32,
    /// Its body in the link's frame; `None` without `<inertial>`.
    pub body: Option<Inertia>,
}

/// A `<mimic>`: `q = multiplier · q_master + offset`.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Mimic {
    pub master: String,
    pub multiplier: f64,
    pub offset: f64,
}

/// A `<joint>`.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Joint {
    pub name: String,
    pub line: u32,
    pub kind: Kind,
    pub parent: String,
    pub child: String,
    /// The joint frame in the parent link's frame.
    pub parent_from_joint: Isometry3<f64>,
    /// The unit axis in the joint frame (`(1, 0, 0)` where it does not apply).
    pub axis: Vector3<f64>,
    /// Position limits (0 when absent or not applicable).
    pub lower: f64,
    pub upper: f64,
    /// rad/s (m/s) and N·m (N); `None` for no limit.
    pub velocity: Option<f64>,
    pub effort: Option<f64>,
    pub mimic: Option<Mimic>,
}

/// The links and joints of a document, in file order.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Elements {
    pub links: Vec<Link>,
    pub joints: Vec<Joint>,
}

/// Reads `text`, reporting every problem found (an XML error stops there).
pub(super) fn elements(text: &str, limits: &UrdfLimits) -> Result<Elements, Vec<Problem>> {
    let options = ParsingOptions {
        allow_dtd: false,
        ..ParsingOptions::default()
    };
    let doc = Document::parse_with_options(text, options).map_err(|e| {
        let detail = match e {
            roxmltree::Error::DtdDetected => {
                "holds a DTD (<!DOCTYPE …>), which a URDF does not need and graspmap does not \
                 read"
                    .to_owned()
            }
            _ => format!("is not well-formed XML: {e}"),
        };
        vec![Problem::new(e.pos().row, detail)]
    })?;
    let robot = doc.root_element();
    let mut reader = Reader {
        line_starts: std::iter::once(0)
            .chain(text.match_indices('\n').map(|(i, _)| i + 1))
            .collect(),
        problems: Vec::new(),
    };
    if robot.tag_name().name() != "robot" || !unprefixed(&robot) {
        let line = reader.line(&robot);
        return Err(vec![Problem::new(
            line,
            format!(
                "has the root element <{}>; a URDF's root element is <robot>",
                robot.tag_name().name()
            ),
        )]);
    }
    let named = |name: &'static str| {
        robot
            .children()
            .filter(move |n| n.is_element() && n.tag_name().name() == name && unprefixed(n))
    };
    // Count before reading: a document of too many links is refused in one
    // pass over the root's children.
    let (link_count, joint_count) = (named("link").count(), named("joint").count());
    if link_count > limits.max_links || joint_count > limits.max_links {
        return Err(vec![Problem::new(
            reader.line(&robot),
            format!(
                "has {link_count} links and {joint_count} joints; the service's limit is {} of \
                 each",
                limits.max_links
            ),
        )]);
    }
    let links: Vec<Option<Link>> = named("link").map(|n| reader.link(&n)).collect();
    let joints: Vec<Option<Joint>> = named("joint").map(|n| reader.joint(&n)).collect();
    let links: Option<Vec<Link>> = links.into_iter().collect();
    let joints: Option<Vec<Joint>> = joints.into_iter().collect();
    match (links, joints) {
        (Some(links), Some(joints)) if reader.problems.is_empty() => Ok(Elements { links, joints }),
        _ => Err(reader.problems),
    }
}

/// Whether an element has no namespace prefix (a prefixed element such as
/// `<xacro:macro>` is not URDF's).
fn unprefixed(node: &Node) -> bool {
    node.tag_name().namespace() == node.default_namespace()
}

/// Where the lines start, and the problems found so far.
struct Reader {
    /// The byte offset of each line's start, in order (`roxmltree`'s
    /// `text_pos_at` counts from the start of the text on every call, which
    /// would make reporting quadratic).
    line_starts: Vec<usize>,
    problems: Vec<Problem>,
}

impl Reader {
    /// The 1-based line a node starts on.
    fn line(&self, node: &Node) -> u32 {
        let start = node.range().start;
        let line = self.line_starts.partition_point(|&s| s <= start);
        u32::try_from(line).unwrap_or(u32::MAX)
    }

    fn push(&mut self, node: &Node, detail: String) {
        let line = self.line(node);
        self.problems.push(Problem::new(line, detail));
    }

    /// The one child element `name` of `node`, if any; a second one is a problem.
    fn child<'a, 'b>(
        &mut self,
        node: &Node<'a, 'b>,
        name: &str,
        what: &str,
    ) -> Option<Node<'a, 'b>> {
        let mut found = node
            .children()
            .filter(|n| n.is_element() && n.tag_name().name() == name && unprefixed(n));
        let first = found.next()?;
        if let Some(second) = found.next() {
            self.push(
                &second,
                format!("{what}: has a second <{name}>; give it once"),
            );
        }
        Some(first)
    }

    /// A required attribute's text.
    fn required<'a>(
        &mut self,
        node: &Node<'a, '_>,
        attribute: &str,
        what: &str,
    ) -> Option<&'a str> {
        let value = node.attribute(attribute);
        if value.is_none() {
            self.push(
                node,
                format!(
                    "{what}: <{}> needs the attribute `{attribute}`",
                    node.tag_name().name()
                ),
            );
        }
        value
    }

    /// A number attribute: `None` when absent, a problem when not a finite
    /// number (or, when `bounded`, beyond [`MAX_MAGNITUDE`]).
    fn number(
        &mut self,
        node: &Node,
        attribute: &str,
        what: &str,
        bounded: bool,
    ) -> Result<Option<f64>, ()> {
        let Some(text) = node.attribute(attribute) else {
            return Ok(None);
        };
        match self.value(text, bounded) {
            Ok(v) => Ok(Some(v)),
            Err(why) => {
                self.push(
                    node,
                    format!(
                        "{what}: `{attribute}` of <{}> {why} (got {text:?})",
                        node.tag_name().name()
                    ),
                );
                Err(())
            }
        }
    }

    fn value(&self, text: &str, bounded: bool) -> Result<f64, String> {
        let v: f64 = text
            .trim()
            .parse()
            .map_err(|_| "is not a number".to_owned())?;
        if !v.is_finite() {
            return Err("is not a finite number".to_owned());
        }
        if bounded && v.abs() > MAX_MAGNITUDE {
            return Err(format!("must be at most {MAX_MAGNITUDE:e} in magnitude"));
        }
        Ok(v)
    }

    /// Three numbers separated by white space (`xyz`, `rpy`); zero when absent.
    fn triple(&mut self, node: &Node, attribute: &str, what: &str) -> Option<Vector3<f64>> {
        let Some(text) = node.attribute(attribute) else {
            return Some(Vector3::zeros());
        };
        let parts: Vec<&str> = text.split_whitespace().collect();
        let values: Result<Vec<f64>, String> = parts.iter().map(|p| self.value(p, true)).collect();
        match values {
            Ok(v) if v.len() == 3 => Some(Vector3::new(v[0], v[1], v[2])),
            Ok(v) => {
                self.push(
                    node,
                    format!(
                        "{what}: `{attribute}` of <{}> must be three numbers (got {} in {text:?})",
                        node.tag_name().name(),
                        v.len()
                    ),
                );
                None
            }
            Err(why) => {
                self.push(
                    node,
                    format!(
                        "{what}: `{attribute}` of <{}> has a value that {why} (got {text:?})",
                        node.tag_name().name()
                    ),
                );
                None
            }
        }
    }

    /// An `<origin>` child: `xyz`, then `rpy` with `R = Rz(yaw) Ry(pitch) Rx(roll)`.
    fn origin(&mut self, node: &Node, what: &str) -> Option<Isometry3<f64>> {
        let Some(origin) = self.child(node, "origin", what) else {
            return Some(Isometry3::identity());
        };
        let xyz = self.triple(&origin, "xyz", what);
        let rpy = self.triple(&origin, "rpy", what);
        let (xyz, rpy) = (xyz?, rpy?);
        Some(Isometry3::from_parts(
            Translation3::from(xyz),
            UnitQuaternion::from_euler_angles(rpy.x, rpy.y, rpy.z),
        ))
    }

    fn link(&mut self, node: &Node) -> Option<Link> {
        let line = self.line(node);
        let name = self.required(node, "name", "a link")?.to_owned();
        let what = format!("link {name:?}");
        let body = match self.child(node, "inertial", &what) {
            None => Some(None),
            Some(inertial) => self.inertial(&inertial, &what).map(Some),
        };
        Some(Link {
            name,
            line,
            body: body?,
        })
    }

    /// An `<inertial>`: the body in the link's frame.
    fn inertial(&mut self, node: &Node, what: &str) -> Option<Inertia> {
        let origin = self.origin(node, what);
        let mass = match self.child(node, "mass", what) {
            Some(m) => self
                .required(&m, "value", what)
                .and_then(|_| self.number(&m, "value", what, true).ok().flatten()),
            None => {
                self.push(node, format!("{what}: <inertial> needs <mass>"));
                None
            }
        };
        let tensor = match self.child(node, "inertia", what) {
            Some(i) => {
                let entries: Vec<Option<f64>> = ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]
                    .iter()
                    .map(|a| {
                        self.required(&i, a, what)
                            .and_then(|_| self.number(&i, a, what, true).ok().flatten())
                    })
                    .collect();
                let e: Option<Vec<f64>> = entries.into_iter().collect();
                e.map(|e| Matrix3::new(e[0], e[1], e[2], e[1], e[3], e[4], e[2], e[4], e[5]))
            }
            None => {
                self.push(node, format!("{what}: <inertial> needs <inertia>"));
                None
            }
        };
        let (origin, mass, tensor) = (origin?, mass?, tensor?);
        match Inertia::new(mass, Vector3::zeros(), tensor) {
            Ok(body) => Some(body.transformed(&nalgebra::IsometryMatrix3::from_parts(
                origin.translation,
                origin.rotation.to_rotation_matrix(),
            ))),
            Err(problem) => {
                let why = match problem {
                    InertiaProblem::NegativeMass => format!("has a negative mass ({mass})"),
                    InertiaProblem::NotPositiveSemidefinite => format!(
                        "has an inertia tensor that is not positive semidefinite (its smallest \
                         eigenvalue is {:e}, below -{INERTIA_EIGEN_TOLERANCE:e} × its largest \
                         entry)",
                        tensor.symmetric_eigenvalues().min()
                    ),
                    // The six entries make a symmetric tensor of finite numbers.
                    InertiaProblem::NotSymmetric | InertiaProblem::NotFinite => {
                        "has an unusable inertia tensor".to_owned()
                    }
                };
                self.push(node, format!("{what} {why}"));
                None
            }
        }
    }

    fn joint(&mut self, node: &Node) -> Option<Joint> {
        let line = self.line(node);
        let name = self.required(node, "name", "a joint")?.to_owned();
        let what = format!("joint {name:?}");
        let kind = match self.required(node, "type", &what) {
            Some(text) => match Kind::parse(text) {
                Some(kind) => Some(kind),
                None => {
                    self.push(
                        node,
                        format!(
                            "{what}: the type {text:?} is not a URDF joint type (revolute, \
                             continuous, prismatic, fixed, floating, planar)"
                        ),
                    );
                    None
                }
            },
            None => None,
        };
        let origin = self.origin(node, &what);
        let parent = self.link_ref(node, "parent", &what);
        let child = self.link_ref(node, "child", &what);
        let kind = kind?;
        let axis = match kind {
            // URDF reads no axis for these.
            Kind::Fixed | Kind::Floating => Some(Vector3::x()),
            _ => self.axis(node, &what),
        };
        let limits = self.limits(node, kind, &what);
        let mimic = self.mimic(node, &what);
        let (lower, upper, velocity, effort) = limits?;
        Some(Joint {
            name,
            line,
            kind,
            parent: parent?,
            child: child?,
            parent_from_joint: origin?,
            axis: axis?,
            lower,
            upper,
            velocity,
            effort,
            mimic: mimic?,
        })
    }

    /// `<parent link>` or `<child link>`.
    fn link_ref(&mut self, node: &Node, element: &str, what: &str) -> Option<String> {
        match self.child(node, element, what) {
            Some(e) => self.required(&e, "link", what).map(str::to_owned),
            None => {
                self.push(node, format!("{what}: needs <{element} link=\"…\"/>"));
                None
            }
        }
    }

    /// The normalised `<axis xyz>`, `(1, 0, 0)` when absent.
    fn axis(&mut self, node: &Node, what: &str) -> Option<Vector3<f64>> {
        let Some(axis) = self.child(node, "axis", what) else {
            return Some(Vector3::x());
        };
        if axis.attribute("xyz").is_none() {
            return Some(Vector3::x());
        }
        let xyz = self.triple(&axis, "xyz", what)?;
        // Scaled by its largest component first, so tiny axes do not
        // underflow when squared.
        let largest = xyz.abs().max();
        if largest == 0.0 {
            self.push(&axis, format!("{what}: the axis is zero"));
            return None;
        }
        Some((xyz / largest).normalize())
    }

    /// `(lower, upper, velocity, effort)` from `<limit>`.
    fn limits(
        &mut self,
        node: &Node,
        kind: Kind,
        what: &str,
    ) -> Option<(f64, f64, Option<f64>, Option<f64>)> {
        let Some(limit) = self.child(node, "limit", what) else {
            if kind.is_bounded() {
                self.push(
                    node,
                    format!(
                        "{what}: a {} joint needs <limit lower=\"…\" upper=\"…\"/>",
                        kind.as_str()
                    ),
                );
                return None;
            }
            return Some((0.0, 0.0, None, None));
        };
        if !matches!(kind, Kind::Revolute | Kind::Continuous | Kind::Prismatic) {
            return Some((0.0, 0.0, None, None));
        }
        let lower = self.number(&limit, "lower", what, false);
        let upper = self.number(&limit, "upper", what, false);
        let velocity = self.number(&limit, "velocity", what, false);
        let effort = self.number(&limit, "effort", what, false);
        let (lower, upper) = (lower.ok()?.unwrap_or(0.0), upper.ok()?.unwrap_or(0.0));
        let positive = |v: Option<f64>| v.filter(|&v| v > 0.0);
        let (velocity, effort) = (positive(velocity.ok()?), positive(effort.ok()?));
        if kind == Kind::Continuous {
            return Some((0.0, 0.0, velocity, effort));
        }
        if lower > upper {
            self.push(
                &limit,
                format!("{what}: the lower limit {lower} is above the upper limit {upper}"),
            );
            return None;
        }
        Some((lower, upper, velocity, effort))
    }

    /// `<mimic joint multiplier offset>`, if any.
    fn mimic(&mut self, node: &Node, what: &str) -> Option<Option<Mimic>> {
        let Some(mimic) = self.child(node, "mimic", what) else {
            return Some(None);
        };
        let master = self.required(&mimic, "joint", what).map(str::to_owned);
        let multiplier = self.number(&mimic, "multiplier", what, true);
        let offset = self.number(&mimic, "offset", what, true);
        Some(Some(Mimic {
            master: master?,
            multiplier: multiplier.ok()?.unwrap_or(1.0),
            offset: offset.ok()?.unwrap_or(0.0),
        }))
    }
}
