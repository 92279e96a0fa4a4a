//! `POST /v1/map`: the Object Grasping Map as SVG or PNG.

use axum::body::Body;
use axum::http::{Method, Request};
use serde_json::json;

use crate::support::{paper, Served, TestApp};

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

#[tokio::test]
async fn accept_is_negotiated_by_q_value_and_406_when_it_allows_neither_type() {
    let served = Served::start(|_| {}).await;
    let body = paper().to_string();
    let problem = "application/problem+json";
    for (accept, status, media) in [
        ("image/png", 200, "image/png"),
        ("image/svg+xml", 200, "image/svg+xml"),
        ("image/*", 200, "image/svg+xml"),
        ("*/*;q=0.1, image/png", 200, "image/png"),
        ("image/svg+xml;q=0.5, image/png;q=0.8", 200, "image/png"),
        ("image/png;q=0.5, image/svg+xml", 200, "image/svg+xml"),
        ("image/png;q=0, */*", 200, "image/svg+xml"),
        ("image/png;q=0", 406, problem),
        ("image/*;q=0", 406, problem),
        ("image/jpeg", 406, problem),
        ("text/html", 406, problem),
        ("image/png;q=2", 400, problem),
        ("image/png;q=high", 400, problem),
    ] {
        let (got, headers, bytes) = served
            .call(Method::POST, "/v1/map", &[("accept", accept)], &body)
            .await;
        assert_eq!(got.as_u16(), status, "Accept: {accept}");
        assert_eq!(headers["content-type"], media, "Accept: {accept}");
        if status == 406 {
            let p: serde_json::Value = serde_json::from_slice(&bytes).expect("a problem");
            assert_eq!(p["type"], "urn:graspmap:problem:not-acceptable", "{p}");
        }
        if status == 400 {
            let p: serde_json::Value = serde_json::from_slice(&bytes).expect("a problem");
            assert_eq!(p["type"], "urn:graspmap:problem:malformed-accept", "{p}");
        }
    }
    served.stop().await;
}

/// The note's marked candidates, "red ring: best (a + b)".
fn marked(svg: &[u8]) -> String {
    let text = std::str::from_utf8(svg).expect("utf-8");
    let doc = roxmltree::Document::parse(text).expect("well-formed XML");
    let note = doc
        .descendants()
        .find(|n| n.attribute("id") == Some("note"))
        .and_then(|n| n.text())
        .expect("the note");
    note.split("best (")
        .nth(1)
        .and_then(|rest| rest.split(')').next())
        .expect("the best is named")
        .to_owned()
}

#[tokio::test]
async fn a_cooperative_map_shows_the_configurations_on_the_branch_asked_for() {
    let app = TestApp::new();
    let mut body = paper();
    body["arms"] = json!(["A", "B"]);
    // Every row: 16 · 15 assignments · 4 branch pairs = 960.
    let mut all = body.clone();
    all["top"] = 1000.into();
    let ranking = app.pairs(&all).await.json();
    let rows = ranking["ranking"].as_array().expect("rows");
    let mut seen = Vec::new();
    for branch in ["positive", "negative"] {
        let first = rows
            .iter()
            .find(|r| {
                r["branches"]
                    .as_array()
                    .is_some_and(|b| b.iter().all(|b| b == branch))
            })
            .expect("a row with both arms on the branch");
        let ids: Vec<&str> = first["ids"]
            .as_array()
            .expect("ids")
            .iter()
            .map(|id| id.as_str().expect("an id"))
            .collect();
        let mut map = body.clone();
        map["branch"] = branch.into();
        let reply = app.send(request("/v1/map", None, &map)).await;
        assert_eq!(reply.status, 200, "{:?}", reply.body);
        assert_eq!(marked(&reply.body), ids.join(" + "), "branch {branch}");
        seen.push(ids.join(" + "));
    }
    // The two branches' best rows differ, so a map that ignored branch fails.
    assert_ne!(seen[0], seen[1]);
}
