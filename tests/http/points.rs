//! Every `best`, ranking row and Pareto entry says where its candidates are:
//! `point` (one arm) and `points` (one per arm, in the order of `arms`),
//! the request's own points for the ids beside them; the same in a job.

use std::collections::HashMap;

use graspmap::jobs::JobSettings;
use serde_json::{json, Value};

use crate::support::{paper, TestApp};

/// The request's candidates: id to point.
fn points_by_id(scenario: &Value) -> HashMap<String, Value> {
    scenario["candidates"]
        .as_array()
        .expect("listed candidates")
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let id = c["id"].as_str().map_or((i + 1).to_string(), str::to_owned);
            (id, c["point"].clone())
        })
        .collect()
}

/// Checks that each row's `points` are the request's points of its `ids`.
fn rows_carry_their_points(rows: &Value, by_id: &HashMap<String, Value>) {
    let rows = rows.as_array().expect("rows");
    assert!(!rows.is_empty());
    for row in rows {
        let ids = row["ids"].as_array().expect("ids");
        let points = row["points"].as_array().expect("points beside the ids");
        assert_eq!(points.len(), ids.len(), "{row}");
        for (id, point) in ids.iter().zip(points) {
            assert_eq!(Some(point), by_id.get(id.as_str().expect("an id")), "{row}");
        }
    }
}

#[tokio::test]
async fn the_best_and_the_pareto_front_of_an_evaluation_carry_their_points() {
    let app = TestApp::new();
    let mut body = paper();
    body["pareto"] = true.into();
    let answer = app.evaluate(&body).await.json();
    let by_id = points_by_id(&body);
    // The paper's best grasp is point 6 (Table II), listed at (-0.065, 0.02).
    assert_eq!(answer["best"]["id"], "6");
    assert_eq!(answer["best"]["point"], json!([-0.065, 0.02]));
    let front = answer["pareto"].as_array().expect("a front");
    assert!(!front.is_empty());
    for entry in front {
        let id = entry["id"].as_str().expect("an id");
        assert_eq!(Some(&entry["point"]), by_id.get(id), "{entry}");
    }
}

#[tokio::test]
async fn ranking_rows_carry_one_point_per_arm_in_arm_order() {
    let app = TestApp::new();
    let mut body = paper();
    body["pareto"] = true.into();
    // B before A: the points follow `arms`, as the ids do.
    body["arms"] = json!(["B", "A"]);
    let answer = app.pairs(&body).await.json();
    let by_id = points_by_id(&body);
    rows_carry_their_points(&answer["ranking"], &by_id);
    rows_carry_their_points(&answer["pareto"], &by_id);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_jobs_ranking_rows_carry_their_points_too() {
    let app = TestApp::with_jobs(JobSettings::default(), true).await;
    let body = json!({ "kind": "pairs", "scenario": paper(), "top": 5, "pareto": true });
    let reply = app.submit(&body, None).await;
    assert_eq!(reply.status, 202, "{:?}", reply.body);
    let id = reply.json()["id"].as_str().expect("an id").to_owned();
    let last = app.until_ended(&id).await.pop().expect("a view");
    assert_eq!(last["status"], "succeeded", "{last}");
    let result = &last["result"];
    let by_id = points_by_id(&paper());
    rows_carry_their_points(&result["ranking"], &by_id);
    rows_carry_their_points(&result["pareto"], &by_id);
}
