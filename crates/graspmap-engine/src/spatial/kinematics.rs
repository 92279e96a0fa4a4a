//! Kinematics of a folded chain: forward kinematics `world_from_tool(q)`,
//! the 6 × 6 geometric Jacobian of the tool frame and the drift term
//! `Jdot qdot`, by one forward pass over the six active frames.
//!
//! Frames and units: the world frame; the Jacobian's rows are the tool
//! origin's linear velocity (m/s) and then the tool's angular velocity
//! (rad/s), both in world axes; its columns are the active joints in chain
//! order (rad/s, or m/s for a prismatic joint).

use nalgebra::{IsometryMatrix3, Matrix6, Vector3, Vector6};

use super::chain::{Chain, Motion, ACTIVE_JOINTS};

/// The active joints' values: rad, or m for a prismatic joint.
pub type Joints = Vector6<f64>;

/// The world frames of one configuration: each active joint's axis and
/// origin in the world, and the tool frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frames {
    /// Joint `k`'s unit axis in world axes.
    pub axes: [Vector3<f64>; ACTIVE_JOINTS],
    /// Joint `k`'s frame origin in the world, m (for a prismatic joint:
    /// before its own translation).
    pub origins: [Vector3<f64>; ACTIVE_JOINTS],
    /// Active frame `k` (joint `k`'s child) in the world.
    pub links: [IsometryMatrix3<f64>; ACTIVE_JOINTS],
    /// The tool frame in the world.
    pub tool: IsometryMatrix3<f64>,
}

/// Every world frame at `q`.
pub fn frames(chain: &Chain, q: &Joints) -> Frames {
    let mut cur = IsometryMatrix3::identity();
    let mut axes = [Vector3::zeros(); ACTIVE_JOINTS];
    let mut origins = [Vector3::zeros(); ACTIVE_JOINTS];
    let mut links = [IsometryMatrix3::identity(); ACTIVE_JOINTS];
    for (k, j) in chain.joints().iter().enumerate() {
        let joint = cur * j.prev_from_joint;
        axes[k] = joint.rotation * j.axis.into_inner();
        origins[k] = joint.translation.vector;
        cur = joint * j.joint_from_child(q[k]);
        links[k] = cur;
    }
    Frames {
        axes,
        origins,
        links,
        tool: cur * chain.last_from_tool(),
    }
}

/// The tool frame in the world at `q`.
pub fn world_from_tool(chain: &Chain, q: &Joints) -> IsometryMatrix3<f64> {
    frames(chain, q).tool
}

/// The geometric Jacobian of the tool frame from its frames: column `k` is
/// `(z_k × (p_tool − o_k), z_k)` for a turning joint and `(z_k, 0)` for a
/// prismatic one.
pub fn jacobian_of(chain: &Chain, f: &Frames) -> Matrix6<f64> {
    let p = f.tool.translation.vector;
    let mut j = Matrix6::zeros();
    for (k, joint) in chain.joints().iter().enumerate() {
        let z = f.axes[k];
        let (lin, ang) = match joint.motion {
            Motion::Prismatic { .. } => (z, Vector3::zeros()),
            _ => (z.cross(&(p - f.origins[k])), z),
        };
        j.fixed_view_mut::<3, 1>(0, k).copy_from(&lin);
        j.fixed_view_mut::<3, 1>(3, k).copy_from(&ang);
    }
    j
}

/// The geometric Jacobian of the tool frame at `q`.
pub fn jacobian(chain: &Chain, q: &Joints) -> Matrix6<f64> {
    jacobian_of(chain, &frames(chain, q))
}

/// `Jdot qdot`: the tool origin's classical acceleration (m/s²) and the
/// tool's angular acceleration (rad/s²), world axes, at `qddot = 0`, by a
/// forward recursion of the frames' velocities and accelerations.
pub fn drift_of(chain: &Chain, f: &Frames, qd: &Joints) -> Vector6<f64> {
    // State of the current active frame's origin: position, linear
    // velocity and acceleration; the frame's angular velocity and acceleration.
    let (mut p, mut v, mut a) = (Vector3::zeros(), Vector3::zeros(), Vector3::zeros());
    let (mut w, mut dw) = (Vector3::zeros(), Vector3::zeros());
    // Moves the tracked point rigidly to `to` on the current frame.
    let carry = |p: &Vector3<f64>,
                 v: &mut Vector3<f64>,
                 a: &mut Vector3<f64>,
                 w: &Vector3<f64>,
                 dw: &Vector3<f64>,
                 to: &Vector3<f64>| {
        let d = to - p;
        *a += dw.cross(&d) + w.cross(&w.cross(&d));
        *v += w.cross(&d);
    };
    for (k, joint) in chain.joints().iter().enumerate() {
        let z = f.axes[k];
        let o = f.origins[k];
        carry(&p, &mut v, &mut a, &w, &dw, &o);
        p = o;
        match joint.motion {
            Motion::Prismatic { .. } => {
                // The child origin is `o + z q`, sliding at `z qd` in a frame
                // turning at `w`.
                let to = f.links[k].translation.vector;
                carry(&p, &mut v, &mut a, &w, &dw, &to);
                a += 2.0 * w.cross(&(z * qd[k]));
                v += z * qd[k];
                p = to;
            }
            _ => {
                let spin = z * qd[k];
                dw += w.cross(&spin);
                w += spin;
            }
        }
    }
    carry(&p, &mut v, &mut a, &w, &dw, &f.tool.translation.vector);
    let mut out = Vector6::zeros();
    out.fixed_rows_mut::<3>(0).copy_from(&a);
    out.fixed_rows_mut::<3>(3).copy_from(&dw);
    out
}

/// `Jdot qdot` at `(q, qdot)`.
pub fn drift(chain: &Chain, q: &Joints, qd: &Joints) -> Vector6<f64> {
    drift_of(chain, &frames(chain, q), qd)
}

/// `log3(R)`: the rotation vector (unit axis × angle in `[0, π]`, rad) of a
/// rotation matrix, accurate at every angle: the angle is
/// `atan2(|v|, (tr R − 1)/2)` with `v` the skew part's vector (`sin θ` times
/// the axis); below π/2 the axis is `v / |v|` (`v θ / sin θ` near 0),
/// above it the axis comes from the symmetric part
/// `(R + Rᵀ)/2 − cos θ I = (1 − cos θ) a aᵀ`, signed like `v`.
pub fn log3(r: &nalgebra::Rotation3<f64>) -> Vector3<f64> {
    let m = r.matrix();
    let v = 0.5
        * Vector3::new(
            m[(2, 1)] - m[(1, 2)],
            m[(0, 2)] - m[(2, 0)],
            m[(1, 0)] - m[(0, 1)],
        );
    let s = v.norm();
    let c = 0.5 * (m.trace() - 1.0);
    let angle = s.atan2(c);
    if c > 0.0 {
        // θ/sin θ = 1 + θ²/6 + ... ; exact division once sin θ is not tiny.
        let factor = if s < 1e-8 {
            1.0 + angle * angle / 6.0
        } else {
            angle / s
        };
        return v * factor;
    }
    let sym = (m + m.transpose()) * 0.5 - nalgebra::Matrix3::identity() * c;
    let (mut best, mut col) = (sym[(0, 0)], 0);
    for i in 1..3 {
        if sym[(i, i)] > best {
            best = sym[(i, i)];
            col = i;
        }
    }
    let mut axis = sym.column(col).into_owned();
    let n = axis.norm();
    if n == 0.0 {
        return Vector3::zeros();
    }
    axis /= n;
    if axis.dot(&v) < 0.0 {
        axis = -axis;
    }
    axis * angle
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spatial::fixtures;
    use proptest::prelude::*;

    /// The pose difference `(p_a − p_b, log3(R_a R_bᵀ))`.
    fn difference(a: &IsometryMatrix3<f64>, b: &IsometryMatrix3<f64>) -> Vector6<f64> {
        let mut d = Vector6::zeros();
        d.fixed_rows_mut::<3>(0)
            .copy_from(&(a.translation.vector - b.translation.vector));
        d.fixed_rows_mut::<3>(3)
            .copy_from(&log3(&(a.rotation * b.rotation.inverse())));
        d
    }

    #[test]
    fn log3_is_accurate_near_zero_and_near_half_a_turn() {
        use nalgebra::{Rotation3, Unit};
        let axis = Unit::new_normalize(Vector3::new(0.3, -0.5, 0.8));
        for angle in [
            1e-12,
            1e-7,
            1e-3,
            0.5,
            1.5,
            3.0,
            std::f64::consts::PI - 1e-9,
        ] {
            let r = Rotation3::from_axis_angle(&axis, angle);
            let w = log3(&r);
            assert!(
                (w - axis.into_inner() * angle).norm() < 1e-14,
                "{angle}: {w}"
            );
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn the_jacobian_equals_central_differences_of_forward_kinematics(
            q in prop::array::uniform6(-3.0f64..3.0), arm in 0usize..5,
        ) {
            let (name, chain) = &fixtures::all()[arm];
            let q = Joints::from(q);
            let j = jacobian(chain, &q);
            let h = 1e-6;
            for k in 0..6 {
                let mut qp = q; qp[k] += h;
                let mut qm = q; qm[k] -= h;
                let col = difference(&world_from_tool(chain, &qp), &world_from_tool(chain, &qm)) / (2.0 * h);
                for r in 0..6 {
                    prop_assert!((col[r] - j[(r, k)]).abs() < 1e-8, "{name} J[{r},{k}] {} vs {}", col[r], j[(r, k)]);
                }
            }
        }

        #[test]
        fn the_drift_equals_the_derivative_of_the_jacobian_along_the_motion(
            q in prop::array::uniform6(-3.0f64..3.0),
            qd in prop::array::uniform6(-2.0f64..2.0),
            arm in 0usize..5,
        ) {
            let (name, chain) = &fixtures::all()[arm];
            let (q, qd) = (Joints::from(q), Joints::from(qd));
            let h = 1e-6;
            let fd = (jacobian(chain, &(q + qd * h)) - jacobian(chain, &(q - qd * h))) / (2.0 * h) * qd;
            let d = drift(chain, &q, &qd);
            prop_assert!((fd - d).abs().max() < 1e-7, "{name}: {fd} vs {d}");
        }
    }
}
