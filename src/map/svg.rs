//! The grasp map drawn as SVG: the title, the bands clipped to the
//! triangulation and to the object (outline minus holes, even-odd), the
//! outline and holes, the segments of the best pairs, the candidates with
//! their ids and the best one marked, and the colour bar with its values.
//!
//! Frames and units: the object frame (m, y up) is scaled uniformly into
//! the picture (px, y down); one length scale for both axes, so the object
//! keeps its shape.

use std::fmt::{self, Write};

use nalgebra::Vector2;

use super::colour::{band_colour, viridis};
use super::field::{Band, Field, Levels};
use super::triangulate::Region;
use super::{MapInput, MapOptions, MapPoint};

/// The font every text is set in; the PNG renderer embeds it.
pub const FONT_FAMILY: &str = "DejaVu Sans";

/// The space around the plot, px.
pub(super) const MARGIN: f64 = 16.0;
/// The title's band at the top, px.
pub(super) const TITLE_HEIGHT: f64 = 40.0;
/// The note's band at the bottom, px.
pub(super) const FOOTER_HEIGHT: f64 = 30.0;
/// The colour bar's column on the right (bar and values), px.
pub(super) const BAR_COLUMN: f64 = 120.0;
/// The colour bar's width, px.
const BAR_WIDTH: f64 = 18.0;
/// Room left around the object for the candidates' labels, px.
const LABEL_ROOM: f64 = 18.0;
/// How far from a candidate its label's corner is looked at, px.
const LABEL_PROBE: f64 = 8.0;
/// The candidates' marker radius, px.
const MARKER: f64 = 4.5;
/// The most ids a map writes: beyond it a picture of any size is a mess of
/// digits, and the colours say more.
pub const MAX_LABELS: usize = 60;
/// A label's box for the overlap test, px: about 0.6 em per character of the
/// 12 px sans-serif face, and the line from above the digits to below them.
const LABEL_CHAR: f64 = 7.2;
const LABEL_ASCENT: f64 = 10.0;
const LABEL_DESCENT: f64 = 3.0;

/// A candidate's id where it is written, and the box it covers
/// (`[left, top, right, bottom]`, px).
struct Label {
    x: f64,
    y: f64,
    anchor: &'static str,
    area: [f64; 4],
}

impl Label {
    /// The label of `p` in the first corner (above right, below right, above
    /// left, below left) that falls outside the object, else above right.
    fn of(p: &MapPoint, region: &Region, frame: &Frame) -> Self {
        let (x, y) = frame.px(p.point);
        let probe = LABEL_PROBE / frame.scale;
        let (right, up) = [(true, true), (true, false), (false, true), (false, false)]
            .into_iter()
            .find(|&(r, u)| {
                let sign = |b: bool| if b { 1.0 } else { -1.0 };
                !region.contains(p.point + Vector2::new(sign(r), sign(u)) * probe)
            })
            .unwrap_or((true, true));
        let (dx, anchor) = if right { (6.0, "start") } else { (-6.0, "end") };
        let dy = if up { -6.0 } else { 15.0 };
        let (x, y) = (x + dx, y + dy);
        let width = LABEL_CHAR * p.id.chars().count() as f64;
        let (left, right) = if right {
            (x, x + width)
        } else {
            (x - width, x)
        };
        Self {
            x,
            y,
            anchor,
            area: [left, y - LABEL_ASCENT, right, y + LABEL_DESCENT],
        }
    }

    fn overlaps(&self, other: &Label) -> bool {
        let (a, b) = (&self.area, &other.area);
        a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]
    }
}

/// Which candidates get their id written: the marked ones always, then the
/// others from the greatest shown value down (the infeasible last, each
/// group in the input's order), each only if its label overlaps none written
/// before it, and at most [`MAX_LABELS`] in all. A sparse map keeps every
/// id; a dense one keeps the best few legible.
fn place_labels(input: &MapInput, region: &Region, frame: &Frame) -> Vec<Option<Label>> {
    let mut rest: Vec<usize> = (0..input.points.len())
        .filter(|i| !input.best.contains(i))
        .collect();
    // Stable: ties keep the input's order.
    rest.sort_by(
        |&a, &b| match (input.points[a].value, input.points[b].value) {
            (Some(x), Some(y)) => y.total_cmp(&x),
            (Some(_), None) => std::cmp::Ordering::Less,
            (None, Some(_)) => std::cmp::Ordering::Greater,
            (None, None) => std::cmp::Ordering::Equal,
        },
    );
    let mut labels: Vec<Option<Label>> = input.points.iter().map(|_| None).collect();
    let mut written: Vec<usize> = Vec::new();
    for &i in &input.best {
        if labels[i].is_none() {
            labels[i] = Some(Label::of(&input.points[i], region, frame));
            written.push(i);
        }
    }
    for i in rest {
        if written.len() >= MAX_LABELS {
            break;
        }
        let label = Label::of(&input.points[i], region, frame);
        if !written
            .iter()
            .any(|&j| labels[j].as_ref().is_some_and(|l| l.overlaps(&label)))
        {
            labels[i] = Some(label);
            written.push(i);
        }
    }
    labels
}

/// The object frame to the picture.
struct Frame {
    scale: f64,
    min: Vector2<f64>,
    max: Vector2<f64>,
    left: f64,
    top: f64,
}

impl Frame {
    fn fit(region: &Region, input: &MapInput, options: &MapOptions) -> Self {
        let all = region
            .rings()
            .flatten()
            .copied()
            .chain(input.points.iter().map(|p| p.point));
        let (mut min, mut max) = (
            Vector2::repeat(f64::INFINITY),
            Vector2::repeat(f64::NEG_INFINITY),
        );
        for p in all {
            min = min.inf(&p);
            max = max.sup(&p);
        }
        let room = |total: f64, fixed: f64| (total - fixed - 2.0 * LABEL_ROOM).max(1.0);
        let width = room(f64::from(options.width), 2.0 * MARGIN + BAR_COLUMN);
        let height = room(f64::from(options.height), TITLE_HEIGHT + FOOTER_HEIGHT);
        let size = (max - min).map(|s| s.max(1e-9));
        let scale = (width / size.x).min(height / size.y);
        Self {
            scale,
            min,
            max,
            left: MARGIN + LABEL_ROOM + 0.5 * (width - size.x * scale),
            top: TITLE_HEIGHT + LABEL_ROOM + 0.5 * (height - size.y * scale),
        }
    }

    fn px(&self, p: Vector2<f64>) -> (f64, f64) {
        (
            self.left + (p.x - self.min.x) * self.scale,
            self.top + (self.max.y - p.y) * self.scale,
        )
    }
}

/// Text safe inside an XML element or attribute.
pub(super) fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for ch in text.chars() {
        match ch {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// How far from the line through its neighbours a vertex must lie to be
/// kept, px: the grid's straight runs collapse to their ends.
const STRAIGHT: f64 = 0.02;

/// A ring in px without the vertices that lie on the line between their
/// kept neighbours (within [`STRAIGHT`]).
fn straightened(frame: &Frame, ring: &[Vector2<f64>]) -> Vec<(f64, f64)> {
    let mut kept: Vec<(f64, f64)> = Vec::with_capacity(ring.len());
    let px: Vec<(f64, f64)> = ring.iter().map(|p| frame.px(*p)).collect();
    for (i, &p) in px.iter().enumerate() {
        let (Some(&a), Some(&b)) = (kept.last(), px.get(i + 1)) else {
            kept.push(p);
            continue;
        };
        let (ux, uy) = (b.0 - a.0, b.1 - a.1);
        let length = ux.hypot(uy);
        let off_line = (ux * (p.1 - a.1) - uy * (p.0 - a.0)).abs() / length.max(1e-12);
        let between = (p.0 - a.0) * ux + (p.1 - a.1) * uy >= 0.0
            && (b.0 - p.0) * ux + (b.1 - p.1) * uy >= 0.0;
        if off_line > STRAIGHT || !between {
            kept.push(p);
        }
    }
    kept
}

/// Appends closed rings as SVG path data.
fn rings_d<'a>(
    out: &mut String,
    frame: &Frame,
    rings: impl IntoIterator<Item = &'a [Vector2<f64>]>,
) -> fmt::Result {
    for ring in rings {
        let ring = straightened(frame, ring);
        for (i, (x, y)) in ring.iter().enumerate() {
            write!(out, "{}{x:.2},{y:.2}", if i == 0 { "M" } else { "L" })?;
        }
        if !ring.is_empty() {
            out.push('Z');
        }
    }
    Ok(())
}

/// Decimals enough to tell the thresholds `step` apart, 2 at least.
fn decimals(step: f64) -> usize {
    if step > 0.0 && step.is_finite() {
        ((-step.log10()).ceil() as i64 + 1).clamp(2, 6) as usize
    } else {
        3
    }
}

/// The map as an SVG document of `options.width` × `options.height` px.
pub fn draw(
    input: &MapInput,
    region: &Region,
    field: &Field,
    levels: &Levels,
    bands: &[Band],
    options: &MapOptions,
) -> Result<String, fmt::Error> {
    let frame = Frame::fit(region, input, options);
    let (w, h) = (options.width, options.height);
    let mut s = begin(w, h, &input.title)?;

    // The object (outline minus holes) and the triangulation, as clips.
    let mut object_d = String::new();
    rings_d(&mut object_d, &frame, region.rings())?;
    let mut triangles_d = String::new();
    rings_d(
        &mut triangles_d,
        &frame,
        (0..field.triangles().len())
            .map(|t| field.corners(t))
            .collect::<Vec<_>>()
            .iter()
            .map(|c| &c[..]),
    )?;
    writeln!(s, "<defs>")?;
    writeln!(
        s,
        r#"<clipPath id="object-clip"><path clip-rule="evenodd" d="{object_d}"/></clipPath>"#
    )?;
    // One path, every triangle turning the same way: nonzero gives their union.
    writeln!(
        s,
        r#"<clipPath id="field-clip"><path clip-rule="nonzero" d="{triangles_d}"/></clipPath>"#
    )?;
    writeln!(s, "</defs>")?;

    // Where there is object but no field, a light grey.
    writeln!(
        s,
        r##"<path id="object" fill="#e6e6e6" fill-rule="evenodd" d="{object_d}"/>"##
    )?;
    writeln!(
        s,
        r#"<g id="bands" clip-path="url(#object-clip)"><g clip-path="url(#field-clip)">"#
    )?;
    for (k, band) in bands.iter().enumerate() {
        let mut d = String::new();
        for poly in &band.polygons {
            rings_d(&mut d, &frame, poly.iter().map(Vec::as_slice))?;
        }
        if !d.is_empty() {
            writeln!(
                s,
                r#"<path class="band" data-lo="{}" data-hi="{}" fill="{}" fill-rule="evenodd" d="{d}"/>"#,
                band.lo,
                band.hi,
                band_colour(k, levels.bands).hex()
            )?;
        }
    }
    writeln!(s, "</g></g>")?;
    writeln!(
        s,
        r##"<path id="outline" fill="none" stroke="#222" stroke-width="1.5" stroke-linejoin="round" fill-rule="evenodd" d="{object_d}"/>"##
    )?;

    // The best pairs: the best one bold, the others thin and dashed.
    writeln!(s, r#"<g id="segments">"#)?;
    for (i, &(a, b)) in input.segments.iter().enumerate() {
        let ((x1, y1), (x2, y2)) = (
            frame.px(input.points[a].point),
            frame.px(input.points[b].point),
        );
        let style = if i == 0 {
            r##"stroke="#d6002a" stroke-width="3""##
        } else {
            r##"stroke="#333" stroke-width="1.3" stroke-dasharray="5 3" stroke-opacity="0.8""##
        };
        writeln!(
            s,
            r#"<line class="segment" x1="{x1:.2}" y1="{y1:.2}" x2="{x2:.2}" y2="{y2:.2}" {style}/>"#
        )?;
    }
    writeln!(s, "</g>")?;

    // The candidates: filled with their colour, or open when infeasible.
    let span = levels.hi - levels.lo;
    let labels = place_labels(input, region, &frame);
    writeln!(s, r#"<g id="candidates">"#)?;
    for (i, p) in input.points.iter().enumerate() {
        let (x, y) = frame.px(p.point);
        if input.best.contains(&i) {
            writeln!(
                s,
                r##"<circle class="best" cx="{x:.2}" cy="{y:.2}" r="{:.1}" fill="none" stroke="#d6002a" stroke-width="2.5"/>"##,
                MARKER * 2.2
            )?;
        }
        let fill = match p.value {
            Some(v) if span > 0.0 => viridis((v - levels.lo) / span).hex(),
            Some(_) => viridis(0.5).hex(),
            None => "white".to_owned(),
        };
        let stroke = if p.value.is_some() { "#111" } else { "#777" };
        writeln!(
            s,
            r#"<circle class="candidate" cx="{x:.2}" cy="{y:.2}" r="{MARKER}" fill="{fill}" stroke="{stroke}" stroke-width="1.3"/>"#
        )?;
        if let Some(label) = &labels[i] {
            writeln!(
                s,
                r##"<text class="label" x="{:.2}" y="{:.2}" text-anchor="{}" font-size="12" fill="#111" stroke="white" stroke-width="3" paint-order="stroke" stroke-linejoin="round">{}</text>"##,
                label.x,
                label.y,
                label.anchor,
                escape(&p.id)
            )?;
        }
    }
    writeln!(s, "</g>")?;

    colour_bar(
        &mut s,
        &input.label,
        levels,
        f64::from(options.width) - BAR_COLUMN + 8.0,
        TITLE_HEIGHT + 24.0,
        f64::from(options.height) - FOOTER_HEIGHT - 12.0,
    )?;

    // The note: what is marked and what the open circles mean.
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
    let labelled = labels.iter().flatten().count();
    if labelled < input.points.len() {
        write!(
            note,
            "; ids: {labelled} of {}, the best first",
            input.points.len()
        )?;
    }
    end(&mut s, &note, h)?;
    Ok(s)
}

/// The document's start: a `w` × `h` px picture on white with its title.
pub(super) fn begin(w: u32, h: u32, title: &str) -> Result<String, fmt::Error> {
    let mut s = String::new();
    writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="{FONT_FAMILY}">"#
    )?;
    writeln!(
        s,
        r#"<rect id="background" width="{w}" height="{h}" fill="white"/>"#
    )?;
    writeln!(
        s,
        r##"<text id="title" x="{MARGIN}" y="26" font-size="16" fill="#111">{}</text>"##,
        escape(title)
    )?;
    Ok(s)
}

/// The note's first parts: the ringed ids, whether lines show the best
/// pairs and open circles the infeasible.
pub(super) fn note_start(best: &[&str], segments: bool, infeasible: bool) -> String {
    let mut parts = Vec::new();
    if !best.is_empty() {
        parts.push(format!("red ring: best ({})", best.join(" + ")));
    }
    if segments {
        parts.push("lines: the best pairs".to_owned());
    }
    if infeasible {
        parts.push("open circles: infeasible".to_owned());
    }
    parts.join("; ")
}

/// The note at the bottom of a picture `h` px high, and the document's end.
pub(super) fn end(s: &mut String, note: &str, h: u32) -> fmt::Result {
    writeln!(
        s,
        r##"<text id="note" x="{MARGIN}" y="{:.1}" font-size="12" fill="#444">{}</text>"##,
        f64::from(h) - 10.0,
        escape(note.trim_start_matches("; "))
    )?;
    writeln!(s, "</svg>")
}

/// The colour bar at `x` from `top` to `bottom` (px): one box per band,
/// lowest at the bottom, the thresholds' values beside it and `label` above.
pub(super) fn colour_bar(
    s: &mut String,
    label: &str,
    levels: &Levels,
    x: f64,
    top: f64,
    bottom: f64,
) -> fmt::Result {
    let height = (bottom - top).max(10.0);
    let n = levels.bands;
    let box_height = height / n as f64;
    writeln!(s, r#"<g id="colour-bar">"#)?;
    writeln!(
        s,
        r##"<text x="{x:.1}" y="{:.1}" font-size="12" fill="#111">{}</text>"##,
        top - 10.0,
        escape(label)
    )?;
    for k in 0..n {
        let y = bottom - (k as f64 + 1.0) * box_height;
        writeln!(
            s,
            r#"<rect x="{x:.1}" y="{y:.2}" width="{BAR_WIDTH}" height="{:.2}" fill="{}"/>"#,
            box_height + 0.3,
            band_colour(k, n).hex()
        )?;
    }
    writeln!(
        s,
        r##"<rect x="{x:.1}" y="{top:.2}" width="{BAR_WIDTH}" height="{height:.2}" fill="none" stroke="#222" stroke-width="0.8"/>"##
    )?;
    // Every threshold labelled while they are 14 px apart, else every other.
    let every = if box_height >= 14.0 { 1 } else { 2 };
    let places = decimals((levels.hi - levels.lo) / n as f64);
    for (k, t) in levels.thresholds().iter().enumerate() {
        if k % every != 0 && k != n {
            continue;
        }
        let y = bottom - k as f64 * box_height;
        writeln!(
            s,
            r##"<line x1="{:.1}" y1="{y:.2}" x2="{:.1}" y2="{y:.2}" stroke="#222" stroke-width="0.8"/>"##,
            x + BAR_WIDTH,
            x + BAR_WIDTH + 4.0
        )?;
        writeln!(
            s,
            r##"<text class="tick" x="{:.1}" y="{:.2}" font-size="11" fill="#111">{t:.places$}</text>"##,
            x + BAR_WIDTH + 7.0,
            y + 4.0
        )?;
    }
    writeln!(s, "</g>")
}
