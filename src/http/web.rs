//! The web page at `/` (README, Web page): static files embedded in the binary
//! (`web/`, plain JavaScript, no CDN, no build step) and the paper's example
//! scenario for the page's "load example" button. Every answer carries a
//! Content-Security-Policy that allows this origin only, so the page can
//! reach nothing but this service.
//!
//! Not part of the API: these routes are not in the OpenAPI document.

use axum::http::header::{
    HeaderName, HeaderValue, CACHE_CONTROL, CONTENT_SECURITY_POLICY, CONTENT_TYPE, REFERRER_POLICY,
    X_CONTENT_TYPE_OPTIONS,
};
use axum::response::IntoResponse;
use axum::routing::get;
use axum::Router;

use super::state::AppState;

/// Scripts, styles, images and requests from this origin only (the map
/// arrives as a `blob:` image made from this service's answer); no plugins,
/// no framing, no `<base>` rewriting, forms post here only.
pub const CONTENT_SECURITY_POLICY_VALUE: &str = "default-src 'none'; script-src 'self'; \
     style-src 'self'; img-src 'self' blob:; connect-src 'self'; base-uri 'none'; \
     form-action 'self'; frame-ancestors 'none'";

/// The page's files: path, media type, contents.
const FILES: [(&str, &str, &str); 11] = [
    ("/", HTML, include_str!("../../web/index.html")),
    ("/app.js", JAVASCRIPT, include_str!("../../web/app.js")),
    (
        "/charts.js",
        JAVASCRIPT,
        include_str!("../../web/charts.js"),
    ),
    (
        "/pointer.js",
        JAVASCRIPT,
        include_str!("../../web/pointer.js"),
    ),
    ("/urdf.js", JAVASCRIPT, include_str!("../../web/urdf.js")),
    (
        "/view3d.js",
        JAVASCRIPT,
        include_str!("../../web/view3d.js"),
    ),
    ("/style.css", CSS, include_str!("../../web/style.css")),
    ("/favicon.svg", SVG, include_str!("../../web/favicon.svg")),
    (
        "/examples/paper.json",
        "application/json",
        include_str!("../../examples/paper.json"),
    ),
    (
        "/examples/ur5-pair.json",
        "application/json",
        include_str!("../../examples/ur5-pair.json"),
    ),
    (
        "/examples/urdf/ur5.urdf",
        "application/xml",
        include_str!("../../examples/urdf/ur5.urdf"),
    ),
];

const HTML: &str = "text/html; charset=utf-8";
const JAVASCRIPT: &str = "text/javascript; charset=utf-8";
const CSS: &str = "text/css; charset=utf-8";
const SVG: &str = "image/svg+xml";

/// Whether `path` is one of the page's files (the `web` group of open routes).
pub fn is_page(path: &str) -> bool {
    FILES.iter().any(|&(file, _, _)| file == path)
}

/// The page's routes: `/`, its scripts and style sheet, and the examples
/// (the paper's, and the two UR5 arms with their URDF).
pub fn routes() -> Router<AppState> {
    FILES
        .iter()
        .fold(Router::new(), |router, &(path, content_type, body)| {
            router.route(path, get(move || async move { page(content_type, body) }))
        })
}

/// `body` as `content_type`, with the page's security headers. The files
/// change only with the binary, so a client revalidates on every load.
fn page(content_type: &'static str, body: &'static str) -> impl IntoResponse {
    let headers: [(HeaderName, HeaderValue); 2] = [
        (CONTENT_TYPE, HeaderValue::from_static(content_type)),
        (CACHE_CONTROL, HeaderValue::from_static("no-cache")),
    ];
    (
        security_headers(CONTENT_SECURITY_POLICY_VALUE),
        headers,
        body,
    )
}

/// The security headers of a page's answers (here and `/docs`): the
/// content security policy `policy`, no media type sniffing, no referrer.
pub fn security_headers(policy: &'static str) -> [(HeaderName, HeaderValue); 3] {
    [
        (CONTENT_SECURITY_POLICY, HeaderValue::from_static(policy)),
        (X_CONTENT_TYPE_OPTIONS, HeaderValue::from_static("nosniff")),
        (REFERRER_POLICY, HeaderValue::from_static("no-referrer")),
    ]
}
