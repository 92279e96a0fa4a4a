//! URDF in the service layer: the robot description of a spatial arm, read
//! and checked here, handed to the engine as its checked
//! [`Chain`](graspmap_engine::spatial::chain::Chain). The engine knows
//! nothing of XML.
//!
//! Reading order: `read.rs` (text to links and joints, each with its line,
//! URDF's defaults), `tree.rs` (one tree of links: names, parents, the
//! root), `arm.rs` (the chain from `base_link` to `tip_link`, locked and
//! held joints, the bodies that ride on the chain, and the engine's chain).
//!
//! Every problem is reported, each with the line of the element it is
//! about. The work is bounded before it is done: the text by
//! [`UrdfLimits::max_bytes`] (checked by the caller, before parsing), the
//! links and joints by [`UrdfLimits::max_links`] (counted before they are
//! read), and every walk over the tree is linear in its size.

mod arm;
mod read;
mod tree;

#[cfg(test)]
mod tests;

pub use arm::{ArmField, ArmProblem, ArmRequest, UrdfArm};
pub use tree::Urdf;

/// The documented bounds on one URDF document.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct UrdfLimits {
    /// At most this many bytes of URDF text per manipulator.
    pub max_bytes: usize,
    /// At most this many `<link>` elements, and as many `<joint>` elements.
    pub max_links: usize,
}

impl UrdfLimits {
    /// The defaults: 1 MiB (the largest URDF of example-robot-data, a
    /// two-armed mobile robot, is 206 KiB) and 1,000 links (it has 94).
    pub const DEFAULT: Self = Self {
        max_bytes: 1024 * 1024,
        max_links: 1_000,
    };
}

impl Default for UrdfLimits {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// One problem in a URDF document: the line of the element it is about
/// (1-based) and what is wrong.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Problem {
    /// The line, from 1.
    pub line: u32,
    /// What is wrong, naming the link or joint.
    pub detail: String,
}

impl Problem {
    fn new(line: u32, detail: String) -> Self {
        Self { line, detail }
    }
}

impl std::fmt::Display for Problem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "line {}: {}", self.line, self.detail)
    }
}
