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
//! Reading order: [`input`] (what is drawn), [`triangulate`] (where the
//! field lives), [`field`] (interpolation and bands), [`colour`], [`svg`],
//! [`png`].

pub mod colour;
pub mod field;
pub mod input;
pub mod png;
pub mod svg;
pub mod triangulate;

pub use input::{MapInput, MapPoint};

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
    let (width, height) = (options.width, options.height);
    if !SIZE_RANGE.contains(&width) || !SIZE_RANGE.contains(&height) {
        return Err(MapError::BadSize { width, height });
    }
    if !(1..=MAX_BANDS).contains(&options.bands) {
        return Err(MapError::BadBands {
            bands: options.bands,
        });
    }
    let finite = |v: nalgebra::Vector2<f64>| v.x.is_finite() && v.y.is_finite();
    if let Some(p) = input
        .points
        .iter()
        .find(|p| !finite(p.point) || p.value.is_some_and(|v| !v.is_finite()))
    {
        return Err(MapError::NotFinite { id: p.id.clone() });
    }
    let points = input.points.len();
    let ends = input.segments.iter().flat_map(|&(a, b)| [a, b]);
    if let Some(index) = input
        .best
        .iter()
        .copied()
        .chain(ends)
        .find(|&i| i >= points)
    {
        return Err(MapError::NoSuchPoint { index, points });
    }
    Ok(())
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
