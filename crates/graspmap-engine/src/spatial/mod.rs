//! Spatial serial arms (real robots described by URDF): the checked chain,
//! its kinematics, dynamics and inverse kinematics, and the 6 × 6n grasp.
//!
//! Reading order: [`inertia`] (bodies), [`chain`] (the checked, folded
//! chain), [`kinematics`] (FK, Jacobian, drift), [`dynamics`] (Newton–Euler).

pub mod chain;
pub mod dynamics;
pub mod ik;
pub mod inertia;
pub mod kinematics;
pub mod subproblems;

#[cfg(test)]
mod fixtures;
#[cfg(test)]
mod fixtures_data;
#[cfg(test)]
mod pinocchio;
#[cfg(test)]
mod pinocchio_data;
