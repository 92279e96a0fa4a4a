//! The HTTP service end to end: the real router through
//! `tower::ServiceExt::oneshot`, and a few tests over a real socket; and,
//! beside the job tests, the job store's conformance suite on SQLite and
//! PostgreSQL (`store`). The real binary through the shared process harness
//! (`tests/common`).

mod actuators;
mod answers;
mod auth;
mod command_line;
#[path = "../common/mod.rs"]
#[expect(
    dead_code,
    reason = "the HTTP tests call the binary through hyper, not the blocking client"
)]
mod common;
mod edge;
mod errors;
#[path = "../service/hostile/gen.rs"]
mod hostile;
mod jobs;
mod limits;
mod map;
mod operations;
mod placement;
mod points;
mod robustness;
mod socket;
mod store;
mod support;
mod web;
