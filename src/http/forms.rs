//! The OpenAPI document's two shapes of a scenario: each request schema
//! that holds a scenario (`WireScenario`, the bodies of `/v1/evaluate` and
//! `/v1/pairs` and `/v1/map`) becomes a documented `oneOf` of its planar and its spatial
//! shape, split by [`FORM_FIELDS`] (the same table that refuses a field of
//! the other form at its pointer), and the answers of the two forms are a
//! `oneOf` of their own types (`EvaluateAnswer`, `RankingAnswer`).
//!
//! The wire types are one set of structs for both forms (the validation
//! tells the forms apart and reports each misplaced field), so the split is
//! made on the generated document: each part of a scenario (`WireArm`,
//! `WireObject`, …) gets a `Planar…` and a `Spatial…` copy without the
//! other form's fields, with the fields its form requires, and with the
//! form's own length of a point and of gravity (`Pair`, `Triple`).

use serde::Serialize;
use serde_json::{json, Map, Value};
use utoipa::{Modify, ToSchema};

use crate::service::answer::{EvaluateResponse, RankingResponse};
use crate::service::scenario::{Form, Place, FORM_FIELDS};
use crate::service::spatial::answer::{SpatialEvaluateResponse, SpatialRankingResponse};

/// The answer of `POST /v1/evaluate`: planar or spatial, as the scenario.
#[derive(Debug, Serialize, ToSchema)]
#[serde(untagged)]
pub enum EvaluateAnswer {
    Planar(EvaluateResponse),
    Spatial(SpatialEvaluateResponse),
}

/// The answer of `POST /v1/pairs`: planar or spatial, as the scenario.
#[derive(Debug, Serialize, ToSchema)]
#[serde(untagged)]
pub enum RankingAnswer {
    Planar(RankingResponse),
    Spatial(SpatialRankingResponse),
}

/// The scenario's parts, each with the place of its fields in
/// [`FORM_FIELDS`] and the fields each form requires beside the common ones.
const PARTS: &[(&str, Place, &[&str], &[&str])] = &[
    (
        "WireArm",
        Place::Arm,
        &["base", "links"],
        &["urdf", "tip_link"],
    ),
    ("WireObject", Place::Object, &[], &[]),
    ("WireInertia", Place::Inertia, &[], &[]),
    ("WireTrajectory", Place::Trajectory, &["psi"], &["z"]),
    ("WireCandidate", Place::Candidate, &[], &[]),
];

/// The request schemas that hold a scenario, and the fields of their own
/// that belong to the planar form only.
const REQUESTS: &[(&str, &[&str])] = &[
    ("WireScenario", &[]),
    ("EvaluateRequest", &[]),
    ("PairsRequest", &[]),
    ("MapRequest", &[]),
];

/// An evaluation's `series` entry: its planar field (`branch`) and its
/// spatial one (`solution`), each required in its form and refused in the
/// other (docs/scenario.md).
const SERIES: (&str, &str, &str) = ("WireSeriesRequest", "branch", "solution");

/// The name of the form's copy of schema `name`.
fn named(form: Form, name: &str) -> String {
    match form {
        Form::Planar => format!("Planar{name}"),
        Form::Spatial => format!("Spatial{name}"),
    }
}

fn reference(name: &str) -> String {
    format!("#/components/schemas/{name}")
}

/// Replaces every `$ref` to one of `names` below `value` with the form's copy.
fn retarget(value: &mut Value, form: Form, names: &[&str]) {
    match value {
        Value::Object(map) => {
            if let Some(Value::String(r)) = map.get_mut("$ref") {
                if let Some(name) = names.iter().find(|n| *r == reference(n)) {
                    *r = reference(&named(form, name));
                }
            }
            map.values_mut().for_each(|v| retarget(v, form, names));
        }
        Value::Array(list) => list.iter_mut().for_each(|v| retarget(v, form, names)),
        _ => {}
    }
}

/// Replaces the `$ref` to `WireVector` below `value` with the form's length.
fn vector(value: &mut Value, form: Form) {
    let length = match form {
        Form::Planar => "Pair",
        Form::Spatial => "Triple",
    };
    match value {
        Value::Object(map) => {
            if map.get("$ref") == Some(&json!(reference("WireVector"))) {
                map.insert("$ref".to_owned(), json!(reference(length)));
            }
            map.values_mut().for_each(|v| vector(v, form));
        }
        Value::Array(list) => list.iter_mut().for_each(|v| vector(v, form)),
        _ => {}
    }
}

/// The form's copy of an object schema: without the fields of the other
/// form (`others`), the form's `required` added, refs retargeted.
fn copy(schema: &Value, form: Form, others: &[&str], required: &[&str]) -> Value {
    let mut out = schema.clone();
    if let Some(Value::Object(properties)) = out.get_mut("properties") {
        properties.retain(|k, _| !others.contains(&k.as_str()));
    }
    if let Some(Value::Array(list)) = out.get_mut("required") {
        list.extend(required.iter().map(|r| json!(r)));
    }
    let kind = match form {
        Form::Planar => "The planar shape (three-link arms in the plane).",
        Form::Spatial => "The spatial shape (arms from URDF, in space).",
    };
    if let Some(Value::String(d)) = out.get_mut("description") {
        d.push_str("\n\n");
        d.push_str(kind);
    }
    retarget(&mut out, form, &ALL_SPLIT);
    vector(&mut out, form);
    out
}

/// Every schema that gets a copy per form.
const ALL_SPLIT: [&str; 8] = [
    "WireArm",
    "WireObject",
    "WireInertia",
    "WireTrajectory",
    "WireCandidate",
    "WireCandidates",
    "WireGenerator",
    SERIES.0,
];

/// The fields of `place` that belong to the other form than `form`.
fn others(place: Place, form: Form) -> Vec<&'static str> {
    FORM_FIELDS
        .iter()
        .filter(|(p, _, f)| *p == place && *f != form)
        .map(|(_, name, _)| *name)
        .collect()
}

/// Splits the scenario's schemas of `doc` (the document as JSON).
fn split(schemas: &mut Map<String, Value>) {
    for form in [Form::Planar, Form::Spatial] {
        for (name, place, planar, spatial) in PARTS {
            let required = match form {
                Form::Planar => *planar,
                Form::Spatial => *spatial,
            };
            if let Some(schema) = schemas.get(*name) {
                let mut other = others(*place, form);
                // HTTP never reads files: `urdf_file` is the command line's.
                other.push("urdf_file");
                let out = copy(schema, form, &other, required);
                schemas.insert(named(form, name), out);
            }
        }
        // The generators: each form's variants, by their key.
        if let Some(Value::Object(schema)) = schemas.get("WireGenerator").cloned() {
            let mut out = schema;
            let other = others(Place::Generator, form);
            if let Some(Value::Array(variants)) = out.get_mut("oneOf") {
                variants.retain(|v| {
                    let key = v["required"][0].as_str().unwrap_or_default();
                    !other.contains(&key)
                });
            }
            schemas.insert(named(form, "WireGenerator"), Value::Object(out));
        }
        if let Some(schema) = schemas.get(SERIES.0) {
            let (name, planar, spatial) = SERIES;
            let (own, other) = match form {
                Form::Planar => (planar, spatial),
                Form::Spatial => (spatial, planar),
            };
            let mut out = copy(schema, form, &[other], &[own]);
            // The form's own field is required: not null either.
            if let Some(field) = out.pointer_mut(&format!("/properties/{own}")) {
                if let Some(Value::Array(choices)) = field.get("oneOf").cloned() {
                    *field = choices[0].clone();
                } else if let Some(Value::Array(kinds)) = field.get("type").cloned() {
                    field["type"] = kinds[0].clone();
                }
            }
            schemas.insert(named(form, name), out);
        }
        if let Some(schema) = schemas.get("WireCandidates").cloned() {
            let mut out = schema;
            retarget(&mut out, form, &ALL_SPLIT);
            schemas.insert(named(form, "WireCandidates"), out);
        }
        for (name, planar_only) in REQUESTS {
            let Some(schema) = schemas.get(*name) else {
                continue;
            };
            let mut other = others(Place::Scenario, form);
            if form == Form::Spatial {
                other.extend_from_slice(planar_only);
            }
            let out = copy(schema, form, &other, &[]);
            schemas.insert(named(form, name), out);
        }
    }
    for (name, _) in REQUESTS {
        let Some(schema) = schemas.get(*name) else {
            continue;
        };
        let description = schema["description"]
            .as_str()
            .unwrap_or_default()
            .to_owned();
        let both = json!({
            "description": format!(
                "{description}\n\nA scenario is planar (three-link arms in the plane) or spatial \
                 (its manipulators carry `urdf`), never both; a field of the other form is a 422 \
                 at its pointer."
            ),
            "oneOf": [
                { "$ref": reference(&named(Form::Planar, name)) },
                { "$ref": reference(&named(Form::Spatial, name)) },
            ],
        });
        schemas.insert((*name).to_owned(), both);
    }
    // The parts are used through their copies only.
    for name in ALL_SPLIT {
        schemas.remove(name);
    }
    schemas.remove("WireVector");
}

/// The bodies that take a scenario get two examples: the paper's planar
/// set-up and the spatial one of two UR5 arms.
fn examples(paths: &mut Map<String, Value>) {
    let spatial = super::openapi::spatial_example();
    for (path, wrap) in [
        ("/v1/evaluate", false),
        ("/v1/pairs", false),
        ("/v1/jobs", true),
    ] {
        let Some(content) = paths
            .get_mut(path)
            .and_then(|p| p.pointer_mut("/post/requestBody/content/application~1json"))
            .and_then(Value::as_object_mut)
        else {
            continue;
        };
        let Some(planar) = content.remove("example") else {
            continue;
        };
        let spatial = if wrap {
            json!({ "kind": "pairs", "scenario": spatial.clone() })
        } else {
            spatial.clone()
        };
        content.insert(
            "examples".to_owned(),
            json!({
                "planar": { "summary": "The paper's two planar arms (examples/paper.json)", "value": planar },
                "spatial": { "summary": "Two UR5 arms lifting and turning a box (examples/ur5-pair.json, the URDF inline)", "value": spatial },
            }),
        );
    }
}

/// The [`Modify`] that splits the scenario's schemas by form and gives
/// the bodies a planar and a spatial example.
pub struct Forms;

impl Modify for Forms {
    fn modify(&self, doc: &mut utoipa::openapi::OpenApi) {
        let mut value = serde_json::to_value(&*doc).expect("the document is JSON");
        if let Some(Value::Object(schemas)) = value.pointer_mut("/components/schemas") {
            split(schemas);
        }
        if let Some(Value::Object(paths)) = value.pointer_mut("/paths") {
            examples(paths);
        }
        *doc = serde_json::from_value(value).expect("the split document reads back");
    }
}
