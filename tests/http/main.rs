//! The HTTP service end to end: the real router through
//! `tower::ServiceExt::oneshot`, and a few tests over a real socket; and,
//! beside the job tests, the job store's conformance suite on SQLite and
//! PostgreSQL (`store`).

mod answers;
mod auth;
mod edge;
mod errors;
#[path = "../hostile/gen.rs"]
mod hostile;
mod jobs;
mod limits;
mod map;
mod operations;
mod placement;
mod robustness;
mod socket;
mod store;
mod support;
mod web;
