//! Placing candidates in a large outline over a real socket: the work is
//! bounded before it runs and answered at once, and the pool is free after.

use axum::http::Method;
use serde_json::json;

use crate::support::{paper, Running, PAPER};
use graspmap::http::HttpSettings;

/// A 9,999-vertex circle of radius 1 m and a grid spacing of 1.001 mm: a
/// body of about 434 KB whose grid examines 1,999² ≈ 4e6 points.
fn circle_with_a_fine_grid() -> (String, f64) {
    let n = 9_999;
    let spacing = 0.001_001;
    let outline: Vec<[f64; 2]> = (0..n)
        .map(|k| {
            let a = std::f64::consts::TAU * f64::from(k) / f64::from(n);
            [a.cos(), a.sin()]
        })
        .collect();
    let mut body = paper();
    body["object"]["outline"] = json!(outline);
    body["candidates"] = json!({ "grid": { "spacing": spacing } });
    (body.to_string(), spacing)
}

#[tokio::test]
async fn a_fine_grid_in_a_large_outline_is_refused_at_once_and_frees_the_pool() {
    // One pool thread and the default 30 s request timeout: before the
    // rows were swept, the simple test took 95 CPU-seconds here (a 503 at
    // 30 s, and the pool thread ran on for a minute and a half).
    let server = Running::start(HttpSettings::default()).await;
    let (body, spacing) = circle_with_a_fine_grid();
    let (status, _, reply) = server.call(Method::POST, "/v1/evaluate", &[], &body).await;
    assert_eq!(status, 422, "{}", String::from_utf8_lossy(&reply));
    let problem: serde_json::Value = serde_json::from_slice(&reply).expect("JSON");
    let detail = problem["errors"][0]["detail"].as_str().unwrap_or("");
    assert_eq!(problem["errors"][0]["pointer"], "/candidates");
    // The lattice points in a disc: its area over the cell's, within the
    // perimeter's count of cells (Gauss's circle problem).
    let count: f64 = detail
        .strip_prefix("generates ")
        .and_then(|rest| rest.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("a count in {detail:?}"));
    let area = std::f64::consts::PI / (spacing * spacing);
    assert!(
        (count - area).abs() < std::f64::consts::TAU / spacing,
        "{count} points for {area}"
    );
    assert!(
        detail.ends_with("more than the service's limit of 10000"),
        "{detail}"
    );
    // The only pool thread is free: the paper's example is answered.
    let (status, _, _) = server.call(Method::POST, "/v1/evaluate", &[], PAPER).await;
    assert_eq!(status, 200);
    server.stop().await;
}
