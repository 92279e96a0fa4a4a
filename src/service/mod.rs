//! The service layer: wire types and their validation into the engine's
//! domain types, the answers, and the work path shared by the command line,
//! the HTTP service and the job workers. It knows nothing of HTTP.

pub mod answer;
pub mod job;
pub mod scenario;
pub mod spatial;
pub mod urdf;
pub mod work;
