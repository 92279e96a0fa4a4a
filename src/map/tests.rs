//! Tests of the whole map: the SVG document, the PNG picture, the errors,
//! and the builders from the service's answers on the paper's example.

use std::collections::{BTreeSet, HashMap};
use std::sync::atomic::AtomicBool;

use nalgebra::Vector2;
use resvg::tiny_skia::Pixmap;

use super::colour::band_colour;
use super::triangulate::tests::{paper, square_with_hole};
use super::*;
use crate::service::answer::{EvaluateResponse, Outcome, RankingResponse};
use crate::service::scenario::{
    parse_json, BranchChoice, EvaluateRequest, Limits, PairsRequest, Term,
};
use crate::service::work;
use graspmap_engine::compute::Pool;
use graspmap_engine::model::Scenario;

const PAPER: &[u8] = include_bytes!("../../examples/paper.json");

fn input(
    outline: Vec<Vector2<f64>>,
    holes: Vec<Vec<Vector2<f64>>>,
    points: &[Vector2<f64>],
) -> MapInput {
    MapInput {
        outline,
        holes,
        points: points
            .iter()
            .enumerate()
            .map(|(i, p)| MapPoint {
                id: (i + 1).to_string(),
                point: *p,
                // A tilted plane: every band gets some area.
                value: Some(0.5 + 0.3 * p.x - 0.2 * p.y),
            })
            .collect(),
        best: vec![5],
        segments: vec![],
        title: "test map".to_owned(),
        label: "MAG index".to_owned(),
    }
}

fn paper_input() -> MapInput {
    let (region, points) = paper();
    input(region.outline, region.holes, &points)
}

fn square_input() -> MapInput {
    let (region, points) = square_with_hole();
    input(region.outline, region.holes, &points)
}

fn by_id<'a>(doc: &'a roxmltree::Document, id: &str) -> roxmltree::Node<'a, 'a> {
    doc.descendants()
        .find(|n| n.attribute("id") == Some(id))
        .unwrap_or_else(|| panic!("no element with id {id:?}"))
}

fn of_class<'a>(doc: &'a roxmltree::Document, class: &str) -> Vec<roxmltree::Node<'a, 'a>> {
    doc.descendants()
        .filter(|n| n.attribute("class") == Some(class))
        .collect()
}

#[test]
fn the_svg_is_well_formed_and_holds_the_outline_every_label_and_the_colour_bar() {
    let svg = render_svg(&paper_input(), &MapOptions::default()).expect("the paper's map");
    let doc = roxmltree::Document::parse(&svg).expect("well-formed XML");
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    // The L-shaped outline: six corners, one closed ring.
    let outline = by_id(&doc, "outline")
        .attribute("d")
        .expect("outline path data");
    assert_eq!(outline.matches('M').count(), 1);
    assert_eq!(outline.matches('L').count(), 5);
    let labels: BTreeSet<String> = of_class(&doc, "label")
        .iter()
        .filter_map(|n| n.text().map(str::to_owned))
        .collect();
    let ids: BTreeSet<String> = (1..=16).map(|i| i.to_string()).collect();
    assert_eq!(labels, ids);
    assert_eq!(of_class(&doc, "candidate").len(), 16);
    assert_eq!(of_class(&doc, "best").len(), 1);
    let bar = by_id(&doc, "colour-bar");
    let boxes = bar.descendants().filter(|n| n.has_tag_name("rect")).count();
    assert_eq!(boxes, 10 + 1, "ten band boxes and the frame");
    let ticks: Vec<f64> = bar
        .descendants()
        .filter(|n| n.attribute("class") == Some("tick"))
        .filter_map(|n| n.text()?.parse().ok())
        .collect();
    assert_eq!(ticks.len(), 11);
    // The plane's least and greatest values over the candidates.
    let values: Vec<f64> = paper_input()
        .points
        .iter()
        .filter_map(|p| p.value)
        .collect();
    let (lo, hi) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    assert!(
        (ticks[0] - lo).abs() < 1e-3 && (ticks[10] - hi).abs() < 1e-3,
        "{ticks:?}"
    );
    assert_eq!(of_class(&doc, "band").len(), 10);
}

#[test]
fn the_bands_are_clipped_to_the_object_minus_its_holes() {
    let svg = render_svg(&square_input(), &MapOptions::default()).expect("the square's map");
    let doc = roxmltree::Document::parse(&svg).expect("well-formed XML");
    let clip = by_id(&doc, "object-clip");
    let path = clip.first_element_child().expect("the clip's path");
    assert_eq!(path.attribute("clip-rule"), Some("evenodd"));
    assert_eq!(
        path.attribute("d").map(|d| d.matches('M').count()),
        Some(2),
        "outline and hole"
    );
    assert_eq!(
        by_id(&doc, "bands").attribute("clip-path"),
        Some("url(#object-clip)")
    );
}

#[test]
fn ids_are_escaped_and_the_document_still_parses() {
    let mut map = paper_input();
    map.points[0].id = "<a&\"b\">".to_owned();
    let svg = render_svg(&map, &MapOptions::default()).expect("map");
    let doc = roxmltree::Document::parse(&svg).expect("well-formed XML");
    assert!(of_class(&doc, "label")
        .iter()
        .any(|n| n.text() == Some("<a&\"b\">")));
}

/// The pixel of a candidate's centre, read from the SVG.
fn centre(doc: &roxmltree::Document, index: usize) -> (f64, f64) {
    let c = &of_class(doc, "candidate")[index];
    let num = |a: &str| {
        c.attribute(a)
            .and_then(|v| v.parse::<f64>().ok())
            .expect("a coordinate")
    };
    (num("cx"), num("cy"))
}

#[test]
fn the_png_has_the_requested_size_background_in_the_hole_and_band_colours_in_the_object() {
    let map = square_input();
    let options = MapOptions {
        width: 640,
        height: 480,
        bands: 10,
    };
    let png = render_png(&map, &options).expect("the square's PNG");
    let pixmap = Pixmap::decode_png(&png).expect("a PNG");
    assert_eq!((pixmap.width(), pixmap.height()), (640, 480));
    let svg = render_svg(&map, &options).expect("the square's SVG");
    let doc = roxmltree::Document::parse(&svg).expect("well-formed XML");
    let rgb = |(x, y): (f64, f64)| {
        let p = pixmap
            .pixel(x.round() as u32, y.round() as u32)
            .expect("inside the picture");
        [p.red(), p.green(), p.blue()]
    };
    let mid = |a: (f64, f64), b: (f64, f64)| ((a.0 + b.0) / 2.0, (a.1 + b.1) / 2.0);
    // Candidates 9..16 go round the hole: 12 is (0.4, 0), 16 is (-0.4, 0).
    let hole = mid(centre(&doc, 11), centre(&doc, 15));
    assert_eq!(rgb(hole), [255, 255, 255], "the hole shows the background");
    let bands: Vec<[u8; 3]> = (0..10).map(|k| band_colour(k, 10).0).collect();
    let near = |a: [u8; 3], b: [u8; 3]| a.iter().zip(b).all(|(x, y)| x.abs_diff(y) <= 2);
    // Between the outer corner (1, 1) and the hole's corner (0.4, 0.4),
    // and between the edge midpoints (0, -1) and (0, -0.4).
    for (a, b) in [(4, 12), (1, 9)] {
        let (x, y) = mid(centre(&doc, a), centre(&doc, b));
        // A band's edge may blend a pixel or two; not all seven.
        let row: Vec<[u8; 3]> = (-3..=3).map(|dx| rgb((x + f64::from(dx), y))).collect();
        assert!(
            row.iter().any(|&got| bands.iter().any(|&c| near(c, got))),
            "{row:?} at ({x}, {y}) holds no band's colour"
        );
    }
}

#[test]
fn two_feasible_candidates_are_too_few_for_a_field() {
    let mut map = paper_input();
    for p in map.points.iter_mut().skip(2) {
        p.value = None;
    }
    let err = render_svg(&map, &MapOptions::default()).expect_err("too few");
    assert_eq!(err, MapError::TooFewCandidates { feasible: 2 });
    assert!(err.to_string().contains("too few candidates"), "{err}");
    assert!(render_png(&map, &MapOptions::default()).is_err());
}

#[test]
fn three_feasible_candidates_on_one_line_are_too_few_for_a_field() {
    let mut map = paper_input();
    // 1, 2, 16 all lie on the bottom edge y = -0.18.
    for (i, p) in map.points.iter_mut().enumerate() {
        if ![0, 1, 15].contains(&i) {
            p.value = None;
        }
    }
    let err = render_svg(&map, &MapOptions::default()).expect_err("collinear");
    assert_eq!(err, MapError::TooFewCandidates { feasible: 3 });
}

#[test]
fn a_picture_too_small_or_without_bands_is_refused() {
    let map = paper_input();
    let tiny = MapOptions {
        width: 10,
        ..MapOptions::default()
    };
    assert_eq!(
        render_svg(&map, &tiny),
        Err(MapError::BadSize {
            width: 10,
            height: 560
        })
    );
    let none = MapOptions {
        bands: 0,
        ..MapOptions::default()
    };
    assert_eq!(
        render_svg(&map, &none),
        Err(MapError::BadBands { bands: 0 })
    );
}

#[test]
fn a_segment_to_a_missing_candidate_is_refused() {
    let mut map = paper_input();
    map.segments.push((0, 16));
    assert_eq!(
        render_svg(&map, &MapOptions::default()),
        Err(MapError::NoSuchPoint {
            index: 16,
            points: 16
        })
    );
}

#[test]
fn without_an_outline_the_map_uses_the_candidates_convex_hull() {
    let pts = [(0.0, 0.0), (1.0, 0.0), (0.5, 0.5), (1.0, 1.0), (0.0, 1.0)]
        .map(|(x, y)| Vector2::new(x, y));
    let mut map = input(vec![], vec![], &pts);
    map.best = vec![];
    let svg = render_svg(&map, &MapOptions::default()).expect("a map from the hull");
    let doc = roxmltree::Document::parse(&svg).expect("well-formed XML");
    let outline = by_id(&doc, "outline").attribute("d").expect("outline");
    assert_eq!(
        outline.matches('L').count(),
        3,
        "the square's four corners: {outline}"
    );
}

fn paper_scenario_and_evaluation() -> (Scenario, EvaluateResponse) {
    let req: EvaluateRequest = parse_json(PAPER).expect("the paper's example parses");
    let w = req.validate(&Limits::default()).expect("and is valid");
    let pool = Pool::new(1).expect("a pool");
    let answer = work::evaluate(&pool, &w.scenario, w.arm);
    (w.scenario, answer)
}

#[test]
fn the_evaluation_map_shows_each_candidates_best_branch_and_marks_the_best() {
    let (scenario, answer) = paper_scenario_and_evaluation();
    let map = MapInput::from_evaluation(&scenario, &answer, Term::Mag, BranchChoice::Best);
    assert_eq!(map.points.len(), 16);
    assert_eq!(map.outline.len(), 6);
    let best = answer.best.as_ref().expect("the paper has a best");
    assert_eq!(map.best.len(), 1);
    assert_eq!(map.points[map.best[0]].id, best.id);
    assert_eq!(map.points[map.best[0]].value, Some(best.mag));
    for (p, r) in map.points.iter().zip(&answer.results) {
        let want = r.best_branch.and_then(|b| {
            let o = match b {
                crate::service::scenario::WireBranch::Positive => r.branches.positive.as_ref(),
                crate::service::scenario::WireBranch::Negative => r.branches.negative.as_ref(),
            };
            match o {
                Some(Outcome::Feasible(s)) => Some(s.mag),
                _ => None,
            }
        });
        assert_eq!(p.value, want, "candidate {}", p.id);
    }
    let svg = render_svg(&map, &MapOptions::default()).expect("the paper's map");
    assert!(roxmltree::Document::parse(&svg).is_ok());
}

#[test]
fn the_c_term_map_shows_c_on_the_chosen_branch() {
    let (scenario, answer) = paper_scenario_and_evaluation();
    let map = MapInput::from_evaluation(&scenario, &answer, Term::C, BranchChoice::Negative);
    for (p, r) in map.points.iter().zip(&answer.results) {
        let want = match &r.branches.negative {
            Some(Outcome::Feasible(s)) => Some(s.c),
            _ => None,
        };
        assert_eq!(p.value, want);
    }
    assert_eq!(map.label, "C-index");
}

fn paper_ranking() -> (Scenario, RankingResponse) {
    let mut req: PairsRequest = parse_json(PAPER).expect("the paper's example parses");
    req.top = Some(100_000);
    let w = req
        .validate(&Limits::default(), 100_000)
        .expect("and is valid");
    let pool = Pool::new(1).expect("a pool");
    let answer = work::rank(
        &pool,
        &w.scenario,
        &w.arms,
        w.top,
        &AtomicBool::new(false),
        &|_| {},
    )
    .expect("a ranking");
    (w.scenario, answer)
}

#[test]
fn the_ranking_map_takes_each_candidates_best_pair_and_draws_distinct_best_pairs() {
    let (scenario, answer) = paper_ranking();
    let map = MapInput::from_ranking(&scenario, &answer, Term::Mag, BranchChoice::Best, 3)
        .expect("a map");
    // Brute force: per id, the greatest mag of the rows that name it.
    let mut best: HashMap<&str, f64> = HashMap::new();
    for row in &answer.ranking {
        for id in &row.ids {
            let v = best.entry(id.as_str()).or_insert(f64::NEG_INFINITY);
            *v = v.max(row.mag);
        }
    }
    for p in &map.points {
        assert_eq!(
            p.value,
            best.get(p.id.as_str()).copied(),
            "candidate {}",
            p.id
        );
    }
    assert_eq!(map.segments.len(), 3);
    let sets: BTreeSet<BTreeSet<&str>> = map
        .segments
        .iter()
        .map(|&(a, b)| [map.points[a].id.as_str(), map.points[b].id.as_str()].into())
        .collect();
    assert_eq!(sets.len(), 3, "three different pairs");
    let first = &answer.ranking[0].ids;
    let (a, b) = map.segments[0];
    assert_eq!(
        [&map.points[a].id, &map.points[b].id],
        [&first[0], &first[1]]
    );
    let marked: Vec<&str> = map
        .best
        .iter()
        .map(|&i| map.points[i].id.as_str())
        .collect();
    assert_eq!(marked, [first[0].as_str(), first[1].as_str()]);
    let svg = render_svg(&map, &MapOptions::default()).expect("the pairs' map");
    let doc = roxmltree::Document::parse(&svg).expect("well-formed XML");
    assert_eq!(of_class(&doc, "segment").len(), 3);
}

#[test]
fn a_ranking_naming_an_unknown_candidate_is_refused() {
    let (scenario, mut answer) = paper_ranking();
    answer.ranking[0].ids[0] = "no such".to_owned();
    assert_eq!(
        MapInput::from_ranking(&scenario, &answer, Term::Mag, BranchChoice::Best, 3),
        Err(MapError::UnknownCandidate {
            id: "no such".to_owned()
        })
    );
}

/// `examples/paper-limits.json`.
const PAPER_LIMITS: &[u8] = include_bytes!("../../examples/paper-limits.json");

#[test]
fn the_peak_torque_map_shows_each_configurations_ratio_and_marks_the_lowest() {
    let req: EvaluateRequest = parse_json(PAPER_LIMITS).expect("the example parses");
    let w = req.validate(&Limits::default()).expect("and is valid");
    let pool = Pool::new(1).expect("a pool");
    let answer = work::evaluate(&pool, &w.scenario, w.arm);
    let term = Term::PeakTorqueRatio;
    let map = MapInput::from_evaluation(&w.scenario, &answer, term, BranchChoice::Negative);
    let mut want = Vec::new();
    for (p, r) in map.points.iter().zip(&answer.results) {
        let v = match &r.branches.negative {
            Some(Outcome::Feasible(s)) => s.peak_torque_ratio,
            _ => None,
        };
        assert_eq!(p.value, v, "candidate {}", p.id);
        want.extend(v);
    }
    // Infeasible candidates (some fail torque_limit) are drawn without a value.
    assert!(map.points.iter().any(|p| p.value.is_none()));
    let lowest = want.iter().copied().fold(f64::INFINITY, f64::min);
    assert_eq!(map.points[map.best[0]].value, Some(lowest));
    assert_eq!(map.label, "peak torque ratio");
    let svg = render_svg(&map, &MapOptions::default()).expect("a map");
    assert!(roxmltree::Document::parse(&svg).is_ok());
    assert_eq!("peak_torque_ratio".parse::<Term>(), Ok(term));
}

#[test]
fn the_ranking_peak_torque_map_takes_each_candidates_least_loaded_pair() {
    let mut req: PairsRequest = parse_json(PAPER_LIMITS).expect("the example parses");
    req.top = Some(100_000);
    let w = req
        .validate(&Limits::default(), 100_000)
        .expect("and is valid");
    let pool = Pool::new(1).expect("a pool");
    let never = AtomicBool::new(false);
    let answer = work::rank(&pool, &w.scenario, &w.arms, w.top, &never, &|_| {}).expect("ranks");
    let map = MapInput::from_ranking(
        &w.scenario,
        &answer,
        Term::PeakTorqueRatio,
        BranchChoice::Best,
        3,
    )
    .expect("a map");
    // Brute force: per id, the lowest over the rows naming it of the row's
    // larger arm ratio.
    let mut lowest: HashMap<&str, f64> = HashMap::new();
    for row in &answer.ranking {
        let [a, b] = [0, 1].map(|i| row.peak_torque_ratio[i].expect("every joint is limited"));
        for id in &row.ids {
            let e = lowest.entry(id.as_str()).or_insert(f64::INFINITY);
            *e = e.min(a.max(b));
        }
    }
    for p in &map.points {
        assert_eq!(p.value, lowest.get(p.id.as_str()).copied(), "{}", p.id);
    }
}
