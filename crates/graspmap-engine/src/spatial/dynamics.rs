//! Rigid-body dynamics of a folded chain: recursive Newton–Euler inverse
//! dynamics `tau = RNEA(q, qdot, qddot, g)` in spatial-vector form
//! (Featherstone's motion and force vectors, each a pair of 3-vectors,
//! expressed in each active frame), and the arm's power.
//!
//! Frames and units: each body in its active frame (mass kg, CoM m, tensor
//! about the CoM kg·m²); gravity in the world, m/s², entering as an upward
//! acceleration of the base. Torques N·m (N for a prismatic joint); power W.
//! Locked joints are folded away: they do no work and have no torque here.

use nalgebra::{Matrix3, Vector3};

use super::chain::{Chain, Motion, ACTIVE_JOINTS};
use super::inertia::Inertia;
use super::kinematics::Joints;
use crate::model::Power;

/// A spatial motion vector (angular, linear) at a frame's origin.
#[derive(Debug, Clone, Copy)]
struct MotionVec {
    ang: Vector3<f64>,
    lin: Vector3<f64>,
}

impl MotionVec {
    /// `self ×_m other`.
    fn cross(&self, o: &MotionVec) -> MotionVec {
        MotionVec {
            ang: self.ang.cross(&o.ang),
            lin: self.ang.cross(&o.lin) + self.lin.cross(&o.ang),
        }
    }
    /// `self ×* f` for a force (moment, force) at the same origin.
    fn cross_force(
        &self,
        moment: &Vector3<f64>,
        force: &Vector3<f64>,
    ) -> (Vector3<f64>, Vector3<f64>) {
        (
            self.ang.cross(moment) + self.lin.cross(force),
            self.ang.cross(force),
        )
    }
}

/// The spatial inertia of a body about its frame's origin, applied to a
/// motion: momentum or inertial force `(c × f + I_c α, m (a + α × c))`.
fn apply(body: &Inertia, m: &MotionVec) -> (Vector3<f64>, Vector3<f64>) {
    let c = body.com();
    let force = (m.lin + m.ang.cross(&c)) * body.mass();
    let moment = body.about_com() * m.ang + c.cross(&force);
    (moment, force)
}

/// Joint torques for the chain's bodies `bodies` (one per active frame, in
/// that frame, e.g. from [`Chain::bodies_with_payload`]) at `(q, qd, qdd)`
/// under `gravity` (world, m/s²).
pub fn inverse_dynamics(
    chain: &Chain,
    bodies: &[Inertia; ACTIVE_JOINTS],
    q: &Joints,
    qd: &Joints,
    qdd: &Joints,
    gravity: &Vector3<f64>,
) -> Joints {
    let mut vel = [MotionVec {
        ang: Vector3::zeros(),
        lin: Vector3::zeros(),
    }; ACTIVE_JOINTS];
    let mut moment = [Vector3::zeros(); ACTIVE_JOINTS];
    let mut force = [Vector3::zeros(); ACTIVE_JOINTS];
    // The parent-from-child rotation and the child origin in the parent.
    let mut rot = [Matrix3::identity(); ACTIVE_JOINTS];
    let mut offset = [Vector3::zeros(); ACTIVE_JOINTS];
    let mut v = MotionVec {
        ang: Vector3::zeros(),
        lin: Vector3::zeros(),
    };
    let mut a = MotionVec {
        ang: Vector3::zeros(),
        lin: -gravity,
    };
    for (k, joint) in chain.joints().iter().enumerate() {
        let x = joint.prev_from_child(q[k]);
        let r = *x.rotation.matrix();
        let p = x.translation.vector;
        // Motion transform parent -> child: ang' = Rᵀ ang, lin' = Rᵀ (lin + ang × p).
        let to_child = |m: &MotionVec| MotionVec {
            ang: r.tr_mul(&m.ang),
            lin: r.tr_mul(&(m.lin + m.ang.cross(&p))),
        };
        let axis = joint.axis.into_inner();
        let s = match joint.motion {
            Motion::Prismatic { .. } => MotionVec {
                ang: Vector3::zeros(),
                lin: axis,
            },
            _ => MotionVec {
                ang: axis,
                lin: Vector3::zeros(),
            },
        };
        let sqd = MotionVec {
            ang: s.ang * qd[k],
            lin: s.lin * qd[k],
        };
        let vj = to_child(&v);
        v = MotionVec {
            ang: vj.ang + sqd.ang,
            lin: vj.lin + sqd.lin,
        };
        let aj = to_child(&a);
        let bias = v.cross(&sqd);
        a = MotionVec {
            ang: aj.ang + s.ang * qdd[k] + bias.ang,
            lin: aj.lin + s.lin * qdd[k] + bias.lin,
        };
        let (hm, hf) = apply(&bodies[k], &v);
        let (im, inf) = apply(&bodies[k], &a);
        let (bm, bf) = v.cross_force(&hm, &hf);
        moment[k] = im + bm;
        force[k] = inf + bf;
        vel[k] = s;
        rot[k] = r;
        offset[k] = p;
    }
    let mut tau = Joints::zeros();
    for k in (0..ACTIVE_JOINTS).rev() {
        tau[k] = vel[k].ang.dot(&moment[k]) + vel[k].lin.dot(&force[k]);
        if k > 0 {
            // Force transform child -> parent: f' = R f, n' = R n + p × R f.
            let f = rot[k] * force[k];
            let n = rot[k] * moment[k] + offset[k].cross(&f);
            force[k - 1] += f;
            moment[k - 1] += n;
        }
    }
    tau
}

/// The arm's power from its joint rates and torques: `|qdotᵀ tau|` (net) or
/// `Σ_j |qdot_j tau_j|` (absolute), W.
pub fn power(kind: Power, qd: &Joints, tau: &Joints) -> f64 {
    match kind {
        Power::Net => qd.dot(tau).abs(),
        Power::Absolute => qd.component_mul(tau).abs().sum(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spatial::fixtures;
    use crate::spatial::kinematics::frames;
    use nalgebra::{Isometry3, Matrix6, Translation3, UnitQuaternion};
    use proptest::prelude::*;

    fn payload() -> (Inertia, Isometry3<f64>) {
        let tensor = Matrix3::new(0.03, 0.002, -0.001, 0.002, 0.05, 0.003, -0.001, 0.003, 0.04);
        let body = Inertia::new(2.5, Vector3::zeros(), tensor).expect("valid");
        let pose = Isometry3::from_parts(
            Translation3::new(0.02, -0.04, 0.11),
            UnitQuaternion::from_euler_angles(0.3, -0.5, 1.1),
        );
        (body, pose)
    }

    /// Kinetic plus potential energy, J, written from each body's world
    /// motion: its CoM velocity and angular velocity by central differences
    /// of its world pose along `q(t)` (h = 1e-6 s).
    fn energy(
        chain: &Chain,
        bodies: &[Inertia; 6],
        q: &dyn Fn(f64) -> Joints,
        t: f64,
        g: &Vector3<f64>,
    ) -> f64 {
        let h = 1e-6;
        let (fp, f0, fm) = (
            frames(chain, &q(t + h)),
            frames(chain, &q(t)),
            frames(chain, &q(t - h)),
        );
        let mut e = 0.0;
        for (k, b) in bodies.iter().enumerate() {
            let com = |f: &crate::spatial::kinematics::Frames| {
                f.links[k] * nalgebra::Point3::from(b.com())
            };
            let vc = (com(&fp) - com(&fm)) / (2.0 * h);
            let dr = fp.links[k].rotation * fm.links[k].rotation.inverse();
            let w = crate::spatial::kinematics::log3(&dr) / (2.0 * h);
            let r = f0.links[k].rotation.matrix();
            let i_world = r * b.about_com() * r.transpose();
            e += 0.5 * b.mass() * vc.norm_squared() + 0.5 * w.dot(&(i_world * w))
                - b.mass() * g.dot(&com(&f0).coords);
        }
        e
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(32))]
        #[test]
        fn joint_power_equals_the_rate_of_change_of_energy_with_the_object_share(
            q0 in prop::array::uniform6(-3.0f64..3.0),
            qd0 in prop::array::uniform6(-1.5f64..1.5),
            qdd0 in prop::array::uniform6(-2.0f64..2.0),
            arm in 0usize..5,
        ) {
            let (name, chain) = &fixtures::all()[arm];
            let (p, pose) = payload();
            let bodies = chain.bodies_with_payload(&p, &pose);
            let (q0, qd0, qdd0) = (Joints::from(q0), Joints::from(qd0), Joints::from(qdd0));
            let path = |t: f64| q0 + qd0 * t + qdd0 * (0.5 * t * t);
            let g = Vector3::new(0.0, 0.0, -9.81);
            let tau = inverse_dynamics(chain, &bodies, &q0, &qd0, &qdd0, &g);
            let h = 1e-4;
            let de = (energy(chain, &bodies, &path, h, &g) - energy(chain, &bodies, &path, -h, &g)) / (2.0 * h);
            let power = qd0.dot(&tau);
            prop_assert!((power - de).abs() < 1e-5 * (1.0 + power.abs()), "{name}: {power} vs {de}");
        }

        #[test]
        fn the_mass_matrix_is_symmetric_positive_definite(
            q in prop::array::uniform6(-3.0f64..3.0), arm in 0usize..5,
        ) {
            let (name, chain) = &fixtures::all()[arm];
            let (p, pose) = payload();
            let bodies = chain.bodies_with_payload(&p, &pose);
            let q = Joints::from(q);
            let zero = Joints::zeros();
            let mut m = Matrix6::zeros();
            for k in 0..6 {
                let mut e = zero;
                e[k] = 1.0;
                m.set_column(k, &inverse_dynamics(chain, &bodies, &q, &zero, &e, &Vector3::zeros()));
            }
            prop_assert!((m - m.transpose()).abs().max() < 1e-12 * m.abs().max(), "{name}");
            prop_assert!(m.cholesky().is_some(), "{name} positive definite");
        }
    }

    #[test]
    fn net_and_absolute_power_differ_when_a_joint_brakes() {
        let qd = Joints::from([1.0, -2.0, 0.0, 0.5, 0.0, 0.0]);
        let tau = Joints::from([3.0, 1.0, 7.0, -2.0, 0.0, 0.0]);
        // 3 - 2 - 1 = 0 net; 3 + 2 + 1 = 6 absolute.
        assert_eq!(power(Power::Net, &qd, &tau), 0.0);
        assert_eq!(power(Power::Absolute, &qd, &tau), 6.0);
    }
}
