//! Spatial scenarios' answers (`answer.rs`) and the work path that makes
//! them (`work.rs`), shared by the command line, HTTP and jobs. The
//! scenario itself is read and checked in [`super::scenario::spatial`].

pub mod answer;
pub mod work;
