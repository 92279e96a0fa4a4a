//! No input makes the service panic, hang or answer 500: random bytes and
//! random edits of the paper's scenario get 200 or a 4xx problem.

use proptest::prelude::*;
use serde_json::Value;

use crate::support::{paper, TestApp};

/// Every JSON pointer into `value`.
fn pointers(value: &Value, at: String, out: &mut Vec<String>) {
    match value {
        Value::Object(map) => {
            for (k, v) in map {
                pointers(v, format!("{at}/{k}"), out);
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

fn replacement() -> impl Strategy<Value = Value> {
    prop_oneof![
        Just(Value::Null),
        Just(Value::Bool(true)),
        Just(serde_json::json!(-1.0)),
        Just(serde_json::json!(0)),
        Just(serde_json::json!(1e308)),
        Just(serde_json::json!(u64::MAX)),
        Just(serde_json::json!("x")),
        Just(serde_json::json!([])),
        Just(serde_json::json!({})),
        Just(serde_json::json!([[0.0, 0.0]])),
        any::<f64>()
            .prop_filter("JSON numbers are finite", |x| x.is_finite())
            .prop_map(Value::from),
    ]
}

fn check(
    app: &TestApp,
    runtime: &tokio::runtime::Runtime,
    path: &str,
    body: Vec<u8>,
) -> Result<(), TestCaseError> {
    let reply = runtime.block_on(app.post_json(path, body));
    let status = reply.status.as_u16();
    prop_assert!(
        [200, 400, 422].contains(&status),
        "status {} for {:?}",
        status,
        reply.body
    );
    if status != 200 {
        reply.problem();
    }
    Ok(())
}

fn runtime() -> tokio::runtime::Runtime {
    tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .expect("a runtime")
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes_get_400_or_422(bytes in proptest::collection::vec(any::<u8>(), 0..256)) {
        let (app, rt) = (TestApp::with(Default::default(), 1), runtime());
        check(&app, &rt, "/v1/evaluate", bytes)?;
    }

    #[test]
    fn random_edits_of_the_paper_never_answer_500(pick in any::<prop::sample::Index>(), value in replacement(), pairs in any::<bool>()) {
        let (app, rt) = (TestApp::with(Default::default(), 1), runtime());
        let mut body = paper();
        let mut all = Vec::new();
        pointers(&body, String::new(), &mut all);
        let at = pick.get(&all).clone();
        match body.pointer_mut(&at) {
            Some(slot) if !at.is_empty() => *slot = value,
            _ => body = value,
        }
        let path = if pairs { "/v1/pairs" } else { "/v1/evaluate" };
        check(&app, &rt, path, body.to_string().into_bytes())?;
    }
}
