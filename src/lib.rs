//! graspmap: grasp planning with the Multiple Aspect Grasp (MAG) index.
//!
//! The crate map, in reading order:
//! - [`engine`]: the pure maths of SPEC §1–§3 (no I/O, no async, no clock).
//! - [`compute`]: the bounded CPU pool that runs the engine's sweeps in parallel.
//! - [`api`]: the HTTP/JSON edge: wire types, validation, handlers, errors.
//! - [`jobs`]: heavy sweeps as durable jobs: the store, the workers, the reaper.
//! - [`map`]: the Object Grasping Map (SVG, PNG) of an evaluation or ranking.
//! - [`server`]: start-up of the HTTP service: bind, serve, shut down gracefully.
//! - [`cli`]: the command line.

pub mod api;
pub mod cli;
pub mod compute;
pub mod engine;
pub mod jobs;
pub mod map;
pub mod server;
