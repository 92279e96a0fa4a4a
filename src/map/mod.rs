//! The Object Grasping Map (the paper's Fig. 5): the object's outline with
//! its holes, the chosen term interpolated linearly between the candidates
//! over a constrained Delaunay triangulation that stays inside the object,
//! filled contour bands with a colour bar, the candidates labelled with
//! their ids, the best one marked, and for a cooperative evaluation the
//! best pairs as segments. SVG, or PNG through resvg.
//!
//! A pure renderer: [`MapInput`] in, a document out; no HTTP, no I/O. The
//! builders [`MapInput::from_evaluation`] and [`MapInput::from_ranking`]
//! read the service's answers.
//!
//! A spatial scenario's map is three orthographic views of the object
//! frame with the candidates as coloured markers ([`SpatialMapInput`],
//! [`render_spatial_svg`]); it has no field, so it needs no triangle, and a
//! set with nothing feasible is still drawn (every marker open).
//!
//! [`work::draw`] is the one path from a validated request of either form
//! to the picture's bytes, which HTTP and the command line share.
//!
//! Reading order: [`input`] (what is drawn), [`triangulate`] (where the
//! field lives), [`field`] (interpolation and bands), [`colour`], [`svg`],
//! [`png`]; [`spatial`] and [`views`] for the spatial map; [`work`].

pub mod colour;
pub mod field;
pub mod input;
pub mod png;
pub mod spatial;
pub mod svg;
pub mod triangulate;
pub mod views;
pub mod work;

pub use input::{MapInput, MapPoint};
pub use spatial::{ArmBase, SpatialMapInput, SpatialPoint};

use crate::service::scenario::{MapOptions, MAX_BANDS, SIZE_RANGE};
use field::{Field, Levels};
use triangulate::{convex_hull, Region};

/// Why a map cannot be drawn.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MapError {
    /// The field needs a triangle: three feasible candidates, not all on one
    /// line, spanning a triangle inside the object.
    #[error(
        "too few candidates to draw a field: {feasible} feasible, and a map needs at least 3 \
         feasible candidates that are not all on one line and span a triangle inside the object"
    )]
    TooFewCandidates { feasible: usize },
    /// The picture's size is outside [`SIZE_RANGE`].
    #[error(
        "the picture must be {} to {} px on each side (got {width} × {height})",
        SIZE_RANGE.start(),
        SIZE_RANGE.end()
    )]
    BadSize { width: u32, height: u32 },
    /// The number of bands is outside `1..=MAX_BANDS`.
    #[error("the map needs 1 to {MAX_BANDS} bands (got {bands})")]
    BadBands { bands: usize },
    /// A candidate's point or value is not a finite number.
    #[error("candidate {id:?} has a point or value that is not a finite number")]
    NotFinite { id: String },
    /// A marked candidate or a segment's end names no candidate.
    #[error("index {index} names no candidate (there are {points})")]
    NoSuchPoint { index: usize, points: usize },
    /// A ranking names a candidate the scenario does not have.
    #[error("the ranking names candidate {id:?}, which the scenario does not have")]
    UnknownCandidate { id: String },
    /// The renderer failed (a broken invariant, not bad input).
    #[error("rendering failed: {0}")]
    Render(String),
}

fn check(input: &MapInput, options: &MapOptions) -> Result<(), MapError> {
    check_options(options)?;
    let finite = |v: nalgebra::Vector2<f64>| v.x.is_finite() && v.y.is_finite();
    if let Some(p) = input
        .points
        .iter()
        .find(|p| !finite(p.point) || p.value.is_some_and(|v| !v.is_finite()))
    {
        return Err(MapError::NotFinite { id: p.id.clone() });
    }
    check_indices(input.points.len(), &input.best, &input.segments)
}

fn check_options(options: &MapOptions) -> Result<(), MapError> {
    let (width, height) = (options.width, options.height);
    if !SIZE_RANGE.contains(&width) || !SIZE_RANGE.contains(&height) {
        return Err(MapError::BadSize { width, height });
    }
    if !(1..=MAX_BANDS).contains(&options.bands) {
        return Err(MapError::BadBands {
            bands: options.bands,
        });
    }
    Ok(())
}

/// Every marked index and segment end names one of `points` candidates.
fn check_indices(
    points: usize,
    best: &[usize],
    segments: &[(usize, usize)],
) -> Result<(), MapError> {
    let ends = segments.iter().flat_map(|&(a, b)| [a, b]);
    if let Some(index) = best.iter().copied().chain(ends).find(|&i| i >= points) {
        return Err(MapError::NoSuchPoint { index, points });
    }
    Ok(())
}

fn check_spatial(input: &SpatialMapInput, options: &MapOptions) -> Result<(), MapError> {
    check_options(options)?;
    let finite = |v: &nalgebra::Vector3<f64>| v.iter().all(|c| c.is_finite());
    if let Some(p) = input
        .points
        .iter()
        .find(|p| !finite(&p.point) || p.value.is_some_and(|v| !v.is_finite()))
    {
        return Err(MapError::NotFinite { id: p.id.clone() });
    }
    if let Some(b) = input.bases.iter().find(|b| !finite(&b.point)) {
        return Err(MapError::NotFinite { id: b.name.clone() });
    }
    if input.size.is_some_and(|s| !finite(&s)) {
        return Err(MapError::NotFinite {
            id: "the box".to_owned(),
        });
    }
    check_indices(input.points.len(), &input.best, &input.segments)
}

/// The map of a spatial scenario, its three views, as an SVG document.
pub fn render_spatial_svg(
    input: &SpatialMapInput,
    options: &MapOptions,
) -> Result<String, MapError> {
    check_spatial(input, options)?;
    views::draw(input, options).map_err(|_| MapError::Render("formatting the SVG".to_owned()))
}

/// The map of a spatial scenario as a PNG image.
pub fn render_spatial_png(
    input: &SpatialMapInput,
    options: &MapOptions,
) -> Result<Vec<u8>, MapError> {
    let svg = render_spatial_svg(input, options)?;
    png::rasterize(&svg, options.width, options.height)
}

/// The object: the input's outline, or the candidates' convex hull.
fn region(input: &MapInput) -> Region {
    let outline = if input.outline.len() >= 3 {
        input.outline.clone()
    } else {
        convex_hull(&input.points.iter().map(|p| p.point).collect::<Vec<_>>())
    };
    Region {
        outline,
        holes: input.holes.clone(),
    }
}

/// The map as an SVG document.
pub fn render_svg(input: &MapInput, options: &MapOptions) -> Result<String, MapError> {
    check(input, options)?;
    let region = region(input);
    let (points, values): (Vec<_>, Vec<_>) = input
        .points
        .iter()
        .filter_map(|p| p.value.map(|v| (p.point, v)))
        .unzip();
    let levels = Levels::spanning(&values, options.bands);
    let field = Field::new(&region, points, values)?;
    let bands = field.bands(&levels)?;
    svg::draw(input, &region, &field, &levels, &bands, options)
        .map_err(|_| MapError::Render("formatting the SVG".to_owned()))
}

/// The map as a PNG image of `options.width` × `options.height` px.
pub fn render_png(input: &MapInput, options: &MapOptions) -> Result<Vec<u8>, MapError> {
    let svg = render_svg(input, options)?;
    png::rasterize(&svg, options.width, options.height)
}

#[cfg(test)]
mod tests;
#[cfg(test)]
mod views_tests;
