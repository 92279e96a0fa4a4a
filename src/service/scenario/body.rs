//! The request bodies: a scenario alone ([`WireScenario`], the `scenario`
//! of a job), and the flat bodies of `/v1/evaluate` and `/v1/pairs`, whose
//! own fields sit beside the scenario's. The scenario's fields are written
//! once, in a macro, because `#[serde(flatten)]` does not combine with
//! `deny_unknown_fields`.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use super::candidates::WireCandidates;
use super::map_fields::{BranchChoice, Term};
use super::parse::{map_only, option_map, option_vec_of_maps, vec_of_maps};
use super::spatial::{WireAngularRates, WireVector};
use super::wire::{
    WireArm, WireBranch, WireDexterity, WireLimits, WireNormalization, WireObject, WirePower,
    WireTrajectory, WireWeights,
};

/// Borrowed views of the scenario's fields, whichever request holds them.
pub(super) struct Fields<'a> {
    pub object: &'a WireObject,
    pub manipulators: &'a [WireArm],
    pub trajectory: &'a WireTrajectory,
    pub candidates: &'a WireCandidates,
    pub weights: Option<&'a WireWeights>,
    pub normalization: Option<WireNormalization>,
    pub dexterity: Option<WireDexterity>,
    pub power: Option<WirePower>,
    pub length_scale: Option<f64>,
    pub gravity: Option<WireVector>,
    pub branches: Option<&'a [WireBranch]>,
    pub angular_rates: Option<WireAngularRates>,
    pub limits: Option<WireLimits>,
    pub notes: Option<&'a str>,
}

/// Writes a request struct holding the scenario's fields (written here once)
/// beside the endpoint's own ones, flat, because `#[serde(flatten)]` does
/// not combine with `deny_unknown_fields`.
macro_rules! scenario_struct {
    // A scenario alone: nothing to split off.
    ($(#[$meta:meta])* pub struct $name:ident {}) => {
        scenario_struct!(@struct $(#[$meta])* $name {});
    };
    // A request: the scenario's fields and its own.
    (
        $(#[$meta:meta])*
        pub struct $name:ident {
            $( $(#[$own_meta:meta])* pub $own:ident: $own_ty:ty, )+
        }
    ) => {
        scenario_struct!(@struct $(#[$meta])* $name { $( $(#[$own_meta])* pub $own: $own_ty, )+ });

        impl $name {
            /// Splits the request into its scenario and its own fields.
            pub fn into_parts(self) -> (WireScenario, $($own_ty),+) {
                let scenario = WireScenario {
                    object: self.object,
                    manipulators: self.manipulators,
                    trajectory: self.trajectory,
                    candidates: self.candidates,
                    weights: self.weights,
                    normalization: self.normalization,
                    dexterity: self.dexterity,
                    power: self.power,
                    length_scale: self.length_scale,
                    gravity: self.gravity,
                    branches: self.branches,
                    angular_rates: self.angular_rates,
                    limits: self.limits,
                    notes: self.notes,
                };
                (scenario, $(self.$own),+)
            }
        }
    };
    (
        @struct $(#[$meta:meta])* $name:ident {
            $( $(#[$own_meta:meta])* pub $own:ident: $own_ty:ty, )*
        }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, PartialEq, Deserialize, Serialize, ToSchema)]
        #[serde(deny_unknown_fields)]
        pub struct $name {
            /// The rigid object.
            #[serde(deserialize_with = "map_only")]
            pub object: WireObject,
            /// The arms: at least 1, at most the service's documented limit
            /// (8 by default), with unique names.
            #[serde(deserialize_with = "vec_of_maps")]
            #[schema(min_items = 1)]
            pub manipulators: Vec<WireArm>,
            /// The object's CoM trajectory.
            #[serde(deserialize_with = "map_only")]
            pub trajectory: WireTrajectory,
            /// The candidate contact points: a list (at least 1, at most the
            /// service's documented limit, 10000 by default, with unique ids)
            /// or generated from the outline.
            pub candidates: WireCandidates,
            /// The weights of the C, D and R terms. Absent: 1/3 each.
            #[serde(default, deserialize_with = "option_map", skip_serializing_if = "Option::is_none")]
            pub weights: Option<WireWeights>,
            /// How the D and P maxima are taken. Absent: `global`.
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub normalization: Option<WireNormalization>,
            /// Which `J*` the D term uses. Absent: `contact`.
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub dexterity: Option<WireDexterity>,
            /// How an arm's power is summed. Absent: `net`.
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub power: Option<WirePower>,
            /// The length the grasp matrix's offsets are divided by, m; from
            /// 1e-9 to 1e6. Absent: 1 m.
            #[serde(default, skip_serializing_if = "Option::is_none")]
            #[schema(minimum = 1e-9, maximum = 1e6)]
            pub length_scale: Option<f64>,
            /// Gravitational acceleration in the world frame, m/s²; each of
            /// magnitude at most 1e6: `[gx, gy]` in a planar scenario (absent:
            /// `[0, -9.81]`), `[gx, gy, gz]` in a spatial one (absent:
            /// `[0, 0, -9.81]`).
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub gravity: Option<WireVector>,
            /// The IK branches to evaluate: at least one, each at most once;
            /// answered in the order positive, negative. Planar scenarios only
            /// (a spatial arm has its own `branches`). Absent: both.
            #[serde(default, skip_serializing_if = "Option::is_none")]
            #[schema(min_items = 1, max_items = 2)]
            pub branches: Option<Vec<WireBranch>>,
            /// How the object's angular rates enter `G` and `D`. Spatial
            /// scenarios only. Absent: `velocity`.
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub angular_rates: Option<WireAngularRates>,
            /// Which limit checks run (joint ranges, joint rates, joint
            /// torques). Absent: all three.
            #[serde(default, deserialize_with = "option_map", skip_serializing_if = "Option::is_none")]
            pub limits: Option<WireLimits>,
            /// Free text for the user, ignored by the maths: at most the
            /// service's documented limit of characters (10000 by default).
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub notes: Option<String>,
            $( $(#[$own_meta])* pub $own: $own_ty, )*
        }

        impl $name {
            /// Borrowed views of the scenario's fields.
            pub(super) fn fields(&self) -> Fields<'_> {
                Fields {
                    object: &self.object,
                    manipulators: &self.manipulators,
                    trajectory: &self.trajectory,
                    candidates: &self.candidates,
                    weights: self.weights.as_ref(),
                    normalization: self.normalization,
                    dexterity: self.dexterity,
                    power: self.power,
                    length_scale: self.length_scale,
                    gravity: self.gravity,
                    branches: self.branches.as_deref(),
                    angular_rates: self.angular_rates,
                    limits: self.limits,
                    notes: self.notes.as_deref(),
                }
            }
        }
    };
}

/// One configuration of a one-arm evaluation whose time series to answer:
/// a candidate and, in a planar scenario, its `branch`, in a spatial one
/// its IK `solution` (each form refuses the other's field).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct WireSeriesRequest {
    /// The candidate's id.
    pub id: String,
    /// Planar scenarios: the branch, one of the requested branches
    /// (required).
    // Read as text, so that a spatial scenario's refusal says what to give
    // instead whatever label a client wrote.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<WireBranch>)]
    pub branch: Option<String>,
    /// Spatial scenarios: the solution's number in the full order, as in
    /// `results[].solutions[].solution` (required): one listed for the
    /// candidate.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub solution: Option<usize>,
}

scenario_struct! {
    /// A scenario (docs/scenario.md): the object, the arms, the trajectory, the
    /// candidates and the settings. A job request carries one as its
    /// `scenario`.
    pub struct WireScenario {}
}

scenario_struct! {
    /// The body of `POST /v1/evaluate`: a scenario and the arm to evaluate.
    pub struct EvaluateRequest {
        /// The name of the arm to evaluate. Absent: the first manipulator.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub manipulator: Option<String>,
        /// `true` adds `pareto` to the answer: the feasible configurations
        /// that no other beats on all of `c`, `d`, `r`. Absent: false.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub pareto: Option<bool>,
        /// Configurations whose time series to add to the answer (at most the
        /// service's documented limit, 16 by default; each a candidate id and a
        /// requested branch, or in a spatial scenario a listed solution's
        /// number). Absent: none.
        #[serde(default, deserialize_with = "option_vec_of_maps", skip_serializing_if = "Option::is_none")]
        pub series: Option<Vec<WireSeriesRequest>>,
    }
}

scenario_struct! {
    /// The body of `POST /v1/pairs`: a scenario, the cooperating arms and the
    /// length of the ranking.
    pub struct PairsRequest {
        /// The names of the cooperating arms, at least two, each once. Absent:
        /// the first two manipulators.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        #[schema(min_items = 2)]
        pub arms: Option<Vec<String>>,
        /// How many ranking rows to answer: from 1 to the service's documented
        /// limit. Absent: 20.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        #[schema(minimum = 1)]
        pub top: Option<u64>,
        /// `true` adds `pareto` to the answer: the feasible configurations
        /// that no other beats on all of `c`, `d`, `r`. Absent: false.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub pareto: Option<bool>,
    }
}

scenario_struct! {
    /// The body of `POST /v1/map`: a scenario, what to show, and the image's
    /// size. Without `arms`, the map of one arm's evaluation; with `arms`,
    /// the map of their cooperation (each candidate's best value over the
    /// configurations that use it) with the best pairs drawn.
    pub struct MapRequest {
        /// The arm of a one-arm map. Absent: the first manipulator.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub manipulator: Option<String>,
        /// The cooperating arms of a cooperative map, at least two, each once.
        /// Absent: a one-arm map.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        #[schema(min_items = 2)]
        pub arms: Option<Vec<String>>,
        /// A cooperative map's best distinct pairs to draw, 1 to 50. Absent: 5.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        #[schema(minimum = 1, maximum = 50)]
        pub top: Option<u64>,
        /// The term shown. Absent: `mag`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub term: Option<Term>,
        /// The branch shown per candidate: a one-arm map's, or with `arms` the
        /// configurations with every arm on it (`best`: any). A spatial
        /// scenario takes `best` only (its arms' `branches` choose the labels
        /// evaluated). Absent: `best`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub branch: Option<BranchChoice>,
        /// Image width, px, 200 to 4096. Absent: 800.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        #[schema(minimum = 200, maximum = 4096)]
        pub width: Option<u32>,
        /// Image height, px, 200 to 4096. Absent: 560.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        #[schema(minimum = 200, maximum = 4096)]
        pub height: Option<u32>,
        /// Contour bands, 1 to 64. Absent: 10.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        #[schema(minimum = 1, maximum = 64)]
        pub bands: Option<u32>,
    }
}
