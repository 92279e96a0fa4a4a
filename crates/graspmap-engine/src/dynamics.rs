//! Rigid-body dynamics of a planar serial arm (docs/model.md §2, eq. 6): recursive
//! Newton–Euler inverse dynamics for any number of revolute links, the mass
//! matrix and bias from it, and the augmented last link that carries the
//! arm's share of the object.
//!
//! Frames and units: each link's frame has its origin at the link's own joint
//! and its x axis along the link towards the next joint; a body's CoM is given
//! in that frame, m. Forces N, torques N·m, joint angles rad (relative), rates
//! rad/s, accelerations rad/s², gravity m/s² in the world frame.

use nalgebra::{DMatrix, DVector, Vector2};

use super::model::{Arm, Link};

/// The most links an arm may have here: a bound for the stack buffers of the
/// recursion (graspmap's arms have three).
pub const MAX_LINKS: usize = 8;

/// The inertial parameters of one link as a rigid body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body {
    /// Joint-to-joint length along the link's x axis, m.
    pub length: f64,
    /// Mass, kg.
    pub mass: f64,
    /// CoM in the link frame, m (off the axis for an augmented link).
    pub com_in_link: Vector2<f64>,
    /// Moment of inertia about the CoM, kg·m².
    pub inertia: f64,
}

impl Body {
    /// A link's own body: CoM on the link axis at `link.com`.
    pub fn from_link(link: &Link) -> Self {
        Self {
            length: link.length,
            mass: link.mass,
            com_in_link: Vector2::new(link.com, 0.0),
            inertia: link.inertia,
        }
    }

    /// This body and a point mass-with-inertia welded to it as one rigid
    /// body (the parallel-axis theorem about the combined CoM).
    pub fn with_payload(&self, mass: f64, inertia: f64, com_in_link: Vector2<f64>) -> Self {
        let total = self.mass + mass;
        let com = (self.com_in_link * self.mass + com_in_link * mass) / total;
        let inertia = self.inertia
            + self.mass * (self.com_in_link - com).norm_squared()
            + inertia
            + mass * (com_in_link - com).norm_squared();
        Self {
            length: self.length,
            mass: total,
            com_in_link: com,
            inertia,
        }
    }
}

/// The arm's bodies with the object's share attached to the last link (the
/// augmented mass matrix `M*` of eq. 6, docs/model.md §2): mass `share_mass` and
/// inertia `share_izz` about the object's CoM, which lies at
/// `-R(-grasp_angle) p` from the contact in the EE (last link) frame.
pub fn augmented_bodies(
    arm: &Arm,
    share_mass: f64,
    share_izz: f64,
    p_contact_obj: Vector2<f64>,
) -> Vec<Body> {
    let mut bodies: Vec<Body> = arm.links.iter().map(Body::from_link).collect();
    let last = bodies.len() - 1;
    let (s, c) = arm.grasp_angle.sin_cos();
    // R(-phi) p
    let p_in_ee = Vector2::new(
        c * p_contact_obj.x + s * p_contact_obj.y,
        -s * p_contact_obj.x + c * p_contact_obj.y,
    );
    let object_com_in_link = Vector2::new(bodies[last].length, 0.0) - p_in_ee;
    bodies[last] = bodies[last].with_payload(share_mass, share_izz, object_com_in_link);
    bodies
}

fn cross(a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    a.x * b.y - a.y * b.x
}

/// `w × r` for an angular quantity `w` normal to the plane.
fn perp(w: f64, r: Vector2<f64>) -> Vector2<f64> {
    Vector2::new(-w * r.y, w * r.x)
}

/// Joint torques `tau = M(q) qdd + C(q, qd) + g(q)` by the recursive
/// Newton–Euler algorithm; gravity enters as an upward acceleration of the
/// base. Writes `bodies.len()` torques into `tau`.
pub fn inverse_dynamics(
    bodies: &[Body],
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    gravity: Vector2<f64>,
    tau: &mut [f64],
) {
    let n = bodies.len();
    assert!(n <= MAX_LINKS, "at most {MAX_LINKS} links");
    let zero = Vector2::zeros();
    let mut com_offset = [zero; MAX_LINKS]; // joint -> CoM, world axes
    let mut to_next = [zero; MAX_LINKS]; // joint -> next joint, world axes
    let mut com_acc = [zero; MAX_LINKS];
    let mut ang_acc = [0.0; MAX_LINKS];
    let (mut phi, mut w, mut dw) = (0.0, 0.0, 0.0);
    let mut joint_acc = -gravity;
    for i in 0..n {
        phi += q[i];
        w += qd[i];
        dw += qdd[i];
        let (s, c) = phi.sin_cos();
        let b = &bodies[i];
        let rc = Vector2::new(
            c * b.com_in_link.x - s * b.com_in_link.y,
            s * b.com_in_link.x + c * b.com_in_link.y,
        );
        let l = Vector2::new(c, s) * b.length;
        com_acc[i] = joint_acc + perp(dw, rc) - rc * (w * w);
        joint_acc += perp(dw, l) - l * (w * w);
        com_offset[i] = rc;
        to_next[i] = l;
        ang_acc[i] = dw;
    }
    let mut force = zero; // exerted by link i on link i+1
    let mut moment = 0.0; // about joint i+1
    for i in (0..n).rev() {
        let b = &bodies[i];
        let inertial = com_acc[i] * b.mass;
        moment +=
            b.inertia * ang_acc[i] + cross(com_offset[i], inertial) + cross(to_next[i], force);
        force += inertial;
        tau[i] = moment;
    }
}

/// The joint-space mass matrix `M(q)`, column `j` being the torques for a
/// unit acceleration of joint `j` at rest without gravity.
pub fn mass_matrix(bodies: &[Body], q: &[f64]) -> DMatrix<f64> {
    let n = bodies.len();
    let mut m = DMatrix::zeros(n, n);
    let zero = vec![0.0; n];
    let mut tau = vec![0.0; n];
    for j in 0..n {
        let mut e = vec![0.0; n];
        e[j] = 1.0;
        inverse_dynamics(bodies, q, &zero, &e, Vector2::zeros(), &mut tau);
        m.set_column(j, &DVector::from_column_slice(&tau));
    }
    m
}

/// The bias `C(q, qd) + g(q)`: torques at zero joint acceleration.
pub fn bias(bodies: &[Body], q: &[f64], qd: &[f64], gravity: Vector2<f64>) -> DVector<f64> {
    let n = bodies.len();
    let mut tau = vec![0.0; n];
    inverse_dynamics(bodies, q, qd, &vec![0.0; n], gravity, &mut tau);
    DVector::from_vec(tau)
}

/// Kinetic plus potential energy, J (potential zero at the base height),
/// written directly from the bodies' velocities: the independent reference
/// for `qd . tau = dE/dt`.
pub fn energy(bodies: &[Body], q: &[f64], qd: &[f64], gravity: Vector2<f64>) -> f64 {
    let (mut phi, mut w) = (0.0, 0.0);
    let (mut joint_pos, mut joint_vel) = (Vector2::zeros(), Vector2::zeros());
    let mut e = 0.0;
    for (i, b) in bodies.iter().enumerate() {
        phi += q[i];
        w += qd[i];
        let (s, c) = phi.sin_cos();
        let rc = Vector2::new(
            c * b.com_in_link.x - s * b.com_in_link.y,
            s * b.com_in_link.x + c * b.com_in_link.y,
        );
        let vc = joint_vel + perp(w, rc);
        e += 0.5 * b.mass * vc.norm_squared() + 0.5 * b.inertia * w * w
            - b.mass * gravity.dot(&(joint_pos + rc));
        let l = Vector2::new(c, s) * b.length;
        joint_vel += perp(w, l);
        joint_pos += l;
    }
    e
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::{arm, paper_links};
    use proptest::prelude::*;

    fn paper_bodies() -> Vec<Body> {
        paper_links().iter().map(Body::from_link).collect()
    }

    #[test]
    fn payload_combines_by_the_parallel_axis_theorem() {
        // 1 kg rod CoM at (0.2, 0) with I = 0.01, plus 1 kg point at (0.4, 0.2):
        // CoM (0.3, 0.1); I = 0.01 + 1*(0.01+0.01) + 0 + 1*(0.01+0.01) = 0.05.
        let b = Body {
            length: 0.4,
            mass: 1.0,
            com_in_link: Vector2::new(0.2, 0.0),
            inertia: 0.01,
        };
        let a = b.with_payload(1.0, 0.0, Vector2::new(0.4, 0.2));
        assert!((a.mass - 2.0).abs() < 1e-15);
        assert!((a.com_in_link - Vector2::new(0.3, 0.1)).norm() < 1e-15);
        assert!((a.inertia - 0.05).abs() < 1e-15);
    }

    #[test]
    fn a_single_pendulum_holds_against_gravity_with_m_g_r() {
        // One link of 2 kg, CoM 0.3 m out, held horizontal: tau = m g r.
        let b = [Body {
            length: 0.6,
            mass: 2.0,
            com_in_link: Vector2::new(0.3, 0.0),
            inertia: 0.06,
        }];
        let mut tau = [0.0];
        inverse_dynamics(
            &b,
            &[0.0],
            &[0.0],
            &[0.0],
            Vector2::new(0.0, -9.81),
            &mut tau,
        );
        assert!((tau[0] - 2.0 * 9.81 * 0.3).abs() < 1e-12);
        // Spun at unit acceleration without gravity: tau = I + m r^2.
        inverse_dynamics(&b, &[0.7], &[3.0], &[1.0], Vector2::zeros(), &mut tau);
        assert!((tau[0] - (0.06 + 2.0 * 0.09)).abs() < 1e-12);
    }

    proptest! {
        #[test]
        fn torques_are_mass_matrix_times_acceleration_plus_bias(
            q in prop::array::uniform3(-3.2f64..3.2),
            qd in prop::array::uniform3(-3.0f64..3.0),
            qdd in prop::array::uniform3(-5.0f64..5.0),
        ) {
            let b = paper_bodies();
            let g = Vector2::new(0.3, -9.81);
            let mut tau = [0.0; 3];
            inverse_dynamics(&b, &q, &qd, &qdd, g, &mut tau);
            let expected = mass_matrix(&b, &q) * DVector::from_column_slice(&qdd) + bias(&b, &q, &qd, g);
            for i in 0..3 {
                prop_assert!((tau[i] - expected[i]).abs() < 1e-10);
            }
        }

        #[test]
        fn joint_power_equals_the_rate_of_change_of_energy(
            q0 in prop::array::uniform3(-3.0f64..3.0),
            w in prop::array::uniform3(-2.0f64..2.0),
            a in prop::array::uniform3(-2.0f64..2.0),
        ) {
            // Along q(t) = q0 + w sin(t) + a t^2/2, at t = 0.4:
            // qd . tau = d/dt (T + V), the latter by central differences of
            // the energy written from the bodies' velocities.
            let arm = arm(Vector2::zeros(), 0.5, paper_links(), None);
            let b = augmented_bodies(&arm, 2.5, 0.15, Vector2::new(-0.1, 0.2));
            let g = Vector2::new(0.0, -9.81);
            let path = |t: f64| {
                let q: Vec<f64> = (0..3).map(|i| q0[i] + w[i] * t.sin() + a[i] * t * t / 2.0).collect();
                let qd: Vec<f64> = (0..3).map(|i| w[i] * t.cos() + a[i] * t).collect();
                let qdd: Vec<f64> = (0..3).map(|i| -w[i] * t.sin() + a[i]).collect();
                (q, qd, qdd)
            };
            let t = 0.4;
            let (q, qd, qdd) = path(t);
            let mut tau = [0.0; 3];
            inverse_dynamics(&b, &q, &qd, &qdd, g, &mut tau);
            let power: f64 = (0..3).map(|i| qd[i] * tau[i]).sum();
            let h = 1e-5;
            let (qp, qdp, _) = path(t + h);
            let (qm, qdm, _) = path(t - h);
            let de = (energy(&b, &qp, &qdp, g) - energy(&b, &qm, &qdm, g)) / (2.0 * h);
            prop_assert!((power - de).abs() < 1e-6 * (1.0 + power.abs()), "{power} vs {de}");
        }
    }
}
