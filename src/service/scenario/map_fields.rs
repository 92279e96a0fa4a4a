//! The map request's own choices (`POST /v1/map`, `graspmap map`): the term
//! shown, the branch per candidate, and the picture's size and bands, with
//! the ranges the service validates. They sit on the service's side of the
//! map/service boundary: the map reads them, the service never reads the map.

use std::fmt;
use std::ops::RangeInclusive;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

/// The smallest and largest picture side, px.
pub const SIZE_RANGE: RangeInclusive<u32> = 200..=4096;
/// The most bands a map may have.
pub const MAX_BANDS: usize = 64;

/// The term a map shows (docs/model.md §3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum Term {
    /// The MAG index.
    #[default]
    Mag,
    /// The C-index (grasp isotropy).
    C,
    /// The D-index (dexterity).
    D,
    /// The R-index (power).
    R,
    /// The largest joint torque over its torque limit (lower is better;
    /// no value where no joint has a torque limit).
    #[serde(rename = "peak_torque_ratio")]
    PeakTorqueRatio,
}

impl Term {
    /// The term's name, as the colour bar's caption.
    pub fn label(self) -> &'static str {
        match self {
            Term::Mag => "MAG index",
            Term::C => "C-index",
            Term::D => "D-index",
            Term::R => "R-index",
            Term::PeakTorqueRatio => "peak torque ratio",
        }
    }

    /// Whether a lower value is the better one (a candidate's value in a
    /// ranking map is then its lowest, and the one-arm map marks the lowest).
    pub fn lower_is_better(self) -> bool {
        matches!(self, Term::PeakTorqueRatio)
    }

    /// The better of two values.
    pub fn better(self, a: f64, b: f64) -> f64 {
        if self.lower_is_better() {
            a.min(b)
        } else {
            a.max(b)
        }
    }
}

/// Which branch's value a single-arm map shows per candidate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum BranchChoice {
    /// Each candidate's `best_branch` (the feasible one with the higher `mag`).
    #[default]
    Best,
    /// The positive branch.
    Positive,
    /// The negative branch.
    Negative,
}

/// A word that names no [`Term`] or [`BranchChoice`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{given:?} is not one of {expected}")]
pub struct UnknownChoice {
    pub given: String,
    pub expected: &'static str,
}

impl FromStr for Term {
    type Err = UnknownChoice;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "mag" => Ok(Term::Mag),
            "c" => Ok(Term::C),
            "d" => Ok(Term::D),
            "r" => Ok(Term::R),
            "peak_torque_ratio" => Ok(Term::PeakTorqueRatio),
            _ => Err(UnknownChoice {
                given: s.to_owned(),
                expected: "mag, c, d, r, peak_torque_ratio",
            }),
        }
    }
}

impl FromStr for BranchChoice {
    type Err = UnknownChoice;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "best" => Ok(BranchChoice::Best),
            "positive" => Ok(BranchChoice::Positive),
            "negative" => Ok(BranchChoice::Negative),
            _ => Err(UnknownChoice {
                given: s.to_owned(),
                expected: "best, positive, negative",
            }),
        }
    }
}

impl fmt::Display for BranchChoice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            BranchChoice::Best => "best",
            BranchChoice::Positive => "positive",
            BranchChoice::Negative => "negative",
        })
    }
}

/// The picture's size and the number of bands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MapOptions {
    /// Width, px, within [`SIZE_RANGE`].
    pub width: u32,
    /// Height, px, within [`SIZE_RANGE`].
    pub height: u32,
    /// Filled bands between the least and the greatest shown value, 1 to
    /// [`MAX_BANDS`].
    pub bands: usize,
}

impl Default for MapOptions {
    fn default() -> Self {
        Self {
            width: 800,
            height: 560,
            bands: 10,
        }
    }
}
