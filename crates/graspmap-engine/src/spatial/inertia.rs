//! A rigid body's inertial parameters and the two exact operations the
//! chain needs: re-expressing a body in another frame, and welding two
//! bodies into one (the parallel-axis theorem with full tensors).
//!
//! Frames and units: a body is expressed in some frame `F`: its centre of
//! mass (CoM) `com` in `F`, m; its mass, kg; its 3 × 3 inertia tensor about
//! the CoM with `F`'s axes, kg·m².

use nalgebra::{IsometryMatrix3, Matrix3, Point3, Vector3};

/// A tensor may have an eigenvalue down to this fraction of its largest
/// entry below zero (rounding in a URDF's six printed entries); below it the
/// tensor is refused.
pub const INERTIA_EIGEN_TOLERANCE: f64 = 1e-12;

/// A tensor is symmetric when `|I - Iᵀ|` stays within this fraction of its
/// largest entry.
const SYMMETRY_TOLERANCE: f64 = 1e-12;

/// A rigid body: mass, CoM and inertia about the CoM, in one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertia {
    mass: f64,
    com: Vector3<f64>,
    about_com: Matrix3<f64>,
}

/// Why a body was refused (the chain's error says which body).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InertiaProblem {
    /// A NaN or infinite number.
    NotFinite,
    /// Mass below zero.
    NegativeMass,
    /// The tensor is not symmetric.
    NotSymmetric,
    /// An eigenvalue below `-INERTIA_EIGEN_TOLERANCE ×` the largest entry.
    NotPositiveSemidefinite,
}

impl Inertia {
    /// A body of `mass` (kg, >= 0) with its CoM at `com` (m) and the tensor
    /// `about_com` (kg·m², symmetric, positive semidefinite within
    /// [`INERTIA_EIGEN_TOLERANCE`]), all in one frame.
    pub fn new(
        mass: f64,
        com: Vector3<f64>,
        about_com: Matrix3<f64>,
    ) -> Result<Self, InertiaProblem> {
        if !mass.is_finite() || com.iter().any(|v| !v.is_finite()) {
            return Err(InertiaProblem::NotFinite);
        }
        if about_com.iter().any(|v| !v.is_finite()) {
            return Err(InertiaProblem::NotFinite);
        }
        if mass < 0.0 {
            return Err(InertiaProblem::NegativeMass);
        }
        let largest = about_com.abs().max();
        if (about_com - about_com.transpose()).abs().max() > SYMMETRY_TOLERANCE * largest {
            return Err(InertiaProblem::NotSymmetric);
        }
        let eigen = about_com.symmetric_eigenvalues();
        if eigen.min() < -INERTIA_EIGEN_TOLERANCE * largest {
            return Err(InertiaProblem::NotPositiveSemidefinite);
        }
        Ok(Self {
            mass,
            com,
            about_com,
        })
    }

    /// No body at all.
    pub fn zero() -> Self {
        Self {
            mass: 0.0,
            com: Vector3::zeros(),
            about_com: Matrix3::zeros(),
        }
    }

    /// Mass, kg.
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// The CoM in the body's frame, m.
    pub fn com(&self) -> Vector3<f64> {
        self.com
    }

    /// The inertia tensor about the CoM with the frame's axes, kg·m².
    pub fn about_com(&self) -> Matrix3<f64> {
        self.about_com
    }

    /// The same body expressed in frame `A`, given in frame `B` and
    /// `a_from_b`: `c_A = a_from_b · c_B`, `I_A = R I_B Rᵀ`.
    pub fn transformed(&self, a_from_b: &IsometryMatrix3<f64>) -> Self {
        let r = a_from_b.rotation.into_inner();
        Self {
            mass: self.mass,
            com: a_from_b.transform_point(&Point3::from(self.com)).coords,
            about_com: r * self.about_com * r.transpose(),
        }
    }

    /// The two bodies (in one frame) welded into one: masses add, the CoM is
    /// the mass-weighted mean, and each tensor moves to the common CoM by the
    /// parallel-axis theorem `I + m (|d|² E - d dᵀ)`. Two massless bodies keep
    /// their tensors and take the origin as CoM.
    pub fn combined(&self, other: &Self) -> Self {
        let mass = self.mass + other.mass;
        let com = if mass > 0.0 {
            (self.com * self.mass + other.com * other.mass) / mass
        } else {
            Vector3::zeros()
        };
        let shift = |b: &Self| {
            let d = b.com - com;
            b.about_com + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * b.mass
        };
        Self {
            mass,
            com,
            about_com: shift(self) + shift(other),
        }
    }

    /// This body's share `1/n` (mass and tensor divided by `n`, CoM kept).
    pub fn share(&self, n: usize) -> Self {
        let n = n as f64;
        Self {
            mass: self.mass / n,
            com: self.com,
            about_com: self.about_com / n,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Translation3};

    /// A solid box of sides `a, b, c` about its centre: `m/12 (b² + c², ...)`.
    fn box_tensor(m: f64, a: f64, b: f64, c: f64) -> Matrix3<f64> {
        Matrix3::from_diagonal(&Vector3::new(
            m / 12.0 * (b * b + c * c),
            m / 12.0 * (a * a + c * c),
            m / 12.0 * (a * a + b * b),
        ))
    }

    #[test]
    fn two_half_boxes_weld_into_the_whole_box() {
        // A 2 × 1 × 1 box of 2 kg is two 1 × 1 × 1 boxes of 1 kg at x = ±0.5.
        let half = |x: f64| {
            Inertia::new(
                1.0,
                Vector3::new(x, 0.0, 0.0),
                box_tensor(1.0, 1.0, 1.0, 1.0),
            )
            .expect("valid")
        };
        let whole = half(-0.5).combined(&half(0.5));
        let expected = box_tensor(2.0, 2.0, 1.0, 1.0);
        assert_eq!(whole.mass(), 2.0);
        assert!(whole.com().norm() < 1e-15);
        assert!((whole.about_com() - expected).abs().max() < 1e-15);
    }

    #[test]
    fn a_rotated_body_turns_its_tensor_and_moves_its_com() {
        let body = Inertia::new(
            3.0,
            Vector3::new(0.1, 0.2, 0.3),
            box_tensor(3.0, 0.4, 0.2, 0.1),
        )
        .expect("valid");
        // A quarter turn about z, then a shift: x -> y, y -> -x.
        let a_from_b = IsometryMatrix3::from_parts(
            Translation3::new(1.0, 0.0, 0.0),
            Rotation3::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2),
        );
        let t = body.transformed(&a_from_b);
        assert!((t.com() - Vector3::new(1.0 - 0.2, 0.1, 0.3)).norm() < 1e-15);
        let d = box_tensor(3.0, 0.4, 0.2, 0.1);
        let expected = Matrix3::from_diagonal(&Vector3::new(d[(1, 1)], d[(0, 0)], d[(2, 2)]));
        assert!((t.about_com() - expected).abs().max() < 1e-16);
    }

    #[test]
    fn bad_bodies_are_refused_with_their_problem() {
        let i = Matrix3::identity();
        assert_eq!(
            Inertia::new(-1.0, Vector3::zeros(), i),
            Err(InertiaProblem::NegativeMass)
        );
        assert_eq!(
            Inertia::new(1.0, Vector3::new(f64::NAN, 0.0, 0.0), i),
            Err(InertiaProblem::NotFinite)
        );
        let mut skew = i;
        skew[(0, 1)] = 0.1;
        assert_eq!(
            Inertia::new(1.0, Vector3::zeros(), skew),
            Err(InertiaProblem::NotSymmetric)
        );
        let indefinite = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -0.01));
        assert_eq!(
            Inertia::new(1.0, Vector3::zeros(), indefinite),
            Err(InertiaProblem::NotPositiveSemidefinite)
        );
        // A point mass (zero tensor) and a massless body are valid.
        assert!(Inertia::new(1.0, Vector3::zeros(), Matrix3::zeros()).is_ok());
        assert!(Inertia::new(0.0, Vector3::zeros(), Matrix3::zeros()).is_ok());
    }
}
