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
        ("/style.css", "text/css; charset=utf-8"),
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
async fn no_page_script_requests_another_origin() {
    let app = TestApp::new();
    for path in ["/", "/app.js", "/charts.js", "/pointer.js", "/style.css"] {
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
