//! Spatial serial arms (real robots described by URDF): the checked chain,
//! its kinematics, dynamics and inverse kinematics, and the 6 × 6n grasp.
//!
//! Reading order: [`inertia`] (bodies), [`chain`] (the checked, folded
//! chain), [`kinematics`] (FK, Jacobian, drift), [`dynamics`] (Newton–Euler),
//! [`subproblems`] and [`ik`] (every solution at t0), [`motion`] (the object's
//! six-axis trajectory and the contacts' motion), [`track`] (one arm
//! configuration along the task), [`grasp`] (the 6 × 6n grasp matrix),
//! [`plan`] (every arm configuration of a set, before normalisation),
//! [`set`] (the set of configurations, its normalisation and the index),
//! [`evaluate`] (one arm), [`sweep`] (n cooperating arms, in chunks).

pub mod chain;
pub mod dynamics;
pub mod evaluate;
pub mod grasp;
pub mod ik;
pub mod inertia;
pub mod kinematics;
pub mod motion;
pub mod plan;
pub mod set;
pub mod subproblems;
pub mod sweep;
pub mod track;

#[cfg(test)]
mod fixtures;
#[cfg(test)]
mod fixtures_data;
#[cfg(test)]
mod pinocchio;
#[cfg(test)]
mod pinocchio_data;
#[cfg(test)]
mod pinocchio_tracking;
#[cfg(test)]
mod pinocchio_tracking_data;
