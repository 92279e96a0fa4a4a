//! The object's CoM trajectory: axes, uniform samples and trapezoid weights
//! (docs/model.md §2, §3).
//!
//! Units: time in s; `x`, `y` in m (and m/s, m/s²); `psi` in rad (rad/s, rad/s²).

use nalgebra::Vector3;

use super::model::{Axis, Trajectory};

/// Position, velocity and acceleration of one axis at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisState {
    /// The position (m, or rad for `psi`).
    pub pos: f64,
    /// Its first time derivative (per s).
    pub vel: f64,
    /// Its second time derivative (per s²).
    pub acc: f64,
}

/// The object's state at one sample: `(x, y, psi)` and its first two time
/// derivatives, in the world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time, s.
    pub t: f64,
    /// `(x, y, psi)`: m, m, rad.
    pub pos: Vector3<f64>,
    /// `(xdot, ydot, psidot)`: m/s, m/s, rad/s.
    pub vel: Vector3<f64>,
    /// `(xddot, yddot, psiddot)`: m/s², m/s², rad/s².
    pub acc: Vector3<f64>,
    /// `(sin psi, cos psi)` of `pos.z`, taken once here for every arm
    /// configuration that follows the sample (set it anew when changing
    /// `pos.z`).
    pub sin_cos_psi: (f64, f64),
}

/// The coefficients `a0..a5` (in `s = t - t0`) of the rest-to-rest quintic
/// from `from` to `to` over a duration `span`:
/// `from + (to - from)(10 u^3 - 15 u^4 + 6 u^5)`, `u = s / span`.
pub fn rest_to_rest_coefficients(from: f64, to: f64, span: f64) -> [f64; 6] {
    let h = to - from;
    [
        from,
        0.0,
        0.0,
        10.0 * h / span.powi(3),
        -15.0 * h / span.powi(4),
        6.0 * h / span.powi(5),
    ]
}

/// Value, first and second derivative of `sum a_i s^i` at `s` (Horner).
fn polynomial(a: &[f64; 6], s: f64) -> AxisState {
    let mut pos = 0.0;
    let mut vel = 0.0;
    let mut acc = 0.0;
    for i in (0..6).rev() {
        acc = acc * s + vel * 2.0;
        vel = vel * s + pos;
        pos = pos * s + a[i];
    }
    AxisState { pos, vel, acc }
}

/// One axis evaluated at `s = t - t0` for a trajectory of duration `span`.
pub fn axis_state(axis: &Axis, s: f64, span: f64) -> AxisState {
    match axis {
        Axis::Constant(v) => AxisState {
            pos: *v,
            vel: 0.0,
            acc: 0.0,
        },
        Axis::Quintic(a) => polynomial(a, s),
        Axis::RestToRest { from, to } => {
            polynomial(&rest_to_rest_coefficients(*from, *to, span), s)
        }
    }
}

impl Trajectory {
    /// Sample times `t_k = t0 + k (tf - t0) / (N - 1)`, `k = 0..N-1`.
    pub fn time(&self, k: usize) -> f64 {
        let n = self.samples - 1;
        if k == n {
            // Land exactly on tf rather than on a rounded sum.
            self.tf
        } else {
            self.t0 + (k as f64) * (self.tf - self.t0) / (n as f64)
        }
    }

    /// The object's state at sample `k`.
    pub fn sample(&self, k: usize) -> Sample {
        let t = self.time(k);
        let s = t - self.t0;
        let span = self.tf - self.t0;
        let [x, y, psi] = [&self.x, &self.y, &self.psi].map(|a| axis_state(a, s, span));
        Sample {
            t,
            pos: Vector3::new(x.pos, y.pos, psi.pos),
            vel: Vector3::new(x.vel, y.vel, psi.vel),
            acc: Vector3::new(x.acc, y.acc, psi.acc),
            sin_cos_psi: psi.pos.sin_cos(),
        }
    }

    /// Every sample, in time order.
    pub fn all_samples(&self) -> Vec<Sample> {
        (0..self.samples).map(|k| self.sample(k)).collect()
    }

    /// Trapezoid weights `w_k` such that `sum_k w_k f(t_k)` is the trapezoid
    /// rule for `1/(tf - t0) ∫ f dt` (docs/model.md §3): `1/(2(N-1))` at the ends,
    /// `1/(N-1)` inside.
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
}

#[cfg(test)]
mod tests {
    use super::*;

    fn traj(x: Axis, samples: usize) -> Trajectory {
        crate::testing::trajectory(
            1.0,
            3.0,
            samples,
            [x, Axis::Constant(1.0), Axis::Constant(0.5)],
        )
    }

    #[test]
    fn paper_quintic_is_the_rest_to_rest_quintic_from_0_to_half_a_metre_in_2_s() {
        // The paper scenario's coefficients, derived by hand:
        // 0.5 * 10 / 2^3 = 0.625, 0.5 * 15 / 2^4 = 0.46875, 0.5 * 6 / 2^5 = 0.09375.
        let a = rest_to_rest_coefficients(0.0, 0.5, 2.0);
        assert_eq!(a, [0.0, 0.0, 0.0, 0.625, -0.46875, 0.09375]);
    }

    #[test]
    fn rest_to_rest_starts_and_ends_at_rest_at_the_given_values() {
        let t = traj(
            Axis::RestToRest {
                from: -0.2,
                to: 0.7,
            },
            11,
        );
        let first = t.sample(0);
        let last = t.sample(10);
        assert_eq!(first.t, 1.0);
        assert_eq!(last.t, 3.0);
        assert!((first.pos.x + 0.2).abs() < 1e-15);
        assert!((last.pos.x - 0.7).abs() < 1e-12);
        for s in [first, last] {
            assert!(s.vel.x.abs() < 1e-12 && s.acc.x.abs() < 1e-12);
        }
        // Midpoint: by symmetry halfway, at peak speed 15/8 * h / span.
        let mid = t.sample(5);
        assert!((mid.pos.x - 0.25).abs() < 1e-12);
        assert!((mid.vel.x - 15.0 / 8.0 * 0.9 / 2.0).abs() < 1e-12);
        assert!(mid.acc.x.abs() < 1e-12);
    }

    #[test]
    fn quintic_is_a_polynomial_in_time_since_t0_with_exact_derivatives() {
        let a = [0.3, -1.0, 0.5, 0.25, -0.125, 0.0625];
        let t = traj(Axis::Quintic(a), 5);
        let s: f64 = 1.5; // t = 2.5 is sample 3
        let st = t.sample(3);
        let pos: f64 = (0..6).map(|i| a[i] * s.powi(i as i32)).sum();
        let vel: f64 = (1..6).map(|i| i as f64 * a[i] * s.powi(i as i32 - 1)).sum();
        let acc: f64 = (2..6)
            .map(|i| (i * (i - 1)) as f64 * a[i] * s.powi(i as i32 - 2))
            .sum();
        assert!((st.t - 2.5).abs() < 1e-15);
        assert!((st.pos.x - pos).abs() < 1e-13);
        assert!((st.vel.x - vel).abs() < 1e-13);
        assert!((st.acc.x - acc).abs() < 1e-13);
        assert_eq!(st.pos.y, 1.0);
        assert_eq!(st.vel.z, 0.0);
    }

    #[test]
    fn trapezoid_weights_sum_to_one_and_integrate_a_line_exactly() {
        let t = traj(Axis::Constant(0.0), 7);
        let w = t.trapezoid_weights();
        assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        // mean of f(t) = t over [1, 3] is 2.
        let mean: f64 = (0..7).map(|k| w[k] * t.time(k)).sum();
        assert!((mean - 2.0).abs() < 1e-15);
    }
}
