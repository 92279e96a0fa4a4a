//! Tests of parsing and validation, grouped by concern; the helpers edit the
//! paper's scenario (`examples/paper.json`) one field at a time.

mod generated;
mod guard;
mod inside;
mod lists;
mod parsing;
mod requests;
mod rules;
mod schema;
mod shapes;

use serde_json::Value;

use super::{parse_json, FieldError, Limits, ParseError, WireScenario};
use graspmap_engine::model::Scenario;

/// The paper's set-up (docs/paper.md), as shipped in `examples/`.
pub(super) const PAPER: &str = include_str!("../../../../examples/paper.json");

/// The paper's scenario as a JSON value to edit.
pub(super) fn paper() -> Value {
    serde_json::from_str(PAPER).expect("the paper scenario is JSON")
}

/// Sets the value at `pointer`, adding the last key to its object if absent.
pub(super) fn set(doc: &mut Value, pointer: &str, value: Value) {
    let (parent, last) = pointer.rsplit_once('/').expect("a pointer has a slash");
    match doc.pointer_mut(parent).expect("the parent exists") {
        Value::Object(map) => {
            map.insert(last.to_owned(), value);
        }
        Value::Array(list) => {
            let index: usize = last.parse().expect("an array index");
            list[index] = value;
        }
        other => panic!("cannot set {pointer} in {other}"),
    }
}

/// Removes the key at `pointer` from its object.
pub(super) fn remove(doc: &mut Value, pointer: &str) {
    let (parent, last) = pointer.rsplit_once('/').expect("a pointer has a slash");
    match doc.pointer_mut(parent).expect("the parent exists") {
        Value::Object(map) => {
            map.remove(last).expect("the key exists");
        }
        other => panic!("cannot remove {pointer} from {other}"),
    }
}

/// The paper's scenario with each `(pointer, value)` set.
pub(super) fn paper_with(edits: &[(&str, Value)]) -> Value {
    let mut doc = paper();
    for (pointer, value) in edits {
        set(&mut doc, pointer, value.clone());
    }
    doc
}

/// Parses a document as a scenario (it must parse) and validates it.
pub(super) fn validate(doc: &Value, limits: &Limits) -> Result<Scenario, Vec<FieldError>> {
    let bytes = serde_json::to_vec(doc).expect("a value serializes");
    let wire: WireScenario = parse_json(&bytes).expect("the document parses");
    wire.validate(limits, "")
}

/// The validation errors of a document that must be invalid.
pub(super) fn errors(doc: &Value) -> Vec<FieldError> {
    validate(doc, &Limits::default()).expect_err("the document is invalid")
}

/// The one validation error of a document that must have exactly one.
pub(super) fn only_error(doc: &Value) -> FieldError {
    let mut all = errors(doc);
    assert_eq!(all.len(), 1, "expected one error, got {all:#?}");
    all.remove(0)
}

/// A validated document that must be valid.
pub(super) fn valid(doc: &Value) -> Scenario {
    validate(doc, &Limits::default()).expect("the document is valid")
}

/// The one parse error of bytes that must fail with a data error.
pub(super) fn parse_error(bytes: &[u8]) -> FieldError {
    match parse_json::<WireScenario>(bytes) {
        Err(ParseError::Data(mut errors)) => {
            assert_eq!(errors.len(), 1, "one error per parse: {errors:#?}");
            errors.remove(0)
        }
        other => panic!("expected a data error, got {other:?}"),
    }
}

/// The pointers of some errors, in order.
pub(super) fn pointers(errors: &[FieldError]) -> Vec<&str> {
    errors.iter().map(|e| e.pointer.as_str()).collect()
}
