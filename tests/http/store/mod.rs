//! The job store's conformance suite, beside the job tests: every case of
//! [`cases`] runs on a fresh in-memory SQLite database, and on PostgreSQL
//! when `GRASPMAP_TEST_POSTGRES_URL` names a database (each case in a schema
//! of its own, dropped afterwards). Without the URL a PostgreSQL case fails
//! when `CI=true`; elsewhere it passes without running and says so on the
//! terminal (written past the test harness's capture). Backend-specific
//! cases are in [`backends`].

mod backends;
mod cases;

use std::str::FromStr;
use std::sync::Arc;

use graspmap::jobs::postgres::PgStore;
use graspmap::jobs::store::{
    Claim, Failure, JobRecord, Kind, Lease, NewJob, Reaped, Reaping, Store, Submitted,
};
use sqlx::postgres::PgConnectOptions;
use uuid::Uuid;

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
        .claim(
            job,
            Claim {
                owner: "w".to_owned(),
                now,
                until: now + 100,
            },
        )
        .await
        .expect("claims")
}

/// A reaper's pass at `now`: 3 attempts, nothing too old, 100 jobs kept.
pub fn pass(now: i64) -> Reaping {
    Reaping {
        now,
        max_attempts: 3,
        purge_before: 0,
        retained: 100,
    }
}

/// What `store` reaped in `pass`.
pub async fn reap(store: &dyn Store, pass: Reaping) -> Reaped {
    store.reap(pass).await.expect("reaps")
}

/// A release's failure: `error`, the job failing after `max_attempts`.
pub fn failure(error: &str, max_attempts: u64) -> Option<Failure> {
    Some(Failure {
        error: error.to_owned(),
        max_attempts,
    })
}

/// The test database's options; `None` (saying so) where the PostgreSQL
/// cases may be skipped, a failure where they must run (`CI=true`).
fn postgres_options(case: &str) -> Option<PgConnectOptions> {
    match std::env::var(POSTGRES_URL) {
        Ok(url) if !url.is_empty() => {
            Some(PgConnectOptions::from_str(&url).expect("a PostgreSQL URL"))
        }
        _ if std::env::var("CI").is_ok_and(|ci| ci == "true") => {
            panic!("postgres::{case}: {POSTGRES_URL} is not set, and CI=true requires this case to run")
        }
        _ => {
            say(&format!(
                "postgres::{case}: NOT RUN ({POSTGRES_URL} is not set)"
            ));
            None
        }
    }
}

/// Writes to the terminal past the test harness's capture.
fn say(text: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr().lock(), "{text}");
}

/// Runs `statement` on the test database itself (outside any test schema).
async fn admin(options: &PgConnectOptions, statement: String) -> sqlx::Result<()> {
    let mut admin = sqlx::ConnectOptions::connect(options).await?;
    sqlx::query(sqlx::AssertSqlSafe(statement))
        .execute(&mut admin)
        .await?;
    Ok(())
}

/// Runs `case` on a store in a fresh schema of its own (dropped afterwards,
/// also when the case fails), with the options that reach that schema; or
/// says that it did not run.
pub async fn on_postgres<F, Fut>(name: &str, case: F)
where
    F: FnOnce(Arc<dyn Store>, PgConnectOptions) -> Fut + Send + 'static,
    Fut: std::future::Future<Output = ()> + Send + 'static,
{
    in_postgres_schema(name, |scoped| async move {
        let store = PgStore::open_with(scoped.clone(), 16)
            .await
            .expect("opens the store");
        case(Arc::new(store), scoped).await;
    })
    .await;
}

/// Runs `case` with the options that reach a fresh, empty schema of its
/// own (dropped afterwards, also when the case fails); or says that it did
/// not run.
pub async fn in_postgres_schema<F, Fut>(name: &str, case: F)
where
    F: FnOnce(PgConnectOptions) -> Fut,
    Fut: std::future::Future<Output = ()> + Send + 'static,
{
    let Some(options) = postgres_options(name) else {
        return;
    };
    let schema = format!("graspmap_test_{}", Uuid::new_v4().simple());
    admin(&options, format!("CREATE SCHEMA {schema}"))
        .await
        .expect("connects to the test database and creates a schema");
    let scoped = options.clone().options([("search_path", schema.as_str())]);
    let ran = tokio::spawn(case(scoped)).await;
    let dropped = admin(&options, format!("DROP SCHEMA IF EXISTS {schema} CASCADE")).await;
    if let Err(failure) = ran {
        std::panic::resume_unwind(failure.into_panic());
    }
    dropped.expect("drops the test schema");
}

/// The schema's first migration, as the first version shipped it.
const FIRST_MIGRATION: &str = "20260101000000_jobs.sql";

/// The migrations as the first version shipped them: the first one only.
pub async fn first_schema() -> sqlx::migrate::Migrator {
    let dir = std::env::temp_dir().join(format!("graspmap-first-schema-{}", Uuid::new_v4()));
    std::fs::create_dir_all(&dir).expect("a scratch directory");
    let shipped = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("migrations");
    std::fs::copy(shipped.join(FIRST_MIGRATION), dir.join(FIRST_MIGRATION)).expect("copies");
    let migrator = sqlx::migrate::Migrator::new(dir.as_path())
        .await
        .expect("reads the migration");
    let _ = std::fs::remove_dir_all(&dir);
    migrator
}

/// What the first version's store held for a succeeded pairs job `id`
/// created at `at` (ms) with its `answer` whole, and for a queued job
/// `queued` of two chunks with an idempotency key, created 100 ms before:
/// its statements (the first version's columns).
pub fn written_by_the_first_version(
    (id, queued): (Uuid, Uuid),
    answer: &str,
    at: i64,
) -> Vec<String> {
    let (before, started, finished) = (at - 100, at + 100, at + 200);
    let quoted = answer.replace('\'', "''");
    vec![
        format!(
            "INSERT INTO jobs (id, kind, request, idempotency_key, status, total, done, \
             chunk_count, result, created_at, started_at, finished_at) VALUES ('{id}', \
             'pairs', '{{}}', NULL, 'succeeded', 10, 10, 1, '{quoted}', {at}, {started}, {finished})"
        ),
        format!(
            "INSERT INTO chunks (job_id, seq, range_start, range_end, status, attempts, \
             evaluated, result) VALUES ('{id}', 0, 0, 5, 'done', 1, 10, 'r')"
        ),
        format!(
            "INSERT INTO jobs (id, kind, request, idempotency_key, status, total, done, \
             chunk_count, created_at) VALUES ('{queued}', 'pairs', '{{\"q\":1}}', 'key-1', \
             'queued', 20, 0, 2, {before})"
        ),
        format!(
            "INSERT INTO chunks (job_id, seq, range_start, range_end, status) VALUES \
             ('{queued}', 0, 0, 5, 'pending'), ('{queued}', 1, 5, 10, 'pending')"
        ),
    ]
}

/// One test per case and backend: `sqlite::case` and `postgres::case`.
macro_rules! suite {
    ($($case:ident),* $(,)?) => {
        mod sqlite {
            $(
                #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
                async fn $case() {
                    let store = graspmap::jobs::sqlite::SqliteStore::memory()
                        .await
                        .expect("a store");
                    super::cases::$case(std::sync::Arc::new(store)).await;
                }
            )*
        }
        mod postgres {
            $(
                #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
                async fn $case() {
                    super::on_postgres(stringify!($case), |store, _| super::cases::$case(store))
                        .await;
                }
            )*
        }
    };
}

suite!(
    chunks_are_claimed_in_order_completed_once_and_the_job_ends,
    a_ranking_answer_is_read_a_window_of_rows_at_a_time,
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
