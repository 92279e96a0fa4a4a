//! The cases that only one backend has: what opening does with leases
//! (SQLite takes back a dead process's, PostgreSQL leaves other replicas'
//! alone), a damaged file, notifications between replicas, concurrent
//! reapers; and on both, a damaged count read back.

use std::sync::Arc;
use std::time::Duration;

use graspmap::jobs::answer::{Answer, Page, Ranking};
use graspmap::jobs::postgres::PgStore;
use graspmap::jobs::sqlite::SqliteStore;
use graspmap::jobs::store::{
    Completed, Outcome, Reaping, Signal, Status, Store, StoreError, Submitted, Window,
};
use sqlx::postgres::PgPool;
use sqlx::sqlite::{SqliteConnectOptions, SqlitePool};
use uuid::Uuid;

use super::{
    claim, created, first_schema, in_postgres_schema, new_job, on_postgres, pass, say,
    written_by_the_first_version, POSTGRES_URL,
};

mod sqlite {
    use super::*;

    #[tokio::test]
    async fn opening_the_file_again_returns_a_dead_process_s_leases() {
        let path = std::env::temp_dir().join(format!("graspmap-leases-{}.db", Uuid::new_v4()));
        let path = path.to_string_lossy().into_owned();
        let store = SqliteStore::open(&path, 2).await.expect("a store");
        let job = created(&store, new_job(None, "{}", 2)).await;
        let lease = claim(&store, job.id, 0).await.expect("a chunk");
        store.pool().close().await;
        let reopened = SqliteStore::open(&path, 2).await.expect("opens again");
        let again = claim(&reopened, job.id, 0).await.expect("a chunk");
        reopened.pool().close().await;
        for suffix in ["", "-wal", "-shm"] {
            let _ = std::fs::remove_file(format!("{path}{suffix}"));
        }
        assert_eq!(
            (again.seq, again.attempts),
            (lease.seq, 1),
            "not counted as an attempt"
        );
    }

    #[tokio::test]
    async fn a_corrupt_file_fails_at_opening() {
        let path = std::env::temp_dir().join(format!("graspmap-corrupt-{}.db", Uuid::new_v4()));
        std::fs::write(&path, vec![0x5a; 8192]).expect("writes");
        let opened = SqliteStore::open(&path.to_string_lossy(), 1).await;
        let _ = std::fs::remove_file(&path);
        assert!(opened.is_err(), "opened a corrupt file");
    }
}

mod postgres {
    use super::*;

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn opening_leaves_other_replicas_leases_alone() {
        on_postgres(
            "opening_leaves_other_replicas_leases_alone",
            |store, options| async move {
                let job = created(store.as_ref(), new_job(None, "{}", 2)).await;
                let held = claim(store.as_ref(), job.id, 0).await.expect("a chunk");
                let other = PgStore::open_with(options, 2)
                    .await
                    .expect("a second replica");
                let next = claim(&other, job.id, 0).await.expect("a chunk");
                assert_eq!((held.seq, next.seq), (0, 1), "the held chunk stayed leased");
                assert_eq!(claim(&other, job.id, 0).await, None);
                let done = store
                    .complete(held, 10, "r".to_owned())
                    .await
                    .expect("completes");
                assert_eq!(done, Completed::Accepted { remaining: 1 });
            },
        )
        .await;
    }

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn another_replica_hears_of_new_work_and_changes() {
        on_postgres(
            "another_replica_hears_of_new_work_and_changes",
            |store, options| async move {
                let other = PgStore::open_with(options, 2)
                    .await
                    .expect("a second replica");
                let mut signals = other.signals().expect("PostgreSQL announces changes");
                // The listener's first signal says it is listening.
                let first = tokio::time::timeout(Duration::from_secs(10), signals.recv()).await;
                assert_eq!(first.expect("listens").expect("a signal"), Signal::Work);
                let job = created(store.as_ref(), new_job(None, "{}", 1)).await;
                let heard = tokio::time::timeout(Duration::from_secs(10), signals.recv()).await;
                assert_eq!(heard.expect("in time").expect("a signal"), Signal::Work);
                store.cancel(job.id, 5).await.expect("cancels");
                let heard = tokio::time::timeout(Duration::from_secs(10), signals.recv()).await;
                assert_eq!(heard.expect("in time").expect("a signal"), Signal::Change);
            },
        )
        .await;
    }

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn two_replicas_reaping_at_once_return_each_lease_once() {
        on_postgres(
            "two_replicas_reaping_at_once_return_each_lease_once",
            |store, options| async move {
                let other: Arc<dyn Store> =
                    Arc::new(PgStore::open_with(options, 4).await.expect("a replica"));
                let job = created(store.as_ref(), new_job(None, "{}", 8)).await;
                while claim(store.as_ref(), job.id, 0).await.is_some() {}
                let passes: Vec<_> = [Arc::clone(&store), Arc::clone(&other), store, other]
                    .into_iter()
                    .map(|s| tokio::spawn(async move { s.reap(pass(1_000)).await.expect("reaps") }))
                    .collect();
                let mut returned = 0;
                for pass in passes {
                    returned += pass.await.expect("a reaper").returned;
                }
                assert_eq!(returned, 8);
            },
        )
        .await;
    }
}

/// A job whose `done` reads back negative (no version writes one) is a
/// store error, not a job with nothing done, and fails the store's check;
/// so does a table gone from under the store.
async fn a_negative_count_is_a_store_error<Fut>(store: &dyn Store, damage: impl Fn(String) -> Fut)
where
    Fut: std::future::Future<Output = ()>,
{
    let job = created(store, new_job(None, "{}", 1)).await;
    store.check().await.expect("a sound store passes its check");
    damage(format!("UPDATE jobs SET done = -1 WHERE id = '{}'", job.id)).await;
    let checked = store.check().await;
    assert!(
        checked.as_ref().is_err_and(StoreError::is_unusable),
        "{checked:?}"
    );
    let read = store.job(job.id).await;
    assert!(
        matches!(&read, Err(StoreError::Corrupt(detail)) if detail.contains("done -1")),
        "{read:?}"
    );
    let listed = store
        .list(
            None,
            Window {
                offset: 0,
                limit: 10,
            },
        )
        .await;
    assert!(matches!(listed, Err(StoreError::Corrupt(_))), "{listed:?}");
    damage(format!("UPDATE jobs SET done = 0 WHERE id = '{}'", job.id)).await;
    store.check().await.expect("passes again");
    // A table gone from under the store: unusable until it is back.
    damage("ALTER TABLE result_rows RENAME TO result_rows_away".to_owned()).await;
    let checked = store.check().await;
    assert!(
        checked.as_ref().is_err_and(StoreError::is_unusable),
        "{checked:?}"
    );
    damage("ALTER TABLE result_rows_away RENAME TO result_rows".to_owned()).await;
    store.check().await.expect("passes again");
}

#[tokio::test]
async fn sqlite_reports_a_negative_count_as_a_store_error() {
    let store = SqliteStore::memory().await.expect("a store");
    a_negative_count_is_a_store_error(&store, |statement| async {
        sqlx::query(sqlx::AssertSqlSafe(statement))
            .execute(store.pool())
            .await
            .expect("damages the store");
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn postgres_reports_a_negative_count_as_a_store_error() {
    on_postgres("reports_a_negative_count", |store, options| async move {
        let raw = PgStore::open_with(options, 2)
            .await
            .expect("a second store");
        a_negative_count_is_a_store_error(store.as_ref(), |statement| async {
            sqlx::query(sqlx::AssertSqlSafe(statement))
                .execute(raw.pool())
                .await
                .expect("damages the store");
        })
        .await;
    })
    .await;
}

/// With the URL the database must answer; without it, a banner (or, with
/// `CI=true`, a failure).
#[tokio::test]
async fn the_postgres_suite_ran_or_says_it_did_not() {
    match std::env::var(POSTGRES_URL) {
        Ok(url) if !url.is_empty() => {
            let store = PgStore::open(&url, 2).await.expect("connects");
            store.ping().await.expect("pings");
        }
        _ => {
            on_postgres("the_suite", |_, _| async {}).await;
            say(&format!(
                "\n{bar}\n!! The PostgreSQL store conformance tests did NOT run:\n\
                 !! set {POSTGRES_URL} to a database URL to run them.\n{bar}\n",
                bar = "!".repeat(72),
            ));
        }
    }
}

/// A store the first version of the schema wrote, opened (and so migrated)
/// by this version: its finished ranking is read back whole (to be cut when
/// served), listed, and its queued job keeps its request, its key and its
/// chunks.
async fn reads_and_runs_what_the_first_version_wrote(
    store: &dyn Store,
    (finished, queued): (Uuid, Uuid),
    answer: &str,
) {
    let job = store.job(finished).await.expect("reads").expect("kept");
    assert_eq!(
        (job.status, job.done, job.finished_at),
        (Status::Succeeded, 10, Some(1_200))
    );
    let all = Window {
        offset: 0,
        limit: 10,
    };
    let read = store.answer(finished, all).await.expect("reads");
    assert_eq!(read, Some(Page::Unsplit(answer.to_owned())));
    let (listed, total) = store.list(None, all).await.expect("lists");
    assert_eq!(total, 2);
    assert_eq!(
        listed.iter().map(|j| j.id).collect::<Vec<_>>(),
        [finished, queued]
    );
    let request = store.request(queued).await.expect("reads");
    assert_eq!(request.as_deref(), Some("{\"q\":1}"));
    let again = store
        .submit(new_job(Some("key-1"), "{\"q\":1}", 2), 10)
        .await;
    match again.expect("submits") {
        Submitted::Existing(job) => assert_eq!((job.id, job.chunk_count), (queued, 2)),
        other => panic!("the key's job was not kept: {other:?}"),
    }
    let next = store.next_job(vec![]).await.expect("reads").expect("work");
    assert_eq!(next.id, queued);
    let lease = claim(store, queued, 2_000).await.expect("a chunk");
    assert_eq!((lease.seq, lease.range), (0, 0..5));
}

/// An answer with a quote, as a candidate id may hold one.
const FIRST_ANSWER: &str =
    r#"{"arms":["A","B"],"ranking":[{"rank":1,"ids":["it's"]}],"evaluated":10}"#;

#[tokio::test]
async fn sqlite_reads_and_runs_what_the_first_version_wrote() {
    let path = std::env::temp_dir().join(format!("graspmap-first-{}.db", Uuid::new_v4()));
    let ids = (Uuid::new_v4(), Uuid::new_v4());
    let options = SqliteConnectOptions::new()
        .filename(&path)
        .create_if_missing(true);
    let pool = SqlitePool::connect_with(options).await.expect("creates");
    first_schema()
        .await
        .run(&pool)
        .await
        .expect("the first schema");
    for statement in written_by_the_first_version(ids, FIRST_ANSWER, 1_000) {
        sqlx::query(sqlx::AssertSqlSafe(statement))
            .execute(&pool)
            .await
            .expect("writes as the first version did");
    }
    pool.close().await;
    let store = SqliteStore::open(&path.to_string_lossy(), 2)
        .await
        .expect("opens and migrates");
    reads_and_runs_what_the_first_version_wrote(&store, ids, FIRST_ANSWER).await;
    store.pool().close().await;
    for suffix in ["", "-wal", "-shm"] {
        let _ = std::fs::remove_file(format!("{}{suffix}", path.to_string_lossy()));
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn postgres_reads_and_runs_what_the_first_version_wrote() {
    in_postgres_schema(
        "reads_and_runs_what_the_first_version_wrote",
        |options| async move {
            let ids = (Uuid::new_v4(), Uuid::new_v4());
            let pool = PgPool::connect_with(options.clone())
                .await
                .expect("connects");
            first_schema()
                .await
                .run(&pool)
                .await
                .expect("the first schema");
            for statement in written_by_the_first_version(ids, FIRST_ANSWER, 1_000) {
                sqlx::query(sqlx::AssertSqlSafe(statement))
                    .execute(&pool)
                    .await
                    .expect("writes as the first version did");
            }
            pool.close().await;
            let store = PgStore::open_with(options, 2)
                .await
                .expect("opens and migrates");
            reads_and_runs_what_the_first_version_wrote(&store, ids, FIRST_ANSWER).await;
        },
    )
    .await;
}

#[tokio::test]
async fn removed_and_purged_jobs_leave_no_answer_rows() {
    let store = SqliteStore::memory().await.expect("a store");
    let rows = || async {
        sqlx::query_scalar::<_, i64>("SELECT COUNT(*) FROM result_rows")
            .fetch_one(store.pool())
            .await
            .expect("counts")
    };
    let mut ids = Vec::new();
    for _ in 0..2 {
        let job = created(&store, new_job(None, "{}", 1)).await;
        let lease = claim(&store, job.id, 0).await.expect("a chunk");
        store
            .complete(lease, 10, "r".to_owned())
            .await
            .expect("completes");
        let ranking = Ranking {
            head: "{\"ranking\":[".to_owned(),
            rows: vec!["1".to_owned(), "2".to_owned(), "3".to_owned()],
            tail: "]}".to_owned(),
        };
        let outcome = Outcome::Succeeded(Answer::Ranking(ranking));
        assert!(store.finish(job.id, outcome, 10).await.expect("ends"));
        ids.push(job.id);
    }
    assert_eq!(rows().await, 6);
    assert!(store.remove(ids[0]).await.expect("removes"));
    assert_eq!(rows().await, 3);
    let purge = Reaping {
        purge_before: 11,
        ..pass(20)
    };
    assert_eq!(store.reap(purge).await.expect("reaps").purged, 1);
    assert_eq!(rows().await, 0);
}

#[tokio::test]
async fn a_sqlite_file_with_damaged_pages_fails_its_check() {
    let path = std::env::temp_dir().join(format!("graspmap-pages-{}.db", Uuid::new_v4()));
    let name = path.to_string_lossy().into_owned();
    let store = SqliteStore::open(&name, 2).await.expect("a store");
    for _ in 0..64 {
        let job = new_job(None, &format!("{{\"pad\":\"{}\"}}", "x".repeat(4_000)), 1);
        store.submit(job, 1_000).await.expect("submits");
    }
    sqlx::query("PRAGMA wal_checkpoint(TRUNCATE)")
        .execute(store.pool())
        .await
        .expect("checkpoints");
    store.check().await.expect("a sound file passes its check");
    // Pages 10 to 40 overwritten under the open store.
    let mut bytes = std::fs::read(&path).expect("reads");
    assert!(bytes.len() > 41 * 4096, "{} bytes", bytes.len());
    bytes[10 * 4096..40 * 4096].fill(0x5a);
    std::fs::write(&path, &bytes).expect("overwrites");
    let checked = store.check().await;
    store.pool().close().await;
    for suffix in ["", "-wal", "-shm"] {
        let _ = std::fs::remove_file(format!("{name}{suffix}"));
    }
    assert!(
        checked.as_ref().is_err_and(StoreError::is_unusable),
        "{checked:?}"
    );
}
