//! The store's conformance cases: each one function over an
//! `Arc<dyn Store>`, run on every backend by [`super`].

use std::collections::HashSet;
use std::sync::Arc;

use graspmap::jobs::answer::{Answer, Page, Ranking};
use graspmap::jobs::store::{
    Claim, Completed, NewJob, Outcome, Reaping, Status, Store, Submitted, Window,
};
use uuid::Uuid;

use super::{claim, created, failure, new_job, pass, reap};

pub async fn chunks_are_claimed_in_order_completed_once_and_the_job_ends(store: Arc<dyn Store>) {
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
    let outcome = Outcome::Succeeded(Answer::Whole("answer".to_owned()));
    assert!(store
        .finish(job.id, outcome.clone(), 3_000)
        .await
        .expect("ends"));
    assert!(!store.finish(job.id, outcome, 3_000).await.expect("answers"));
    let ended = store.job(job.id).await.expect("reads").expect("a job");
    assert_eq!(ended.status, Status::Succeeded);
    assert_eq!((ended.done, ended.finished_at), (20, Some(3_000)));
    let all = Window {
        offset: 0,
        limit: 10,
    };
    let answer = store.answer(job.id, all).await.expect("reads");
    // A ranking's kind stored whole: cut when it is read.
    assert_eq!(answer, Some(Page::Unsplit("answer".to_owned())));
}

pub async fn a_ranking_answer_is_read_a_window_of_rows_at_a_time(store: Arc<dyn Store>) {
    let store = store.as_ref();
    let job = created(store, new_job(None, "{}", 1)).await;
    let window = |offset, limit| Window { offset, limit };
    assert_eq!(
        store.answer(job.id, window(0, 9)).await.expect("reads"),
        None,
        "not yet"
    );
    let lease = claim(store, job.id, 0).await.expect("a chunk");
    store
        .complete(lease, 10, "r".to_owned())
        .await
        .expect("completes");
    let rows: Vec<String> = (1..=2_345)
        .map(|rank| format!("{{\"rank\":{rank}}}"))
        .collect();
    let ranking = Ranking {
        head: "{\"arms\":[\"A\",\"B\"],\"ranking\":[".to_owned(),
        rows: rows.clone(),
        tail: "],\"evaluated\":10}".to_owned(),
    };
    let outcome = Outcome::Succeeded(Answer::Ranking(ranking.clone()));
    assert!(store.finish(job.id, outcome, 50).await.expect("ends"));
    let read = |offset, limit| async move {
        match store
            .answer(job.id, window(offset, limit))
            .await
            .expect("reads")
        {
            Some(Page::Rows { ranking, total }) => (ranking, total),
            other => panic!("not a page of rows: {other:?}"),
        }
    };
    let (whole, total) = read(0, 10_000).await;
    assert_eq!((whole.join(), total), (ranking.join(), 2_345));
    let (one, _) = read(1_000, 1).await;
    assert_eq!(one.rows, [rows[1_000].clone()]);
    assert_eq!((one.head, one.tail), (ranking.head, ranking.tail));
    let (last, _) = read(2_340, 100).await;
    assert_eq!(last.rows, rows[2_340..]);
    let (past, total) = read(2_345, 5).await;
    assert_eq!((past.rows.len(), total), (0, 2_345));
    assert!(store.remove(job.id).await.expect("removes"));
    assert_eq!(
        store.answer(job.id, window(0, 9)).await.expect("reads"),
        None
    );
}

pub async fn an_expired_lease_is_reclaimed_and_the_late_result_changes_nothing(
    store: Arc<dyn Store>,
) {
    let store = store.as_ref();
    let job = created(store, new_job(None, "{}", 1)).await;
    let lost = claim(store, job.id, 0).await.expect("a chunk");
    // Not expired yet: nothing to reap.
    let reaped = reap(store, pass(50)).await;
    assert_eq!(reaped.returned, 0);
    let reaped = reap(store, pass(101)).await;
    assert_eq!(reaped.returned, 1);
    let taken = claim(store, job.id, 200).await.expect("claimed again");
    assert_eq!((taken.seq, taken.attempts), (0, 2));
    assert!(!store.renew(lost.clone(), 999).await.expect("answers"));
    assert!(store.renew(taken.clone(), 999).await.expect("renews"));
    // Renewed: not expired at the first lease's end.
    assert_eq!(reap(store, pass(400)).await.returned, 0);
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

pub async fn a_chunk_that_fails_on_every_attempt_fails_its_job(store: Arc<dyn Store>) {
    let store = store.as_ref();
    let job = created(store, new_job(None, "{}", 1)).await;
    for attempt in 1..=2 {
        let lease = claim(store, job.id, 0).await.expect("a chunk");
        assert_eq!(lease.attempts, attempt);
        store
            .release(lease, failure("boom", 3), 0)
            .await
            .expect("releases");
    }
    // Expiry counts as an attempt too.
    claim(store, job.id, 0).await.expect("a chunk");
    let reaped = reap(store, pass(1_000)).await;
    assert_eq!(reaped.failed, 1);
    let failed = store.job(job.id).await.expect("reads").expect("a job");
    assert_eq!(failed.status, Status::Failed);
    assert_eq!(
        failed.error.as_deref(),
        Some("chunk 0 failed on each of 3 attempts: the lease expired on every attempt")
    );
    assert_eq!(claim(store, job.id, 2_000).await, None);
}

pub async fn a_release_with_the_last_attempt_s_error_fails_the_job_with_it(store: Arc<dyn Store>) {
    let store = store.as_ref();
    let job = created(store, new_job(None, "{}", 2)).await;
    let lease = claim(store, job.id, 0).await.expect("a chunk");
    store
        .release(lease, failure("the engine panicked", 1), 7)
        .await
        .expect("releases");
    let failed = store.job(job.id).await.expect("reads").expect("a job");
    assert_eq!(
        (failed.status, failed.finished_at),
        (Status::Failed, Some(7))
    );
    assert_eq!(
        failed.error.as_deref(),
        Some("chunk 0 failed on each of 1 attempts: the engine panicked")
    );
    assert_eq!(claim(store, job.id, 8).await, None, "the job ended");
}

pub async fn a_release_without_error_is_not_an_attempt(store: Arc<dyn Store>) {
    let store = store.as_ref();
    let job = created(store, new_job(None, "{}", 1)).await;
    let lease = claim(store, job.id, 0).await.expect("a chunk");
    store.release(lease, None, 0).await.expect("releases");
    let lease = claim(store, job.id, 0).await.expect("claimed again");
    assert_eq!(lease.attempts, 1);
}

pub async fn cancelling_stops_claims_while_queued_and_while_running(store: Arc<dyn Store>) {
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
        .finish(
            running.id,
            Outcome::Succeeded(Answer::Whole("x".to_owned())),
            7
        )
        .await
        .expect("answers"));
    store.release(lease, None, 7).await.expect("releases");
    assert_eq!(store.next_job(vec![]).await.expect("reads"), None);
    assert_eq!(
        store.cancel(Uuid::new_v4(), 8).await.expect("answers"),
        None
    );
}

pub async fn removing_a_running_job_deletes_it_and_a_late_lease_changes_nothing(
    store: Arc<dyn Store>,
) {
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
    store.release(lease, None, 7).await.expect("releases");
    assert!(!store
        .finish(
            running.id,
            Outcome::Succeeded(Answer::Whole("x".to_owned())),
            7
        )
        .await
        .expect("answers"));
    assert_eq!(store.next_job(vec![]).await.expect("reads"), None);
    assert_eq!(
        store
            .list(
                None,
                Window {
                    offset: 0,
                    limit: 10
                }
            )
            .await
            .expect("lists")
            .1,
        0
    );
    assert!(!store.remove(running.id).await.expect("answers"));
}

pub async fn submission_is_idempotent_by_key_and_bounded(store: Arc<dyn Store>) {
    let store = store.as_ref();
    let first = created(store, new_job(Some("k"), "{\"a\":1}", 1)).await;
    let same = store.submit(new_job(Some("k"), "{\"a\":1}", 1), 10).await;
    assert_eq!(same.expect("answers"), Submitted::Existing(first.clone()));
    let other = store.submit(new_job(Some("k"), "{\"a\":2}", 1), 10).await;
    assert_eq!(other.expect("answers"), Submitted::KeyReused);
    let request = store.request(first.id).await.expect("reads");
    assert_eq!(request.as_deref(), Some("{\"a\":1}"));
    assert_eq!(store.request(Uuid::new_v4()).await.expect("reads"), None);
    let full = store.submit(new_job(None, "{}", 1), 1).await;
    assert_eq!(full.expect("answers"), Submitted::Full { active: 1 });
    assert_eq!(store.active().await.expect("counts"), 1);
}

pub async fn a_job_of_many_chunks_stores_every_range(store: Arc<dyn Store>) {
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

pub async fn finished_jobs_are_removed_after_their_retention(store: Arc<dyn Store>) {
    let store = store.as_ref();
    let job = created(store, new_job(None, "{}", 1)).await;
    store.cancel(job.id, 10).await.expect("cancels");
    let finished_before = |purge_before| Reaping {
        purge_before,
        ..pass(20)
    };
    assert_eq!(reap(store, finished_before(10)).await.purged, 0);
    assert_eq!(reap(store, finished_before(11)).await.purged, 1);
    assert_eq!(store.job(job.id).await.expect("reads"), None);
    assert_eq!(store.results(job.id).await.expect("reads").len(), 0);
}

pub async fn finished_jobs_beyond_the_count_retained_are_removed_oldest_first(
    store: Arc<dyn Store>,
) {
    let store = store.as_ref();
    let mut finished = Vec::new();
    for at in [40, 10, 30, 20] {
        let job = created(store, new_job(None, "{}", 1)).await;
        let lease = claim(store, job.id, 0).await.expect("a chunk");
        store
            .complete(lease, 10, "r".to_owned())
            .await
            .expect("completes");
        let outcome = Outcome::Succeeded(Answer::Whole("answer".to_owned()));
        store.finish(job.id, outcome, at).await.expect("ends");
        finished.push((at, job.id));
    }
    // Unfinished jobs do not count and are never removed.
    let running = created(store, new_job(None, "{}", 2)).await;
    claim(store, running.id, 0).await.expect("a chunk");
    let queued = created(store, new_job(None, "{}", 1)).await;
    let keeping = |retained| Reaping {
        retained,
        ..pass(50)
    };
    // At the limit: nothing removed.
    assert_eq!(reap(store, keeping(4)).await.purged, 0);
    // One past it: the oldest finished job goes, with its chunks.
    assert_eq!(reap(store, keeping(3)).await.purged, 1);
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
    let (_, total) = store
        .list(
            None,
            Window {
                offset: 0,
                limit: 10,
            },
        )
        .await
        .expect("lists");
    assert_eq!(total, 5);
}

pub async fn listing_pages_newest_first_and_filters_by_status(store: Arc<dyn Store>) {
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
    let (page, total) = store
        .list(
            None,
            Window {
                offset: 1,
                limit: 1,
            },
        )
        .await
        .expect("lists");
    assert_eq!((page.len(), total), (1, 3));
    assert_eq!(page[0].id, ids[1], "the second newest");
    let (cancelled, total) = store
        .list(
            Some(Status::Cancelled),
            Window {
                offset: 0,
                limit: 10,
            },
        )
        .await
        .expect("lists");
    assert_eq!(total, 1);
    assert_eq!(cancelled[0].id, ids[1]);
}

pub async fn next_job_is_the_oldest_with_work_other_than_those_skipped(store: Arc<dyn Store>) {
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
pub async fn concurrent_claimers_lease_every_chunk_exactly_once(store: Arc<dyn Store>) {
    const CHUNKS: u64 = 60;
    let job = created(store.as_ref(), new_job(None, "{}", CHUNKS)).await;
    let claimers = (0..12).map(|i| {
        let store = Arc::clone(&store);
        tokio::spawn(async move {
            let mut mine = Vec::new();
            loop {
                let lease = store
                    .claim(
                        job.id,
                        Claim {
                            owner: format!("w{i}"),
                            now: 0,
                            until: i64::MAX / 2,
                        },
                    )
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
pub async fn concurrent_submissions_keep_the_key_and_the_bound(store: Arc<dyn Store>) {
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
