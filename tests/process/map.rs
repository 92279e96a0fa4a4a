//! `graspmap map` as a user runs it: the real binary, real files.

use crate::common::{graspmap, Scratch};

#[test]
fn map_writes_the_papers_map_as_svg_with_every_candidate() {
    let dir = Scratch::new("map-svg");
    let file = dir.path("map.svg");
    let out = graspmap(&[
        "map",
        "examples/paper.json",
        "-o",
        file.to_str().expect("utf-8"),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let svg = std::fs::read_to_string(&file).expect("the map was written");
    assert!(svg.starts_with("<svg"));
    for id in 1..=16 {
        assert!(svg.contains(&format!(">{id}</text>")), "no label {id}");
    }
}

#[test]
fn map_writes_a_png_of_the_requested_size_for_pairs() {
    let dir = Scratch::new("map-png");
    let file = dir.path("pairs.png");
    let path = file.to_str().expect("utf-8");
    let out = graspmap(&[
        "map",
        "examples/paper.json",
        "--pairs",
        "--term",
        "c",
        "-o",
        path,
        "--width",
        "500",
        "--height",
        "300",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let png = std::fs::read(&file).expect("the map was written");
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    // The IHDR chunk: width and height, big-endian, at bytes 16..24.
    assert_eq!(
        u32::from_be_bytes([png[16], png[17], png[18], png[19]]),
        500
    );
    assert_eq!(
        u32::from_be_bytes([png[20], png[21], png[22], png[23]]),
        300
    );
}

#[test]
fn map_refuses_an_unknown_extension_or_term() {
    let out = graspmap(&["map", "examples/paper.json", "-o", "map.gif"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains(".svg or .png"));
    assert!(!std::path::Path::new("map.gif").exists());
    let out = graspmap(&["map", "examples/paper.json", "-o", "map.svg", "--term", "x"]);
    assert_eq!(out.status.code(), Some(2), "clap refuses the value");
    assert!(String::from_utf8_lossy(&out.stderr).contains("mag, c, d, r"));
}

#[test]
fn a_dense_grid_writes_only_ids_that_do_not_overlap_and_always_the_best() {
    let dir = Scratch::new("map-dense");
    let text = std::fs::read_to_string("examples/paper.json").expect("the example");
    let mut scenario: serde_json::Value = serde_json::from_str(&text).expect("JSON");
    // A 2 cm grid: 548 candidates, whose ids used to overprint into a blot.
    scenario["candidates"] = serde_json::json!({ "grid": { "spacing": 0.02 } });
    let input = dir.path("dense.json");
    std::fs::write(&input, scenario.to_string()).expect("a scratch file");
    let file = dir.path("dense.svg");
    let out = graspmap(&[
        "map",
        input.to_str().expect("utf-8"),
        "-o",
        file.to_str().expect("utf-8"),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let svg = std::fs::read_to_string(&file).expect("the map was written");
    let doc = roxmltree::Document::parse(&svg).expect("well-formed XML");
    let class = |n: &roxmltree::Node, c: &str| n.attribute("class") == Some(c);
    let candidates = doc.descendants().filter(|n| class(n, "candidate")).count();
    assert!(candidates > 500, "{candidates} candidates");
    // Each id's box at 12 px: 0.6 em a character, from 10 px above the
    // baseline to 3 px below, on the side its anchor says.
    let boxes: Vec<(String, [f64; 4])> = doc
        .descendants()
        .filter(|n| class(n, "label"))
        .map(|n| {
            let number = |a: &str| -> f64 {
                n.attribute(a)
                    .expect("a coordinate")
                    .parse()
                    .expect("a number")
            };
            let (x, y) = (number("x"), number("y"));
            let id = n.text().expect("an id").to_owned();
            let width = 7.2 * id.chars().count() as f64;
            let (left, right) = match n.attribute("text-anchor") {
                Some("end") => (x - width, x),
                _ => (x, x + width),
            };
            (id, [left, y - 10.0, right, y + 3.0])
        })
        .collect();
    assert!(
        !boxes.is_empty() && boxes.len() <= 60,
        "{} ids written",
        boxes.len()
    );
    for (i, (a, p)) in boxes.iter().enumerate() {
        for (b, q) in &boxes[i + 1..] {
            // The SVG rounds coordinates to 0.01 px.
            let apart = p[2] <= q[0] + 0.02
                || q[2] <= p[0] + 0.02
                || p[3] <= q[1] + 0.02
                || q[3] <= p[1] + 0.02;
            assert!(apart, "ids {a} and {b} overlap: {p:?} {q:?}");
        }
    }
    let note = doc
        .descendants()
        .find(|n| n.attribute("id") == Some("note"))
        .and_then(|n| n.text())
        .expect("the note");
    let best = note
        .split("best (")
        .nth(1)
        .and_then(|rest| rest.split(')').next())
        .expect("the best is named");
    assert!(
        boxes.iter().any(|(id, _)| id == best),
        "the best, {best}, has its id"
    );
    assert!(
        note.contains(&format!("ids: {} of {candidates}", boxes.len())),
        "{note}"
    );
}
