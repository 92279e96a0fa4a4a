//! The HTTP/JSON edge: wire types and their validation into the engine's
//! domain types (more modules join as the service grows).

pub mod answer;
pub mod scenario;
pub mod work;
