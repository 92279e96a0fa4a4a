//! The OpenAPI 3.1 document, generated from the handlers' and wire types'
//! annotations (utoipa), served at `/openapi.json`, committed as
//! `openapi/openapi.json`, and shown offline at `/docs` (Swagger UI,
//! vendored; no validator is called).

use axum::Router;
use utoipa::openapi::header::HeaderBuilder;
use utoipa::openapi::security::{HttpAuthScheme, HttpBuilder, SecurityRequirement, SecurityScheme};
use utoipa::openapi::{ContentBuilder, Ref, ResponseBuilder, Type};
use utoipa::{Modify, OpenApi};
use utoipa_swagger_ui::{Config, SwaggerUi};

use super::auth::OpenRoutes;
use super::forms::Forms;
use super::problem::PROBLEM_JSON;
use super::state::{AppState, HttpSettings};
use super::{handlers, jobs, map, ops, web};

/// The name of the bearer security scheme in the document.
const BEARER: &str = "bearer";

/// The service's OpenAPI document.
#[derive(OpenApi)]
#[openapi(
    info(
        title = "graspmap",
        description = "Grasp planning with the Multiple Aspect Grasp (MAG) index: score where robot \
            arms should grasp an object, and rank the candidate points of cooperating arms. SI units \
            throughout (m, kg, s, rad). Errors are RFC 9457 `application/problem+json` with an \
            `errors` list of `{pointer, detail}`. The unversioned paths `POST /evaluate` and \
            `POST /pairs` answer exactly as their `/v1/` twins, and so do `POST /map` and `/jobs…`. \
            Access control is optional: a service started with API keys (`--api-keys`, \
            `--api-keys-file`) answers 401 to a request without `Authorization: Bearer <key>` on \
            every operation that lists the `bearer` security requirement; one started without \
            keys needs none (hence the empty requirement beside it). The operations without a \
            requirement are open by default (`--open-routes`: health, readiness, docs, web); the \
            operator may close them, or open `/metrics`.",
        license(name = "MIT OR Apache-2.0", identifier = "MIT OR Apache-2.0"),
    ),
    paths(handlers::evaluate, handlers::pairs, map::map, jobs::submit, jobs::list, jobs::get, jobs::cancel, jobs::delete,
        jobs::events, ops::healthz, ops::readyz, ops::metrics, ops::openapi_json),
    modifiers(&Forms, &Security),
    tags(
        (name = "grasps", description = "Evaluate grasp candidates and rank cooperative grasps."),
        (name = "jobs", description = "Heavy sweeps as durable jobs: submit, follow, fetch, cancel."),
        (name = "operations", description = "Health, readiness, metrics and this document."),
    )
)]
pub struct ApiDoc;

/// The bearer scheme, and on each operation that is not open by default
/// (the same [`OpenRoutes`] the middleware uses) the optional requirement
/// and its 401 answer.
struct Security;

impl Modify for Security {
    fn modify(&self, doc: &mut utoipa::openapi::OpenApi) {
        let scheme = HttpBuilder::new()
            .scheme(HttpAuthScheme::Bearer)
            .description(Some(
                "An API key the service was started with, as `Authorization: Bearer <key>`; \
                 needed only when the service has keys.",
            ))
            .build();
        doc.components
            .get_or_insert_with(Default::default)
            .add_security_scheme(BEARER, SecurityScheme::Http(scheme));
        let open = OpenRoutes::default();
        let unauthorized = ResponseBuilder::new()
            .description(
                "The service has API keys and the request carries none of them (no, a malformed \
                 or a wrong `Authorization: Bearer` header).",
            )
            .header(
                "WWW-Authenticate",
                HeaderBuilder::new()
                    .schema(Some(utoipa::openapi::schema::Object::with_type(
                        Type::String,
                    )))
                    .description(Some(
                        "`Bearer realm=\"graspmap\"`, with `error=\"invalid_token\"` when a \
                         malformed or wrong key was sent.",
                    ))
                    .build(),
            )
            .content(
                PROBLEM_JSON,
                ContentBuilder::new()
                    .schema(Some(Ref::from_schema_name("Problem")))
                    .build(),
            )
            .build();
        for (path, item) in &mut doc.paths.paths {
            if open.is_open(path) {
                continue;
            }
            let operations = [
                &mut item.get,
                &mut item.post,
                &mut item.put,
                &mut item.delete,
                &mut item.patch,
            ];
            for operation in operations.into_iter().flatten() {
                operation.security = Some(vec![
                    SecurityRequirement::default(),
                    SecurityRequirement::new(BEARER, Vec::<String>::new()),
                ]);
                operation
                    .responses
                    .responses
                    .insert("401".to_owned(), unauthorized.clone().into());
            }
        }
    }
}

/// The paper's example (docs/scenario.md), the example body of every operation that
/// takes a scenario: it shows a working request in `/docs`, and lets contract
/// tests reach the answers, not only the rejections.
const PAPER: &str = include_str!("../../examples/paper.json");

/// The paper's example as the body of `POST /v1/evaluate`, `/v1/pairs` and `/v1/map`.
pub fn scenario_example() -> serde_json::Value {
    // Rendered once, at start-up (the document is built by `AppState::new`);
    // tests/http/operations.rs posts every example body.
    serde_json::from_str(PAPER).expect("examples/paper.json is JSON")
}

/// examples/ur5-pair.json and the URDF its arms read.
const UR5_PAIR: &str = include_str!("../../examples/ur5-pair.json");
const UR5: &str = include_str!("../../examples/urdf/ur5.urdf");

/// The spatial example (examples/ur5-pair.json) as a body of `POST
/// /v1/evaluate` and `/v1/pairs`: each `urdf_file` replaced by the URDF's
/// text, as HTTP takes it.
pub fn spatial_example() -> serde_json::Value {
    let mut doc: serde_json::Value =
        serde_json::from_str(UR5_PAIR).expect("examples/ur5-pair.json is JSON");
    if let Some(arms) = doc["manipulators"].as_array_mut() {
        for arm in arms {
            if let Some(arm) = arm.as_object_mut() {
                arm.remove("urdf_file");
                arm.insert("urdf".to_owned(), UR5.into());
            }
        }
    }
    doc
}

/// The paper's example as the body of `POST /v1/jobs`: its pair ranking.
pub fn job_example() -> serde_json::Value {
    serde_json::json!({ "kind": "pairs", "scenario": scenario_example() })
}

/// The document as pretty JSON with a final newline: the committed form.
pub fn to_json() -> String {
    let mut text = ApiDoc::openapi()
        .to_pretty_json()
        .expect("the OpenAPI document serialises");
    text.push('\n');
    text
}

/// The policy of `/docs`: the web page's ([`web::CONTENT_SECURITY_POLICY_VALUE`])
/// with the `data:` images of Swagger UI's style sheet and the inline
/// styles its script sets (styles only: no inline script).
pub const DOCS_CONTENT_SECURITY_POLICY: &str = "default-src 'none'; script-src 'self'; \
     style-src 'self' 'unsafe-inline'; img-src 'self' data:; connect-src 'self'; base-uri 'none'; \
     form-action 'self'; frame-ancestors 'none'";

/// Where Swagger UI reads the document of a service without API keys:
/// [`without_keys`], so it shows no lock on any operation.
pub const DOCS_DOCUMENT_WITHOUT_KEYS: &str = "/docs/openapi.json";

/// The document as a service without API keys answers it: no operation
/// needs a key nor answers 401 (what `/openapi.json` says of both kinds of
/// service, with the empty requirement beside the bearer one).
pub fn without_keys() -> String {
    let mut doc = ApiDoc::openapi();
    for item in doc.paths.paths.values_mut() {
        let operations = [
            &mut item.get,
            &mut item.post,
            &mut item.put,
            &mut item.delete,
            &mut item.patch,
        ];
        for operation in operations.into_iter().flatten() {
            operation.security = None;
            operation.responses.responses.remove("401");
        }
    }
    if let Some(components) = doc.components.as_mut() {
        components.security_schemes.clear();
    }
    doc.to_json().expect("the OpenAPI document serialises")
}

/// `/docs`: Swagger UI, its assets in the binary, with the web page's
/// security headers ([`web::security_headers`]), over `/openapi.json`, or
/// over [`DOCS_DOCUMENT_WITHOUT_KEYS`] when `settings` has no API keys.
pub fn docs(settings: &HttpSettings) -> Router<AppState> {
    let keys = !settings.api_keys.is_empty();
    let url = if keys {
        "/openapi.json"
    } else {
        DOCS_DOCUMENT_WITHOUT_KEYS
    };
    let mut ui: Router<AppState> = SwaggerUi::new("/docs")
        .config(Config::new([url]).validator_url("none"))
        .into();
    if !keys {
        let document: std::sync::Arc<str> = without_keys().into();
        ui = ui.route(
            DOCS_DOCUMENT_WITHOUT_KEYS,
            axum::routing::get(move || async move {
                (
                    [(
                        axum::http::header::CONTENT_TYPE,
                        axum::http::HeaderValue::from_static("application/json"),
                    )],
                    document.to_string(),
                )
            }),
        );
    }
    ui.layer(axum::middleware::map_response(
        |mut response: axum::response::Response| async move {
            for (name, value) in web::security_headers(DOCS_CONTENT_SECURITY_POLICY) {
                response.headers_mut().insert(name, value);
            }
            response
        },
    ))
}
