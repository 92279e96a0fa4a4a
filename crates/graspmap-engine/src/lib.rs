#![doc = include_str!("../README.md")]
//!
//! ## Reading order
//!
//! [`model`] (validated types), [`trajectory`] (samples and trapezoid
//! weights), [`kinematics`] (FK, Jacobian, IK), [`dynamics`] (recursive
//! Newton–Euler), [`grasp`] (grasp matrix, C), [`track`] (one arm
//! configuration along the trajectory), [`mag`] (normalisation and the
//! index), [`evaluate`] (one arm), [`cooperate`] (n arms, chunked sweeps),
//! [`pareto`] (the non-dominated configurations), [`compute`] (the bounded
//! CPU pool that runs sweeps in chunks); [`spatial`] the same for 6-DOF
//! chains.

#![warn(missing_docs)]

pub mod assignment;
pub mod compute;
pub mod cooperate;
pub mod dynamics;
pub mod evaluate;
pub mod geometry;
pub mod grasp;
pub mod kinematics;
pub mod mag;
pub mod model;
pub mod nearest;
pub mod pareto;
pub mod participation;
pub mod spatial;
pub mod track;
pub mod trajectory;

/// What the engine can refuse for a valid scenario.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum Error {
    /// The stop flag was raised between chunks.
    #[error("the sweep was cancelled")]
    Cancelled,
    /// The number of configurations does not fit in 64 bits.
    #[error("the set of configurations is too large to count")]
    TooLarge,
}

#[cfg(test)]
mod testing;
