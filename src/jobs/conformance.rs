//! The store's conformance suite: every case is one function over an
//! `Arc<dyn Store>`, run on a fresh in-memory SQLite database always, and
//! on PostgreSQL when `GRASPMAP_TEST_POSTGRES_URL` names a database (each
//! case in a schema of its own, dropped afterwards). Without the URL the
//! PostgreSQL cases pass without running and say so on the terminal
//! (written past the test harness's capture), and the test named
//! `postgres::suite_ran_or_says_it_did_not` prints a banner.
//! Backend-specific cases follow the suite.

use std::collections::HashSet;
use std::sync::Arc;

use uuid::Uuid;

use super::postgres::PgStore;
use super::sqlite::SqliteStore;
use super::store::{Completed, JobRecord, Kind, Lease, NewJob, Outcome, Status, Store, Submitted};

/// The variable naming the PostgreSQL database of the tests.
pub const POSTGRES_URL: &str = "GRASPMAP_TEST_POSTGRES_URL";

pub fn new_job(key: Option<&str>, request: &str, chunks: u64) -> NewJob {
    NewJob {
        id: Uuid::new_v4(),
        kind: Kind::Pairs,
        request: request.to_owned(),
        idempotency_key: key.map(str::to_owned),
        total: chunks * 10,
        chunks: (0..chunks).map(|i| i * 5..(i + 1) * 5).collect(),
        created_at: 1_000,
    }
}

pub async fn created(store: &dyn Store, job: NewJob) -> JobRecord {
    match store.submit(job, 10).await.expect("submits") {
        Submitted::Created(job) => job,
        other => panic!("not created: {other:?}"),
    }
}

pub async fn claim(store: &dyn Store, job: Uuid, now: i64) -> Option<Lease> {
    store
        .claim(job, "w".to_owned(), now, now + 100)
        .await
        .expect("claims")
}

async fn chunks_are_claimed_in_order_completed_once_and_the_job_ends(store: Arc<dyn Store>) {
    let store = store.as_ref();
    let job = created(store, new_job(None, "{}", 2)).await;
    assert_eq!((job.status, job.chunk_count), (Status::Queued, 2));
    let first = claim(store, job.id, 2_000).await.expect("a chunk");
    assert_eq!(
        (first.seq, first.range.clone(), first.attempts),
        (0, 0..5, 1)
    );
    let running = store.job(job.id).await.expect("reads").expect("a job");
    assert_eq!(
        (running.status, running.started_at),
        (Status::Running, Some(2_000))
    );
    let second = claim(store, job.id, 2_000).await.expect("a chunk");
    assert_eq!(second.seq, 1);
    assert_eq!(claim(store, job.id, 2_000).await, None, "none left");
    let done = store.complete(first.clone(), 10, "a".to_owned()).await;
    assert_eq!(
        done.expect("completes"),
        Completed::Accepted { remaining: 1 }
    );
    // The same result again changes nothing.
    let again = store.complete(first, 10, "b".to_owned()).await;
    assert_eq!(again.expect("answers"), Completed::Stale);
    let done = store.complete(second, 10, "c".to_owned()).await;
    assert_eq!(
        done.expect("completes"),
        Completed::Accepted { remaining: 0 }
    );
    assert_eq!(store.results(job.id).await.expect("reads"), ["a", "c"]);
    let outcome = Outcome::Succeeded("answer".to_owned());
    assert!(store
        .finish(job.id, outcome.clone(), 3_000)
        .await
        .expect("ends"));
    assert!(!store.finish(job.id, outcome, 3_000).await.expect("answers"));
    let ended = store.job(job.id).await.expect("reads").expect("a job");
    assert_eq!(ended.status, Status::Succeeded);
    assert_eq!((ended.done, ended.result.as_deref()), (20, Some("answer")));
    assert_eq!(ended.finished_at, Some(3_000));
}

async fn an_expired_lease_is_reclaimed_and_the_late_result_changes_nothing(store: Arc<dyn Store>) {
    let store = store.as_ref();
    let job = created(store, new_job(None, "{}", 1)).await;
    let lost = claim(store, job.id, 0).await.expect("a chunk");
    // Not expired yet: nothing to reap.
    let reaped = store.reap(50, 3, 0, 100).await.expect("reaps");
    assert_eq!(reaped.returned, 0);
    let reaped = store.reap(101, 3, 0, 100).await.expect("reaps");
    assert_eq!(reaped.returned, 1);
    let taken = claim(store, job.id, 200).await.expect("claimed again");
    assert_eq!((taken.seq, taken.attempts), (0, 2));
    assert!(!store.renew(lost.clone(), 999).await.expect("answers"));
    assert!(store.renew(taken.clone(), 999).await.expect("renews"));
    // Renewed: not expired at the first lease's end.
    assert_eq!(store.reap(400, 3, 0, 100).await.expect("reaps").returned, 0);
    let late = store.complete(lost, 10, "late".to_owned()).await;
    assert_eq!(late.expect("answers"), Completed::Stale);
    let done = store.complete(taken, 10, "fresh".to_owned()).await;
    assert_eq!(
        done.expect("completes"),
        Completed::Accepted { remaining: 0 }
    );
    assert_eq!(store.results(job.id).await.expect("reads"), ["fresh"]);
    let job = store.job(job.id).await.expect("reads").expect("a job");
    assert_eq!(job.done, 10, "counted once");
}

async fn a_chunk_that_fails_on_every_attempt_fails_its_job(store: Arc<dyn Store>) {
    let store = store.as_ref();
    let job = created(store, new_job(None, "{}", 1)).await;
    for attempt in 1..=2 {
        let lease = claim(store, job.id, 0).await.expect("a chunk");
        assert_eq!(lease.attempts, attempt);
        let error = Some("boom".to_owned());
        store.release(lease, error, 3, 0).await.expect("releases");
    }
    // Expiry counts as an attempt too.
    claim(store, job.id, 0).await.expect("a chunk");
    let reaped = store.reap(1_000, 3, 0, 100).await.expect("reaps");
    assert_eq!(reaped.failed, 1);
    let failed = store.job(job.id).await.expect("reads").expect("a job");
    assert_eq!(failed.status, Status::Failed);
    assert!(failed.error.expect("a reason").contains("3 attempts"));
    assert_eq!(claim(store, job.id, 2_000).await, None);
}

async fn a_release_with_the_last_attempt_s_error_fails_the_job_with_it(store: Arc<dyn Store>) {
    let store = store.as_ref();
    let job = created(store, new_job(None, "{}", 2)).await;
    let lease = claim(store, job.id, 0).await.expect("a chunk");
    let error = Some("the engine panicked".to_owned());
    store.release(lease, error, 1, 7).await.expect("releases");
    let failed = store.job(job.id).await.expect("reads").expect("a job");
    assert_eq!(
        (failed.status, failed.finished_at),
        (Status::Failed, Some(7))
    );
    let reason = failed.error.expect("a reason");
    assert!(reason.contains("the engine panicked"), "{reason}");
    assert_eq!(claim(store, job.id, 8).await, None, "the job ended");
}

async fn a_release_without_error_is_not_an_attempt(store: Arc<dyn Store>) {
    let store = store.as_ref();
    let job = created(store, new_job(None, "{}", 1)).await;
    let lease = claim(store, job.id, 0).await.expect("a chunk");
    store.release(lease, None, 1, 0).await.expect("releases");
    let lease = claim(store, job.id, 0).await.expect("claimed again");
    assert_eq!(lease.attempts, 1);
}

async fn cancelling_stops_claims_while_queued_and_while_running(store: Arc<dyn Store>) {
    let store = store.as_ref();
    let queued = created(store, new_job(None, "{}", 2)).await;
    let job = store
        .cancel(queued.id, 5)
        .await
        .expect("cancels")
        .expect("a job");
    assert_eq!((job.status, job.finished_at), (Status::Cancelled, Some(5)));
    assert_eq!(claim(store, queued.id, 6).await, None);
    let running = created(store, new_job(None, "{}", 2)).await;
    let lease = claim(store, running.id, 0).await.expect("a chunk");
    store.cancel(running.id, 5).await.expect("cancels");
    assert_eq!(claim(store, running.id, 6).await, None);
    assert_eq!(
        store.status(running.id).await.expect("reads"),
        Some(Status::Cancelled)
    );
    assert!(!store
        .finish(running.id, Outcome::Succeeded("x".to_owned()), 7)
        .await
        .expect("answers"));
    store.release(lease, None, 3, 7).await.expect("releases");
    assert_eq!(store.next_job(vec![]).await.expect("reads"), None);
    assert_eq!(
        store.cancel(Uuid::new_v4(), 8).await.expect("answers"),
        None
    );
}

async fn removing_a_running_job_deletes_it_and_a_late_lease_changes_nothing(store: Arc<dyn Store>) {
    let store = store.as_ref();
    let running = created(store, new_job(None, "{}", 2)).await;
    let first = claim(store, running.id, 0).await.expect("a chunk");
    store
        .complete(first, 5, "{\"done\":0}".to_owned())
        .await
        .expect("completes");
    let lease = claim(store, running.id, 0).await.expect("a chunk");
    assert!(store.remove(running.id).await.expect("removes"));
    assert_eq!(store.job(running.id).await.expect("reads"), None);
    assert_eq!(store.status(running.id).await.expect("reads"), None);
    assert!(store.results(running.id).await.expect("reads").is_empty());
    // The worker that held the lease finds nothing to write to.
    assert_eq!(
        store
            .complete(lease.clone(), 1, "{}".to_owned())
            .await
            .expect("answers"),
        Completed::Stale
    );
    store.release(lease, None, 3, 7).await.expect("releases");
    assert!(!store
        .finish(running.id, Outcome::Succeeded("x".to_owned()), 7)
        .await
        .expect("answers"));
    assert_eq!(store.next_job(vec![]).await.expect("reads"), None);
    assert_eq!(store.list(None, 0, 10).await.expect("lists").1, 0);
    assert!(!store.remove(running.id).await.expect("answers"));
}

async fn submission_is_idempotent_by_key_and_bounded(store: Arc<dyn Store>) {
    let store = store.as_ref();
    let first = created(store, new_job(Some("k"), "{\"a\":1}", 1)).await;
    let same = store.submit(new_job(Some("k"), "{\"a\":1}", 1), 10).await;
    assert_eq!(same.expect("answers"), Submitted::Existing(first.clone()));
    let other = store.submit(new_job(Some("k"), "{\"a\":2}", 1), 10).await;
    assert_eq!(other.expect("answers"), Submitted::KeyReused);
    let full = store.submit(new_job(None, "{}", 1), 1).await;
    assert_eq!(full.expect("answers"), Submitted::Full { active: 1 });
    assert_eq!(store.active().await.expect("counts"), 1);
}

async fn a_job_of_many_chunks_stores_every_range(store: Arc<dyn Store>) {
    let store = store.as_ref();
    // More chunks than one insert statement holds.
    let job = created(store, new_job(None, "{}", 2_345)).await;
    assert_eq!(job.chunk_count, 2_345);
    let mut seen = Vec::new();
    while let Some(lease) = claim(store, job.id, 0).await {
        assert_eq!(lease.range, lease.seq * 5..(lease.seq + 1) * 5);
        seen.push(lease.seq);
        if seen.len() > 3 {
            break;
        }
    }
    assert_eq!(seen, [0, 1, 2, 3]);
}

async fn finished_jobs_are_removed_after_their_retention(store: Arc<dyn Store>) {
    let store = store.as_ref();
    let job = created(store, new_job(None, "{}", 1)).await;
    store.cancel(job.id, 10).await.expect("cancels");
    assert_eq!(store.reap(20, 3, 10, 100).await.expect("reaps").purged, 0);
    assert_eq!(store.reap(20, 3, 11, 100).await.expect("reaps").purged, 1);
    assert_eq!(store.job(job.id).await.expect("reads"), None);
    assert_eq!(store.results(job.id).await.expect("reads").len(), 0);
}

async fn finished_jobs_beyond_the_count_retained_are_removed_oldest_first(store: Arc<dyn Store>) {
    let store = store.as_ref();
    let mut finished = Vec::new();
    for at in [40, 10, 30, 20] {
        let job = created(store, new_job(None, "{}", 1)).await;
        let lease = claim(store, job.id, 0).await.expect("a chunk");
        store
            .complete(lease, 10, "r".to_owned())
            .await
            .expect("completes");
        let outcome = Outcome::Succeeded("answer".to_owned());
        store.finish(job.id, outcome, at).await.expect("ends");
        finished.push((at, job.id));
    }
    // Unfinished jobs do not count and are never removed.
    let running = created(store, new_job(None, "{}", 2)).await;
    claim(store, running.id, 0).await.expect("a chunk");
    let queued = created(store, new_job(None, "{}", 1)).await;
    // At the limit: nothing removed.
    let reaped = store.reap(50, 3, 0, 4).await.expect("reaps");
    assert_eq!(reaped.purged, 0);
    // One past it: the oldest finished job goes, with its chunks.
    let reaped = store.reap(50, 3, 0, 3).await.expect("reaps");
    assert_eq!(reaped.purged, 1);
    for (at, id) in &finished {
        let kept = store.job(*id).await.expect("reads").is_some();
        assert_eq!(kept, *at != 10, "the job finished at {at}");
        assert_eq!(
            store.results(*id).await.expect("reads").len(),
            usize::from(kept)
        );
    }
    for id in [running.id, queued.id] {
        assert!(store.job(id).await.expect("reads").is_some());
    }
    let (_, total) = store.list(None, 0, 10).await.expect("lists");
    assert_eq!(total, 5);
}

async fn listing_pages_newest_first_and_filters_by_status(store: Arc<dyn Store>) {
    let store = store.as_ref();
    let mut ids = Vec::new();
    for created_at in [1, 2, 3] {
        let job = NewJob {
            created_at,
            ..new_job(None, "{}", 1)
        };
        ids.push(created(store, job).await.id);
    }
    store.cancel(ids[1], 9).await.expect("cancels");
    let (page, total) = store.list(None, 1, 1).await.expect("lists");
    assert_eq!((page.len(), total), (1, 3));
    assert_eq!(page[0].id, ids[1], "the second newest");
    let (cancelled, total) = store
        .list(Some(Status::Cancelled), 0, 10)
        .await
        .expect("lists");
    assert_eq!(total, 1);
    assert_eq!(cancelled[0].id, ids[1]);
}

async fn next_job_is_the_oldest_with_work_other_than_those_skipped(store: Arc<dyn Store>) {
    let store = store.as_ref();
    let old = created(
        store,
        NewJob {
            created_at: 1,
            ..new_job(None, "{}", 1)
        },
    )
    .await;
    let young = created(
        store,
        NewJob {
            created_at: 2,
            ..new_job(None, "{}", 1)
        },
    )
    .await;
    let next =
        |skip: Vec<Uuid>| async move { store.next_job(skip).await.expect("reads").map(|j| j.id) };
    assert_eq!(next(vec![]).await, Some(old.id));
    assert_eq!(next(vec![old.id]).await, Some(young.id));
    assert_eq!(next(vec![old.id, young.id]).await, None);
    // Every chunk leased: no work until one is done or returned.
    let lease = claim(store, old.id, 0).await.expect("a chunk");
    assert_eq!(next(vec![]).await, Some(young.id));
    // Every chunk done but no answer yet (its worker died): work again.
    store
        .complete(lease, 10, "r".to_owned())
        .await
        .expect("completes");
    assert_eq!(next(vec![]).await, Some(old.id));
    store.ping().await.expect("the store answers");
}

/// Many tasks claiming at once: every chunk leased exactly once, and
/// exactly one completion sees no chunk remaining.
async fn concurrent_claimers_lease_every_chunk_exactly_once(store: Arc<dyn Store>) {
    const CHUNKS: u64 = 60;
    let job = created(store.as_ref(), new_job(None, "{}", CHUNKS)).await;
    let claimers = (0..12).map(|i| {
        let store = Arc::clone(&store);
        tokio::spawn(async move {
            let mut mine = Vec::new();
            loop {
                let lease = store
                    .claim(job.id, format!("w{i}"), 0, i64::MAX / 2)
                    .await
                    .expect("claims");
                let Some(lease) = lease else { break };
                let seq = lease.seq;
                let done = store
                    .complete(lease, 10, format!("{seq}"))
                    .await
                    .expect("completes");
                let Completed::Accepted { remaining } = done else {
                    panic!("a fresh lease was stale")
                };
                mine.push((seq, remaining));
            }
            mine
        })
    });
    let mut all = Vec::new();
    for claimer in claimers.collect::<Vec<_>>() {
        all.extend(claimer.await.expect("a claimer"));
    }
    let seqs: HashSet<u64> = all.iter().map(|(seq, _)| *seq).collect();
    assert_eq!(all.len() as u64, CHUNKS, "a chunk leased twice or never");
    assert_eq!(seqs, (0..CHUNKS).collect::<HashSet<_>>());
    let last = all.iter().filter(|(_, remaining)| *remaining == 0).count();
    assert_eq!(last, 1, "completions that saw none remaining");
    let results = store.results(job.id).await.expect("reads");
    let expected: Vec<String> = (0..CHUNKS).map(|s| s.to_string()).collect();
    assert_eq!(results, expected, "in chunk order, each once");
    let job = store.job(job.id).await.expect("reads").expect("a job");
    assert_eq!(job.done, CHUNKS * 10);
}

/// Many submissions at once: the key's job is created once, and no more
/// jobs than allowed are accepted.
async fn concurrent_submissions_keep_the_key_and_the_bound(store: Arc<dyn Store>) {
    let submit = |key: Option<&'static str>, max: u64| {
        let store = Arc::clone(&store);
        tokio::spawn(async move {
            store
                .submit(new_job(key, "{}", 3), max)
                .await
                .expect("submits")
        })
    };
    let keyed: Vec<_> = (0..8).map(|_| submit(Some("same"), 100)).collect();
    let mut ids = HashSet::new();
    let mut created = 0;
    for s in keyed {
        match s.await.expect("a submitter") {
            Submitted::Created(job) => {
                created += 1;
                ids.insert(job.id);
            }
            Submitted::Existing(job) => {
                ids.insert(job.id);
            }
            other => panic!("unexpected {other:?}"),
        }
    }
    assert_eq!((created, ids.len()), (1, 1));
    let bounded: Vec<_> = (0..8).map(|_| submit(None, 4)).collect();
    let mut accepted = 0;
    for s in bounded {
        match s.await.expect("a submitter") {
            Submitted::Created(_) => accepted += 1,
            Submitted::Full { active } => assert_eq!(active, 4),
            other => panic!("unexpected {other:?}"),
        }
    }
    assert_eq!(accepted, 3, "one job was active already; the bound is 4");
}

/// A fresh PostgreSQL schema for one test, when the URL is set: the store
/// in it, and the schema's name.
async fn postgres_schema() -> Option<(PgStore, String, sqlx::postgres::PgConnectOptions)> {
    use std::str::FromStr;
    let url = std::env::var(POSTGRES_URL).ok().filter(|u| !u.is_empty())?;
    let options = sqlx::postgres::PgConnectOptions::from_str(&url).expect("a PostgreSQL URL");
    let schema = format!("graspmap_test_{}", Uuid::new_v4().simple());
    let mut admin = sqlx::ConnectOptions::connect(&options)
        .await
        .expect("connects to the test database");
    sqlx::query(sqlx::AssertSqlSafe(format!("CREATE SCHEMA {schema}")))
        .execute(&mut admin)
        .await
        .expect("creates a schema");
    let scoped = options.clone().options([("search_path", schema.as_str())]);
    let store = PgStore::open_with(scoped.clone(), 16)
        .await
        .expect("opens the store");
    Some((store, schema, scoped))
}

async fn drop_schema(schema: &str) {
    use std::str::FromStr;
    let Ok(url) = std::env::var(POSTGRES_URL) else {
        return;
    };
    let Ok(options) = sqlx::postgres::PgConnectOptions::from_str(&url) else {
        return;
    };
    if let Ok(mut admin) = sqlx::ConnectOptions::connect(&options).await {
        let drop = format!("DROP SCHEMA IF EXISTS {schema} CASCADE");
        let _ = sqlx::query(sqlx::AssertSqlSafe(drop))
            .execute(&mut admin)
            .await;
    }
}

/// Writes to the terminal past the test harness's capture.
fn say(text: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr().lock(), "{text}");
}

/// Runs `case` in its own schema (dropped afterwards, also when it
/// fails), or says that it did not run.
pub async fn on_postgres<F, Fut>(name: &str, case: F)
where
    F: FnOnce(Arc<dyn Store>, sqlx::postgres::PgConnectOptions) -> Fut,
    Fut: std::future::Future<Output = ()> + Send + 'static,
{
    let Some((store, schema, options)) = postgres_schema().await else {
        say(&format!(
            "postgres::{name}: NOT RUN ({POSTGRES_URL} is not set)"
        ));
        return;
    };
    let ran = tokio::spawn(case(Arc::new(store), options)).await;
    drop_schema(&schema).await;
    if let Err(failure) = ran {
        std::panic::resume_unwind(failure.into_panic());
    }
}

macro_rules! suite {
    ($($case:ident),* $(,)?) => {
        mod sqlite {
            $(
                #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
                async fn $case() {
                    let store = super::SqliteStore::memory().await.expect("a store");
                    super::$case(std::sync::Arc::new(store)).await;
                }
            )*
        }
        mod postgres {
            $(
                #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
                async fn $case() {
                    super::on_postgres(stringify!($case), |store, _| super::$case(store)).await;
                }
            )*

            /// The banner when the PostgreSQL cases did not run; with the
            /// URL, the database must answer.
            #[tokio::test]
            async fn suite_ran_or_says_it_did_not() {
                match std::env::var(super::POSTGRES_URL) {
                    Ok(url) if !url.is_empty() => {
                        let store = super::PgStore::open(&url, 2).await.expect("connects");
                        crate::jobs::store::Store::ping(&store).await.expect("pings");
                    }
                    _ => super::say(&format!(
                        "\n{bar}\n!! The PostgreSQL store conformance tests did NOT run:\n\
                         !! set {} to a database URL to run them.\n{bar}\n",
                        super::POSTGRES_URL,
                        bar = "!".repeat(72),
                    )),
                }
            }
        }
    };
}

suite!(
    chunks_are_claimed_in_order_completed_once_and_the_job_ends,
    an_expired_lease_is_reclaimed_and_the_late_result_changes_nothing,
    a_chunk_that_fails_on_every_attempt_fails_its_job,
    a_release_with_the_last_attempt_s_error_fails_the_job_with_it,
    a_release_without_error_is_not_an_attempt,
    cancelling_stops_claims_while_queued_and_while_running,
    removing_a_running_job_deletes_it_and_a_late_lease_changes_nothing,
    submission_is_idempotent_by_key_and_bounded,
    a_job_of_many_chunks_stores_every_range,
    finished_jobs_are_removed_after_their_retention,
    finished_jobs_beyond_the_count_retained_are_removed_oldest_first,
    listing_pages_newest_first_and_filters_by_status,
    next_job_is_the_oldest_with_work_other_than_those_skipped,
    concurrent_claimers_lease_every_chunk_exactly_once,
    concurrent_submissions_keep_the_key_and_the_bound,
);
