//! The map of a spatial scenario as SVG: three orthographic views of the
//! object frame on one length scale, laid out as an engineering drawing —
//! the top view (looking down −z: x right, y up) above the front view
//! (looking along +y: x right, z up), the side view (looking along −x:
//! y right, z up) right of the front view, so x lines up between top and
//! front and z between front and side.
//!
//! Each view holds the box's outline, every candidate as a marker filled
//! with its value's band colour (open when it has none), the best ringed,
//! the best pairs as segments and the arms' bases (a diamond where the base
//! falls inside the view, else an arrow at the view's edge pointing toward
//! it). One colour bar and one metre scale serve all three. Where markers
//! coincide in a view (a point seen through the box, or one point with
//! several rolls) the better value is drawn on top; markers shrink with the
//! distance between neighbouring positions so a dense set stays a pattern of
//! colours, and ids are written only where they do not overlap.
//!
//! Frames and units: the object frame (m) into the picture (px, y down).

use std::collections::HashMap;
use std::fmt::{self, Write};

use nalgebra::{Vector2, Vector3};

use super::colour::band_colour;
use super::field::Levels;
use super::spatial::SpatialMapInput;
use super::svg::{
    begin, colour_bar, end, escape, note_start, BAR_COLUMN, FOOTER_HEIGHT, MARGIN, TITLE_HEIGHT,
};
use super::MapOptions;

/// The room for a view's caption above it, px.
const CAPTION: f64 = 18.0;
/// The gap between views, px.
const GAP: f64 = 26.0;
/// The largest and smallest marker radius, px.
pub const MARKER_MAX: f64 = 4.5;
pub const MARKER_MIN: f64 = 1.2;
/// A marker's radius is this share of the distance to the nearest other
/// marker position (capped by [`MARKER_MAX`]), so neighbours never touch.
pub const MARKER_SHARE: f64 = 0.4;
/// Positions closer than this are one position (coinciding markers), px.
const SAME: f64 = 0.05;
/// The most ids written per view; [`MAX_LABELS_DENSE`] once markers shrink
/// below their full size (a dense set: the colours say more than digits).
pub const MAX_LABELS: usize = 24;
pub const MAX_LABELS_DENSE: usize = 8;
/// The clear space kept around every id, px.
const LABEL_CLEAR: f64 = 6.0;
/// A label's box: about 0.6 em per character of the 11 px face.
const LABEL_CHAR: f64 = 6.6;
const LABEL_HEIGHT: f64 = 12.0;
/// The drawn area reaches this share of the largest extent beyond the box
/// and the candidates on every side.
const PAD: f64 = 0.08;

/// One of the three views.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum View {
    /// Looking down −z: x right, y up.
    Top,
    /// Looking along +y: x right, z up.
    Front,
    /// Looking along −x: y right, z up.
    Side,
}

impl View {
    pub const ALL: [View; 3] = [View::Top, View::Front, View::Side];

    /// The object-frame axes drawn right and up (0: x, 1: y, 2: z).
    pub fn axes(self) -> (usize, usize) {
        match self {
            View::Top => (0, 1),
            View::Front => (0, 2),
            View::Side => (1, 2),
        }
    }

    /// The view's id in the SVG.
    pub fn id(self) -> &'static str {
        match self {
            View::Top => "view-top",
            View::Front => "view-front",
            View::Side => "view-side",
        }
    }

    fn caption(self) -> &'static str {
        match self {
            View::Top => "top: looking down −z",
            View::Front => "front: looking along +y",
            View::Side => "side: looking along −x",
        }
    }

    /// The point's coordinates drawn right and up.
    pub fn project(self, p: &Vector3<f64>) -> Vector2<f64> {
        let (u, v) = self.axes();
        Vector2::new(p[u], p[v])
    }
}

const AXIS_NAMES: [&str; 3] = ["x", "y", "z"];

/// Where the object frame goes in the picture: one scale, the drawn range
/// of each axis, and each view's rectangle.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// px per m, the same in every view.
    pub scale: f64,
    /// The drawn range of x, y, z, m.
    pub min: Vector3<f64>,
    pub max: Vector3<f64>,
    /// The left edge of the first column (top and front views) and of the
    /// second (side view), px.
    pub columns: [f64; 2],
    /// The top edge of the first row (top view) and of the second (front
    /// and side views), px.
    pub rows: [f64; 2],
}

impl Layout {
    /// The layout of the box and the candidates in a picture of
    /// `width` × `height` px.
    pub fn fit(input: &SpatialMapInput, width: u32, height: u32) -> Self {
        let (mut min, mut max) = (
            Vector3::repeat(f64::INFINITY),
            Vector3::repeat(f64::NEG_INFINITY),
        );
        let half = input.size.map(|s| s / 2.0);
        for p in half
            .iter()
            .flat_map(|h| [-h, *h])
            .chain(input.points.iter().map(|p| p.point))
        {
            min = min.inf(&p);
            max = max.sup(&p);
        }
        if !min.x.is_finite() {
            (min, max) = (Vector3::repeat(-0.05), Vector3::repeat(0.05));
        }
        let pad = (PAD * (max - min).max()).max(0.01);
        let (min, max) = (min.add_scalar(-pad), max.add_scalar(pad));
        let extent = max - min;
        let area_w = (f64::from(width) - 2.0 * MARGIN - BAR_COLUMN - GAP).max(1.0);
        let area_h =
            (f64::from(height) - TITLE_HEIGHT - FOOTER_HEIGHT - 2.0 * CAPTION - GAP).max(1.0);
        let scale = (area_w / (extent.x + extent.y)).min(area_h / (extent.y + extent.z));
        let left = MARGIN + 0.5 * (area_w - scale * (extent.x + extent.y));
        let top = TITLE_HEIGHT + CAPTION + 0.5 * (area_h - scale * (extent.y + extent.z));
        Self {
            scale,
            min,
            max,
            columns: [left, left + scale * extent.x + GAP],
            rows: [top, top + scale * extent.y + GAP + CAPTION],
        }
    }

    /// The view's rectangle `[left, top, right, bottom]`, px.
    pub fn rect(&self, view: View) -> [f64; 4] {
        let (u, v) = view.axes();
        let (left, top) = match view {
            View::Top => (self.columns[0], self.rows[0]),
            View::Front => (self.columns[0], self.rows[1]),
            View::Side => (self.columns[1], self.rows[1]),
        };
        let extent = self.max - self.min;
        [
            left,
            top,
            left + extent[u] * self.scale,
            top + extent[v] * self.scale,
        ]
    }

    /// Where `p` (object frame, m) lands in `view`, px.
    pub fn px(&self, view: View, p: &Vector3<f64>) -> Vector2<f64> {
        let (u, v) = view.axes();
        let [left, top, ..] = self.rect(view);
        Vector2::new(
            left + (p[u] - self.min[u]) * self.scale,
            top + (self.max[v] - p[v]) * self.scale,
        )
    }
}

/// The marker radius for positions `at` (px): [`MARKER_SHARE`] of the
/// smallest distance between two distinct positions, within
/// [`MARKER_MIN`]..=[`MARKER_MAX`]. A grid of cells as large as the distance
/// that gives the largest marker, so only neighbouring cells are compared.
pub fn marker_radius(at: &[Vector2<f64>]) -> f64 {
    let reach = MARKER_MAX / MARKER_SHARE;
    let floor = MARKER_MIN / MARKER_SHARE;
    let cell = |p: &Vector2<f64>| ((p.x / reach).floor() as i64, (p.y / reach).floor() as i64);
    let mut grid: HashMap<(i64, i64), Vec<Vector2<f64>>> = HashMap::new();
    let mut nearest = reach;
    for p in at {
        let (cx, cy) = cell(p);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for q in grid.get(&(cx + dx, cy + dy)).into_iter().flatten() {
                    let d = (p - q).norm();
                    if d > SAME {
                        nearest = nearest.min(d);
                    }
                }
            }
        }
        if nearest <= floor {
            return MARKER_MIN;
        }
        let list = grid.entry((cx, cy)).or_default();
        // One copy of each position: coinciding markers add no work.
        if !list.iter().any(|q| (p - q).norm() <= SAME) {
            list.push(*p);
        }
    }
    (MARKER_SHARE * nearest).clamp(MARKER_MIN, MARKER_MAX)
}

/// The order candidates are drawn in: without a value first, then from the
/// worst value to the best (ties in the input's order), so where markers
/// coincide the best is on top.
pub fn drawing_order(input: &SpatialMapInput) -> Vec<usize> {
    let mut order: Vec<usize> = (0..input.points.len()).collect();
    order.sort_by(
        |&a, &b| match (input.points[a].value, input.points[b].value) {
            (None, None) => std::cmp::Ordering::Equal,
            (None, Some(_)) => std::cmp::Ordering::Less,
            (Some(_), None) => std::cmp::Ordering::Greater,
            (Some(x), Some(y)) if input.lower_is_better => y.total_cmp(&x),
            (Some(x), Some(y)) => x.total_cmp(&y),
        },
    );
    order
}

/// A length for the scale bar: 1, 2 or 5 × 10^k m, at most `longest` m.
pub fn scale_length(longest: f64) -> f64 {
    let power = 10f64.powf(longest.log10().floor());
    [5.0, 2.0, 1.0]
        .into_iter()
        .map(|m| m * power)
        .find(|&l| l <= longest * (1.0 + 1e-12))
        .unwrap_or(power)
}

/// A length in m as the scale bar writes it.
fn metres(l: f64) -> String {
    if l >= 1.0 {
        format!("{l} m")
    } else if l >= 0.01 {
        format!("{} cm", (l * 100.0).round())
    } else {
        format!("{} mm", (l * 1000.0 * 1000.0).round() / 1000.0)
    }
}

/// The band of value `v` (0-based) among `levels`.
fn band_of(v: f64, levels: &Levels) -> usize {
    let span = levels.hi - levels.lo;
    if span <= 0.0 {
        return 0;
    }
    (((v - levels.lo) / span * levels.bands as f64)
        .floor()
        .max(0.0) as usize)
        .min(levels.bands - 1)
}

/// Where the segment from the rectangle's centre toward `p` leaves the
/// rectangle `[left, top, right, bottom]`, and the unit direction.
pub fn edge_point(rect: [f64; 4], p: Vector2<f64>) -> (Vector2<f64>, Vector2<f64>) {
    let centre = Vector2::new(0.5 * (rect[0] + rect[2]), 0.5 * (rect[1] + rect[3]));
    let d = p - centre;
    let half = Vector2::new(0.5 * (rect[2] - rect[0]), 0.5 * (rect[3] - rect[1]));
    // The largest t with centre + t d inside: each axis limits it.
    let t = [(d.x, half.x), (d.y, half.y)]
        .into_iter()
        .filter(|(di, _)| di.abs() > 1e-12)
        .map(|(di, hi)| hi / di.abs())
        .fold(f64::INFINITY, f64::min);
    let norm = d.norm().max(1e-12);
    (centre + d * t.min(1.0), d / norm)
}

fn inside(rect: [f64; 4], p: Vector2<f64>) -> bool {
    p.x >= rect[0] && p.x <= rect[2] && p.y >= rect[1] && p.y <= rect[3]
}

/// The map as an SVG document of `options.width` × `options.height` px.
pub fn draw(input: &SpatialMapInput, options: &MapOptions) -> Result<String, fmt::Error> {
    let (w, h) = (options.width, options.height);
    let layout = Layout::fit(input, w, h);
    let values: Vec<f64> = input.points.iter().filter_map(|p| p.value).collect();
    let levels = (!values.is_empty()).then(|| Levels::spanning(&values, options.bands));
    let order = drawing_order(input);
    let mut s = begin(w, h, &input.title)?;
    let mut labelled = 0;
    for view in View::ALL {
        labelled = labelled.max(draw_view(&mut s, input, &layout, view, &order, levels)?);
    }

    let x = f64::from(w) - BAR_COLUMN + 8.0;
    let scale_top = f64::from(h) - FOOTER_HEIGHT - 34.0;
    match levels {
        Some(levels) => colour_bar(
            &mut s,
            &input.label,
            &levels,
            x,
            TITLE_HEIGHT + 24.0,
            scale_top - 16.0,
        )?,
        None => writeln!(
            s,
            r##"<text id="colour-bar" x="{x:.1}" y="{:.1}" font-size="12" fill="#111">no {}: none feasible</text>"##,
            TITLE_HEIGHT + 14.0,
            escape(&input.label)
        )?,
    }
    // The metre scale: a round length of at most 100 px.
    let length = scale_length((BAR_COLUMN - 20.0) / layout.scale);
    let bar = length * layout.scale;
    writeln!(
        s,
        r##"<g id="scale" data-metres="{length}" data-px="{bar:.3}"><path d="M{x:.1},{a:.1}V{b:.1}H{e:.2}V{a:.1}" fill="none" stroke="#222" stroke-width="1.3"/><text x="{x:.1}" y="{t:.1}" font-size="11" fill="#111">{}</text></g>"##,
        metres(length),
        a = scale_top + 14.0,
        b = scale_top + 20.0,
        e = x + bar,
        t = scale_top + 8.0,
    )?;

    let best: Vec<&str> = input
        .best
        .iter()
        .map(|&i| input.points[i].id.as_str())
        .collect();
    let mut note = note_start(
        &best,
        !input.segments.is_empty(),
        input.points.iter().any(|p| p.value.is_none()),
    );
    if !input.bases.is_empty() {
        write!(note, "; ◆/arrow: arm bases")?;
    }
    write!(note, "; overlapping: the better on top")?;
    if labelled < input.points.len() {
        write!(note, "; ids: the best few")?;
    }
    end(&mut s, &note, h)?;
    Ok(s)
}

/// One view: frame, caption, axes, box, segments, markers, ids, bases.
/// Returns how many ids it wrote.
fn draw_view(
    s: &mut String,
    input: &SpatialMapInput,
    layout: &Layout,
    view: View,
    order: &[usize],
    levels: Option<Levels>,
) -> Result<usize, fmt::Error> {
    let rect = layout.rect(view);
    let [left, top, right, bottom] = rect;
    let (u, v) = view.axes();
    writeln!(s, r#"<g id="{}" class="view">"#, view.id())?;
    writeln!(
        s,
        r##"<rect class="frame" x="{left:.2}" y="{top:.2}" width="{:.2}" height="{:.2}" fill="#fafafa" stroke="#bbb" stroke-width="0.8"/>"##,
        right - left,
        bottom - top
    )?;
    writeln!(
        s,
        r##"<text class="caption" x="{left:.2}" y="{:.2}" font-size="12" fill="#333">{} ({} right, {} up)</text>"##,
        top - 5.0,
        view.caption(),
        AXIS_NAMES[u],
        AXIS_NAMES[v]
    )?;
    // The axes through the object's origin, where they cross the view.
    let origin = layout.px(view, &Vector3::zeros());
    if inside(rect, origin) {
        writeln!(
            s,
            r##"<path class="axes" d="M{:.2},{:.2}H{right:.2}M{:.2},{bottom:.2}V{top:.2}" stroke="#999" stroke-width="0.7" stroke-dasharray="3 3" fill="none"/>"##,
            left, origin.y, origin.x
        )?;
        writeln!(
            s,
            r##"<text class="axis-name" x="{:.2}" y="{:.2}" font-size="11" fill="#666" text-anchor="end">{}</text><text class="axis-name" x="{:.2}" y="{:.2}" font-size="11" fill="#666">{}</text>"##,
            right - 3.0,
            origin.y - 4.0,
            AXIS_NAMES[u],
            origin.x + 4.0,
            top + 11.0,
            AXIS_NAMES[v]
        )?;
    }
    if let Some(size) = input.size {
        let corner = layout.px(view, &Vector3::new(-size.x, size.y, size.z).scale(0.5));
        let far = layout.px(view, &Vector3::new(size.x, -size.y, -size.z).scale(0.5));
        // Top-left in px: the least right coordinate, the greatest up one.
        let (x0, y0) = (corner.x.min(far.x), corner.y.min(far.y));
        writeln!(
            s,
            r##"<rect class="box" x="{x0:.2}" y="{y0:.2}" width="{:.2}" height="{:.2}" fill="#ececec" stroke="#222" stroke-width="1.5"/>"##,
            (far.x - corner.x).abs(),
            (far.y - corner.y).abs()
        )?;
    }
    for (i, &(a, b)) in input.segments.iter().enumerate() {
        let (p, q) = (
            layout.px(view, &input.points[a].point),
            layout.px(view, &input.points[b].point),
        );
        let style = if i == 0 {
            r##"stroke="#d6002a" stroke-width="2.5""##
        } else {
            r##"stroke="#333" stroke-width="1" stroke-dasharray="4 3" stroke-opacity="0.7""##
        };
        writeln!(
            s,
            r#"<line class="segment" x1="{:.2}" y1="{:.2}" x2="{:.2}" y2="{:.2}" {style}/>"#,
            p.x, p.y, q.x, q.y
        )?;
    }
    let at: Vec<Vector2<f64>> = input
        .points
        .iter()
        .map(|p| layout.px(view, &p.point))
        .collect();
    let radius = marker_radius(&at);
    // The marker on top at each position: the last drawn there.
    let mut top_at: HashMap<(i64, i64), usize> = HashMap::new();
    let key = |p: &Vector2<f64>| ((p.x / SAME).round() as i64, (p.y / SAME).round() as i64);
    for &i in order {
        top_at.insert(key(&at[i]), i);
    }
    for &i in order {
        let p = &input.points[i];
        let (fill, stroke) = match (p.value, levels) {
            (Some(value), Some(levels)) => (
                band_colour(band_of(value, &levels), levels.bands).hex(),
                "#111",
            ),
            _ => ("white".to_owned(), "#777"),
        };
        writeln!(
            s,
            r#"<circle class="candidate" data-id="{}" cx="{:.2}" cy="{:.2}" r="{radius:.2}" fill="{fill}" stroke="{stroke}" stroke-width="{:.2}"/>"#,
            escape(&p.id),
            at[i].x,
            at[i].y,
            (radius * 0.25).clamp(0.4, 1.2)
        )?;
    }
    for &i in &input.best {
        writeln!(
            s,
            r##"<circle class="best" data-id="{}" cx="{:.2}" cy="{:.2}" r="{:.2}" fill="none" stroke="#d6002a" stroke-width="2"/>"##,
            escape(&input.points[i].id),
            at[i].x,
            at[i].y,
            (2.2 * radius).max(6.0)
        )?;
    }
    // Ids: the best first, then from the best value down, each only on the
    // marker on top of its position and where it overlaps no id written.
    let mut boxes: Vec<[f64; 4]> = Vec::new();
    let candidates = input.best.iter().copied().chain(
        order
            .iter()
            .rev()
            .copied()
            .filter(|i| !input.best.contains(i)),
    );
    let most = if radius < MARKER_MAX {
        MAX_LABELS_DENSE
    } else {
        MAX_LABELS
    };
    for i in candidates {
        if boxes.len() >= most {
            break;
        }
        if top_at.get(&key(&at[i])) != Some(&i) && !input.best.contains(&i) {
            continue;
        }
        let id = &input.points[i].id;
        let (x, y) = (at[i].x + radius + 2.0, at[i].y - radius - 1.0);
        let area = [
            x,
            y - LABEL_HEIGHT,
            x + LABEL_CHAR * id.chars().count() as f64,
            y + 2.0,
        ];
        let c = LABEL_CLEAR;
        let overlaps = |b: &[f64; 4]| {
            area[0] - c < b[2] && b[0] < area[2] + c && area[1] - c < b[3] && b[1] < area[3] + c
        };
        if boxes.iter().any(overlaps) && !input.best.contains(&i) {
            continue;
        }
        boxes.push(area);
        writeln!(
            s,
            r##"<text class="label" x="{x:.2}" y="{y:.2}" font-size="11" fill="#111" stroke="white" stroke-width="3" paint-order="stroke" stroke-linejoin="round">{}</text>"##,
            escape(id)
        )?;
    }
    for base in &input.bases {
        let p = layout.px(view, &base.point);
        let name = escape(&base.name);
        if inside(rect, p) {
            writeln!(
                s,
                r##"<g class="base" data-arm="{name}"><path d="M{:.2},{:.2}l6,6l-6,6l-6,-6Z" fill="#1f6fb4" stroke="#0b3a66" stroke-width="1"/><text x="{:.2}" y="{:.2}" font-size="11" fill="#0b3a66">{name}</text></g>"##,
                p.x,
                p.y - 6.0,
                p.x + 8.0,
                p.y + 4.0
            )?;
        } else {
            let (tip, d) = edge_point(rect, p);
            let tail = tip - d * 22.0;
            let n = Vector2::new(-d.y, d.x);
            let (l, r) = (tip - d * 7.0 + n * 4.0, tip - d * 7.0 - n * 4.0);
            let distance = (base.point[u].hypot(base.point[v]) * 100.0).round() / 100.0;
            // The name inside the view, behind the arrow's tail.
            let label = tail - d * 4.0;
            let anchor = if d.x > 0.3 {
                "end"
            } else if d.x < -0.3 {
                "start"
            } else {
                "middle"
            };
            writeln!(
                s,
                r##"<g class="base-arrow" data-arm="{name}" data-x="{:.2}" data-y="{:.2}"><line x1="{:.2}" y1="{:.2}" x2="{:.2}" y2="{:.2}" stroke="#1f6fb4" stroke-width="2"/><path d="M{:.2},{:.2}L{:.2},{:.2}L{:.2},{:.2}Z" fill="#1f6fb4"/><text x="{:.2}" y="{:.2}" font-size="11" fill="#0b3a66" text-anchor="{anchor}" stroke="white" stroke-width="3" paint-order="stroke">{name} ({distance} m)</text></g>"##,
                tip.x,
                tip.y,
                tail.x,
                tail.y,
                tip.x,
                tip.y,
                tip.x,
                tip.y,
                l.x,
                l.y,
                r.x,
                r.y,
                label.x,
                label.y + if d.y < -0.3 { 10.0 } else { 0.0 },
            )?;
        }
    }
    writeln!(s, "</g>")?;
    Ok(boxes.len())
}
