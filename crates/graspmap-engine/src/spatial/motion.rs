//! The object's motion in space: a six-axis trajectory (CoM position and
//! roll, pitch, yaw), its samples, and each contact's pose, twist and
//! acceleration.
//!
//! Frames and units: `world_from_object` has the rotation
//! `R = Rz(yaw) Ry(pitch) Rx(roll)`; with `eta = (roll, pitch, yaw)` the
//! object's angular velocity in the world is `omega = E(eta) etadot`, `E`'s
//! columns `(cos y cos p, sin y cos p, −sin p)`, `(−sin y, cos y, 0)`,
//! `(0, 0, 1)`, and its angular acceleration `alpha = E etaddot + Ė etadot`.
//! Metres, radians, seconds.

use nalgebra::{IsometryMatrix3, Matrix3, Rotation3, Translation3, Vector3, Vector6};

use crate::model::Axis;
use crate::trajectory::axis_state;

/// The object's trajectory: `x, y, z` (m) and `roll, pitch, yaw` (rad).
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Start time, s.
    pub t0: f64,
    /// End time, s (> t0).
    pub tf: f64,
    /// Number of uniform samples N (>= 2).
    pub samples: usize,
    /// `x, y, z, roll, pitch, yaw`.
    pub axes: [Axis; 6],
}

/// The object's state at one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time, s.
    pub t: f64,
    /// The object frame in the world.
    pub world_from_object: IsometryMatrix3<f64>,
    /// The CoM's velocity, m/s (world).
    pub velocity: Vector3<f64>,
    /// The CoM's acceleration, m/s² (world).
    pub acceleration: Vector3<f64>,
    /// Angular velocity, rad/s (world).
    pub omega: Vector3<f64>,
    /// Angular acceleration, rad/s² (world).
    pub alpha: Vector3<f64>,
    /// `(roll, pitch, yaw)`, rad.
    pub eta: Vector3<f64>,
}

/// `E(eta)` with `omega = E(eta) etadot`.
pub fn euler_rates(eta: &Vector3<f64>) -> Matrix3<f64> {
    let (sp, cp) = eta.y.sin_cos();
    let (sy, cy) = eta.z.sin_cos();
    Matrix3::new(cy * cp, -sy, 0.0, sy * cp, cy, 0.0, -sp, 0.0, 1.0)
}

impl Trajectory {
    /// `t_k = t0 + k (tf − t0)/(N − 1)`, landing exactly on `tf`.
    pub fn time(&self, k: usize) -> f64 {
        let n = self.samples - 1;
        if k == n {
            self.tf
        } else {
            self.t0 + (k as f64) * (self.tf - self.t0) / (n as f64)
        }
    }

    /// The trapezoid weights of the samples (summing to one).
    pub fn trapezoid_weights(&self) -> Vec<f64> {
        let intervals = (self.samples - 1) as f64;
        (0..self.samples)
            .map(|k| {
                if k == 0 || k == self.samples - 1 {
                    0.5 / intervals
                } else {
                    1.0 / intervals
                }
            })
            .collect()
    }

    /// The object's state at time `t`.
    pub fn state_at(&self, t: f64) -> Sample {
        let span = self.tf - self.t0;
        let s = self
            .axes
            .each_ref()
            .map(|a| axis_state(a, t - self.t0, span));
        let eta = Vector3::new(s[3].pos, s[4].pos, s[5].pos);
        let etadot = Vector3::new(s[3].vel, s[4].vel, s[5].vel);
        let etaddot = Vector3::new(s[3].acc, s[4].acc, s[5].acc);
        let e = euler_rates(&eta);
        let (sp, cp) = eta.y.sin_cos();
        let (sy, cy) = eta.z.sin_cos();
        let (pd, yd) = (etadot.y, etadot.z);
        // Ė etadot: the first column's derivative times roll rate, the second's times pitch rate.
        let d_first = Vector3::new(
            -sy * cp * yd - cy * sp * pd,
            cy * cp * yd - sy * sp * pd,
            -cp * pd,
        );
        let d_second = Vector3::new(-cy * yd, -sy * yd, 0.0);
        let alpha = e * etaddot + d_first * etadot.x + d_second * pd;
        Sample {
            t,
            world_from_object: IsometryMatrix3::from_parts(
                Translation3::new(s[0].pos, s[1].pos, s[2].pos),
                Rotation3::from_euler_angles(eta.x, eta.y, eta.z),
            ),
            velocity: Vector3::new(s[0].vel, s[1].vel, s[2].vel),
            acceleration: Vector3::new(s[0].acc, s[1].acc, s[2].acc),
            omega: e * etadot,
            alpha,
            eta,
        }
    }

    /// Every sample, in time order.
    pub fn all_samples(&self) -> Vec<Sample> {
        (0..self.samples)
            .map(|k| self.state_at(self.time(k)))
            .collect()
    }
}

/// A contact frame's motion at one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactMotion {
    /// The tool target `world_from_object · object_from_contact`.
    pub target: IsometryMatrix3<f64>,
    /// `(v + omega × r, omega)`: m/s, rad/s.
    pub twist: Vector6<f64>,
    /// `(a + alpha × r + omega × (omega × r), alpha)`: m/s², rad/s².
    pub acceleration: Vector6<f64>,
}

impl Sample {
    /// The motion of the contact `object_from_contact`, with `r = R p`.
    pub fn contact(&self, object_from_contact: &IsometryMatrix3<f64>) -> ContactMotion {
        let r = self.world_from_object.rotation * object_from_contact.translation.vector;
        let (w, dw) = (self.omega, self.alpha);
        let mut twist = Vector6::zeros();
        twist
            .fixed_rows_mut::<3>(0)
            .copy_from(&(self.velocity + w.cross(&r)));
        twist.fixed_rows_mut::<3>(3).copy_from(&w);
        let mut acc = Vector6::zeros();
        acc.fixed_rows_mut::<3>(0)
            .copy_from(&(self.acceleration + dw.cross(&r) + w.cross(&w.cross(&r))));
        acc.fixed_rows_mut::<3>(3).copy_from(&dw);
        ContactMotion {
            target: self.world_from_object * object_from_contact,
            twist,
            acceleration: acc,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spatial::kinematics::log3;

    fn moving() -> Trajectory {
        Trajectory {
            t0: 0.5,
            tf: 2.5,
            samples: 11,
            axes: [
                Axis::RestToRest { from: 0.1, to: 0.4 },
                Axis::Quintic([0.2, 0.1, -0.05, 0.01, 0.0, 0.0]),
                Axis::Constant(0.3),
                Axis::Quintic([0.3, 0.4, -0.2, 0.05, 0.0, 0.0]),
                Axis::Quintic([-0.2, 0.5, 0.1, -0.08, 0.0, 0.0]),
                Axis::RestToRest { from: 0.0, to: 1.2 },
            ],
        }
    }

    #[test]
    fn the_contact_twist_and_acceleration_are_the_derivatives_of_its_pose() {
        let traj = moving();
        let contact = IsometryMatrix3::from_parts(
            Translation3::new(0.12, -0.05, 0.08),
            Rotation3::from_euler_angles(0.3, -0.2, 0.9),
        );
        let h = 1e-5;
        for t in [0.7, 1.3, 2.1] {
            let at = |t: f64| traj.state_at(t).contact(&contact);
            let (p, m, c) = (at(t + h), at(t - h), at(t));
            // Linear: central differences of the position; angular: of the rotation.
            let v = (p.target.translation.vector - m.target.translation.vector) / (2.0 * h);
            let w = log3(&(p.target.rotation * m.target.rotation.inverse())) / (2.0 * h);
            assert!((v - c.twist.fixed_rows::<3>(0)).norm() < 1e-8, "v at {t}");
            assert!(
                (w - c.twist.fixed_rows::<3>(3)).norm() < 1e-8,
                "omega at {t}"
            );
            let a = (p.twist - m.twist) / (2.0 * h);
            assert!(
                (a - c.acceleration).norm() < 1e-7,
                "acceleration at {t}: {a} vs {}",
                c.acceleration
            );
        }
    }

    #[test]
    fn omega_in_the_object_frame_is_the_papers_s_obj_times_the_euler_rates() {
        // Rᵀ omega = S_obj etadot, eq. (2).
        let s = moving().state_at(1.1);
        let (sr, cr) = s.eta.x.sin_cos();
        let (sp, cp) = s.eta.y.sin_cos();
        let s_obj = Matrix3::new(1.0, 0.0, -sp, 0.0, cr, cp * sr, 0.0, -sr, cp * cr);
        let e = euler_rates(&s.eta);
        let r = s.world_from_object.rotation.matrix();
        assert!((r.transpose() * e - s_obj).abs().max() < 1e-15);
    }
}
