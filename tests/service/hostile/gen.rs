//! Hostile request bodies for the property tests, shared by the in-process
//! fuzz (`tests/service/hostile`) and the one over HTTP (`tests/http/robustness.rs`):
//! arbitrary JSON, and edits of the paper's scenario — extreme magnitudes,
//! zero and negative values, text where numbers belong, huge arrays, deep
//! nesting, repeated keys, wrong types, unicode in ids and names — and the
//! checks every answer must pass: a rejection names a field that exists in
//! the request (or its parent, for a missing field), an accepted request
//! yields terms in `[0, 1]` and finite numbers only.

use proptest::prelude::*;
use serde_json::{json, Value};

/// The paper's scenario.
pub const PAPER: &str = include_str!("../../../examples/paper.json");

/// Strings that have broken parsers and renderers elsewhere: right-to-left
/// overrides, combining marks, emoji, NUL and other controls, JSON-looking
/// text, and one character past the 64-character limit.
pub fn hostile_text() -> impl Strategy<Value = String> {
    prop_oneof![
        Just(String::new()),
        Just("\u{202E}A\u{202C}".to_owned()),
        Just("שלום".to_owned()),
        Just("e\u{0301}\u{0301}\u{0301}".to_owned()),
        Just("🤖🦾".to_owned()),
        Just("👩🏽‍🔧".to_owned()),
        Just("\u{0}".to_owned()),
        Just("a\u{0}b\u{1b}[31m".to_owned()),
        Just("\u{FEFF}6".to_owned()),
        Just("NaN".to_owned()),
        Just("Infinity".to_owned()),
        Just("-inf".to_owned()),
        Just("1e999".to_owned()),
        Just("/candidates/~0~1".to_owned()),
        Just("x".repeat(64)),
        Just("é".repeat(65)),
        "\\PC{0,70}",
    ]
}

/// Numbers at and past every edge: the magnitude limit, overflow and
/// underflow, zero of both signs, integers past 2^53 and u64.
pub fn hostile_number() -> impl Strategy<Value = Value> {
    prop_oneof![
        Just(json!(1e300)),
        Just(json!(-1e300)),
        Just(json!(1e-300)),
        Just(json!(-1e-300)),
        Just(json!(f64::MIN_POSITIVE / 2.0)),
        Just(json!(0)),
        Just(json!(-0.0)),
        Just(json!(-1)),
        Just(json!(1)),
        Just(json!(2)),
        Just(json!(1e6)),
        Just(json!(-1e6)),
        Just(json!(1_000_000.000_000_1)),
        Just(json!(1e-9)),
        Just(json!(9.99e-10)),
        Just(json!(9_007_199_254_740_993_u64)),
        Just(json!(u64::MAX)),
        Just(json!(i64::MIN)),
        Just(json!(f64::MAX)),
        any::<f64>()
            .prop_filter("JSON numbers are finite", |x| x.is_finite())
            .prop_map(Value::from),
        (-1e3..1e3f64).prop_map(Value::from),
    ]
}

/// A JSON value of any shape, its leaves hostile, its keys the scenario's
/// own vocabulary (so that it gets past the first checks) or anything.
pub fn any_json() -> impl Strategy<Value = Value> {
    let leaf = prop_oneof![
        Just(Value::Null),
        any::<bool>().prop_map(Value::Bool),
        hostile_number(),
        hostile_text().prop_map(Value::String),
    ];
    leaf.prop_recursive(6, 64, 8, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..8).prop_map(Value::Array),
            prop::collection::vec((key(), inner), 0..8)
                .prop_map(|entries| Value::Object(entries.into_iter().collect())),
        ]
    })
}

/// A key of the requests' vocabulary, or any text.
pub fn key() -> impl Strategy<Value = String> {
    prop_oneof![
        prop::sample::select(vec![
            "object",
            "mass",
            "inertia",
            "izz",
            "outline",
            "holes",
            "manipulators",
            "name",
            "base",
            "links",
            "length",
            "com",
            "joint_limits",
            "grasp_angle",
            "trajectory",
            "t0",
            "tf",
            "samples",
            "x",
            "y",
            "psi",
            "constant",
            "quintic",
            "rest_to_rest",
            "from",
            "to",
            "candidates",
            "id",
            "point",
            "grid",
            "along_outline",
            "spacing",
            "weights",
            "c",
            "d",
            "r",
            "normalization",
            "dexterity",
            "power",
            "gravity",
            "branches",
            "length_scale",
            "notes",
            "manipulator",
            "arms",
            "top",
            "pareto",
            "series",
            "branch",
            "kind",
            "scenario",
        ])
        .prop_map(str::to_owned),
        hostile_text(),
    ]
}

/// What an edit puts in place of a value. The `Raw` ones are not values:
/// they are spliced into the text (JSON that `serde_json::Value` cannot
/// hold, or that would be slow to build as one).
#[derive(Debug, Clone)]
pub enum Replacement {
    /// A JSON value.
    Value(Value),
    /// The value at this place scaled by a factor (kept a number).
    Scaled(f64),
    /// Arrays nested this deep, around the value that was there.
    Nested(usize),
    /// `count` copies of the value that was there, in an array.
    Repeated(usize),
    /// Raw JSON text: `NaN`, `1e400`, a lone surrogate.
    Raw(&'static str),
    /// The object at this place with its first key repeated, holding `Value`.
    DuplicateKey(Value),
    /// The key removed from its parent object.
    Removed,
    /// An unknown key, or an endpoint's field, added to the object here.
    Added(String, Value),
}

pub fn replacement() -> impl Strategy<Value = Replacement> {
    prop_oneof![
        4 => hostile_number().prop_map(Replacement::Value),
        2 => hostile_text().prop_map(|s| Replacement::Value(Value::String(s))),
        1 => prop::sample::select(vec![1e300, 1e-300, -1.0, 0.0, 1e6, 1e-6, -1e-300])
            .prop_map(Replacement::Scaled),
        1 => prop::sample::select(vec![2, 127, 128, 129, 10_000, 100_000])
            .prop_map(Replacement::Nested),
        1 => prop::sample::select(vec![0, 2, 3, 17, 10_001, 20_000]).prop_map(Replacement::Repeated),
        1 => prop::sample::select(vec![
            "NaN", "Infinity", "-Infinity", "1e400", "-1e400", "1e-400", "0e99999",
            "\"\\ud800\"", "\"\\u0000\"", "\"\\udbff\\udfff\"", "01", "1.", "+1", "[1,]", "nul",
        ])
        .prop_map(Replacement::Raw),
        1 => any_json().prop_map(Replacement::DuplicateKey),
        2 => Just(Replacement::Removed),
        2 => (key(), any_json()).prop_map(|(k, v)| Replacement::Added(k, v)),
        2 => any_json().prop_map(Replacement::Value),
        1 => prop::sample::select(vec![
            Value::Null, json!(true), json!([]), json!({}), json!([[0.0, 0.0]]),
            json!([0.0, 0.0, 0.0]), json!({"constant": 1e300}), json!({"grid": {"spacing": 1e-300}}),
            json!({"along_outline": {"spacing": 1e-9}}), json!({"rest_to_rest": {"from": -1e6, "to": 1e6}}),
            json!({"quintic": [1e6, 1e6, 1e6, 1e6, 1e6, 1e6]}),
        ])
        .prop_map(Replacement::Value),
    ]
}

/// Every JSON pointer into `value` (the root is `""`).
pub fn pointers(value: &Value, at: String, out: &mut Vec<String>) {
    match value {
        Value::Object(map) => {
            for (k, v) in map {
                pointers(v, format!("{at}/{}", escape(k)), out);
            }
        }
        Value::Array(items) => {
            for (i, v) in items.iter().enumerate() {
                pointers(v, format!("{at}/{i}"), out);
            }
        }
        _ => {}
    }
    out.push(at);
}

/// An RFC 6901 reference token.
pub fn escape(key: &str) -> String {
    key.replace('~', "~0").replace('/', "~1")
}

/// A marker that cannot occur in the paper, replaced in the text by raw JSON.
const SPLICE: &str = "\u{E000}splice\u{E000}";

/// The paper's scenario with `edits` applied in turn, each at the pointer
/// that its index picks among the scenario's pointers at that moment, as
/// request text.
pub fn edited(base: Value, edits: &[(prop::sample::Index, Replacement)]) -> String {
    let mut body = base;
    let mut splices: Vec<String> = Vec::new();
    for (pick, edit) in edits {
        let mut all = Vec::new();
        pointers(&body, String::new(), &mut all);
        let at = pick.get(&all).clone();
        let old = body.pointer(&at).cloned().unwrap_or(Value::Null);
        let raw = |text: String, splices: &mut Vec<String>| {
            splices.push(text);
            Value::String(format!("{SPLICE}{}", splices.len() - 1))
        };
        let new = match edit {
            Replacement::Value(v) => Some(v.clone()),
            Replacement::Scaled(f) => Some(match old.as_f64() {
                Some(x) => json!(x * f),
                None => old.clone(),
            }),
            Replacement::Nested(depth) => {
                let inner = serde_json::to_string(&old).unwrap_or_default();
                Some(raw(
                    format!("{}{inner}{}", "[".repeat(*depth), "]".repeat(*depth)),
                    &mut splices,
                ))
            }
            Replacement::Repeated(count) => {
                // At most about a megabyte of copies.
                let size = old.to_string().len().max(1);
                let count = (*count).min(((1 << 20) / size).max(1));
                Some(Value::Array(vec![old.clone(); count]))
            }
            Replacement::Raw(text) => Some(raw((*text).to_owned(), &mut splices)),
            Replacement::DuplicateKey(v) => match &old {
                Value::Object(map) if !map.is_empty() => {
                    let mut text = String::from("{");
                    for (k, value) in map {
                        text.push_str(&format!("{}:{},", json!(k), value));
                    }
                    let first = map.keys().next().cloned().unwrap_or_default();
                    text.push_str(&format!("{}:{}}}", json!(first), v));
                    Some(raw(text, &mut splices))
                }
                _ => Some(v.clone()),
            },
            Replacement::Removed => {
                remove(&mut body, &at);
                None
            }
            Replacement::Added(k, v) => {
                if let Some(Value::Object(map)) = body.pointer_mut(&at) {
                    map.insert(k.clone(), v.clone());
                    None
                } else {
                    Some(v.clone())
                }
            }
        };
        if let Some(new) = new {
            match body.pointer_mut(&at) {
                Some(slot) if !at.is_empty() => *slot = new,
                _ => body = new,
            }
        }
    }
    let mut text = body.to_string();
    // Later splices may sit inside earlier ones' text: undo them last first.
    for (i, splice) in splices.iter().enumerate().rev() {
        text = text.replace(&json!(format!("{SPLICE}{i}")).to_string(), splice);
    }
    text
}

/// Removes the value at `at` from its parent (an object's key or an array's element).
fn remove(body: &mut Value, at: &str) {
    let Some(cut) = at.rfind('/') else { return };
    let (parent, token) = (&at[..cut], &at[cut + 1..]);
    match body.pointer_mut(parent) {
        Some(Value::Object(map)) => {
            map.remove(&token.replace("~1", "/").replace("~0", "~"));
        }
        Some(Value::Array(items)) => {
            if let Ok(i) = token.parse::<usize>() {
                if i < items.len() {
                    items.remove(i);
                }
            }
        }
        _ => {}
    }
}

/// A job request wrapping `scenario_text`.
pub fn as_job(kind: &str, scenario_text: &str) -> String {
    format!(r#"{{"kind":{},"scenario":{scenario_text}}}"#, json!(kind))
}

/// Checks a rejection's errors against the request text: at least one; each
/// pointer an RFC 6901 pointer that resolves in the request, or whose
/// parent does (a missing field); the empty pointer only where the request
/// as a whole is at fault — `body_level` (malformed JSON, a body too large,
/// a request too large to answer), or a body that is not a JSON object.
pub fn check_errors(
    request: &[u8],
    errors: &[(String, String)],
    body_level: bool,
) -> Result<(), TestCaseError> {
    prop_assert!(!errors.is_empty(), "a rejection without errors");
    // A request that `Value` cannot hold (1e400, nesting past 128) has no
    // tree to resolve pointers in.
    let tree: Option<Value> = serde_json::from_slice(request).ok();
    for (pointer, detail) in errors {
        prop_assert!(!detail.is_empty(), "an error without detail at {pointer:?}");
        if pointer.is_empty() {
            let whole = body_level || tree.as_ref().is_none_or(|t| !t.is_object());
            prop_assert!(whole, "an empty pointer for a field's problem: {detail}");
            continue;
        }
        prop_assert!(pointer.starts_with('/'), "not a JSON pointer: {pointer:?}");
        if let Some(tree) = &tree {
            let parent = &pointer[..pointer.rfind('/').unwrap_or(0)];
            let resolves = tree.pointer(pointer).is_some()
                || tree.pointer(parent).is_some_and(Value::is_object);
            prop_assert!(
                resolves,
                "{pointer:?} ({detail}) names nothing in the request"
            );
        }
    }
    Ok(())
}

/// Checks an answer: every term (`mag`, `c`, `d`, `r`, the summaries' means
/// and bests, the series' columns) is a number in `[0, 1]`, every `at` lies
/// in `[t0, tf]`, and no value is `null` (how serde_json writes NaN and
/// infinities) except where the contract allows it.
pub fn check_answer(answer: &Value, span: (f64, f64)) -> Result<(), TestCaseError> {
    walk(answer, "", span)
}

/// Keys whose value may be `null`: nothing best, nothing recommended, no
/// feasible candidate on a branch, no joint with an actuator limit.
const NULLABLE: [&str; 7] = [
    "best",
    "recommended_branch",
    "best_branch",
    "mean_mag",
    "best_mag",
    "peak_velocity_ratio",
    "peak_torque_ratio",
];

fn walk(value: &Value, key: &str, span: (f64, f64)) -> Result<(), TestCaseError> {
    let term = ["mag", "c", "d", "r", "mean_mag", "best_mag"].contains(&key);
    match value {
        Value::Null => prop_assert!(NULLABLE.contains(&key), "null at {key:?}"),
        Value::Number(n) => {
            let x = n.as_f64().unwrap_or(f64::NAN);
            prop_assert!(x.is_finite(), "{key} = {x}");
            if term {
                prop_assert!(
                    (-1e-12..=1.0 + 1e-12).contains(&x),
                    "{key} = {x} outside [0, 1]"
                );
            }
            if key == "at" {
                prop_assert!(span.0 <= x && x <= span.1, "at = {x} outside {span:?}");
            }
        }
        Value::Array(items) => {
            for item in items {
                // A series column's entries are checked as the column.
                walk(item, key, span)?;
            }
        }
        Value::Object(map) => {
            for (k, v) in map {
                walk(v, k, span)?;
            }
        }
        Value::Bool(_) | Value::String(_) => {}
    }
    Ok(())
}

/// The task's time span of a request body (for `at`), when it has one.
pub fn span_of(request: &Value) -> (f64, f64) {
    let t = &request["trajectory"];
    (
        t["t0"].as_f64().unwrap_or(f64::NEG_INFINITY),
        t["tf"].as_f64().unwrap_or(f64::INFINITY),
    )
}
