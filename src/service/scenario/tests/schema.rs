//! The OpenAPI schemas say what the parser accepts.

use serde_json::Value;
use utoipa::PartialSchema;

use crate::service::scenario::{EvaluateRequest, Pair, WireAxis, WireObject};

fn json_of<T: PartialSchema>() -> Value {
    serde_json::to_value(T::schema()).expect("a schema serializes")
}

#[test]
fn a_request_schema_requires_the_scenario_and_closes_the_object() {
    let schema = json_of::<EvaluateRequest>();
    assert_eq!(schema["additionalProperties"], Value::Bool(false));
    assert_eq!(
        schema["required"],
        serde_json::json!(["object", "manipulators", "trajectory", "candidates"])
    );
    for field in ["weights", "gravity", "branches", "notes", "manipulator"] {
        assert!(
            schema["properties"][field].is_object(),
            "{field} is documented"
        );
    }
    assert_eq!(
        json_of::<WireObject>()["properties"]["mass"]["minimum"],
        serde_json::json!(1e-9)
    );
}

#[test]
fn a_pair_schema_is_two_bounded_numbers() {
    let schema = json_of::<Pair>();
    assert_eq!(
        (schema["minItems"].as_u64(), schema["maxItems"].as_u64()),
        (Some(2), Some(2))
    );
    assert_eq!(schema["items"]["maximum"].as_f64(), Some(1e6));
}

#[test]
fn the_axis_schema_offers_three_closed_forms() {
    let schema = json_of::<WireAxis>();
    let forms = schema["oneOf"].as_array().expect("oneOf");
    let names: Vec<&str> = forms
        .iter()
        .map(|form| form["required"][0].as_str().expect("one required field"))
        .collect();
    assert_eq!(names, ["constant", "quintic", "rest_to_rest"]);
    assert!(forms
        .iter()
        .all(|form| form["additionalProperties"] == Value::Bool(false)));
    assert_eq!(
        forms[1]["properties"]["quintic"]["minItems"].as_u64(),
        Some(6)
    );
}
