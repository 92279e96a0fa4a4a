//! The HTTP/JSON edge: wire types and their validation into the engine's
//! domain types, the answers, the shared work path, and the HTTP service.

pub mod answer;
pub mod http;
pub mod job;
pub mod scenario;
pub mod work;
