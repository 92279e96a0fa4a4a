//! The bridge from async handlers to the CPU pool: a job runs on a pool
//! thread, never on the runtime's, and its answer comes back on a oneshot.
//!
//! At most one job per pool thread is started at a time (the gate, a fair
//! semaphore): the others wait here, in async land, holding no thread, and
//! are counted as the pool's queue. A job whose caller has gone (the client
//! disconnected, the request timed out) is told so by its stop flag, which
//! the sweep polls between chunks; a job still queued is simply never
//! started.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;

use tokio::sync::{oneshot, Semaphore};

use graspmap_engine::compute::Pool;

/// Why a job gave no answer.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum JobError {
    /// The job panicked (a broken invariant); the message is for the log.
    #[error("the job panicked: {0}")]
    Panicked(String),
    /// The job was dropped before it answered (the pool is shutting down).
    #[error("the job was lost before it answered")]
    Lost,
}

/// The CPU pool, shared by every request, and its queue.
#[derive(Debug)]
pub struct Compute {
    pool: Arc<Pool>,
    gate: Arc<Semaphore>,
    waiting: AtomicUsize,
    running: Arc<AtomicUsize>,
}

/// Counts itself in an atomic for as long as it lives.
struct Count<'a>(&'a AtomicUsize);

impl<'a> Count<'a> {
    fn enter(counter: &'a AtomicUsize) -> Self {
        counter.fetch_add(1, Ordering::Relaxed);
        Self(counter)
    }
}

impl Drop for Count<'_> {
    fn drop(&mut self) {
        self.0.fetch_sub(1, Ordering::Relaxed);
    }
}

/// Raises the job's stop flag when the handler's future is dropped.
struct StopOnDrop(Arc<AtomicBool>);

impl Drop for StopOnDrop {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Relaxed);
    }
}

impl Compute {
    /// Wraps `pool`; one job per pool thread runs at a time.
    pub fn new(pool: Pool) -> Self {
        let gate = Arc::new(Semaphore::new(pool.threads().max(1)));
        Self {
            pool: Arc::new(pool),
            gate,
            waiting: AtomicUsize::new(0),
            running: Arc::new(AtomicUsize::new(0)),
        }
    }

    /// The pool itself (the job workers sweep on it too).
    pub fn pool(&self) -> &Arc<Pool> {
        &self.pool
    }

    /// The pool's threads.
    pub fn threads(&self) -> usize {
        self.pool.threads()
    }

    /// Jobs waiting for a pool thread (the pool's queue depth).
    pub fn waiting(&self) -> usize {
        self.waiting.load(Ordering::Relaxed)
    }

    /// Jobs running on the pool.
    pub fn running(&self) -> usize {
        self.running.load(Ordering::Relaxed)
    }

    /// Runs `job` on the pool and awaits its answer. `job` gets the pool
    /// (for its parallel work) and the stop flag, raised when this future
    /// is dropped.
    pub async fn run<T, F>(&self, job: F) -> Result<T, JobError>
    where
        F: FnOnce(&Pool, &AtomicBool) -> T + Send + 'static,
        T: Send + 'static,
    {
        let permit = {
            let _queued = Count::enter(&self.waiting);
            // The gate is never closed, so acquiring fails only in theory.
            self.gate
                .clone()
                .acquire_owned()
                .await
                .map_err(|_| JobError::Lost)?
        };
        let stop = Arc::new(AtomicBool::new(false));
        let _cancel = StopOnDrop(Arc::clone(&stop));
        let (tx, rx) = oneshot::channel();
        let pool = Arc::clone(&self.pool);
        let running = Arc::clone(&self.running);
        self.pool.spawn(move || {
            let _permit = permit;
            if stop.load(Ordering::Relaxed) {
                return;
            }
            let answer = {
                // Counted as running until the answer is ready, not sent.
                let _running = Count::enter(&running);
                catch_unwind(AssertUnwindSafe(|| job(&pool, &stop)))
            };
            let answer = answer.map_err(|panic| {
                let message = panic
                    .downcast_ref::<&str>()
                    .map(|s| (*s).to_owned())
                    .or_else(|| panic.downcast_ref::<String>().cloned())
                    .unwrap_or_else(|| "a non-string panic".to_owned());
                JobError::Panicked(message)
            });
            // The receiver is gone when the caller left; nothing to tell.
            let _ = tx.send(answer);
        });
        rx.await.unwrap_or(Err(JobError::Lost))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn compute(threads: usize) -> Arc<Compute> {
        Arc::new(Compute::new(Pool::new(threads).expect("a test pool")))
    }

    #[tokio::test]
    async fn a_job_runs_on_a_pool_thread_and_answers() {
        let compute = compute(1);
        let name = compute
            .run(|_, _| std::thread::current().name().map(str::to_owned))
            .await;
        assert_eq!(name, Ok(Some("graspmap-cpu-0".to_owned())));
        assert_eq!((compute.waiting(), compute.running()), (0, 0));
    }

    #[tokio::test]
    async fn a_panicking_job_is_an_error_and_the_pool_lives_on() {
        let compute = compute(1);
        let answer: Result<(), _> = compute.run(|_, _| panic!("broken invariant")).await;
        assert_eq!(
            answer,
            Err(JobError::Panicked("broken invariant".to_owned()))
        );
        assert_eq!(compute.run(|_, _| 7).await, Ok(7));
    }

    #[tokio::test]
    async fn dropping_the_caller_raises_the_jobs_stop_flag() {
        let compute = compute(1);
        let (started_tx, started_rx) = oneshot::channel();
        let (saw_tx, saw_rx) = oneshot::channel();
        let caller = {
            let compute = Arc::clone(&compute);
            tokio::spawn(async move {
                compute
                    .run(move |_, stop| {
                        let _ = started_tx.send(());
                        while !stop.load(Ordering::Relaxed) {
                            std::thread::yield_now();
                        }
                        let _ = saw_tx.send(true);
                    })
                    .await
            })
        };
        started_rx.await.expect("the job started");
        caller.abort();
        assert_eq!(saw_rx.await, Ok(true));
    }
}
