//! The cases that only one backend has: what opening does with leases
//! (SQLite takes back a dead process's, PostgreSQL leaves other replicas'
//! alone), a damaged file, notifications between replicas, concurrent
//! reapers; and on both, a damaged count read back.

use std::sync::Arc;
use std::time::Duration;

use graspmap::jobs::postgres::PgStore;
use graspmap::jobs::sqlite::SqliteStore;
use graspmap::jobs::store::{Completed, Signal, Store, StoreError, Window};

use super::{claim, created, new_job, on_postgres, pass, say, POSTGRES_URL};

mod sqlite {
    use super::*;

    #[tokio::test]
    async fn opening_the_file_again_returns_a_dead_process_s_leases() {
        let path =
            std::env::temp_dir().join(format!("graspmap-leases-{}.db", uuid::Uuid::new_v4()));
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
        let path =
            std::env::temp_dir().join(format!("graspmap-corrupt-{}.db", uuid::Uuid::new_v4()));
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
/// store error, not a job with nothing done.
async fn a_negative_count_is_a_store_error<Fut>(
    store: &dyn Store,
    damage: impl FnOnce(String) -> Fut,
) where
    Fut: std::future::Future<Output = ()>,
{
    let job = created(store, new_job(None, "{}", 1)).await;
    damage(format!("UPDATE jobs SET done = -1 WHERE id = '{}'", job.id)).await;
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
}

#[tokio::test]
async fn sqlite_reports_a_negative_count_as_a_store_error() {
    let store = SqliteStore::memory().await.expect("a store");
    a_negative_count_is_a_store_error(&store, |statement| async {
        sqlx::query(sqlx::AssertSqlSafe(statement))
            .execute(store.pool())
            .await
            .expect("damages the row");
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
                .expect("damages the row");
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
