//! The examples' rate loop: a job run from two callers for a few seconds.

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// The seconds an example runs for: its first argument, 3 by default.
pub fn seconds() -> f64 {
    std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(3.0)
}

/// Runs `job` from two callers (keeping a pool of both cores busy) until
/// `seconds` have passed; the runs per second.
pub fn rate(seconds: f64, job: &(dyn Fn() + Sync)) -> f64 {
    let done = AtomicU64::new(0);
    let start = Instant::now();
    let until = start + Duration::from_secs_f64(seconds);
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| {
                while Instant::now() < until {
                    job();
                    done.fetch_add(1, Ordering::Relaxed);
                }
            });
        }
    });
    done.load(Ordering::Relaxed) as f64 / start.elapsed().as_secs_f64()
}
