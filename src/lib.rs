//! graspmap: grasp planning with the Multiple Aspect Grasp (MAG) index, as an
//! HTTP/JSON service and a command line. The maths lives in the
//! [`graspmap_engine`] crate; this crate is its edge.
//!
//! The crate map, in reading order (each layer uses only those above it):
//! - [`service`]: wire types, validation into engine types, answers, and the
//!   work path shared by the command line, HTTP and jobs. No HTTP.
//! - [`jobs`]: heavy sweeps as durable jobs: the store, the workers, the reaper.
//! - [`map`]: the Object Grasping Map (SVG, PNG) of an evaluation or ranking.
//! - [`http`]: the HTTP service: router, handlers, middleware, problem+json,
//!   start-up and graceful shutdown.
//! - [`cli`]: the command line; nothing imports it.

pub mod cli;
pub mod http;
pub mod jobs;
pub mod map;
pub mod service;
