//! The scenario as it travels in JSON (docs/scenario.md): serde and OpenAPI types.
//!
//! These types only describe the shape of a request; the ranges written in
//! their doc comments are enforced by the validation (`validate.rs`), which
//! turns them into the engine's domain types. Units are SI: metres,
//! kilograms, seconds, radians.
//!
//! Every object rejects unknown fields, and every object must be a JSON
//! object: serde's derived impls would also take a struct written as an
//! array of its fields, which the contract does not have, so every field of a
//! struct type goes through `map_only` and friends (`parse.rs`). The request
//! bodies that hold these types are in `body.rs`.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use utoipa::openapi::schema::{
    AdditionalProperties, ArrayBuilder, KnownFormat, ObjectBuilder, OneOfBuilder, Schema,
    SchemaFormat, Type,
};
use utoipa::openapi::RefOr;

use super::parse::{map_only, option_map, option_vec_of_maps};
use super::spatial::{Triple, WireBox, WireLocked, WirePose, WireVector};
use super::validate::MAX_MAGNITUDE;
use graspmap_engine::model::{Branch, Dexterity, Normalization, Power};
use nalgebra::Vector2;

/// Two numbers `[a, b]`, each of magnitude at most 1e6; the field that holds
/// it says what they mean and in which unit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Pair(pub [f64; 2]);

impl From<Vector2<f64>> for Pair {
    fn from(v: Vector2<f64>) -> Self {
        Self([v.x, v.y])
    }
}

impl utoipa::PartialSchema for Pair {
    fn schema() -> RefOr<Schema> {
        numbers(
            2,
            2,
            "Two numbers `[a, b]`, each of magnitude at most 1e6; the field says what they \
             mean and in which unit.",
        )
    }
}

/// The schema of an array of `min..=max` numbers, each of magnitude at most
/// [`MAX_MAGNITUDE`], for hand-written schemas.
pub(super) fn numbers(min: usize, max: usize, description: &str) -> RefOr<Schema> {
    ArrayBuilder::new()
        .items(bounded_number())
        .min_items(Some(min))
        .max_items(Some(max))
        .description(Some(description))
        .into()
}

/// A number of magnitude at most [`MAX_MAGNITUDE`], for hand-written schemas.
pub(super) fn bounded_number() -> ObjectBuilder {
    ObjectBuilder::new()
        .schema_type(Type::Number)
        .format(Some(SchemaFormat::KnownFormat(KnownFormat::Double)))
        .minimum(Some(-MAX_MAGNITUDE))
        .maximum(Some(MAX_MAGNITUDE))
}

impl ToSchema for Pair {}

/// The object's inertia tensor about its CoM, in the object frame: in a
/// planar scenario its principal moments; in a spatial one the tensor
/// `[[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]` (as in URDF), which
/// must be positive definite.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct WireInertia {
    /// About the object's x axis, kg·m²; >= 0 and at most 1e6.
    #[schema(minimum = 0.0, maximum = 1e6)]
    pub ixx: f64,
    /// About the object's y axis, kg·m²; >= 0 and at most 1e6.
    #[schema(minimum = 0.0, maximum = 1e6)]
    pub iyy: f64,
    /// About the object's z axis (in a planar scenario the axis normal to
    /// the plane, the only one that enters the planar dynamics), kg·m²; >= 0
    /// and at most 1e6.
    #[schema(minimum = 0.0, maximum = 1e6)]
    pub izz: f64,
    /// Product of inertia `ixy`, kg·m²; magnitude at most 1e6. Spatial
    /// scenarios only. Absent: 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = -1e6, maximum = 1e6)]
    pub ixy: Option<f64>,
    /// Product of inertia `ixz`, kg·m²; magnitude at most 1e6. Spatial
    /// scenarios only. Absent: 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = -1e6, maximum = 1e6)]
    pub ixz: Option<f64>,
    /// Product of inertia `iyz`, kg·m²; magnitude at most 1e6. Spatial
    /// scenarios only. Absent: 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = -1e6, maximum = 1e6)]
    pub iyz: Option<f64>,
}

/// The rigid object held by the arms, in its own frame (origin at the CoM;
/// in a planar scenario the axes are the principal axes).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct WireObject {
    /// Mass, kg; from 1e-9 to 1e6.
    #[schema(minimum = 1e-9, maximum = 1e6)]
    pub mass: f64,
    /// Principal moments of inertia about the CoM, kg·m².
    #[serde(deserialize_with = "map_only")]
    pub inertia: WireInertia,
    /// The object's outline in the object frame, m: `[x, y]` vertices of a
    /// simple polygon (at least 3, no repeated consecutive vertices, no
    /// self-intersection), in either orientation. When given, every candidate
    /// must lie inside it or on its boundary (within 1e-9 m). Absent: no
    /// outline, no containment check.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(min_items = 3)]
    pub outline: Option<Vec<Pair>>,
    /// Holes cut from the outline, each a simple polygon of `[x, y]` vertices
    /// in the object frame, m, strictly inside the outline and disjoint from
    /// the other holes. Candidates must not lie strictly inside a hole (its
    /// boundary is the object's edge and allowed). Needs an outline. Absent:
    /// no holes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub holes: Option<Vec<Vec<Pair>>>,
    /// A box centred on the CoM along the object's axes: every candidate
    /// must lie on or inside it (within 1e-9 m), and `box_faces` generates
    /// candidates on its faces. Spatial scenarios only. Absent: no box.
    #[serde(
        default,
        deserialize_with = "option_map",
        skip_serializing_if = "Option::is_none"
    )]
    pub r#box: Option<WireBox>,
}

/// One rigid link of an arm.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct WireLink {
    /// Joint-to-joint length, m; from 1e-9 to 1e6.
    #[schema(minimum = 1e-9, maximum = 1e6)]
    pub length: f64,
    /// Mass, kg; from 1e-9 to 1e6.
    #[schema(minimum = 1e-9, maximum = 1e6)]
    pub mass: f64,
    /// Distance from the link's own joint to its CoM along the link, m; any
    /// number of magnitude at most 1e6.
    #[schema(minimum = -1e6, maximum = 1e6)]
    pub com: f64,
    /// Moment of inertia about the link's CoM, normal to the plane, kg·m²;
    /// >= 0 and at most 1e6.
    #[schema(minimum = 0.0, maximum = 1e6)]
    pub inertia: f64,
    /// The largest joint rate `|thetadot|` of the joint at the link's base,
    /// rad/s; greater than 0 and at most 1e6. A configuration whose joint
    /// turns faster at some sample is infeasible (`velocity_limit`). Absent
    /// or null: no limit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(exclusive_minimum = 0.0, maximum = 1e6)]
    pub velocity_limit: Option<f64>,
    /// The largest joint torque `|tau|` of the joint at the link's base,
    /// N·m; greater than 0 and at most 1e6. A configuration whose joint
    /// needs more at some sample (with the object's share `m/n` of the arms
    /// evaluated together) is infeasible (`torque_limit`). Absent or null:
    /// no limit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(exclusive_minimum = 0.0, maximum = 1e6)]
    pub torque_limit: Option<f64>,
}

/// A manipulator welded to the object at its end-effector: a planar serial
/// arm of three revolute joints (`base`, `links`), or a spatial arm from a
/// URDF (`urdf`, `tip_link`), never both.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct WireArm {
    /// The arm's name, by which requests pick it: 1 to 64 characters, unique
    /// among the manipulators.
    #[schema(min_length = 1, max_length = 64)]
    pub name: String,
    /// Position `[x, y]` of the first joint in the world frame, m; each of
    /// magnitude at most 1e6. Planar arms only (required there).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base: Option<Pair>,
    /// End-effector orientation relative to the object's frame, rad: the EE is
    /// held at `psi + grasp_angle` (`pi` takes the object from the right);
    /// magnitude at most 1e6. Absent: 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = -1e6, maximum = 1e6)]
    pub grasp_angle: Option<f64>,
    /// The links from the base outwards: exactly three (graspmap solves the
    /// inverse kinematics of RRR arms in closed form). Planar arms only
    /// (required there).
    #[serde(
        default,
        deserialize_with = "option_vec_of_maps",
        skip_serializing_if = "Option::is_none"
    )]
    #[schema(min_items = 3, max_items = 3)]
    pub links: Option<Vec<WireLink>>,
    /// Joint ranges `[min, max]`, rad, one per link (`min <= max`), compared
    /// with the joint angles wrapped into `(-pi, pi]`. Planar arms only.
    /// Absent: no limits.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joint_limits: Option<Vec<Pair>>,
    /// The arm's URDF document, as text (at most the service's documented
    /// size, 1 MiB by default): its `<link>` and `<joint>` children of
    /// `<robot>`; every other element is ignored and meshes are never
    /// loaded. Spatial arms only (required there).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub urdf: Option<String>,
    /// The command line only: a URDF file, relative to the scenario file, read
    /// into `urdf`. Over HTTP (which reads no files) it is refused.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(ignore)]
    pub urdf_file: Option<String>,
    /// The link the arm is mounted by: a link of the URDF. Spatial arms only.
    /// Absent: the URDF's root link.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(min_length = 1)]
    pub base_link: Option<String>,
    /// The last link of the chain, below `base_link`: the chain is the path of
    /// joints from `base_link` down to it. Spatial arms only (required there).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(min_length = 1)]
    pub tip_link: Option<String>,
    /// `world_from_base_link`: where `base_link` is in the world. Spatial
    /// arms only. Absent: the identity.
    #[serde(
        default,
        deserialize_with = "option_map",
        skip_serializing_if = "Option::is_none"
    )]
    pub base_pose: Option<WirePose>,
    /// `tip_from_tool`: the tool frame, welded to the object while grasping,
    /// in `tip_link`'s frame. Spatial arms only. Absent: the identity.
    #[serde(
        default,
        deserialize_with = "option_map",
        skip_serializing_if = "Option::is_none"
    )]
    pub tool: Option<WirePose>,
    /// Joints held at a value for the whole task; the chain's movable joints
    /// that are not locked (its active joints) must be exactly six, so a
    /// 7-DOF arm locks one. Spatial arms only. Absent: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub locked_joints: Option<WireLocked>,
    /// Active joints whose sign (of the offset from their limits' midpoint at
    /// `t0`) labels a solution's branch, in this order (`"+-"`): each once.
    /// Spatial arms only. Absent or empty: every branch is `"all"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub branch_signs: Option<Vec<String>>,
    /// The branch labels whose solutions are evaluated: each a string of `+`
    /// and `-`, one per `branch_signs` entry (`"all"` when it is empty), each
    /// once. Spatial arms only. Absent: every label that occurs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(min_items = 1)]
    pub branches: Option<Vec<String>>,
}

/// The rest-to-rest quintic of one axis.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct WireRestToRest {
    /// The value at `t0`, in the axis' unit (m for `x`, `y`; rad for `psi`);
    /// magnitude at most 1e6.
    #[schema(minimum = -1e6, maximum = 1e6)]
    pub from: f64,
    /// The value at `tf`, in the axis' unit; magnitude at most 1e6.
    #[schema(minimum = -1e6, maximum = 1e6)]
    pub to: f64,
}

/// One coordinate of the CoM trajectory as a function of time: exactly one
/// of `constant`, `quintic`, `rest_to_rest`. Values are in the axis' unit: m
/// for `x` and `y`, rad for `psi`.
///
/// Its schema is written by hand (below): the derived one would neither
/// close the forms' objects nor bound the numbers of a tuple variant.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case", try_from = "AxisFields")]
pub enum WireAxis {
    /// A constant value; magnitude at most 1e6.
    Constant(f64),
    /// Exactly six coefficients `[a0, …, a5]` of `a0 + a1 s + … + a5 s^5`
    /// with `s = t - t0` in seconds (`a_k` in the axis' unit per s^k); each of
    /// magnitude at most 1e6.
    Quintic(Vec<f64>),
    /// The quintic from `from` at `t0` to `to` at `tf` with zero velocity and
    /// acceleration at both ends.
    RestToRest(WireRestToRest),
}

impl utoipa::PartialSchema for WireAxis {
    fn schema() -> RefOr<Schema> {
        let form = |name: &str, value: RefOr<Schema>, description: &str| {
            ObjectBuilder::new()
                .property(name, value)
                .required(name)
                .additional_properties(Some(AdditionalProperties::FreeForm(false)))
                .description(Some(description))
        };
        let quintic = ArrayBuilder::new()
            .items(bounded_number())
            .min_items(Some(6))
            .max_items(Some(6));
        OneOfBuilder::new()
            .item(form(
                "constant",
                bounded_number().into(),
                "A constant value; magnitude at most 1e6.",
            ))
            .item(form(
                "quintic",
                quintic.into(),
                "Exactly six coefficients `[a0, …, a5]` of `a0 + a1 s + … + a5 s^5` with \
                 `s = t - t0` in seconds (`a_k` in the axis' unit per s^k); each of magnitude \
                 at most 1e6.",
            ))
            .item(form(
                "rest_to_rest",
                // A reference, not the schema inline: client generators
                // name an inline object after its place and collide.
                utoipa::openapi::Ref::from_schema_name("WireRestToRest").into(),
                "The quintic from `from` at `t0` to `to` at `tf` with zero velocity and \
                 acceleration at both ends.",
            ))
            .description(Some(
                "One coordinate of the CoM trajectory as a function of time: exactly one of \
                 `constant`, `quintic`, `rest_to_rest`. Values are in the axis' unit: m for `x` \
                 and `y`, rad for `psi`.",
            ))
            .into()
    }
}

impl ToSchema for WireAxis {
    fn schemas(schemas: &mut Vec<(String, RefOr<Schema>)>) {
        schemas.push((
            WireRestToRest::name().into_owned(),
            <WireRestToRest as utoipa::PartialSchema>::schema(),
        ));
        <WireRestToRest as ToSchema>::schemas(schemas);
    }
}

/// The axis as an object of optional fields, so that an axis naming two
/// forms, or a form twice, is a data error with a pointer rather than a JSON
/// syntax error (serde_json's externally tagged enums stop at the first key).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct AxisFields {
    #[serde(default)]
    constant: Option<f64>,
    #[serde(default)]
    quintic: Option<Vec<f64>>,
    #[serde(default, deserialize_with = "option_map")]
    rest_to_rest: Option<WireRestToRest>,
}

impl TryFrom<AxisFields> for WireAxis {
    type Error = String;

    fn try_from(fields: AxisFields) -> Result<Self, Self::Error> {
        match (fields.constant, fields.quintic, fields.rest_to_rest) {
            (Some(value), None, None) => Ok(WireAxis::Constant(value)),
            (None, Some(coefficients), None) => Ok(WireAxis::Quintic(coefficients)),
            (None, None, Some(rest)) => Ok(WireAxis::RestToRest(rest)),
            (None, None, None) => Err(
                "must give exactly one of `constant`, `quintic` or `rest_to_rest` (got none)"
                    .to_owned(),
            ),
            (constant, quintic, rest) => {
                let given: Vec<&str> = [
                    constant.map(|_| "`constant`"),
                    quintic.map(|_| "`quintic`"),
                    rest.map(|_| "`rest_to_rest`"),
                ]
                .into_iter()
                .flatten()
                .collect();
                Err(format!(
                    "must give exactly one of `constant`, `quintic` or `rest_to_rest` (got {})",
                    given.join(" and ")
                ))
            }
        }
    }
}

/// The object's trajectory in the world frame, sampled uniformly on
/// `[t0, tf]`: `(x, y, psi)` in a planar scenario; in a spatial one the CoM
/// `(x, y, z)` and the orientation `(roll, pitch, yaw)`, with
/// `world_from_object` rotation `R = Rz(yaw) Ry(pitch) Rx(roll)`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct WireTrajectory {
    /// Start time, s; magnitude at most 1e6.
    #[schema(minimum = -1e6, maximum = 1e6)]
    pub t0: f64,
    /// End time, s; at least 1e-9 s after `t0`, magnitude at most 1e6.
    #[schema(minimum = -1e6, maximum = 1e6)]
    pub tf: f64,
    /// Number of uniform samples N, `t_k = t0 + k (tf - t0) / (N - 1)`; from 2
    /// to the service's documented limit (100001 by default).
    #[schema(minimum = 2)]
    pub samples: u64,
    /// The CoM's x coordinate, m.
    #[serde(deserialize_with = "map_only")]
    pub x: WireAxis,
    /// The CoM's y coordinate, m.
    #[serde(deserialize_with = "map_only")]
    pub y: WireAxis,
    /// The object's orientation, rad. Planar scenarios only (required there).
    #[serde(
        default,
        deserialize_with = "option_map",
        skip_serializing_if = "Option::is_none"
    )]
    pub psi: Option<WireAxis>,
    /// The CoM's z coordinate, m. Spatial scenarios only (required there).
    #[serde(
        default,
        deserialize_with = "option_map",
        skip_serializing_if = "Option::is_none"
    )]
    pub z: Option<WireAxis>,
    /// Roll, rad. Spatial scenarios only. Absent: `{"constant": 0}`.
    #[serde(
        default,
        deserialize_with = "option_map",
        skip_serializing_if = "Option::is_none"
    )]
    pub roll: Option<WireAxis>,
    /// Pitch, rad. Spatial scenarios only. Absent: `{"constant": 0}`.
    #[serde(
        default,
        deserialize_with = "option_map",
        skip_serializing_if = "Option::is_none"
    )]
    pub pitch: Option<WireAxis>,
    /// Yaw, rad. Spatial scenarios only. Absent: `{"constant": 0}`.
    #[serde(
        default,
        deserialize_with = "option_map",
        skip_serializing_if = "Option::is_none"
    )]
    pub yaw: Option<WireAxis>,
}

/// A candidate contact: a point in the plane, or in a spatial scenario a
/// contact frame (`object_from_contact`) with which the arm's tool frame
/// coincides while grasping.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct WireCandidate {
    /// The candidate's id: 1 to 64 characters, unique among the candidates.
    /// Absent: the candidate's 1-based position, as text (`"1"`, `"2"`, …).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(min_length = 1, max_length = 64)]
    pub id: Option<String>,
    /// The contact point in the object frame, m; each number of magnitude at
    /// most 1e6: `[x, y]` in a planar scenario (inside the outline or on its
    /// boundary within 1e-9 m and not strictly inside a hole, when an outline
    /// is given), `[x, y, z]` in a spatial one (on or inside `object.box`
    /// within 1e-9 m, when a box is given).
    pub point: WireVector,
    /// The contact frame's orientation `[roll, pitch, yaw]` in the object
    /// frame, rad (`R = Rz(yaw) Ry(pitch) Rx(roll)`); each of magnitude at
    /// most 1e6. Spatial scenarios only. Absent: 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rpy: Option<Triple>,
}

/// The weights `W1, W2, W3` of the MAG index (eq. 7).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct WireWeights {
    /// Weight of the C term (grasp conditioning); >= 0.
    #[schema(minimum = 0.0)]
    pub c: f64,
    /// Weight of the D term (dexterity); >= 0.
    #[schema(minimum = 0.0)]
    pub d: f64,
    /// Weight of the R term (power); >= 0. The three sum to 1 within 1e-6.
    #[schema(minimum = 0.0)]
    pub r: f64,
}

/// Which limit checks run, for a what-if study: each switch is optional
/// (absent or null: `true`). The actuator peaks are reported either way.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct WireLimits {
    /// `false` waives the joint ranges (`joint_limits`): no `joint_limit`
    /// failure. Absent or null: `true`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position: Option<bool>,
    /// `false` waives the links' `velocity_limit`s: no `velocity_limit`
    /// failure. Absent or null: `true`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity: Option<bool>,
    /// `false` waives the links' `torque_limit`s: no `torque_limit` failure.
    /// Absent or null: `true`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque: Option<bool>,
}

/// How the D and P maxima are taken (docs/model.md §3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum WireNormalization {
    /// Over every feasible configuration and every sample (the default).
    Global,
    /// Over every feasible configuration at the same sample.
    PerInstant,
}

/// Which `J*` the dexterity term uses (docs/model.md §2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum WireDexterity {
    /// `J*_i = (G_i^T)^# J_i`, so `D_i = det(J_i)^2` (the default).
    Contact,
    /// `J*_i = (G G^T)^-1 G_i J_i`, the paper's literal reading.
    Grasp,
}

/// How an arm's power is summed over its joints (docs/model.md §2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum WirePower {
    /// `|qdot · tau|`, the net mechanical power of eq. (6) (the default).
    Net,
    /// `Σ_j |qdot_j tau_j|`: a braking joint does not cancel a driving one.
    Absolute,
}

/// An inverse-kinematics branch of an RRR arm (docs/model.md §2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum WireBranch {
    /// The `+` sign in the `theta1` formula.
    Positive,
    /// The `-` sign.
    Negative,
}

/// `From` both ways between a wire enum and the engine's enum of the same
/// variants (a new engine variant breaks the build here, not a request).
macro_rules! mirrored {
    ($wire:ident <=> $engine:ident { $($variant:ident),+ $(,)? }) => {
        impl From<$engine> for $wire {
            fn from(value: $engine) -> Self {
                match value {
                    $($engine::$variant => $wire::$variant,)+
                }
            }
        }

        impl From<$wire> for $engine {
            fn from(value: $wire) -> Self {
                match value {
                    $($wire::$variant => $engine::$variant,)+
                }
            }
        }
    };
}

mirrored!(WireNormalization <=> Normalization { Global, PerInstant });
mirrored!(WireDexterity <=> Dexterity { Contact, Grasp });
mirrored!(WirePower <=> Power { Net, Absolute });
mirrored!(WireBranch <=> Branch { Positive, Negative });
