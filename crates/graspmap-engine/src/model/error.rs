//! Why a model value was refused: the invariant it breaks and where.
//!
//! Every location is relative to the value being built: [`Field::LinkMass`]
//! is the `mass` of the link that [`Link::new`](super::Link::new) refused,
//! [`ModelError::RepeatedArmName`] names the arm's index in the list handed
//! to [`Scenario::new`](super::Scenario::new). So a caller that knows where
//! it took a value from (a JSON pointer, a line of a file) can say where the
//! problem is.

use std::fmt;

use super::{MIN_DURATION, MIN_POSITIVE, RRR_LINKS, WEIGHT_SUM_TOLERANCE};

/// A value that breaks one of the model's invariants.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// A number is NaN or infinite.
    #[error("{0} must be a finite number (got {1})")]
    NotFinite(Field, f64),
    /// A mass, length or length scale below [`MIN_POSITIVE`].
    #[error("{0} must be at least {MIN_POSITIVE:e} (got {1})")]
    TooSmall(Field, f64),
    /// An inertia or weight below 0.
    #[error("{0} must be at least 0 (got {1})")]
    Negative(Field, f64),
    /// An actuator limit of 0 or below.
    #[error("{0} must be greater than 0 (got {1})")]
    NotPositive(Field, f64),
    /// A joint limit whose lower bound is above its upper bound.
    #[error("a joint limit's min must not be greater than its max (got [{min}, {max}])")]
    ReversedLimit {
        /// The lower bound, rad.
        min: f64,
        /// The upper bound, rad.
        max: f64,
    },
    /// An arm with other than [`RRR_LINKS`] links.
    #[error("an arm needs exactly {RRR_LINKS} links (got {0})")]
    LinkCount(usize),
    /// Joint limits that are not one per link.
    #[error("an arm with {links} links needs {links} joint limits (got {limits})")]
    JointLimitCount {
        /// The arm's links.
        links: usize,
        /// The limits given.
        limits: usize,
    },
    /// A polygon of fewer than three vertices.
    #[error("{polygon} needs at least 3 vertices (got {vertices})")]
    TooFewVertices {
        /// Which polygon.
        polygon: Polygon,
        /// Its vertices.
        vertices: usize,
    },
    /// Holes given without an outline to cut them from.
    #[error("holes need an outline to be cut from")]
    HolesWithoutOutline,
    /// A task shorter than [`MIN_DURATION`] (or ending before it starts).
    #[error("tf must be at least {MIN_DURATION:e} s after t0 (got t0 = {t0} s, tf = {tf} s)")]
    TooShort {
        /// Start, s.
        t0: f64,
        /// End, s.
        tf: f64,
    },
    /// Fewer than two samples.
    #[error("a trajectory needs at least 2 samples (got {0})")]
    TooFewSamples(usize),
    /// Weights that do not sum to 1 within [`WEIGHT_SUM_TOLERANCE`].
    #[error("the weights must sum to 1 within {WEIGHT_SUM_TOLERANCE:e} (got {0})")]
    WeightSum(f64),
    /// No branch requested.
    #[error("at least one branch must be requested")]
    NoBranches,
    /// A branch requested twice.
    #[error("branch {index} repeats an earlier one")]
    RepeatedBranch {
        /// Its index in the list given.
        index: usize,
    },
    /// A scenario without arms.
    #[error("a scenario needs at least one arm")]
    NoArms,
    /// Two arms with one name.
    #[error("arm {index} repeats the name of arm {first}")]
    RepeatedArmName {
        /// The later arm's index.
        index: usize,
        /// The earlier arm's index.
        first: usize,
    },
    /// A scenario without candidates.
    #[error("a scenario needs at least one candidate")]
    NoCandidates,
    /// Two candidates with one id.
    #[error("candidate {index} repeats the id of candidate {first}")]
    RepeatedCandidateId {
        /// The later candidate's index.
        index: usize,
        /// The earlier candidate's index.
        first: usize,
    },
}

/// The number a [`ModelError`] is about, in the value being built.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Field {
    /// A link's length, m.
    LinkLength,
    /// A link's mass, kg.
    LinkMass,
    /// A link's CoM distance from its joint, m.
    LinkCom,
    /// A link's inertia about its CoM, kg·m².
    LinkInertia,
    /// The velocity limit of a link's joint, rad/s.
    VelocityLimit,
    /// The torque limit of a link's joint, N·m.
    TorqueLimit,
    /// A joint limit's lower bound, rad.
    LimitMin,
    /// A joint limit's upper bound, rad.
    LimitMax,
    /// A coordinate (0: x, 1: y) of an arm's base, m.
    Base(usize),
    /// An arm's grasp angle, rad.
    GraspAngle,
    /// The object's mass, kg.
    ObjectMass,
    /// The object's principal inertia about x, kg·m².
    ObjectIxx,
    /// The object's principal inertia about y, kg·m².
    ObjectIyy,
    /// The object's principal inertia about z, kg·m².
    ObjectIzz,
    /// A coordinate (0: x, 1: y) of a polygon's vertex, m.
    Vertex {
        /// Which polygon.
        polygon: Polygon,
        /// The vertex's index.
        vertex: usize,
        /// 0: x, 1: y.
        coordinate: usize,
    },
    /// The start time, s.
    T0,
    /// The end time, s.
    Tf,
    /// A value of a trajectory axis.
    Axis {
        /// Which axis.
        axis: AxisName,
        /// Which of its values.
        value: AxisValue,
    },
    /// A coordinate (0: x, 1: y) of a candidate's point, m.
    Point(usize),
    /// One of the index's weights.
    Weight(Term),
    /// The grasp matrix's length scale, m.
    LengthScale,
    /// A coordinate (0: x, 1: y) of gravity, m/s².
    Gravity(usize),
}

/// The object's outline or one of its holes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Polygon {
    /// The outline.
    Outline,
    /// The hole with this index.
    Hole(usize),
}

/// A trajectory axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AxisName {
    /// `x`, m.
    X,
    /// `y`, m.
    Y,
    /// `psi`, rad.
    Psi,
}

impl AxisName {
    /// The axis's name: `x`, `y` or `psi`.
    pub fn as_str(self) -> &'static str {
        match self {
            AxisName::X => "x",
            AxisName::Y => "y",
            AxisName::Psi => "psi",
        }
    }
}

/// A value of a trajectory axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AxisValue {
    /// A constant axis's value.
    Constant,
    /// A quintic's coefficient `a_i`.
    Coefficient(usize),
    /// A rest-to-rest axis's start value.
    From,
    /// A rest-to-rest axis's end value.
    To,
}

/// A term of the index.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Term {
    /// The grasp's inverse condition number `C`.
    C,
    /// The dexterity `D`.
    D,
    /// The power term `R`.
    R,
}

fn xy(coordinate: usize) -> &'static str {
    if coordinate == 0 {
        "x"
    } else {
        "y"
    }
}

impl fmt::Display for Field {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Field::LinkLength => f.write_str("the link's length"),
            Field::LinkMass => f.write_str("the link's mass"),
            Field::LinkCom => f.write_str("the link's com"),
            Field::LinkInertia => f.write_str("the link's inertia"),
            Field::VelocityLimit => f.write_str("the link's velocity limit"),
            Field::TorqueLimit => f.write_str("the link's torque limit"),
            Field::LimitMin => f.write_str("the joint limit's min"),
            Field::LimitMax => f.write_str("the joint limit's max"),
            Field::Base(c) => write!(f, "the base's {}", xy(c)),
            Field::GraspAngle => f.write_str("the grasp angle"),
            Field::ObjectMass => f.write_str("the object's mass"),
            Field::ObjectIxx => f.write_str("the object's ixx"),
            Field::ObjectIyy => f.write_str("the object's iyy"),
            Field::ObjectIzz => f.write_str("the object's izz"),
            Field::Vertex {
                polygon,
                vertex,
                coordinate,
            } => write!(f, "vertex {vertex} of {polygon}: its {}", xy(coordinate)),
            Field::T0 => f.write_str("t0"),
            Field::Tf => f.write_str("tf"),
            Field::Axis { axis, value } => {
                let axis = axis.as_str();
                match value {
                    AxisValue::Constant => write!(f, "the {axis} axis's constant"),
                    AxisValue::Coefficient(i) => write!(f, "the {axis} axis's coefficient a{i}"),
                    AxisValue::From => write!(f, "the {axis} axis's from"),
                    AxisValue::To => write!(f, "the {axis} axis's to"),
                }
            }
            Field::Point(c) => write!(f, "the candidate's {}", xy(c)),
            Field::Weight(term) => f.write_str(match term {
                Term::C => "the weight c",
                Term::D => "the weight d",
                Term::R => "the weight r",
            }),
            Field::LengthScale => f.write_str("the length scale"),
            Field::Gravity(c) => write!(f, "gravity's {}", xy(c)),
        }
    }
}

impl fmt::Display for Polygon {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Polygon::Outline => f.write_str("the outline"),
            Polygon::Hole(h) => write!(f, "hole {h}"),
        }
    }
}

/// `value` if it is finite.
pub(super) fn finite(field: Field, value: f64) -> Result<f64, ModelError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ModelError::NotFinite(field, value))
    }
}

/// `value` if it is finite and at least [`MIN_POSITIVE`].
pub(super) fn positive(field: Field, value: f64) -> Result<f64, ModelError> {
    if finite(field, value)? >= MIN_POSITIVE {
        Ok(value)
    } else {
        Err(ModelError::TooSmall(field, value))
    }
}

/// `value` if it is finite and greater than 0.
pub(super) fn strictly_positive(field: Field, value: f64) -> Result<f64, ModelError> {
    if finite(field, value)? > 0.0 {
        Ok(value)
    } else {
        Err(ModelError::NotPositive(field, value))
    }
}

/// `value` if it is finite and at least 0.
pub(super) fn non_negative(field: Field, value: f64) -> Result<f64, ModelError> {
    if finite(field, value)? >= 0.0 {
        Ok(value)
    } else {
        Err(ModelError::Negative(field, value))
    }
}
