//! Hostile input, in process and many times over: arbitrary JSON and
//! edits of the paper's scenario (see `gen.rs`) driven through the path a
//! request takes — parsing, validation, the cost check, the engine and the
//! answer's serialisation — for `/v1/evaluate` and `/v1/pairs`. Nothing
//! panics; a rejection names fields that exist in the request; an accepted
//! request answers terms in `[0, 1]` and finite numbers only. The same
//! bodies go over HTTP, fewer of them, in `tests/http/robustness.rs`.

#[expect(dead_code, reason = "as_job is for the HTTP tests")]
mod gen;

use std::sync::atomic::AtomicBool;

use graspmap::http::ServiceLimits;
use graspmap::service::scenario::{parse_json, EvaluateRequest, Limits, PairsRequest, ParseError};
use graspmap::service::work;
use graspmap_engine::compute::Pool;
use proptest::prelude::*;
use serde_json::{json, Value};

use gen::{any_json, check_answer, check_errors, edited, replacement, span_of, PAPER};

/// Limits small enough that an accepted case runs in milliseconds, large
/// enough for the paper's example (3,232 samples evaluated, 960 pairs).
fn limits() -> ServiceLimits {
    ServiceLimits {
        scenario: Limits {
            max_candidates: 64,
            max_samples: 1_001,
            ..Limits::default()
        },
        max_sync_samples: 20_000,
        max_sync_configurations: 20_000,
        max_top: 1_000,
        ..ServiceLimits::default()
    }
}

fn pool() -> &'static Pool {
    static POOL: std::sync::OnceLock<Pool> = std::sync::OnceLock::new();
    POOL.get_or_init(|| Pool::new(1).expect("a pool"))
}

fn pairs_of(errors: Vec<graspmap::service::scenario::FieldError>) -> Vec<(String, String)> {
    errors.into_iter().map(|e| (e.pointer, e.detail)).collect()
}

/// What happened to a request, for the tests that look further.
#[derive(Debug, PartialEq)]
enum Outcome {
    /// Not JSON: a 400 at the body as a whole.
    Malformed,
    /// A 422 (shape, rule or size), with its errors.
    Rejected(Vec<(String, String)>),
    /// Answered: the answer's JSON.
    Answered(Value),
}

/// One request through parsing, validation, the cost check and the engine,
/// checking each stage's result.
fn drive(pairs: bool, body: &[u8]) -> Result<Outcome, TestCaseError> {
    let limits = limits();
    let parsed = if pairs {
        parse_json::<PairsRequest>(body).map(Err)
    } else {
        parse_json::<EvaluateRequest>(body).map(Ok)
    };
    let request = match parsed {
        Err(ParseError::Syntax { detail }) => {
            prop_assert!(!detail.is_empty());
            return Ok(Outcome::Malformed);
        }
        Err(ParseError::Data(errors)) => {
            let errors = pairs_of(errors);
            check_errors(body, &errors, false)?;
            return Ok(Outcome::Rejected(errors));
        }
        Ok(request) => request,
    };
    let span = serde_json::from_slice::<Value>(body)
        .map(|v| span_of(&v))
        .unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
    let answer = match request {
        Ok(evaluate) => {
            let valid = match evaluate.validate(&limits.scenario) {
                Ok(valid) => valid,
                Err(errors) => return rejected(body, pairs_of(errors), false),
            };
            if let Err(problem) = limits.check(&valid.scenario, 1) {
                prop_assert_eq!(problem.status, 422);
                return rejected(body, pairs_of(problem.errors), true);
            }
            let extras = work::Extras {
                pareto: valid.pareto,
                series: valid.series,
            };
            let answer = work::evaluate_with(pool(), &valid.scenario, valid.arm, &extras);
            serde_json::to_value(&answer).expect("an answer serialises")
        }
        Err(pairs) => {
            let valid = match pairs.validate(&limits.scenario, limits.max_top) {
                Ok(valid) => valid,
                Err(errors) => return rejected(body, pairs_of(errors), false),
            };
            if let Err(problem) = limits.check(&valid.scenario, valid.arms.len()) {
                prop_assert_eq!(problem.status, 422);
                return rejected(body, pairs_of(problem.errors), true);
            }
            let stop = AtomicBool::new(false);
            let answer = work::rank_with(
                pool(),
                &valid.scenario,
                &valid.arms,
                valid.top,
                valid.pareto,
                &stop,
                &|_| {},
            );
            let answer = answer.map_err(|e| TestCaseError::fail(format!("the sweep: {e}")))?;
            serde_json::to_value(&answer).expect("an answer serialises")
        }
    };
    check_answer(&answer, span)?;
    Ok(Outcome::Answered(answer))
}

fn rejected(
    body: &[u8],
    errors: Vec<(String, String)>,
    body_level: bool,
) -> Result<Outcome, TestCaseError> {
    check_errors(body, &errors, body_level)?;
    Ok(Outcome::Rejected(errors))
}

fn paper() -> Value {
    serde_json::from_str(PAPER).expect("examples/paper.json is JSON")
}

/// The paper's scenario as compact text (keys sorted, no spaces), for
/// edits of the text itself.
fn compact() -> String {
    paper().to_string()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1024, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_json_is_rejected_with_named_fields_or_answered(value in any_json(), pairs in any::<bool>()) {
        drive(pairs, value.to_string().as_bytes())?;
    }

    #[test]
    fn arbitrary_json_inside_the_scenario_never_panics(
        edits in prop::collection::vec((any::<prop::sample::Index>(), replacement()), 1..4),
        pairs in any::<bool>(),
    ) {
        let body = edited(paper(), &edits);
        drive(pairs, body.as_bytes())?;
    }

    #[test]
    fn extreme_but_allowed_numbers_reach_the_engine_and_answer_finite_terms(
        edits in prop::collection::vec((any::<prop::sample::Index>(), allowed_number()), 1..5),
        axes in prop::collection::vec(any::<bool>(), 3),
        pairs in any::<bool>(),
    ) {
        let mut body = paper();
        // Some axes rest to rest, whose coefficients grow as the duration shrinks.
        for (axis, rest) in ["x", "y", "psi"].iter().zip(axes) {
            if rest {
                body["trajectory"][axis] = json!({ "rest_to_rest": { "from": 0.0, "to": 0.5 } });
            }
        }
        let mut numbers = Vec::new();
        numeric_pointers(&body, String::new(), &mut numbers);
        for (pick, value) in &edits {
            let at: &String = pick.get(&numbers);
            *body.pointer_mut(at).expect("a number") = value.clone();
        }
        drive(pairs, body.to_string().as_bytes())?;
    }

    #[test]
    fn random_bytes_are_malformed_or_rejected(bytes in prop::collection::vec(any::<u8>(), 0..512)) {
        drive(false, &bytes)?;
    }
}

/// Numbers that every magnitude rule allows (at most 1e6), from the
/// smallest to the largest, zeros and signs.
fn allowed_number() -> impl Strategy<Value = Value> {
    prop_oneof![
        Just(json!(1e6)),
        Just(json!(-1e6)),
        Just(json!(1e-300)),
        Just(json!(-1e-300)),
        Just(json!(1e-9)),
        Just(json!(0.0)),
        Just(json!(-0.0)),
        Just(json!(1)),
        (-1e6..1e6f64).prop_map(Value::from),
        (-1.0..1.0f64).prop_map(Value::from),
    ]
}

/// The pointers of every number in `value`, but for `samples` (kept small
/// so that the cases stay fast).
fn numeric_pointers(value: &Value, at: String, out: &mut Vec<String>) {
    match value {
        Value::Object(map) => {
            for (k, v) in map {
                if k != "samples" {
                    numeric_pointers(v, format!("{at}/{k}"), out);
                }
            }
        }
        Value::Array(items) => {
            for (i, v) in items.iter().enumerate() {
                numeric_pointers(v, format!("{at}/{i}"), out);
            }
        }
        Value::Number(_) => out.push(at),
        _ => {}
    }
}

/// `count` nested arrays around `inner`.
fn nested(count: usize, inner: &str) -> String {
    format!("{}{inner}{}", "[".repeat(count), "]".repeat(count))
}

#[test]
fn deep_nesting_is_a_4xx_wherever_it_is_and_never_overflows_the_stack() {
    // A million levels: more than a 2 MiB body can hold.
    let deep = nested(1_000_000, "0");
    let paper_text = &compact();
    let places = [
        deep.clone(),
        paper_text.replacen("\"notes\":", &format!("\"extra\":{deep},\"notes\":"), 1),
        paper_text.replacen("\"candidates\":[", &format!("\"candidates\":[{deep},"), 1),
        paper_text.replacen(
            "\"gravity\":[0.0,-9.81]",
            &format!("\"gravity\":[0.0,-9.81,{deep}]"),
            1,
        ),
        paper_text.replacen("\"samples\":101", &format!("\"samples\":{deep}"), 1),
    ];
    for (i, body) in places.iter().enumerate() {
        assert_ne!(body.as_str(), paper_text, "place {i} was not edited");
        for pairs in [false, true] {
            let outcome =
                drive(pairs, body.as_bytes()).unwrap_or_else(|e| panic!("place {i}: {e}"));
            assert!(
                matches!(outcome, Outcome::Malformed | Outcome::Rejected(_)),
                "place {i}: {outcome:?}"
            );
        }
    }
    // Past serde_json's limit of 128 levels where a value is read whole,
    // the parser says so: a 400, not a deeper descent.
    let mut body = paper();
    body["series"] = json!("SPLICE");
    let text = body.to_string().replace("\"SPLICE\"", &nested(129, "{}"));
    let outcome = drive(false, text.as_bytes()).expect("checked");
    assert!(
        matches!(&outcome, Outcome::Malformed | Outcome::Rejected(_)),
        "{outcome:?}"
    );
}

#[test]
fn a_repeated_key_is_a_422_at_that_key_wherever_it_is() {
    // serde's derived structs refuse a field given twice; serde_json's own
    // map would keep the last silently, so the repeat is checked here.
    let text = &compact();
    let cases = [
        (
            text.replacen(
                "\"normalization\":\"global\"",
                "\"normalization\":\"global\",\"normalization\":\"per_instant\"",
                1,
            ),
            "/normalization",
        ),
        (
            text.replacen("\"samples\":101", "\"samples\":101,\"samples\":101", 1),
            "/trajectory/samples",
        ),
        (
            text.replacen("\"mass\":5.0", "\"mass\":5.0,\"mass\":5.0", 1),
            "/object/mass",
        ),
        (
            text.replacen("{\"id\":\"1\",", "{\"id\":\"1\",\"id\":\"1\",", 1),
            "/candidates/0/id",
        ),
        (
            text.replacen("\"name\":\"A\"", "\"name\":\"A\",\"name\":\"Z\"", 1),
            "/manipulators/0/name",
        ),
    ];
    for (body, pointer) in &cases {
        assert_ne!(body.as_str(), text, "{pointer}: not edited");
        for pairs in [false, true] {
            let outcome = drive(pairs, body.as_bytes()).expect("checked");
            let Outcome::Rejected(errors) = outcome else {
                panic!("{pointer}: {outcome:?}")
            };
            assert_eq!(errors.len(), 1, "{errors:?}");
            assert_eq!(errors[0].0, *pointer);
            assert!(errors[0].1.contains("more than once"), "{errors:?}");
        }
    }
    // The endpoints' own fields too.
    let top = text.replacen('{', "{\"top\":3,\"top\":4,", 1);
    let Outcome::Rejected(errors) = drive(true, top.as_bytes()).expect("checked") else {
        panic!("a repeated top was accepted")
    };
    assert_eq!(errors[0].0, "/top");
    // A trajectory axis with two kinds is a 422 at the axis.
    let axis = text.replacen(
        "\"y\":{\"constant\":1.0}",
        "\"y\":{\"constant\":1.0,\"quintic\":[0,0,0,0,0,0]}",
        1,
    );
    assert_ne!(axis.as_str(), text);
    let Outcome::Rejected(errors) = drive(false, axis.as_bytes()).expect("checked") else {
        panic!("an axis with two kinds was accepted")
    };
    assert!(errors[0].0.starts_with("/trajectory/y"), "{errors:?}");
}

#[test]
fn unicode_ids_and_names_are_kept_exactly_and_echoed() {
    let mut body = paper();
    let ids = [
        "\u{202E}A\u{202C}",
        "שלום",
        "e\u{0301}",
        "🤖🦾",
        "a\u{0}b",
        "👩🏽‍🔧",
    ];
    for (i, id) in ids.iter().enumerate() {
        body["candidates"][i]["id"] = json!(id);
    }
    body["manipulators"][0]["name"] = json!("ذراع");
    body["manipulators"][1]["name"] = json!("\u{0}");
    let Outcome::Answered(answer) = drive(false, body.to_string().as_bytes()).expect("checked")
    else {
        panic!("unicode ids were refused")
    };
    assert_eq!(answer["manipulator"], "ذراع");
    for (i, id) in ids.iter().enumerate() {
        assert_eq!(answer["results"][i]["id"], *id);
    }
    let mut pairs = body.clone();
    pairs["arms"] = json!(["\u{0}", "ذراع"]);
    let Outcome::Answered(ranking) = drive(true, pairs.to_string().as_bytes()).expect("checked")
    else {
        panic!("unicode arms were refused")
    };
    assert_eq!(ranking["arms"], json!(["\u{0}", "ذراع"]));
    // 65 characters is one too many, however few bytes or many code units.
    body["candidates"][0]["id"] = json!("é".repeat(65));
    body["candidates"][1]["id"] = json!("🤖".repeat(64));
    let Outcome::Rejected(errors) = drive(false, body.to_string().as_bytes()).expect("checked")
    else {
        panic!("a 65-character id was accepted")
    };
    assert_eq!(
        errors.iter().map(|e| e.0.as_str()).collect::<Vec<_>>(),
        ["/candidates/0/id"]
    );
}

#[test]
fn extreme_magnitudes_are_refused_at_their_field() {
    for (pointer, value) in [
        ("/object/mass", json!(1e300)),
        ("/object/mass", json!(1e-300)),
        ("/object/mass", json!(0)),
        ("/object/mass", json!(-1)),
        ("/manipulators/0/links/0/length", json!(1e-300)),
        ("/trajectory/tf", json!(1e300)),
        ("/candidates/3/point/0", json!(-1e300)),
        ("/gravity/1", json!(1e7)),
        ("/object/inertia/izz", json!(-1e-300)),
    ] {
        let mut body = paper();
        *body.pointer_mut(pointer).expect("in the paper") = value.clone();
        let outcome = drive(false, body.to_string().as_bytes()).expect("checked");
        let Outcome::Rejected(errors) = outcome else {
            panic!("{pointer} = {value} was accepted")
        };
        assert!(
            errors.iter().any(|e| e.0 == pointer),
            "{pointer} = {value}: {errors:?}"
        );
    }
    // Text where a number belongs, and JSON's own out-of-range numbers.
    for raw in ["\"NaN\"", "\"Infinity\"", "1e400", "-1e400"] {
        let text = compact().replacen("\"mass\":5.0", &format!("\"mass\":{raw}"), 1);
        let Outcome::Rejected(errors) = drive(false, text.as_bytes()).expect("checked") else {
            panic!("mass {raw} was accepted")
        };
        assert_eq!(errors[0].0, "/object/mass", "{raw}");
    }
    for raw in ["NaN", "Infinity", "-Infinity"] {
        let text = compact().replacen("\"mass\":5.0", &format!("\"mass\":{raw}"), 1);
        assert_eq!(
            drive(false, text.as_bytes()).expect("checked"),
            Outcome::Malformed,
            "{raw}"
        );
    }
}

#[test]
fn the_shortest_task_answers_finite_terms_with_the_feasibility_of_a_slow_one() {
    // Feasibility depends on the path only (the paper sets no joint limits),
    // so a rest-to-rest task over 1e-9 s, the shortest allowed, has the
    // feasible configurations of the same path over 2 s; its rates are
    // 2e9 times as large, its accelerations 4e18 times: still finite.
    let mut body = paper();
    body["trajectory"]["x"] = json!({ "rest_to_rest": { "from": 0.0, "to": 0.5 } });
    let feasible = |answer: &Value| -> Vec<bool> {
        answer["results"]
            .as_array()
            .expect("results")
            .iter()
            .flat_map(|r| ["positive", "negative"].map(|b| r["branches"][b]["feasible"] == true))
            .collect()
    };
    let Outcome::Answered(slow) = drive(false, body.to_string().as_bytes()).expect("checked")
    else {
        panic!("the paper was refused")
    };
    body["trajectory"]["tf"] = json!(1e-9);
    let Outcome::Answered(fast) = drive(false, body.to_string().as_bytes()).expect("checked")
    else {
        panic!("a task of 1e-9 s was refused")
    };
    assert_eq!(feasible(&fast), feasible(&slow));
    assert!(feasible(&fast).iter().filter(|f| **f).count() > 16);
    body["trajectory"]["tf"] = json!(1e-300);
    let Outcome::Rejected(errors) = drive(false, body.to_string().as_bytes()).expect("checked")
    else {
        panic!("a task of 1e-300 s was accepted")
    };
    assert_eq!(errors[0].0, "/trajectory/tf");
}
