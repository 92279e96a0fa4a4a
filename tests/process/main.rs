//! The real binary as a user and an operator run it, in one test binary
//! (each test binary links the whole service): the command line (`cli.rs`,
//! `map.rs`, the spatial answers, their time series and maps in
//! `spatial.rs`, `spatial_series.rs`, `spatial_map.rs`), the server's faults
//! (`faults.rs`) and the answers' warnings (`warnings.rs`), through the shared
//! process harness (`tests/common`).

#[path = "../common/mod.rs"]
#[expect(dead_code, reason = "the faults stop the server step by step")]
mod common;

mod cli;
mod faults;
mod map;
mod spatial;
mod spatial_map;
mod spatial_series;
mod warnings;

/// `graspmap serve` on a database in `scratch`, logging to `log` there, with
/// one pool thread and synchronous limits and timeout far above any request
/// of the tests: one long request holds the only thread.
fn one_thread_unlimited(scratch: &common::Scratch, log: &str) -> common::Server {
    common::Server::start(
        &scratch.path("jobs.db"),
        scratch.path(log),
        &[
            "--threads",
            "1",
            "--max-sync-samples",
            "1000000000",
            "--max-sync-configurations",
            "10000000000",
            "--request-timeout",
            "600",
        ],
    )
}
