//! `POST /v1/map`: the Object Grasping Map as SVG or PNG.

use axum::body::Body;
use axum::http::Request;
use serde_json::json;

use crate::support::{paper, TestApp};

fn request(path: &str, accept: Option<&str>, body: &serde_json::Value) -> Request<Body> {
    let mut r = Request::post(path).header("content-type", "application/json");
    if let Some(a) = accept {
        r = r.header("accept", a);
    }
    r.body(Body::from(body.to_string())).expect("a request")
}

#[tokio::test]
async fn the_paper_examples_map_is_an_svg_with_every_candidate() {
    let app = TestApp::new();
    let reply = app.send(request("/v1/map", None, &paper())).await;
    assert_eq!(reply.status, 200);
    assert_eq!(reply.headers["content-type"], "image/svg+xml");
    let text = std::str::from_utf8(&reply.body).expect("utf-8");
    let doc = roxmltree::Document::parse(text).expect("well-formed XML");
    let labels: Vec<&str> = doc
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter_map(|n| n.text())
        .collect();
    for id in 1..=16 {
        assert!(
            labels.contains(&id.to_string().as_str()),
            "label {id} in {labels:?}"
        );
    }
    // The short twin answers the same bytes.
    let twin = app.send(request("/map", None, &paper())).await;
    assert_eq!(twin.body, reply.body);
}

#[tokio::test]
async fn accept_image_png_gets_a_png_of_the_requested_size() {
    let app = TestApp::new();
    let mut body = paper();
    body["width"] = 640.into();
    body["height"] = 480.into();
    body["term"] = "r".into();
    let reply = app
        .send(request("/v1/map", Some("image/png, */*;q=0.1"), &body))
        .await;
    assert_eq!(reply.status, 200);
    assert_eq!(reply.headers["content-type"], "image/png");
    let b = &reply.body;
    assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n");
    // IHDR: width and height, big-endian, at bytes 16..24.
    assert_eq!(u32::from_be_bytes([b[16], b[17], b[18], b[19]]), 640);
    assert_eq!(u32::from_be_bytes([b[20], b[21], b[22], b[23]]), 480);
}

#[tokio::test]
async fn a_cooperative_map_draws_the_best_pairs() {
    let app = TestApp::new();
    let mut body = paper();
    body["arms"] = json!(["A", "B"]);
    body["top"] = 3.into();
    let reply = app.send(request("/v1/map", None, &body)).await;
    assert_eq!(reply.status, 200, "{:?}", reply.body);
    let text = std::str::from_utf8(&reply.body).expect("utf-8");
    let doc = roxmltree::Document::parse(text).expect("well-formed XML");
    assert!(doc.descendants().filter(|n| n.has_tag_name("line")).count() >= 3);
}

#[tokio::test]
async fn too_few_candidates_or_a_bad_size_is_a_422_naming_the_field() {
    let app = TestApp::new();
    let mut body = paper();
    body["candidates"] = json!([{ "point": [-0.065, 0.02] }, { "point": [0.06, 0.02] }]);
    let reply = app.send(request("/v1/map", None, &body)).await;
    assert_eq!(reply.status, 422);
    assert_eq!(reply.pointers(), vec!["/candidates"]);
    let mut body = paper();
    body["width"] = 10.into();
    body["bands"] = 0.into();
    let reply = app.send(request("/v1/map", None, &body)).await;
    assert_eq!(reply.status, 422);
    assert_eq!(reply.pointers(), vec!["/width", "/bands"]);
}
