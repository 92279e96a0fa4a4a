//! The service layer in process, without HTTP, in one test binary (each
//! test binary links the whole service): the paper's example end to end
//! (`paper.rs`), numerical edge cases (`edges.rs`), hostile input
//! (`hostile/`), the URDF reader on real arms (`urdf.rs`) and which fields
//! belong to the planar and the spatial form (`forms.rs`).

mod edges;
mod forms;
mod hostile;
mod paper;
mod urdf;

/// The engine's test fixtures (real arms typed from example-robot-data),
/// for `urdf.rs`; at the crate's root, where their own paths point.
#[path = "../../crates/graspmap-engine/src/spatial"]
#[expect(dead_code, reason = "the test reads a few of the shared fixtures")]
mod spatial {
    pub use graspmap_engine::spatial::{chain, inertia};
    pub mod fixtures;
    pub mod fixtures_data;
}
