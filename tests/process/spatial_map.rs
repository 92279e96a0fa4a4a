//! The map of a spatial scenario, drawn by the real binary (`graspmap map`)
//! and over HTTP (`POST /v1/map`): the two UR5s of examples/ur5-pair.json,
//! one arm and the pair.
//!
//! Nothing expected comes from the map's code. The contact points are
//! generated here from the `box_faces` rule (docs/scenario.md); in each view
//! the markers must be one orthographic projection of them (one scale for
//! the three views, the x offset shared by the top and the front view, the
//! z offset by the front and the side view), the box's outline its
//! projection too; a marker's colour is the band of its value between the
//! least and the greatest value, read off the colour bar, with the values
//! taken from the `graspmap evaluate` and `graspmap pairs` answers (each
//! candidate's best solution, or its best ranked configuration); the ring is
//! the answers' best and the segments join the ranking's best distinct
//! pairs.

use std::collections::HashMap;
use std::io::{Read, Write};

use serde_json::{json, Value};

use crate::common::{graspmap, Scratch, Server};
use crate::spatial::{answer, example, inline, one_ur5, too_large_for_sync, write};

/// The views in the picture's order, each with the object-frame axes drawn
/// right and up: looking down −z, along +y, along −x.
const VIEWS: [(&str, usize, usize); 3] = [
    ("view-top", 0, 1),
    ("view-front", 0, 2),
    ("view-side", 1, 2),
];

/// The SVG writes coordinates to 0.01 px; a fitted projection adds a little.
const PX: f64 = 0.03;

/// The contact points of `box_faces` on a box of `size` (m): faces +x, −x,
/// +y, −y, +z, −z; on each, `floor(edge / spacing + 1e-9)` (at least one)
/// cells along each in-plane axis (in x, y, z order, the first in the outer
/// loop), a point at each cell's centre, `rolls` frames per point; ids the
/// 1-based positions.
fn box_faces(size: [f64; 3], spacing: f64, rolls: usize) -> Vec<(String, [f64; 3])> {
    let cells = |k: usize| ((size[k] / spacing + 1e-9).floor() as usize).max(1);
    let mut out = Vec::new();
    for (axis, sign) in [
        (0, 1.0),
        (0, -1.0),
        (1, 1.0),
        (1, -1.0),
        (2, 1.0),
        (2, -1.0),
    ] {
        let [a, b]: [usize; 2] = match axis {
            0 => [1, 2],
            1 => [0, 2],
            _ => [0, 1],
        };
        for i in 0..cells(a) {
            for j in 0..cells(b) {
                let mut p = [0.0; 3];
                p[axis] = sign * size[axis] / 2.0;
                p[a] = -size[a] / 2.0 + (i as f64 + 0.5) * size[a] / cells(a) as f64;
                p[b] = -size[b] / 2.0 + (j as f64 + 0.5) * size[b] / cells(b) as f64;
                for _ in 0..rolls {
                    out.push(((out.len() + 1).to_string(), p));
                }
            }
        }
    }
    out
}

/// The example's candidates: its box (0.3 × 0.2 × 0.15 m), 10 cm apart,
/// two rolls.
fn example_points() -> Vec<(String, [f64; 3])> {
    let doc = example("ur5-pair.json");
    assert_eq!(doc["object"]["box"]["size"], json!([0.3, 0.2, 0.15]));
    assert_eq!(doc["candidates"]["box_faces"]["spacing"], json!(0.1));
    box_faces([0.3, 0.2, 0.15], 0.1, 2)
}

#[derive(Debug, Clone)]
struct Marker {
    x: f64,
    y: f64,
    fill: String,
    stroke: String,
}

#[derive(Debug, Default)]
struct View {
    markers: HashMap<String, Marker>,
    rings: Vec<(String, f64, f64)>,
    segments: Vec<[f64; 4]>,
    frame: Option<[f64; 4]>,
}

/// What the test reads of a spatial map.
#[derive(Debug)]
struct Picture {
    views: Vec<View>,
    /// The colour bar's band colours, the lowest first.
    bar: Vec<String>,
    /// The colour bar's text (when nothing is feasible, it has no bands).
    bar_text: String,
    note: String,
}

fn parse(svg: &str) -> Picture {
    let doc = roxmltree::Document::parse(svg).expect("well-formed SVG");
    let number = |n: &roxmltree::Node, a: &str| -> f64 {
        n.attribute(a)
            .unwrap_or_else(|| panic!("no {a}"))
            .parse()
            .expect("a number")
    };
    let by_id = |id: &str| {
        doc.descendants()
            .find(|n| n.attribute("id") == Some(id))
            .unwrap_or_else(|| panic!("no #{id}"))
    };
    let views = VIEWS
        .iter()
        .map(|(id, ..)| {
            let mut view = View::default();
            for n in by_id(id).descendants() {
                let id = || n.attribute("data-id").expect("a data-id").to_owned();
                match n.attribute("class") {
                    Some("candidate") => {
                        let marker = Marker {
                            x: number(&n, "cx"),
                            y: number(&n, "cy"),
                            fill: n.attribute("fill").expect("a fill").to_owned(),
                            stroke: n.attribute("stroke").expect("a stroke").to_owned(),
                        };
                        assert!(
                            view.markers.insert(id(), marker).is_none(),
                            "one marker per id"
                        );
                    }
                    Some("best") => view.rings.push((id(), number(&n, "cx"), number(&n, "cy"))),
                    Some("segment") => {
                        view.segments
                            .push(["x1", "y1", "x2", "y2"].map(|a| number(&n, a)));
                    }
                    Some("box") => {
                        view.frame = Some(["x", "y", "width", "height"].map(|a| number(&n, a)));
                    }
                    _ => {}
                }
            }
            view
        })
        .collect();
    let bar_node = by_id("colour-bar");
    let mut bands: Vec<(f64, String)> = bar_node
        .descendants()
        .filter(|n| n.has_tag_name("rect") && n.attribute("fill") != Some("none"))
        .map(|n| {
            (
                number(&n, "y"),
                n.attribute("fill").expect("a fill").to_owned(),
            )
        })
        .collect();
    // The lowest band is drawn at the bottom: the greatest y first.
    bands.sort_by(|a, b| b.0.total_cmp(&a.0));
    let bar_text = bar_node
        .descendants()
        .filter_map(|n| n.text())
        .collect::<Vec<_>>()
        .join(" ");
    let note = by_id("note").text().unwrap_or_default().to_owned();
    Picture {
        views,
        bar: bands.into_iter().map(|b| b.1).collect(),
        bar_text,
        note,
    }
}

/// One view's projection: `x = right + scale · p[u]`, `y = up − scale · p[v]`.
#[derive(Debug, Clone, Copy)]
struct Projection {
    scale: f64,
    right: f64,
    up: f64,
    u: usize,
    v: usize,
}

impl Projection {
    fn px(&self, p: &[f64; 3]) -> (f64, f64) {
        (
            self.right + self.scale * p[self.u],
            self.up - self.scale * p[self.v],
        )
    }
}

/// Fits each view's projection from its markers' extremes and checks every
/// marker of `points` against it, the three scales against each other, the
/// x offsets of the top and front views and the z offsets of the front and
/// side views, and the box's outline (`size`).
fn check_projections(
    pic: &Picture,
    points: &[(String, [f64; 3])],
    size: [f64; 3],
) -> Vec<Projection> {
    let projections: Vec<Projection> = VIEWS
        .iter()
        .zip(&pic.views)
        .map(|(&(name, u, v), view)| {
            assert_eq!(
                view.markers.len(),
                points.len(),
                "{name}: one marker per candidate"
            );
            let at = |id: &str| {
                let m = view
                    .markers
                    .get(id)
                    .unwrap_or_else(|| panic!("{name}: no {id}"));
                (m.x, m.y)
            };
            let extremes = |k: usize| {
                let lo = points
                    .iter()
                    .min_by(|a, b| a.1[k].total_cmp(&b.1[k]))
                    .expect("points");
                let hi = points
                    .iter()
                    .max_by(|a, b| a.1[k].total_cmp(&b.1[k]))
                    .expect("points");
                (lo, hi)
            };
            let ((lo_u, pu), (hi_u, qu)) = {
                let (lo, hi) = extremes(u);
                ((&lo.0, lo.1[u]), (&hi.0, hi.1[u]))
            };
            let scale = (at(hi_u).0 - at(lo_u).0) / (qu - pu);
            let ((lo_v, pv), (hi_v, qv)) = {
                let (lo, hi) = extremes(v);
                ((&lo.0, lo.1[v]), (&hi.0, hi.1[v]))
            };
            let scale_up = (at(lo_v).1 - at(hi_v).1) / (qv - pv);
            assert!(scale > 100.0, "{name}: {scale} px per m");
            assert!(
                (scale - scale_up).abs() < 1e-3 * scale,
                "{name}: right {scale} and up {scale_up} px per m"
            );
            let right = at(lo_u).0 - scale * pu;
            let up = at(lo_v).1 + scale * pv;
            let projection = Projection {
                scale,
                right,
                up,
                u,
                v,
            };
            for (id, p) in points {
                let (x, y) = projection.px(p);
                let (mx, my) = at(id);
                assert!(
                    (mx - x).abs() < PX && (my - y).abs() < PX,
                    "{name}: candidate {id} at {p:?} is drawn at ({mx}, {my}), its projection is \
                     ({x}, {y})"
                );
            }
            let [bx, by, bw, bh] = view.frame.unwrap_or_else(|| panic!("{name}: no box"));
            // Its top-left corner in px: the least coordinate right, the greatest up.
            let mut corner = [0.0; 3];
            corner[u] = -size[u] / 2.0;
            corner[v] = size[v] / 2.0;
            let (x0, y0) = projection.px(&corner);
            let want = [x0, y0, scale * size[u], scale * size[v]];
            for (got, want) in [bx, by, bw, bh].iter().zip(want) {
                assert!(
                    (got - want).abs() < 2.0 * PX,
                    "{name}: box {:?} vs {want:?}",
                    [bx, by, bw, bh]
                );
            }
            projection
        })
        .collect();
    let [top, front, side] = [projections[0], projections[1], projections[2]];
    for p in [front, side] {
        assert!(
            (p.scale - top.scale).abs() < 1e-3 * top.scale,
            "one scale: {} and {}",
            p.scale,
            top.scale
        );
    }
    assert!(
        (top.right - front.right).abs() < PX,
        "x lines up: {top:?} {front:?}"
    );
    assert!(
        (front.up - side.up).abs() < PX,
        "z lines up: {front:?} {side:?}"
    );
    projections
}

/// Checks each marker's colour: the band of its value (`None`: open, white
/// with a grey edge, as the planar map draws an infeasible candidate)
/// among `bands` equal bands from the least to the greatest value.
fn check_colours(pic: &Picture, values: &HashMap<String, Option<f64>>, bands: usize) {
    let known: Vec<f64> = values.values().flatten().copied().collect();
    let lo = known.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = known.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert!(hi - lo > 1e-6, "values spread: {lo} to {hi}");
    assert_eq!(pic.bar.len(), bands, "the colour bar's bands");
    let top_id = values
        .iter()
        .filter_map(|(id, v)| v.map(|v| (id, v)))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(id, _)| id.clone())
        .expect("a value");
    for (view, (name, ..)) in pic.views.iter().zip(VIEWS) {
        assert_eq!(
            view.markers[&top_id].fill,
            pic.bar[bands - 1],
            "{name}: the highest value has the bar's top colour"
        );
        for (id, value) in values {
            let m = &view.markers[id];
            let Some(v) = value else {
                assert_eq!(
                    (m.fill.as_str(), m.stroke.as_str()),
                    ("white", "#777"),
                    "{name}: {id}"
                );
                continue;
            };
            let t = (v - lo) / (hi - lo) * bands as f64;
            let band = (t.floor() as usize).min(bands - 1);
            // A value on a threshold may fall either side of it.
            let near = (t - t.round()).abs() < 1e-9;
            let ok = m.fill == pic.bar[band]
                || (near && band > 0 && m.fill == pic.bar[band - 1])
                || (near && band + 1 < bands && m.fill == pic.bar[band + 1]);
            assert!(
                ok,
                "{name}: {id} of {v} has {}, band {band} is {}",
                m.fill, pic.bar[band]
            );
        }
    }
}

/// Each view has exactly the rings of `ids`, each on its marker.
fn check_rings(pic: &Picture, ids: &[String]) {
    for (view, (name, ..)) in pic.views.iter().zip(VIEWS) {
        let mut got: Vec<&str> = view.rings.iter().map(|r| r.0.as_str()).collect();
        let mut want: Vec<&str> = ids.iter().map(String::as_str).collect();
        got.sort_unstable();
        want.sort_unstable();
        assert_eq!(got, want, "{name}: the ringed candidates");
        for (id, x, y) in &view.rings {
            let m = &view.markers[id];
            assert!(
                (m.x - x).abs() < PX && (m.y - y).abs() < PX,
                "{name}: ring on {id}"
            );
        }
    }
}

/// A one-arm answer's value of `mag` per candidate: its best solution's.
fn best_solutions(evaluation: &Value) -> HashMap<String, Option<f64>> {
    let results = evaluation["results"].as_array().expect("results");
    results
        .iter()
        .map(|r| {
            let value = r["best_solution"].as_u64().map(|best| {
                let solutions = r["solutions"].as_array().expect("solutions");
                let s = solutions
                    .iter()
                    .find(|s| s["solution"].as_u64() == Some(best))
                    .expect("the best solution is listed");
                assert_eq!(s["feasible"], true);
                s["mag"].as_f64().expect("mag")
            });
            (r["id"].as_str().expect("an id").to_owned(), value)
        })
        .collect()
}

/// `graspmap map FILE ARGS -o NAME` in `scratch`, which must succeed: the file's bytes.
fn map(scratch: &Scratch, file: &str, name: &str, args: &[&str]) -> Vec<u8> {
    let out_path = scratch.path(name);
    let out = out_path.to_str().expect("utf-8");
    let mut all = vec!["map", file, "-o", out];
    all.extend_from_slice(args);
    let run = graspmap(&all);
    assert!(
        run.status.success(),
        "{all:?}: {}",
        String::from_utf8_lossy(&run.stderr)
    );
    std::fs::read(&out_path).expect("the map was written")
}

/// `POST path` with `Accept: accept`: the status, the content type and the body.
fn post(server: &Server, path: &str, body: &str, accept: &str) -> (u16, String, Vec<u8>) {
    let mut stream = std::net::TcpStream::connect(("127.0.0.1", server.port)).expect("connects");
    write!(
        stream,
        "POST {path} HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\nContent-Type: \
         application/json\r\nAccept: {accept}\r\nContent-Length: {}\r\n\r\n{body}",
        body.len()
    )
    .expect("sends");
    let mut raw = Vec::new();
    stream.read_to_end(&mut raw).expect("an answer");
    let split = raw
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .expect("headers");
    let head = String::from_utf8_lossy(&raw[..split]).to_ascii_lowercase();
    assert!(!head.contains("transfer-encoding: chunked"), "{head}");
    let status = head
        .split(' ')
        .nth(1)
        .and_then(|s| s.parse().ok())
        .expect("a status");
    let media = head
        .lines()
        .find_map(|l| l.strip_prefix("content-type: "))
        .unwrap_or("")
        .to_owned();
    (status, media, raw[split + 4..].to_vec())
}

#[test]
fn the_one_arm_map_projects_every_candidate_colours_it_by_its_best_solution_and_rings_the_best() {
    let scratch = Scratch::new("spatial-map-one");
    let file = write(&scratch, "pair.json", example("ur5-pair.json"));
    let points = example_points();
    let evaluation = answer(&["evaluate", &file]);
    let ids: Vec<&str> = evaluation["results"]
        .as_array()
        .expect("results")
        .iter()
        .map(|r| r["id"].as_str().expect("an id"))
        .collect();
    let generated: Vec<&str> = points.iter().map(|p| p.0.as_str()).collect();
    assert_eq!(ids, generated, "the answer lists the generated candidates");
    let svg = String::from_utf8(map(&scratch, &file, "one.svg", &[])).expect("UTF-8");
    let pic = parse(&svg);
    check_projections(&pic, &points, [0.3, 0.2, 0.15]);
    let values = best_solutions(&evaluation);
    assert!(
        values.values().any(Option::is_none),
        "some candidates are infeasible"
    );
    check_colours(&pic, &values, 10);
    let best = evaluation["best"]["id"]
        .as_str()
        .expect("a best")
        .to_owned();
    check_rings(&pic, &[best]);
    assert!(
        pic.note.contains("open circles: infeasible"),
        "{}",
        pic.note
    );
    // The other arm: another base, other values.
    let right = answer(&["evaluate", &file, "--manipulator", "right"]);
    let svg = map(
        &scratch,
        &file,
        "right.svg",
        &["--manipulator", "right", "--bands", "7"],
    );
    let pic = parse(&String::from_utf8(svg).expect("UTF-8"));
    check_colours(&pic, &best_solutions(&right), 7);
    check_rings(
        &pic,
        &[right["best"]["id"].as_str().expect("a best").to_owned()],
    );
}

#[test]
fn the_pair_map_colours_each_candidate_by_its_best_configuration_and_draws_the_best_pairs() {
    let scratch = Scratch::new("spatial-map-pair");
    let file = write(&scratch, "pair.json", example("ur5-pair.json"));
    let points = example_points();
    // Every feasible configuration, to know each candidate's best.
    let pairs = answer(&["pairs", &file, "--top", "1000000"]);
    let rows = pairs["ranking"].as_array().expect("a ranking");
    assert_eq!(
        rows.len() as u64,
        pairs["feasible"].as_u64().expect("a count")
    );
    let mut values: HashMap<String, Option<f64>> =
        points.iter().map(|(id, _)| (id.clone(), None)).collect();
    let mut sets: Vec<(Vec<String>, Vec<[f64; 3]>)> = Vec::new();
    for row in rows {
        let ids: Vec<String> = row["ids"]
            .as_array()
            .expect("ids")
            .iter()
            .map(|i| i.as_str().expect("an id").to_owned())
            .collect();
        let mag = row["mag"].as_f64().expect("mag");
        for id in &ids {
            let v = values.get_mut(id).expect("a candidate");
            *v = Some(v.map_or(mag, |old: f64| old.max(mag)));
        }
        let mut key = ids.clone();
        key.sort();
        if sets.len() < 5 && !sets.iter().any(|(k, _)| *k == key) {
            let at = row["points"].as_array().expect("points");
            let at = at.iter().map(|p| {
                let p = p.as_array().expect("a point");
                [0, 1, 2].map(|k| p[k].as_f64().expect("a number"))
            });
            sets.push((key, at.collect()));
        }
    }
    assert_eq!(sets.len(), 5, "five distinct pairs");
    let svg = String::from_utf8(map(&scratch, &file, "pairs.svg", &["--pairs"])).expect("UTF-8");
    let pic = parse(&svg);
    let projections = check_projections(&pic, &points, [0.3, 0.2, 0.15]);
    check_colours(&pic, &values, 10);
    let first: Vec<String> = rows[0]["ids"]
        .as_array()
        .expect("ids")
        .iter()
        .map(|i| i.as_str().expect("an id").to_owned())
        .collect();
    check_rings(&pic, &first);
    for ((view, projection), (name, ..)) in pic.views.iter().zip(&projections).zip(VIEWS) {
        assert_eq!(
            view.segments.len(),
            sets.len(),
            "{name}: one segment per pair"
        );
        for (segment, (ids, at)) in view.segments.iter().zip(&sets) {
            let (a, b) = (projection.px(&at[0]), projection.px(&at[1]));
            let close =
                |p: (f64, f64), x: f64, y: f64| (p.0 - x).abs() < PX && (p.1 - y).abs() < PX;
            assert!(
                close(a, segment[0], segment[1]) && close(b, segment[2], segment[3]),
                "{name}: the segment {segment:?} joins {ids:?} at {a:?} and {b:?}"
            );
        }
    }
    // `--top` draws fewer.
    let svg = map(&scratch, &file, "two.svg", &["--pairs", "--top", "2"]);
    let pic = parse(&String::from_utf8(svg).expect("UTF-8"));
    assert!(pic.views.iter().all(|v| v.segments.len() == 2));
}

#[test]
fn http_draws_the_command_lines_bytes_and_a_png_of_the_asked_size() {
    let scratch = Scratch::new("spatial-map-http");
    let doc = example("ur5-pair.json");
    let file = write(&scratch, "pair.json", doc.clone());
    let body = inline(doc);
    let server = Server::start(&scratch.path("jobs.db"), scratch.path("log"), &[]);
    let (status, media, svg) = post(&server, "/v1/map", &body.to_string(), "image/svg+xml");
    assert_eq!(status, 200, "{}", String::from_utf8_lossy(&svg));
    assert_eq!(media, "image/svg+xml");
    assert_eq!(svg, map(&scratch, &file, "one.svg", &[]), "the one-arm map");
    let mut pair = body.clone();
    pair["arms"] = json!(["right", "left"]);
    pair["term"] = json!("c");
    let (status, _, svg) = post(&server, "/v1/map", &pair.to_string(), "*/*");
    assert_eq!(status, 200, "{}", String::from_utf8_lossy(&svg));
    let cli = map(
        &scratch,
        &file,
        "pair.svg",
        &["--pairs", "--arms", "right,left", "--term", "c"],
    );
    assert_eq!(svg, cli, "the pair map");
    let mut sized = body;
    sized["width"] = json!(640);
    sized["height"] = json!(400);
    let (status, media, png) = post(&server, "/v1/map", &sized.to_string(), "image/png");
    assert_eq!((status, media.as_str()), (200, "image/png"));
    let cli = map(
        &scratch,
        &file,
        "one.png",
        &["--width", "640", "--height", "400"],
    );
    assert_eq!(png, cli, "the PNG");
    let image = resvg::tiny_skia::Pixmap::decode_png(&png).expect("a PNG");
    assert_eq!((image.width(), image.height()), (640, 400));
    // Not all white: the picture is drawn.
    assert!(image.pixels().iter().any(|p| p.red() < 128));
}

#[test]
fn a_spatial_map_is_refused_at_its_pointer_for_a_branch_too_many_configurations_or_the_sync_limit()
{
    let scratch = Scratch::new("spatial-map-refused");
    let doc = example("ur5-pair.json");
    let file = write(&scratch, "pair.json", doc.clone());
    let body = inline(doc);
    // One arm: 1 × 44 candidates × 16 × 51 samples = 35,904 at most; the
    // pair twice that. The map of the pair keeps each of its configurations:
    // the count the IK finds, which the ranking answers as `evaluated`.
    let evaluated = answer(&["pairs", &file, "--top", "1"])["evaluated"]
        .as_u64()
        .expect("a count");
    let limit = (evaluated - 1).to_string();
    let server = Server::start(
        &scratch.path("jobs.db"),
        scratch.path("log"),
        &[
            "--max-sync-samples",
            "35904",
            "--max-map-configurations",
            &limit,
        ],
    );
    let call = |body: &Value| {
        let (status, _, bytes) = post(&server, "/v1/map", &body.to_string(), "image/svg+xml");
        let problem: Value = serde_json::from_slice(&bytes).unwrap_or(Value::Null);
        (status, problem)
    };
    let (status, _) = call(&body);
    assert_eq!(status, 200, "35,904 samples are within the limit");
    let mut branch = body.clone();
    branch["branch"] = json!("negative");
    let (status, problem) = call(&branch);
    assert_eq!(status, 422, "{problem}");
    assert_eq!(problem["errors"][0]["pointer"], "/branch", "{problem}");
    let detail = problem["errors"][0]["detail"].as_str().expect("a detail");
    assert!(
        detail.contains("\"best\"") && detail.contains("negative"),
        "{detail}"
    );
    let mut best = body.clone();
    best["branch"] = json!("best");
    assert_eq!(call(&best).0, 200, "best is the one value taken");
    let mut pair = body.clone();
    pair["arms"] = json!(["left", "right"]);
    let (status, problem) = call(&pair);
    assert_eq!(status, 422, "{problem}");
    too_large_for_sync(&problem, 71808);
    drop(server);
    let server = Server::start(
        &scratch.path("jobs2.db"),
        scratch.path("log2"),
        &["--max-map-configurations", &limit],
    );
    let (status, _, bytes) = post(&server, "/v1/map", &pair.to_string(), "image/svg+xml");
    let problem: Value = serde_json::from_slice(&bytes).expect("a problem");
    assert_eq!(status, 422, "{problem}");
    assert_eq!(problem["errors"][0]["pointer"], "/candidates", "{problem}");
    let detail = problem["errors"][0]["detail"].as_str().expect("a detail");
    assert!(
        detail.contains(&format!("has {evaluated}"))
            && detail.contains(&format!("limit is {limit}")),
        "{detail}"
    );
    drop(server);
    let server = Server::start(
        &scratch.path("jobs3.db"),
        scratch.path("log3"),
        &["--max-map-configurations", &evaluated.to_string()],
    );
    let (status, _, _) = post(&server, "/v1/map", &pair.to_string(), "image/svg+xml");
    assert_eq!(status, 200, "exactly the limit is drawn");
    // The command line says the same of the branch.
    let out = graspmap(&["map", &file, "-o", "x.svg", "--branch", "positive"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("/branch") && err.contains("\"best\""), "{err}");
    assert!(!std::path::Path::new("x.svg").exists());
}

#[test]
fn a_set_with_nothing_feasible_still_gives_a_map_with_every_candidate_open() {
    let scratch = Scratch::new("spatial-map-none");
    // Three metres from a UR5's base: out of its reach.
    let far = one_ur5(json!([
        { "id": "a", "point": [3.0, 0.0, 0.0] },
        { "id": "b", "point": [0.0, 3.0, 0.5] },
        { "id": "c", "point": [-2.0, -2.0, 1.0] }
    ]));
    let file = write(&scratch, "far.json", far);
    let evaluation = answer(&["evaluate", &file]);
    assert_eq!(evaluation["best"], Value::Null);
    let svg = String::from_utf8(map(&scratch, &file, "far.svg", &[])).expect("UTF-8");
    let pic = parse(&svg);
    for (view, (name, ..)) in pic.views.iter().zip(VIEWS) {
        assert_eq!(view.markers.len(), 3, "{name}");
        for (id, m) in &view.markers {
            assert_eq!(
                (m.fill.as_str(), m.stroke.as_str()),
                ("white", "#777"),
                "{name}: {id}"
            );
        }
        assert!(view.rings.is_empty(), "{name}: nothing to ring");
    }
    assert!(pic.bar.is_empty());
    assert!(pic.bar_text.contains("none feasible"), "{}", pic.bar_text);
    let png = map(&scratch, &file, "far.png", &[]);
    let image = resvg::tiny_skia::Pixmap::decode_png(&png).expect("a PNG");
    assert_eq!((image.width(), image.height()), (800, 560));
}
