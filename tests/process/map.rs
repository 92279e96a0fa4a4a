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
