//! Access control: optional API keys, sent as `Authorization: Bearer <key>`.
//!
//! With no key configured the service is open, as before. With keys, every
//! route but the open groups ([`OpenRoutes`]: by default the probes, the
//! document with its docs page, and the web page) answers 401
//! problem+json with a `WWW-Authenticate: Bearer` challenge unless the
//! request carries one of the keys. CORS preflights (`OPTIONS`) never need
//! a key: the CORS layer, outside this one, answers them.
//!
//! Hand-written on purpose (STACK.md): `tower_http::auth::RequireAuthorization`
//! is deprecated, and the check is a few lines. The keys are kept only as
//! SHA-256 digests; a presented key is hashed and compared with every
//! digest in constant time (`subtle`), without stopping at a match, so the
//! time taken tells neither a key's length nor which key matched. No key
//! text is logged, echoed or printed by `Debug`.

use std::fmt;
use std::str::FromStr;

use axum::extract::{Request, State};
use axum::http::header::{HeaderMap, HeaderValue, AUTHORIZATION, WWW_AUTHENTICATE};
use axum::http::{Method, StatusCode};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use sha2::{Digest, Sha256};
use subtle::{Choice, ConstantTimeEq};

use super::problem::Problem;
use super::state::AppState;

/// The shortest API key accepted at start-up, characters. A shorter key is
/// a mistake (a placeholder, a truncated variable), not a secret.
pub const MIN_KEY_LEN: usize = 16;

/// The longest API key accepted at start-up, characters (well inside the
/// header limits of proxies and of this server).
pub const MAX_KEY_LEN: usize = 1024;

/// The configured API keys, as SHA-256 digests. Empty: authentication is off.
#[derive(Clone, Default, PartialEq, Eq)]
pub struct ApiKeys {
    digests: Vec<[u8; 32]>,
}

impl fmt::Debug for ApiKeys {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "ApiKeys({} keys)", self.digests.len())
    }
}

impl ApiKeys {
    /// The keys `keys`, each with where it came from (for the message when
    /// it is not valid; the message never shows the key).
    pub fn new<'a>(keys: impl IntoIterator<Item = (String, &'a str)>) -> Result<Self, String> {
        let mut digests = Vec::new();
        for (place, key) in keys {
            check_key(key).map_err(|why| format!("the API key {place} {why}"))?;
            let digest = digest(key.as_bytes());
            if !digests.contains(&digest) {
                digests.push(digest);
            }
        }
        Ok(Self { digests })
    }

    /// No key is configured: every route is open.
    pub fn is_empty(&self) -> bool {
        self.digests.is_empty()
    }

    /// How many different keys are configured.
    pub fn len(&self) -> usize {
        self.digests.len()
    }

    /// Whether `presented` is one of the keys: its digest is compared in
    /// constant time with every key's, all of them, whatever matched.
    pub fn accepts(&self, presented: &[u8]) -> bool {
        let presented = digest(presented);
        let found = self
            .digests
            .iter()
            .fold(Choice::from(0), |found, key| found | key.ct_eq(&presented));
        bool::from(found)
    }
}

fn digest(bytes: &[u8]) -> [u8; 32] {
    Sha256::digest(bytes).into()
}

/// Why `key` cannot be an API key, or nothing.
fn check_key(key: &str) -> Result<(), String> {
    if key.is_empty() {
        return Err("is empty".to_owned());
    }
    if !key.bytes().all(|b| b.is_ascii_graphic()) {
        return Err(
            "has a character that is not visible ASCII (letters, digits, punctuation; no spaces)"
                .to_owned(),
        );
    }
    if key.len() < MIN_KEY_LEN {
        return Err(format!(
            "is too short ({} characters; at least {MIN_KEY_LEN})",
            key.len()
        ));
    }
    if key.len() > MAX_KEY_LEN {
        return Err(format!(
            "is too long ({} characters; at most {MAX_KEY_LEN})",
            key.len()
        ));
    }
    Ok(())
}

/// The keys of an API keys file: one per line, surrounding blanks removed;
/// blank lines and lines starting with `#` are skipped. Each key comes with
/// its line number.
pub fn keys_in_file(text: &str) -> Vec<(usize, &str)> {
    text.lines()
        .enumerate()
        .map(|(i, line)| (i + 1, line.trim()))
        .filter(|(_, line)| !line.is_empty() && !line.starts_with('#'))
        .collect()
}

/// The groups open by default ([`OpenRoutes::default`]), as the command line writes them.
pub const DEFAULT_OPEN_ROUTES: &str = "health,readiness,docs,web";

/// A group of routes that can be left open when keys are configured.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RouteGroup {
    /// `GET /healthz`.
    Health,
    /// `GET /readyz`.
    Readiness,
    /// `GET /metrics`.
    Metrics,
    /// `GET /openapi.json` and the Swagger UI under `/docs`.
    Docs,
    /// The web page at `/`, its scripts, style sheet and example.
    Web,
}

impl RouteGroup {
    /// Every group, in the order the documentation lists them.
    pub const ALL: [RouteGroup; 5] = [
        RouteGroup::Health,
        RouteGroup::Readiness,
        RouteGroup::Metrics,
        RouteGroup::Docs,
        RouteGroup::Web,
    ];

    /// The group's name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            RouteGroup::Health => "health",
            RouteGroup::Readiness => "readiness",
            RouteGroup::Metrics => "metrics",
            RouteGroup::Docs => "docs",
            RouteGroup::Web => "web",
        }
    }

    /// Whether the request path `path` is one of the group's routes.
    pub fn contains(self, path: &str) -> bool {
        match self {
            RouteGroup::Health => path == "/healthz",
            RouteGroup::Readiness => path == "/readyz",
            RouteGroup::Metrics => path == "/metrics",
            RouteGroup::Docs => {
                path == "/openapi.json" || path == "/docs" || path.starts_with("/docs/")
            }
            RouteGroup::Web => super::web::is_page(path),
        }
    }
}

impl FromStr for RouteGroup {
    type Err = String;

    fn from_str(name: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|g| g.name() == name)
            .ok_or_else(|| {
                let names: Vec<&str> = Self::ALL.iter().map(|g| g.name()).collect();
                format!(
                    "unknown open-route group {name:?}: the groups are {}, or `none`",
                    names.join(", ")
                )
            })
    }
}

/// The groups of routes that need no key when keys are configured.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OpenRoutes {
    groups: Vec<RouteGroup>,
}

impl Default for OpenRoutes {
    /// The probes (an orchestrator's health checks carry no key), the
    /// document and its docs page, and the web page (public, built into
    /// the binary, and the place where a browser user enters a key). The
    /// metrics, which tell about the traffic, need a key.
    fn default() -> Self {
        Self {
            groups: vec![
                RouteGroup::Health,
                RouteGroup::Readiness,
                RouteGroup::Docs,
                RouteGroup::Web,
            ],
        }
    }
}

impl OpenRoutes {
    /// The groups named in `names` (blank names skipped; `none` alone: no
    /// group); an unknown name is an error that lists the known ones.
    pub fn parse<S: AsRef<str>>(names: &[S]) -> Result<Self, String> {
        let names: Vec<&str> = names
            .iter()
            .map(|n| n.as_ref().trim())
            .filter(|n| !n.is_empty())
            .collect();
        if names == ["none"] {
            return Ok(Self { groups: Vec::new() });
        }
        let mut groups = Vec::new();
        for name in names {
            let group = name.parse::<RouteGroup>()?;
            if !groups.contains(&group) {
                groups.push(group);
            }
        }
        Ok(Self { groups })
    }

    /// The open groups.
    pub fn groups(&self) -> &[RouteGroup] {
        &self.groups
    }

    /// The open groups' names, comma-separated (`none` when there is none).
    pub fn names(&self) -> String {
        if self.groups.is_empty() {
            return "none".to_owned();
        }
        let names: Vec<&str> = self.groups.iter().map(|g| g.name()).collect();
        names.join(",")
    }

    /// Whether the request path `path` needs no key.
    pub fn is_open(&self, path: &str) -> bool {
        self.groups.iter().any(|g| g.contains(path))
    }
}

/// Why a request was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Refusal {
    /// No `Authorization` header.
    Missing,
    /// An `Authorization` header of another scheme (`Basic`, …).
    OtherScheme,
    /// `Bearer` without a token, a token with spaces or non-ASCII, or two headers.
    Malformed,
    /// A well-formed token that is not a key.
    Wrong,
}

impl Refusal {
    fn reason(self) -> &'static str {
        match self {
            Refusal::Missing => "no Authorization header",
            Refusal::OtherScheme => "not a Bearer Authorization header",
            Refusal::Malformed => "a malformed Bearer Authorization header",
            Refusal::Wrong => "an API key that is not configured",
        }
    }
}

impl IntoResponse for Refusal {
    fn into_response(self) -> Response {
        let detail = match self {
            Refusal::Missing => {
                "This route needs an API key: send it as Authorization: Bearer <key>."
            }
            Refusal::OtherScheme => {
                "Only API keys are accepted, sent as Authorization: Bearer <key>."
            }
            Refusal::Malformed => {
                "The Authorization header is not one Bearer token of visible ASCII characters."
            }
            Refusal::Wrong => "The API key is not valid.",
        };
        // RFC 6750 §3: no error code when no credentials were offered.
        let challenge = match self {
            Refusal::Missing | Refusal::OtherScheme => r#"Bearer realm="graspmap""#,
            Refusal::Malformed | Refusal::Wrong => {
                r#"Bearer realm="graspmap", error="invalid_token""#
            }
        };
        let mut response = Problem::unauthorized(detail).into_response();
        response
            .headers_mut()
            .insert(WWW_AUTHENTICATE, HeaderValue::from_static(challenge));
        response
    }
}

/// The key in `headers`, checked against `keys`.
fn check(keys: &ApiKeys, headers: &HeaderMap) -> Result<(), Refusal> {
    let mut values = headers.get_all(AUTHORIZATION).iter();
    let value = values.next().ok_or(Refusal::Missing)?;
    if values.next().is_some() {
        return Err(Refusal::Malformed);
    }
    let token = bearer_token(value.as_bytes())?;
    if keys.accepts(token) {
        Ok(())
    } else {
        Err(Refusal::Wrong)
    }
}

/// The token of `Bearer <token>` (the scheme in any case, RFC 9110
/// §11.1); the token is one run of visible ASCII.
fn bearer_token(value: &[u8]) -> Result<&[u8], Refusal> {
    let (scheme, rest) = match value.iter().position(|&b| b == b' ') {
        Some(at) => (&value[..at], &value[at..]),
        None => (value, &[][..]),
    };
    if !scheme.eq_ignore_ascii_case(b"bearer") {
        return Err(Refusal::OtherScheme);
    }
    let start = rest.iter().position(|&b| b != b' ').unwrap_or(rest.len());
    let token = &rest[start..];
    if token.is_empty() || !token.iter().all(u8::is_ascii_graphic) {
        return Err(Refusal::Malformed);
    }
    Ok(token)
}

/// The middleware: lets a request through when no key is configured, when
/// it is a preflight, when its route is open, or when it carries a key;
/// answers 401 otherwise (logged with the reason, never the key).
pub async fn require_key(State(state): State<AppState>, request: Request, next: Next) -> Response {
    let settings = &state.settings;
    if settings.api_keys.is_empty()
        || request.method() == Method::OPTIONS
        || settings.open_routes.is_open(request.uri().path())
    {
        return next.run(request).await;
    }
    match check(&settings.api_keys, request.headers()) {
        Ok(()) => next.run(request).await,
        Err(refusal) => {
            tracing::info!(
                reason = refusal.reason(),
                status = StatusCode::UNAUTHORIZED.as_u16(),
                "refused: no valid API key"
            );
            refusal.into_response()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const A: &str = "alpha-0123456789abcdef";
    const B: &str = "bravo-0123456789abcdef";

    fn keys(list: &[&'static str]) -> ApiKeys {
        ApiKeys::new(list.iter().enumerate().map(|(i, k)| (format!("#{i}"), *k)))
            .expect("valid keys")
    }

    #[test]
    fn accepts_exactly_the_configured_keys() {
        let keys = keys(&[A, B]);
        assert!(keys.accepts(A.as_bytes()));
        assert!(keys.accepts(B.as_bytes()));
        let last_char = format!("{}g", &A[..A.len() - 1]);
        for other in [
            last_char.as_str(),
            &A[..A.len() - 1],
            &format!("{A}x"),
            "",
            &A.to_uppercase(),
            "charlie-0123456789abcdef",
        ] {
            assert!(!keys.accepts(other.as_bytes()), "{other:?} accepted");
        }
        assert!(!ApiKeys::default().accepts(A.as_bytes()));
        assert!(!ApiKeys::default().accepts(b""));
    }

    #[test]
    fn keys_are_checked_and_the_message_never_shows_the_key() {
        for (key, why) in [
            ("", "is empty"),
            ("short-key", "too short (9 characters; at least 16)"),
            ("with a space in it, long enough", "not visible ASCII"),
            ("caf\u{e9}-0123456789abcdef", "not visible ASCII"),
        ] {
            let error = ApiKeys::new([("on line 3".to_owned(), key)]).expect_err(key);
            assert!(error.starts_with("the API key on line 3 "), "{error}");
            assert!(error.contains(why), "{error}");
            assert!(key.is_empty() || !error.contains(key), "{error}");
        }
        let long = "k".repeat(MAX_KEY_LEN + 1);
        assert!(
            ApiKeys::new([("x".to_owned(), long.as_str())]).is_err_and(|e| e.contains("too long"))
        );
        assert_eq!(keys(&[A, B, A]).len(), 2, "duplicates count once");
    }

    #[test]
    fn debug_shows_the_number_of_keys_only() {
        let text = format!("{:?}", keys(&[A, B]));
        assert_eq!(text, "ApiKeys(2 keys)");
    }

    #[test]
    fn a_keys_file_skips_blank_lines_and_comments() {
        let text = format!("# rotation 2026-12\n\n  {A}  \r\n#{B}\n{B}\n");
        assert_eq!(keys_in_file(&text), vec![(3, A), (5, B)]);
        assert!(keys_in_file("# none\n\n   \n").is_empty());
    }

    #[test]
    fn bearer_tokens_are_parsed_strictly() {
        assert_eq!(bearer_token(b"Bearer abc"), Ok(&b"abc"[..]));
        assert_eq!(bearer_token(b"bearer  abc"), Ok(&b"abc"[..]));
        assert_eq!(bearer_token(b"BEARER abc"), Ok(&b"abc"[..]));
        assert_eq!(bearer_token(b"Basic abc"), Err(Refusal::OtherScheme));
        assert_eq!(bearer_token(b"Bearerabc"), Err(Refusal::OtherScheme));
        assert_eq!(bearer_token(b"abc"), Err(Refusal::OtherScheme));
        assert_eq!(bearer_token(b"Bearer"), Err(Refusal::Malformed));
        assert_eq!(bearer_token(b"Bearer "), Err(Refusal::Malformed));
        assert_eq!(bearer_token(b"Bearer a b"), Err(Refusal::Malformed));
        assert_eq!(bearer_token(b"Bearer a\tb"), Err(Refusal::Malformed));
        assert_eq!(bearer_token(b"Bearer caf\xc3\xa9"), Err(Refusal::Malformed));
    }

    #[test]
    fn open_route_groups_parse_and_match() {
        let open = OpenRoutes::default();
        assert_eq!(open.names(), DEFAULT_OPEN_ROUTES);
        for path in [
            "/healthz",
            "/readyz",
            "/openapi.json",
            "/docs",
            "/docs/index.html",
            "/",
            "/app.js",
        ] {
            assert!(open.is_open(path), "{path}");
        }
        for path in [
            "/metrics",
            "/v1/evaluate",
            "/v1/jobs",
            "/nowhere",
            "/healthz/",
            "/docsx",
        ] {
            assert!(!open.is_open(path), "{path}");
        }
        let only = OpenRoutes::parse(&["health", " metrics ", "", "health"]).expect("known groups");
        assert_eq!(only.groups(), [RouteGroup::Health, RouteGroup::Metrics]);
        assert_eq!(only.names(), "health,metrics");
        assert!(only.is_open("/metrics") && !only.is_open("/readyz"));
        let none = OpenRoutes::parse(&["none"]).expect("none");
        assert!(none.groups().is_empty() && !none.is_open("/healthz"));
        assert_eq!(none.names(), "none");
        let error = OpenRoutes::parse(&["health", "probes"]).expect_err("unknown");
        assert!(
            error.contains("\"probes\"") && error.contains("health, readiness, metrics, docs, web"),
            "{error}"
        );
        assert!(OpenRoutes::parse(&["none", "health"]).is_err());
    }
}
