//! Jobs through the real router: the synchronous answer bit for bit,
//! monotone progress, server-sent events, cancellation, idempotency, the
//! bounded queue, paging, and a three-arm sweep against brute force.

use std::collections::HashSet;

use axum::body::Body;
use axum::http::{Method, Request};
use graspmap::jobs::JobSettings;
use graspmap::service::job::JobRequest;
use graspmap::service::scenario::{parse_json, Limits};
use graspmap_engine::cooperate::RANK_TIE;
use graspmap_engine::mag::ConfigSet;
use graspmap_engine::model::Branch;
use serde_json::value::RawValue;
use serde_json::{json, Value};

use crate::support::{paper, Served, TestApp};

/// Small chunks, so that even the paper's sweep is many chunks.
fn small_chunks() -> JobSettings {
    JobSettings {
        chunk_configurations: 64,
        ..JobSettings::default()
    }
}

fn job(kind: &str, scenario: Value) -> Value {
    json!({ "kind": kind, "scenario": scenario })
}

/// The raw text of the `result` of a job view.
fn raw_result(body: &[u8]) -> String {
    #[derive(serde::Deserialize)]
    struct View<'a> {
        #[serde(borrow)]
        result: &'a RawValue,
    }
    let view: View = serde_json::from_slice(body).expect("a job with a result");
    view.result.get().to_owned()
}

async fn submitted(app: &TestApp, body: &Value) -> String {
    let reply = app.submit(body, None).await;
    assert_eq!(reply.status, 202, "{:?}", reply.body);
    let job = reply.json();
    let id = job["id"].as_str().expect("an id").to_owned();
    assert_eq!(reply.headers["location"], format!("/v1/jobs/{id}"));
    assert_eq!(job["status"], "queued");
    id
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_pairs_job_answers_the_synchronous_bytes_with_monotone_progress() {
    let app = TestApp::with_jobs(small_chunks(), true).await;
    let id = submitted(&app, &job("pairs", paper())).await;
    let seen = app.until_ended(&id).await;
    let last = seen.last().expect("a view");
    assert_eq!(last["status"], "succeeded", "{last}");
    let done: Vec<u64> = seen
        .iter()
        .map(|v| v["progress"]["done"].as_u64().expect("done"))
        .collect();
    assert!(done.windows(2).all(|w| w[0] <= w[1]), "{done:?}");
    assert_eq!(last["progress"]["done"], 960);
    assert_eq!(last["progress"]["total"], 960);
    let reply = app.get(&format!("/v1/jobs/{id}")).await;
    let sync = app.pairs(&paper()).await;
    assert_eq!(sync.status, 200);
    assert_eq!(raw_result(&reply.body).as_bytes(), &sync.body[..]);
    // The short twin answers the same.
    let twin = app.get(&format!("/jobs/{id}")).await;
    assert_eq!(raw_result(&twin.body), raw_result(&reply.body));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_evaluate_job_answers_the_synchronous_bytes() {
    let app = TestApp::with_jobs(JobSettings::default(), true).await;
    let mut body = job("evaluate", paper());
    body["manipulator"] = "B".into();
    let id = submitted(&app, &body).await;
    let last = app.until_ended(&id).await.pop().expect("a view");
    assert_eq!(last["status"], "succeeded", "{last}");
    assert_eq!(last["progress"]["total"], 32);
    let mut sync = paper();
    sync["manipulator"] = "B".into();
    let sync = app.evaluate(&sync).await;
    let reply = app.get(&format!("/v1/jobs/{id}")).await;
    assert_eq!(raw_result(&reply.body).as_bytes(), &sync.body[..]);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn jobs_with_pareto_answer_the_synchronous_front_across_many_chunks() {
    // 960 configurations in chunks of 64: every chunk's front is stored and
    // merged, and the answer is the synchronous one, front included.
    let app = TestApp::with_jobs(small_chunks(), true).await;
    for kind in ["pairs", "evaluate"] {
        let mut body = job(kind, paper());
        body["pareto"] = true.into();
        let id = submitted(&app, &body).await;
        let last = app.until_ended(&id).await.pop().expect("a view");
        assert_eq!(last["status"], "succeeded", "{last}");
        let mut sync = paper();
        sync["pareto"] = true.into();
        let sync = if kind == "pairs" {
            app.pairs(&sync).await
        } else {
            app.evaluate(&sync).await
        };
        let reply = app.get(&format!("/v1/jobs/{id}")).await;
        assert_eq!(raw_result(&reply.body).as_bytes(), &sync.body[..], "{kind}");
        let answer: Value = serde_json::from_slice(&sync.body).expect("json");
        assert!(answer["pareto"].as_array().is_some_and(|f| !f.is_empty()));
    }
}

/// The paper's scenario with six candidates, 21 samples and a third arm of
/// the same build below the object.
fn three_arms() -> Value {
    let mut s = paper();
    s["trajectory"]["samples"] = 21.into();
    let cands: Vec<Value> = s["candidates"].as_array().expect("candidates")[..6].to_vec();
    s["candidates"] = cands.into();
    let mut c = s["manipulators"][0].clone();
    c["name"] = "C".into();
    c["base"] = json!([0.3, -0.2]);
    c["grasp_angle"] = std::f64::consts::FRAC_PI_2.into();
    s["manipulators"].as_array_mut().expect("arms").push(c);
    s
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_three_arm_cooperate_job_equals_brute_force() {
    let app = TestApp::with_jobs(small_chunks(), true).await;
    let mut body = job("cooperate", three_arms());
    body["top"] = 1000.into();
    let id = submitted(&app, &body).await;
    let last = app.until_ended(&id).await.pop().expect("a view");
    assert_eq!(last["status"], "succeeded", "{last}");
    let answer = &app.get(&format!("/v1/jobs/{id}")).await.json()["result"];
    assert_eq!(answer["arms"], json!(["A", "B", "C"]));
    // Brute force: every ordered triple of distinct candidates × every
    // branch combination, scored one by one, sorted by the ranking rule of docs/model.md §4.
    let request: JobRequest = parse_json(body.to_string().as_bytes()).expect("parses");
    let work = request.validate(&Limits::default(), 1000).expect("valid");
    let set = ConfigSet::new(&work.scenario, &work.arms);
    let k = work.scenario.candidates().len();
    let mut rows = vec![];
    for a in 0..k {
        for b in (0..k).filter(|&b| b != a) {
            for c in (0..k).filter(|&c| c != a && c != b) {
                let cands = [a, b, c];
                let grasp = set.grasp(&cands);
                for combo in 0..8usize {
                    let branches = [combo >> 2 & 1, combo >> 1 & 1, combo & 1];
                    if let Ok(s) = set.score(&cands, &branches, &grasp) {
                        rows.push((s.mag, cands, branches));
                    }
                }
            }
        }
    }
    assert_eq!(answer["evaluated"], 6 * 5 * 4 * 8);
    assert_eq!(answer["feasible"], rows.len());
    assert!(!rows.is_empty(), "a case with feasible configurations");
    rows.sort_by(|x, y| y.0.total_cmp(&x.0).then((x.1, x.2).cmp(&(y.1, y.2))));
    let mut i = 0;
    while i < rows.len() {
        let lead = rows[i].0;
        let end = i + rows[i..]
            .iter()
            .take_while(|r| lead - r.0 <= RANK_TIE)
            .count();
        rows[i..end].sort_by_key(|r| (r.1, r.2));
        i = end;
    }
    let ranking = answer["ranking"].as_array().expect("a ranking");
    assert_eq!(ranking.len(), rows.len());
    let ids: Vec<String> = work
        .scenario
        .candidates()
        .iter()
        .map(|c| c.id().to_owned())
        .collect();
    let name = |b: usize| match set.branches()[b] {
        Branch::Positive => "positive",
        Branch::Negative => "negative",
    };
    for (got, (mag, cands, branches)) in ranking.iter().zip(&rows) {
        assert_eq!(got["mag"].as_f64(), Some(*mag), "{got}");
        let want_ids: Vec<&str> = cands.iter().map(|&c| ids[c].as_str()).collect();
        assert_eq!(got["ids"], json!(want_ids), "{got}");
        let want_branches: Vec<&str> = branches.iter().map(|&b| name(b)).collect();
        assert_eq!(got["branches"], json!(want_branches), "{got}");
    }
}

/// The events of a finished stream: (name, data) pairs.
async fn events(app: &TestApp, id: &str) -> Vec<(String, Value)> {
    let reply = app.get(&format!("/v1/jobs/{id}/events")).await;
    assert_eq!(reply.status, 200);
    assert!(reply.headers["content-type"]
        .to_str()
        .expect("text")
        .starts_with("text/event-stream"));
    let text = String::from_utf8(reply.body.to_vec()).expect("UTF-8");
    text.split("\n\n")
        .filter_map(|block| {
            let mut name = None;
            let mut data = None;
            for line in block.lines() {
                if let Some(n) = line.strip_prefix("event: ") {
                    name = Some(n.to_owned());
                }
                if let Some(d) = line.strip_prefix("data: ") {
                    data = serde_json::from_str(d).ok();
                }
            }
            Some((name?, data?))
        })
        .collect()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn events_stream_progress_and_end_also_for_a_finished_job() {
    let app = TestApp::with_jobs(small_chunks(), true).await;
    let id = submitted(&app, &job("pairs", paper())).await;
    let live = events(&app, &id).await;
    let (last, rest) = live.split_last().expect("events");
    assert_eq!(last.0, "end");
    assert_eq!(last.1["status"], "succeeded");
    assert_eq!(last.1["progress"]["done"], 960);
    assert!(rest.iter().all(|(name, _)| name == "progress"), "{live:?}");
    let done: Vec<u64> = live
        .iter()
        .map(|(_, v)| v["progress"]["done"].as_u64().expect("done"))
        .collect();
    assert!(done.windows(2).all(|w| w[0] <= w[1]), "{done:?}");
    let after = events(&app, &id).await;
    assert_eq!(after.len(), 1);
    assert_eq!(after[0].0, "end");
}

async fn without_body(app: &TestApp, method: Method, path: &str) -> crate::support::Reply {
    app.send(
        Request::builder()
            .method(method)
            .uri(path)
            .body(Body::empty())
            .expect("a request"),
    )
    .await
}

/// `POST /v1/jobs/{id}/cancel`.
async fn cancel(app: &TestApp, id: &str) -> crate::support::Reply {
    without_body(app, Method::POST, &format!("/v1/jobs/{id}/cancel")).await
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_queued_job_is_cancelled_and_never_runs() {
    let app = TestApp::with_jobs(JobSettings::default(), false).await;
    let id = submitted(&app, &job("pairs", paper())).await;
    let cancelled = cancel(&app, &id).await;
    assert_eq!(cancelled.status, 200);
    assert_eq!(cancelled.json()["status"], "cancelled");
    assert_eq!(cancel(&app, &id).await.status, 200);
    let view = app.get(&format!("/v1/jobs/{id}")).await.json();
    assert_eq!(view["status"], "cancelled");
    assert_eq!(view["progress"]["done"], 0);
    assert!(view.get("result").is_none());
    let missing = cancel(&app, "00000000-0000-0000-0000-000000000000").await;
    assert_eq!(missing.status, 404);
    missing.problem();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_finished_job_cannot_be_cancelled_but_can_be_deleted() {
    let app = TestApp::with_jobs(JobSettings::default(), true).await;
    let id = submitted(&app, &job("pairs", paper())).await;
    let last = app.until_ended(&id).await.pop().expect("a view");
    assert_eq!(last["status"], "succeeded");
    let refused = cancel(&app, &id).await;
    assert_eq!(refused.status, 409);
    assert_eq!(
        refused.problem()["type"],
        "urn:graspmap:problem:job-finished"
    );
    let deleted = without_body(&app, Method::DELETE, &format!("/v1/jobs/{id}")).await;
    assert_eq!(deleted.status, 204);
    assert!(deleted.body.is_empty());
}

/// Schemathesis' use-after-free check: once a DELETE succeeded, every URL
/// of the job answers 404, and so does a second DELETE.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_deleted_job_is_gone_from_every_url_and_the_list() {
    let app = TestApp::with_jobs(JobSettings::default(), false).await;
    let id = submitted(&app, &job("pairs", paper())).await;
    let kept = submitted(&app, &job("evaluate", paper())).await;
    let deleted = without_body(&app, Method::DELETE, &format!("/v1/jobs/{id}")).await;
    assert_eq!(deleted.status, 204, "{:?}", deleted.body);
    for path in [
        format!("/v1/jobs/{id}"),
        format!("/v1/jobs/{id}/events"),
        format!("/jobs/{id}"),
    ] {
        let gone = app.get(&path).await;
        assert_eq!(gone.status, 404, "{path}");
        assert_eq!(gone.problem()["type"], "urn:graspmap:problem:job-not-found");
    }
    assert_eq!(cancel(&app, &id).await.status, 404);
    let again = without_body(&app, Method::DELETE, &format!("/v1/jobs/{id}")).await;
    assert_eq!(again.status, 404);
    again.problem();
    let list = app.get("/v1/jobs").await.json();
    assert_eq!(list["total"], 1);
    assert_eq!(list["jobs"][0]["id"], kept.as_str());
}

/// 200 candidates on a grid inside the paper's object, three arms.
fn large_three_arms() -> Value {
    let mut s = three_arms();
    let cands: Vec<Value> = (0..200)
        .map(|n| json!({ "point": [-0.43 + (n % 20) as f64 * 0.024, -0.17 + (n / 20) as f64 * 0.018] }))
        .collect();
    s["candidates"] = cands.into();
    s
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_running_sweep_is_cancelled_between_chunks() {
    let settings = JobSettings {
        chunk_configurations: 1 << 16,
        ..JobSettings::default()
    };
    let app = TestApp::with_jobs(settings, true).await;
    let id = submitted(&app, &job("cooperate", large_three_arms())).await;
    // Wait (bounded) until a chunk is done, then cancel.
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
    loop {
        let view = app.get(&format!("/v1/jobs/{id}")).await.json();
        if view["progress"]["done"].as_u64() > Some(0) {
            assert_eq!(view["status"], "running");
            break;
        }
        assert!(std::time::Instant::now() < deadline, "no progress: {view}");
        let _ = tokio::time::timeout(
            std::time::Duration::from_millis(20),
            app.jobs().subscribe().changed(),
        )
        .await;
    }
    let cancelled = cancel(&app, &id).await;
    assert_eq!(cancelled.status, 200, "{:?}", cancelled.body);
    let last = app.until_ended(&id).await.pop().expect("a view");
    assert_eq!(last["status"], "cancelled");
    // The workers let go of it: no chunk stays leased.
    let store = app.jobs().store();
    let next = store.next_job(vec![]).await.expect("the store answers");
    assert!(next.is_none(), "{next:?}");
    assert!(
        last["progress"]["done"].as_u64() < last["progress"]["total"].as_u64(),
        "{last}"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_idempotency_key_returns_the_same_job_and_refuses_another_body() {
    let app = TestApp::with_jobs(JobSettings::default(), false).await;
    let body = job("pairs", paper());
    let first = app.submit(&body, Some("key-1")).await;
    assert_eq!(first.status, 202);
    let again = app.submit(&body, Some("key-1")).await;
    assert_eq!(again.status, 202);
    assert_eq!(again.headers["idempotent-replayed"], "true");
    assert_eq!(first.json()["id"], again.json()["id"]);
    let mut other = body.clone();
    other["top"] = 3.into();
    let refused = app.submit(&other, Some("key-1")).await;
    assert_eq!(refused.status, 422);
    refused.problem();
    let list = app.get("/v1/jobs").await.json();
    assert_eq!(list["total"], 1);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_full_queue_answers_503_with_retry_after_and_readyz_says_saturated() {
    let settings = JobSettings {
        max_active: 1,
        ..JobSettings::default()
    };
    let app = TestApp::with_jobs(settings, false).await;
    assert_eq!(app.get("/readyz").await.status, 200);
    submitted(&app, &job("pairs", paper())).await;
    let full = app.submit(&job("pairs", paper()), None).await;
    assert_eq!(full.status, 503);
    assert!(full.headers.contains_key("retry-after"));
    assert_eq!(full.problem()["type"], "urn:graspmap:problem:queue-full");
    let ready = app.get("/readyz").await;
    assert_eq!(ready.status, 503);
    assert!(ready.problem()["detail"]
        .as_str()
        .expect("a detail")
        .contains("Saturated"));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn jobs_are_listed_by_status_and_paged() {
    let app = TestApp::with_jobs(JobSettings::default(), false).await;
    let mut ids = HashSet::new();
    for _ in 0..3 {
        ids.insert(submitted(&app, &job("pairs", paper())).await);
    }
    let cancelled = ids.iter().next().expect("a job").clone();
    cancel(&app, &cancelled).await;
    let queued = app.get("/v1/jobs?status=queued").await.json();
    assert_eq!(queued["total"], 2);
    let page = app.get("/v1/jobs?limit=1&offset=1").await.json();
    assert_eq!(page["total"], 3);
    assert_eq!(page["jobs"].as_array().map(Vec::len), Some(1));
    let only = app.get("/v1/jobs?status=cancelled").await.json();
    assert_eq!(only["jobs"][0]["id"], cancelled.as_str());
    let bad = app.get("/v1/jobs?status=done").await;
    assert_eq!(bad.status, 400);
    bad.problem();
}

/// The document's bounds on `offset` and `limit` are the server's: at the
/// bound a 200, one past it a 400 naming the parameter.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn paging_parameters_are_accepted_at_their_bounds_and_refused_past_them() {
    let app = TestApp::with_jobs(JobSettings::default(), false).await;
    let id = submitted(&app, &job("pairs", paper())).await;
    let max = i64::MAX;
    for (path, limit) in [
        ("/v1/jobs".to_owned(), 500),
        (format!("/v1/jobs/{id}"), 10_000),
    ] {
        let at = app.get(&format!("{path}?offset={max}&limit={limit}")).await;
        assert_eq!(at.status, 200, "{path}: {:?}", at.body);
        at.json();
        for (query, name) in [
            (format!("offset={}", max as u64 + 1), "offset"),
            (format!("limit={}", limit + 1), "limit"),
            ("limit=0".to_owned(), "limit"),
        ] {
            let past = app.get(&format!("{path}?{query}")).await;
            assert_eq!(past.status, 400, "{path}?{query}");
            let problem = past.problem();
            assert_eq!(problem["type"], "urn:graspmap:problem:bad-query");
            assert!(
                problem["detail"].as_str().is_some_and(|d| d.contains(name)),
                "{problem}"
            );
        }
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_large_ranking_is_paged() {
    let app = TestApp::with_jobs(small_chunks(), true).await;
    let mut body = job("pairs", paper());
    body["top"] = 50.into();
    let id = submitted(&app, &body).await;
    app.until_ended(&id).await;
    let whole = app.get(&format!("/v1/jobs/{id}")).await.json();
    let page = app
        .get(&format!("/v1/jobs/{id}?offset=10&limit=5"))
        .await
        .json();
    assert_eq!(
        page["page"],
        json!({ "offset": 10, "limit": 5, "rows": 50 })
    );
    let rows = page["result"]["ranking"].as_array().expect("rows");
    assert_eq!(rows.len(), 5);
    assert_eq!(rows[0]["rank"], 11);
    assert_eq!(
        rows[..],
        whole["result"]["ranking"].as_array().expect("rows")[10..15]
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_job_is_checked_against_the_job_limits_and_its_own_fields() {
    let settings = JobSettings {
        max_configurations: 100,
        ..JobSettings::default()
    };
    let app = TestApp::with_jobs(settings, false).await;
    let big = app.submit(&job("pairs", paper()), None).await;
    assert_eq!(big.status, 422);
    assert_eq!(
        big.problem()["type"],
        "urn:graspmap:problem:too-large-for-job"
    );
    let mut wrong = job("evaluate", paper());
    wrong["arms"] = json!(["A", "B"]);
    wrong["scenario"]["trajectory"]["samples"] = 1.into();
    let reply = app.submit(&wrong, None).await;
    assert_eq!(reply.status, 422);
    assert_eq!(reply.pointers(), ["/scenario/trajectory/samples", "/arms"]);
    let unknown = app.get("/v1/jobs/not-a-job").await;
    assert_eq!(unknown.status, 404);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_job_is_found_by_its_id_in_the_one_form_given_out_and_no_other() {
    let served = Served::start(|_| {}).await;
    let reply = served.post("/v1/jobs", &job("evaluate", paper())).await;
    assert_eq!(reply.status, 202, "{:?}", reply.body);
    let id = reply.json()["id"].as_str().expect("an id").to_owned();
    let uuid = uuid::Uuid::parse_str(&id).expect("a UUID");
    assert_eq!(
        id,
        uuid.hyphenated().to_string(),
        "given out lower-case, hyphenated"
    );
    let found = served
        .send(Method::GET, &format!("/v1/jobs/{id}"), "")
        .await;
    assert_eq!(found.status, 200);
    // The same UUID spelt otherwise (braces percent-encoded, as a client sends them).
    let spellings = [
        format!("urn:uuid:{id}"),
        format!("%7B{id}%7D"),
        id.to_uppercase(),
        uuid.simple().to_string(),
    ];
    for other in &spellings {
        for (method, path) in [
            (Method::GET, format!("/v1/jobs/{other}")),
            (Method::GET, format!("/v1/jobs/{other}/events")),
            (Method::POST, format!("/v1/jobs/{other}/cancel")),
            (Method::DELETE, format!("/v1/jobs/{other}")),
        ] {
            let reply = served.send(method.clone(), &path, "").await;
            assert_eq!(reply.status, 404, "{method} {path}");
            assert_eq!(
                reply.problem()["type"],
                "urn:graspmap:problem:job-not-found"
            );
        }
    }
    // Still there, and not cancelled.
    let kept = served
        .send(Method::GET, &format!("/v1/jobs/{id}"), "")
        .await;
    assert_eq!(kept.status, 200);
    assert_ne!(kept.json()["status"], "cancelled");
    served.stop().await;
}

/// The job `id`'s view once it has ended, polled over the socket (bounded).
async fn ended_over_socket(served: &Served, id: &str) -> Value {
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(120);
    loop {
        let view = served
            .send(Method::GET, &format!("/v1/jobs/{id}?limit=1"), "")
            .await
            .json();
        if view["status"] != "queued" && view["status"] != "running" {
            return view;
        }
        assert!(
            std::time::Instant::now() < deadline,
            "the job did not end: {view}"
        );
        tokio::time::sleep(std::time::Duration::from_millis(20)).await;
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_ranking_stored_whole_by_the_first_version_is_served_paged_with_the_same_bytes() {
    let answer = TestApp::new().pairs(&paper()).await;
    assert_eq!(answer.status, 200);
    let answer = String::from_utf8(answer.body.to_vec()).expect("UTF-8");
    // A store the first version of the schema wrote: the answer whole.
    let db = std::env::temp_dir().join(format!("graspmap-first-{}.db", uuid::Uuid::new_v4()));
    let (old, queued) = (uuid::Uuid::new_v4(), uuid::Uuid::new_v4());
    let now = graspmap::jobs::now_ms();
    let options = sqlx::sqlite::SqliteConnectOptions::new()
        .filename(&db)
        .create_if_missing(true);
    let pool = sqlx::SqlitePool::connect_with(options)
        .await
        .expect("creates");
    crate::store::first_schema()
        .await
        .run(&pool)
        .await
        .expect("the first schema");
    for statement in crate::store::written_by_the_first_version((old, queued), &answer, now) {
        sqlx::query(sqlx::AssertSqlSafe(statement))
            .execute(&pool)
            .await
            .expect("writes as the first version did");
    }
    pool.close().await;
    let served = Served::start(|config| config.db = db.to_string_lossy().into_owned()).await;
    let reply = served.post("/v1/jobs", &job("pairs", paper())).await;
    assert_eq!(reply.status, 202, "{:?}", reply.body);
    let new = reply.json()["id"].as_str().expect("an id").to_owned();
    assert_eq!(
        ended_over_socket(&served, &new).await["status"],
        "succeeded"
    );
    for (offset, limit) in [(0, 1_000), (1, 2), (19, 5), (25, 3)] {
        let page = |id: String| {
            let served = &served;
            async move {
                let path = format!("/v1/jobs/{id}?offset={offset}&limit={limit}");
                let reply = served.send(Method::GET, &path, "").await;
                assert_eq!(reply.status, 200, "{path}");
                (raw_result(&reply.body), reply.json()["page"].clone())
            }
        };
        let (stored_whole, stored_by_rows) = (page(old.to_string()).await, page(new.clone()).await);
        assert_eq!(
            stored_whole, stored_by_rows,
            "offset {offset}, limit {limit}"
        );
        assert_eq!(
            stored_whole.1,
            json!({ "offset": offset, "limit": limit, "rows": 20 })
        );
        if offset == 0 {
            assert_eq!(stored_whole.0, answer, "the synchronous bytes");
        }
    }
    served.stop().await;
    for suffix in ["", "-wal", "-shm"] {
        let _ = std::fs::remove_file(format!("{}{suffix}", db.to_string_lossy()));
    }
}
