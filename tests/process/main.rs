//! The real binary as a user and an operator run it, in one test binary
//! (each test binary links the whole service): the command line (`cli.rs`,
//! `map.rs`), the server's faults (`faults.rs`) and the answers' warnings
//! (`warnings.rs`), through the shared process harness (`tests/common`).

#[path = "../common/mod.rs"]
#[expect(dead_code, reason = "the faults stop the server step by step")]
mod common;

mod cli;
mod faults;
mod map;
mod spatial;
mod warnings;
