//! The spatial scenario's own wire types (serde and OpenAPI): three-number
//! vectors, poses, the object's box, locked joints, the `box_faces`
//! generator, angular rates and the limit switches; and [`WireVector`], a
//! point or gravity of either form. Lengths m, angles rad, accelerations
//! m/s². The ranges in the doc comments are enforced by the validation.

use std::fmt;

use serde::de::{self, Deserializer, IgnoredAny, MapAccess, SeqAccess, Visitor};
use serde::{Deserialize, Serialize, Serializer};
use utoipa::openapi::schema::{AdditionalProperties, ObjectBuilder, Schema};
use utoipa::openapi::RefOr;
use utoipa::ToSchema;

use super::super::wire::{bounded_number, numbers, Pair};

/// Reads an array of `min..=max` numbers, counting a longer one so the
/// error can say how many there were (serde_json calls extra elements of a
/// fixed array "trailing characters", a syntax error).
struct NumbersVisitor {
    min: usize,
    max: usize,
    expecting: &'static str,
}

impl<'de> Visitor<'de> for NumbersVisitor {
    type Value = Vec<f64>;

    fn expecting(&self, formatter: &mut fmt::Formatter) -> fmt::Result {
        formatter.write_str(self.expecting)
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<f64>, A::Error> {
        let mut numbers = Vec::with_capacity(self.max);
        while numbers.len() < self.max {
            match seq.next_element::<f64>()? {
                Some(v) => numbers.push(v),
                None => break,
            }
        }
        let mut extra = 0;
        while seq.next_element::<IgnoredAny>()?.is_some() {
            extra += 1;
        }
        if numbers.len() < self.min || extra > 0 {
            return Err(de::Error::invalid_length(numbers.len() + extra, &self));
        }
        Ok(numbers)
    }
}

/// Three numbers `[a, b, c]`, each of magnitude at most 1e6; the field that
/// holds it says what they mean and in which unit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Triple(pub [f64; 3]);

impl<'de> Deserialize<'de> for Triple {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let v = deserializer.deserialize_seq(NumbersVisitor {
            min: 3,
            max: 3,
            expecting: "an array of three numbers",
        })?;
        Ok(Triple([v[0], v[1], v[2]]))
    }
}

impl utoipa::PartialSchema for Triple {
    fn schema() -> RefOr<Schema> {
        numbers(
            3,
            3,
            "Three numbers `[a, b, c]`, each of magnitude at most 1e6; the field says what they \
             mean and in which unit.",
        )
    }
}

impl ToSchema for Triple {}

/// A point or vector of either form: `[x, y]` in a planar scenario,
/// `[x, y, z]` in a spatial one; each number of magnitude at most 1e6.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WireVector {
    /// Two numbers.
    Planar([f64; 2]),
    /// Three numbers.
    Spatial([f64; 3]),
}

impl WireVector {
    /// The two numbers of a planar vector.
    pub fn planar(&self) -> Option<Pair> {
        match self {
            WireVector::Planar(v) => Some(Pair(*v)),
            WireVector::Spatial(_) => None,
        }
    }

    /// How many numbers it has.
    pub fn dimensions(&self) -> usize {
        match self {
            WireVector::Planar(_) => 2,
            WireVector::Spatial(_) => 3,
        }
    }
}

impl Serialize for WireVector {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match self {
            WireVector::Planar(v) => v.serialize(serializer),
            WireVector::Spatial(v) => v.serialize(serializer),
        }
    }
}

impl<'de> Deserialize<'de> for WireVector {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let v = deserializer.deserialize_seq(NumbersVisitor {
            min: 2,
            max: 3,
            expecting: "an array of two numbers (planar) or three (spatial)",
        })?;
        Ok(match v.as_slice() {
            [a, b] => WireVector::Planar([*a, *b]),
            [a, b, c] => WireVector::Spatial([*a, *b, *c]),
            _ => return Err(de::Error::invalid_length(v.len(), &"two or three numbers")),
        })
    }
}

impl utoipa::PartialSchema for WireVector {
    fn schema() -> RefOr<Schema> {
        numbers(
            2,
            3,
            "`[x, y]` in a planar scenario, `[x, y, z]` in a spatial one; each number of \
             magnitude at most 1e6. The field says in which frame and unit.",
        )
    }
}

impl ToSchema for WireVector {}

/// A frame relative to another: a translation, then a rotation
/// `R = Rz(yaw) Ry(pitch) Rx(roll)` (URDF's `origin`).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct WirePose {
    /// The translation `[x, y, z]`, m; each of magnitude at most 1e6. Absent: 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub xyz: Option<Triple>,
    /// `[roll, pitch, yaw]`, rad; each of magnitude at most 1e6. Absent: 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rpy: Option<Triple>,
}

/// A box centred on the object's CoM, along the object's axes.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct WireBox {
    /// The edges `[lx, ly, lz]` along the object's x, y and z axes, m; each
    /// from 1e-9 to 1e6.
    pub size: Triple,
}

/// Joints held at a value for the whole task: joint name → value (rad for
/// revolute and continuous joints, m for prismatic ones), in the order
/// given, each joint once.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct WireLocked(pub Vec<(String, f64)>);

impl Serialize for WireLocked {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_map(self.0.iter().map(|(k, v)| (k, v)))
    }
}

impl<'de> Deserialize<'de> for WireLocked {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Entries;
        impl<'de> Visitor<'de> for Entries {
            type Value = WireLocked;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("an object of joint names and values")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<WireLocked, A::Error> {
                let mut entries: Vec<(String, f64)> = Vec::new();
                let mut seen = std::collections::HashSet::new();
                while let Some((name, value)) = map.next_entry::<String, f64>()? {
                    if !seen.insert(name.clone()) {
                        return Err(de::Error::custom(format!(
                            "names the joint {name:?} twice; each joint may be locked once"
                        )));
                    }
                    entries.push((name, value));
                }
                Ok(WireLocked(entries))
            }
        }
        deserializer.deserialize_map(Entries)
    }
}

impl utoipa::PartialSchema for WireLocked {
    fn schema() -> RefOr<Schema> {
        ObjectBuilder::new()
            .additional_properties(Some(AdditionalProperties::RefOr(bounded_number().into())))
            .description(Some(
                "Joints held at a value for the whole task: joint name → value (rad for revolute \
                 and continuous joints, m for prismatic ones; magnitude at most 1e6), each a \
                 revolute, continuous or prismatic joint of the URDF, within its limits.",
            ))
            .into()
    }
}

impl ToSchema for WireLocked {}

/// Contact frames generated on the six faces of `object.box`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct WireBoxFaces {
    /// The distance between neighbouring points on a face, m; from 1e-9 to 1e6.
    pub spacing: f64,
    /// The rolls of each point's frame about its approach axis, rad; at least
    /// one, each of magnitude at most 1e6. Absent: `[0]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rolls: Option<Vec<f64>>,
}

/// How the object's angular rates enter `G` and `D`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum WireAngularRates {
    /// The object's angular velocity `omega` (the default): C is constant
    /// along the task.
    Velocity,
    /// The Euler-angle rates `etadot`, the paper's eq. (1) literally: `G`
    /// becomes `diag(I3, (R S_obj)^T) G` and D is divided by `cos(pitch)^2`.
    Euler,
}

/// The limit checks' switches: the same as a planar scenario's.
pub use super::super::wire::WireLimits;
