//! The web page: `/` is HTML under a same-origin Content-Security-Policy,
//! and every file it loads answers with its own media type.

use axum::http::header::{CONTENT_SECURITY_POLICY, CONTENT_TYPE, X_CONTENT_TYPE_OPTIONS};

use crate::support::{paper, TestApp};

#[tokio::test]
async fn the_page_is_html_under_a_same_origin_policy() {
    let app = TestApp::new();
    let reply = app.get("/").await;
    assert_eq!(reply.status, 200);
    assert_eq!(reply.headers[CONTENT_TYPE], "text/html; charset=utf-8");
    assert_eq!(reply.headers[X_CONTENT_TYPE_OPTIONS], "nosniff");
    let policy = reply.headers[CONTENT_SECURITY_POLICY]
        .to_str()
        .expect("an ASCII policy");
    let directives: Vec<&str> = policy.split(';').map(str::trim).collect();
    for directive in [
        "default-src 'none'",
        "script-src 'self'",
        "style-src 'self'",
        "connect-src 'self'",
        "frame-ancestors 'none'",
    ] {
        assert!(
            directives.contains(&directive),
            "{directive:?} not in {policy:?}"
        );
    }
    assert!(
        !policy.contains("unsafe") && !policy.contains("http"),
        "the policy allows more than this origin: {policy:?}"
    );
    let html = String::from_utf8(reply.body.to_vec()).expect("UTF-8");
    assert!(html.starts_with("<!doctype html>"), "{html:.80}");
    for asset in [r#"src="/app.js""#, r#"href="/style.css""#] {
        assert!(html.contains(asset), "the page does not load {asset}");
    }
}

#[tokio::test]
async fn the_page_files_answer_with_their_media_types() {
    let app = TestApp::new();
    for (path, media_type) in [
        ("/app.js", "text/javascript; charset=utf-8"),
        ("/charts.js", "text/javascript; charset=utf-8"),
        ("/pointer.js", "text/javascript; charset=utf-8"),
        ("/urdf.js", "text/javascript; charset=utf-8"),
        ("/view3d.js", "text/javascript; charset=utf-8"),
        ("/style.css", "text/css; charset=utf-8"),
        ("/favicon.svg", "image/svg+xml"),
        ("/examples/ur5-pair.json", "application/json"),
        ("/examples/urdf/ur5.urdf", "application/xml"),
    ] {
        let reply = app.get(path).await;
        assert_eq!(reply.status, 200, "{path}");
        assert_eq!(reply.headers[CONTENT_TYPE], media_type, "{path}");
        assert!(
            reply.headers.contains_key(CONTENT_SECURITY_POLICY),
            "{path}"
        );
        assert!(!reply.body.is_empty(), "{path} is empty");
    }
}

#[tokio::test]
async fn the_page_serves_the_papers_example() {
    let app = TestApp::new();
    let reply = app.get("/examples/paper.json").await;
    assert_eq!(reply.status, 200);
    assert_eq!(reply.json(), paper());
}

#[tokio::test]
async fn the_page_serves_the_two_ur5_example_and_the_urdf_it_names() {
    let app = TestApp::new();
    let reply = app.get("/examples/ur5-pair.json").await;
    assert_eq!(reply.status, 200);
    let example: serde_json::Value = reply.json();
    let file = example["manipulators"][0]["urdf_file"]
        .as_str()
        .expect("the example names its URDF");
    let urdf = app.get(&format!("/examples/{file}")).await;
    assert_eq!(urdf.status, 200, "{file}");
    assert_eq!(
        urdf.body.as_ref(),
        include_bytes!("../../examples/urdf/ur5.urdf").as_slice()
    );
}

#[tokio::test]
async fn no_page_script_requests_another_origin() {
    let app = TestApp::new();
    for path in [
        "/",
        "/app.js",
        "/charts.js",
        "/pointer.js",
        "/urdf.js",
        "/view3d.js",
        "/style.css",
    ] {
        let text = String::from_utf8(app.get(path).await.body.to_vec()).expect("UTF-8");
        for line in text.lines() {
            // The SVG namespace is a name, not a request.
            let line = line.replace("http://www.w3.org/2000/svg", "");
            assert!(
                !line.contains("http://") && !line.contains("https://") && !line.contains("//cdn"),
                "{path} names another origin: {line}"
            );
        }
    }
}

#[tokio::test]
async fn the_docs_answer_with_the_pages_security_headers_over_a_socket() {
    let server = crate::support::Served::start(|_| {}).await;
    let index = server.send(axum::http::Method::GET, "/", "").await;
    assert!(String::from_utf8_lossy(&index.body)
        .contains(r#"<link rel="icon" href="/favicon.svg" type="image/svg+xml">"#));
    let favicon = server
        .send(axum::http::Method::GET, "/favicon.svg", "")
        .await;
    assert_eq!(favicon.status, 200);
    assert_eq!(favicon.headers[CONTENT_TYPE], "image/svg+xml");
    assert!(String::from_utf8_lossy(&favicon.body).starts_with("<svg"));
    let page = index.headers;
    for path in [
        "/docs/",
        "/docs/swagger-initializer.js",
        "/docs/swagger-ui-bundle.js",
        "/docs/swagger-ui.css",
    ] {
        let reply = server.send(axum::http::Method::GET, path, "").await;
        assert_eq!(reply.status, 200, "{path}");
        assert_eq!(reply.headers[X_CONTENT_TYPE_OPTIONS], "nosniff", "{path}");
        assert_eq!(reply.headers["referrer-policy"], page["referrer-policy"]);
        let policy = reply.headers[CONTENT_SECURITY_POLICY]
            .to_str()
            .expect("an ASCII policy");
        let directives: Vec<&str> = policy.split(';').map(str::trim).collect();
        // The page's policy, but for the `data:` images of Swagger UI's
        // style sheet and the inline styles its script sets.
        let pages = page[CONTENT_SECURITY_POLICY].to_str().expect("ASCII");
        for directive in pages.split(';').map(str::trim) {
            let wanted = match directive {
                "img-src 'self' blob:" => "img-src 'self' data:",
                "style-src 'self'" => "style-src 'self' 'unsafe-inline'",
                _ => directive,
            };
            assert!(
                directives.contains(&wanted),
                "{path}: {wanted:?} not in {policy:?}"
            );
        }
        assert_eq!(policy.matches("unsafe").count(), 1, "{path}: {policy:?}");
    }
    server.stop().await;
}

#[tokio::test]
async fn swagger_ui_shows_no_key_requirement_when_the_service_has_no_keys() {
    let server = crate::support::Served::start(|_| {}).await;
    let initializer = server
        .send(axum::http::Method::GET, "/docs/swagger-initializer.js", "")
        .await;
    let text = String::from_utf8_lossy(&initializer.body);
    assert!(text.contains(r#""/docs/openapi.json""#), "{text}");
    let reply = server
        .send(axum::http::Method::GET, "/docs/openapi.json", "")
        .await;
    assert_eq!(reply.status, 200);
    let doc = reply.json();
    let mut operations = 0;
    for (path, item) in doc["paths"].as_object().expect("paths") {
        for (method, operation) in item.as_object().expect("an item") {
            operations += 1;
            assert!(operation.get("security").is_none(), "{method} {path}");
            assert!(
                operation["responses"].get("401").is_none(),
                "{method} {path}"
            );
        }
    }
    assert!(operations >= 10);
    assert!(
        doc["components"]["securitySchemes"]
            .as_object()
            .is_none_or(|schemes| schemes.is_empty()),
        "{doc}"
    );
    // The served /openapi.json is still the committed document, with them.
    let full = server
        .send(axum::http::Method::GET, "/openapi.json", "")
        .await;
    assert!(full.json()["components"]["securitySchemes"]["bearer"].is_object());
    server.stop().await;
    // With keys, Swagger UI reads /openapi.json and locks what needs a key.
    let keyed = crate::support::Served::start(|c| {
        c.http.api_keys =
            graspmap::http::ApiKeys::new([("test".to_owned(), "0123456789abcdef0123")])
                .expect("a key");
    })
    .await;
    let initializer = keyed
        .send(axum::http::Method::GET, "/docs/swagger-initializer.js", "")
        .await;
    let text = String::from_utf8_lossy(&initializer.body);
    assert!(
        text.contains(r#""/openapi.json""#) && !text.contains("/docs/openapi.json"),
        "{text}"
    );
    keyed.stop().await;
}
