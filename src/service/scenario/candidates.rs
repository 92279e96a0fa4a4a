//! Candidates on the wire: a list of points, or generated from the outline
//! (issue 5): `{"grid": {"spacing": s}}` inside it, `{"along_outline":
//! {"spacing": s}}` on it. Lengths in the object frame, m.
//!
//! The generated order, and so the ids (`"1"`, `"2"`, … by position), is
//! deterministic and documented:
//! - `grid`: the points `(x_min + i s, y_min + j s)` of the outline's
//!   bounding box, row by row (`j`, that is `y`, ascending, then `i`, `x`,
//!   ascending), that lie inside the outline or on its boundary (within
//!   1e-9 m) and not strictly inside a hole;
//! - `along_outline`: points along the outline's edges in the order its
//!   vertices are given, starting at vertex 0 and every `s` of arc length
//!   after it, while the arc length is below the perimeter (so the start is
//!   not repeated).

use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use super::parse::{map_only, vec_of_maps};
use super::spatial::WireBoxFaces;
use super::wire::WireCandidate;

/// The spacing of generated candidates.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct WireSpacing {
    /// The distance between neighbouring candidates, m; from 1e-9 to 1e6.
    pub spacing: f64,
}

/// Generated candidates: from the object's outline (`grid`, `along_outline`;
/// planar scenarios), or on the faces of its box (`box_faces`; spatial
/// scenarios). The shape they need must be given.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum WireGenerator {
    /// A square grid inside the outline, row by row from its bounding box's
    /// lower-left corner.
    Grid(#[serde(deserialize_with = "map_only")] WireSpacing),
    /// Points along the outline from vertex 0, every `spacing` of arc length.
    AlongOutline(#[serde(deserialize_with = "map_only")] WireSpacing),
    /// Contact frames on the six faces of `object.box`, in the order `+x`,
    /// `−x`, `+y`, `−y`, `+z`, `−z`: on each face a grid of equal cells
    /// (`floor(a/spacing + 1e-9)` along each edge `a`, at least one), each
    /// frame's z axis into the object, rolls innermost.
    BoxFaces(#[serde(deserialize_with = "map_only")] WireBoxFaces),
}

/// The candidate contact points: a list, or a generator.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
#[serde(untagged)]
pub enum WireCandidates {
    /// At least 1, at most the service's documented limit (10000 by
    /// default), with unique ids.
    List(Vec<WireCandidate>),
    /// Generated from the outline; ids `"1"`, `"2"`, … in the documented order.
    Generated(WireGenerator),
}

impl<'de> Deserialize<'de> for WireCandidates {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Either;
        impl<'de> Visitor<'de> for Either {
            type Value = WireCandidates;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str(
                    "an array of candidates or an object {\"grid\": …}, {\"along_outline\": …} \
                     or {\"box_faces\": …}",
                )
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Self::Value, A::Error> {
                vec_of_maps(de::value::SeqAccessDeserializer::new(seq)).map(WireCandidates::List)
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Self::Value, A::Error> {
                WireGenerator::deserialize(de::value::MapAccessDeserializer::new(map))
                    .map(WireCandidates::Generated)
            }
        }
        deserializer.deserialize_any(Either)
    }
}
