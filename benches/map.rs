//! The map of a spatial scenario (divan): 1,000 candidates on the faces of
//! a 0.3 × 0.2 × 0.15 m box (every frame `box_faces` makes at a 1 cm
//! spacing, the first 1,000 of 2,700, so five faces and part of the sixth;
//! two arm bases, the ten best pairs), drawn as SVG and as PNG at the
//! default 800 × 560 px.
//!
//! `cargo bench --bench map` prints the figures; docs/performance.md
//! records them.

use std::sync::atomic::AtomicBool;

use graspmap::map::{
    render_spatial_png, render_spatial_svg, ArmBase, SpatialMapInput, SpatialPoint,
};
use graspmap::service::scenario::spatial::box_faces;
use graspmap::service::scenario::MapOptions;
use nalgebra::Vector3;

fn main() {
    divan::main();
}

/// 1,000 candidates valued by a smooth function of their point.
fn input() -> SpatialMapInput {
    let frames = box_faces(
        &Vector3::new(0.3, 0.2, 0.15),
        0.01,
        &[0.0],
        &AtomicBool::new(false),
    )
    .expect("not stopped");
    let points: Vec<SpatialPoint> = frames
        .iter()
        .take(1_000)
        .enumerate()
        .map(|(k, (p, _))| SpatialPoint {
            id: (k + 1).to_string(),
            point: *p,
            value: (k % 13 != 0).then(|| 0.5 + p.x - 0.8 * p.y + 0.6 * p.z),
        })
        .collect();
    assert_eq!(points.len(), 1_000);
    SpatialMapInput {
        size: Some(Vector3::new(0.3, 0.2, 0.15)),
        best: vec![1],
        segments: (0..10).map(|k| (k, 999 - 37 * k)).collect(),
        points,
        bases: vec![
            ArmBase {
                name: "left".to_owned(),
                point: Vector3::new(0.0, -0.6, -0.3),
            },
            ArmBase {
                name: "right".to_owned(),
                point: Vector3::new(0.0, 0.6, -0.3),
            },
        ],
        lower_is_better: false,
        title: "bench".to_owned(),
        label: "MAG index".to_owned(),
    }
}

#[divan::bench]
fn svg_1000(bencher: divan::Bencher) {
    let input = input();
    let options = MapOptions::default();
    bencher.bench(|| render_spatial_svg(divan::black_box(&input), &options).expect("drawn"));
}

#[divan::bench]
fn png_1000(bencher: divan::Bencher) {
    let input = input();
    let options = MapOptions::default();
    bencher.bench(|| render_spatial_png(divan::black_box(&input), &options).expect("drawn"));
}
