//! The map's one work path, which `POST /v1/map` and `graspmap map` share
//! so that they give the same bytes: a validated map request of either form
//! evaluated (one arm) or ranked (every configuration of the cooperating
//! arms) on the CPU pool, its answer read into the map's input, drawn as
//! SVG or PNG. The caller checks the synchronous limits before; this path
//! checks how many configurations a cooperative map keeps.

use std::sync::atomic::AtomicBool;

use super::{
    render_png, render_spatial_png, render_spatial_svg, render_svg, MapError, MapInput,
    SpatialMapInput,
};
use crate::service::scenario::{FieldError, MapTask};
use crate::service::spatial::work::{self as spatial, Progress};
use crate::service::work::{self, Cost, Extras};
use graspmap_engine::compute::Pool;
use graspmap_engine::Error;

/// The picture's format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Svg,
    Png,
}

impl Format {
    /// Its media type.
    pub const fn media(self) -> &'static str {
        match self {
            Format::Svg => "image/svg+xml",
            Format::Png => "image/png",
        }
    }
}

/// Why a map was not drawn.
#[derive(Debug, Clone, PartialEq)]
pub enum MapFailure {
    /// The engine stopped: the request was cancelled, or its set is too
    /// large to count.
    Engine(Error),
    /// A cooperative map would keep more configurations than its limit
    /// (a spatial one counted once the IK has run).
    TooManyConfigurations {
        /// The configurations of the set.
        configurations: u64,
        /// The limit.
        max: u64,
    },
    /// The map cannot be drawn from the answer.
    Map(MapError),
}

impl From<Error> for MapFailure {
    fn from(error: Error) -> Self {
        Self::Engine(error)
    }
}

impl From<MapError> for MapFailure {
    fn from(error: MapError) -> Self {
        Self::Map(error)
    }
}

impl MapFailure {
    /// The problem of [`MapFailure::TooManyConfigurations`], at `/candidates`.
    pub fn too_many(configurations: u64, max: u64) -> FieldError {
        FieldError {
            pointer: "/candidates".to_owned(),
            detail: format!(
                "a cooperative map scores every configuration: this one has {configurations}, \
                 the limit is {max}; use fewer candidates or a one-arm map"
            ),
        }
    }
}

/// Every one of `configurations` rows, when they are at most `max`.
fn every(configurations: u64, max: u64) -> Result<usize, MapFailure> {
    if configurations > max {
        return Err(MapFailure::TooManyConfigurations {
            configurations,
            max,
        });
    }
    Ok(usize::try_from(configurations).unwrap_or(usize::MAX))
}

/// The map of `task` in `format`: a cooperative map keeps at most
/// `max_configurations` configurations. Polls `stop` while the engine
/// works and reports its progress (a planar one-arm map reports none).
pub fn draw(
    task: &MapTask,
    format: Format,
    max_configurations: u64,
    pool: &Pool,
    stop: &AtomicBool,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<Vec<u8>, MapFailure> {
    match task {
        MapTask::Planar(w) => {
            let input = if let [arm] = w.arms[..] {
                let answer =
                    work::evaluate_until(pool, &w.scenario, arm, &Extras::default(), stop)?;
                MapInput::from_evaluation(&w.scenario, &answer, w.term, w.branch)
            } else {
                let total =
                    Cost::of(&w.scenario, w.arms.len()).map_or(u64::MAX, |c| c.configurations);
                let all = every(total, max_configurations)?;
                let swept = |done| progress(Progress::Sweeping { done, total });
                let answer = work::rank(pool, &w.scenario, &w.arms, all, stop, &swept)?;
                MapInput::from_ranking(&w.scenario, &answer, w.term, w.branch, w.top)?
            };
            Ok(match format {
                Format::Svg => render_svg(&input, &w.options)?.into_bytes(),
                Format::Png => render_png(&input, &w.options)?,
            })
        }
        MapTask::Spatial(w) => {
            let input = if let [arm] = w.arms[..] {
                let answer = spatial::evaluate(pool, &w.scenario, arm, false, stop, progress)?;
                SpatialMapInput::from_evaluation(&w.scenario, &answer, w.term)
            } else {
                let keep = |total| every(total, max_configurations);
                let answer =
                    spatial::rank(pool, &w.scenario, &w.arms, false, keep, stop, progress)?;
                SpatialMapInput::from_ranking(&w.scenario, &answer, w.term, w.top)?
            };
            Ok(match format {
                Format::Svg => render_spatial_svg(&input, &w.options)?.into_bytes(),
                Format::Png => render_spatial_png(&input, &w.options)?,
            })
        }
    }
}
