//! The object's CoM trajectory `X(t) = (x, y, psi)` on `[t0, tf]`: times s,
//! `x` and `y` in m, `psi` in rad. Sampling and the trapezoid weights are in
//! [`crate::trajectory`].

use super::error::{finite, AxisName, AxisValue, Field, ModelError};
use super::MIN_DURATION;

/// One coordinate of the object's CoM trajectory as a function of time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Axis {
    /// A constant value (m or rad).
    Constant(f64),
    /// `a0 + a1 s + ... + a5 s^5` with `s = t - t0` (SI units of the axis per
    /// second to the power of the coefficient's index).
    Quintic([f64; 6]),
    /// The quintic from `from` to `to` over `[t0, tf]` with zero velocity and
    /// acceleration at both ends.
    RestToRest {
        /// The value at `t0`.
        from: f64,
        /// The value at `tf`.
        to: f64,
    },
}

impl Axis {
    /// Every value finite.
    fn check(&self, axis: AxisName) -> Result<(), ModelError> {
        let field = |value| Field::Axis { axis, value };
        match *self {
            Axis::Constant(v) => finite(field(AxisValue::Constant), v).map(drop),
            Axis::Quintic(a) => a
                .iter()
                .enumerate()
                .try_for_each(|(i, v)| finite(field(AxisValue::Coefficient(i)), *v).map(drop)),
            Axis::RestToRest { from, to } => {
                finite(field(AxisValue::From), from)?;
                finite(field(AxisValue::To), to).map(drop)
            }
        }
    }
}

/// The CoM trajectory `X(t) = (x, y, psi)` sampled uniformly on `[t0, tf]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    pub(crate) t0: f64,
    pub(crate) tf: f64,
    pub(crate) samples: usize,
    pub(crate) x: Axis,
    pub(crate) y: Axis,
    pub(crate) psi: Axis,
}

/// What [`Trajectory::new`] checks and builds a trajectory from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajectorySpec {
    /// Start time, s: finite.
    pub t0: f64,
    /// End time, s: finite, at least [`MIN_DURATION`] after `t0`.
    pub tf: f64,
    /// Number of uniform samples N: at least 2.
    pub samples: usize,
    /// `x(t)`, m: finite values.
    pub x: Axis,
    /// `y(t)`, m: finite values.
    pub y: Axis,
    /// `psi(t)`, rad: finite values.
    pub psi: Axis,
}

impl Trajectory {
    /// The trajectory of `spec`, or the first rule of [`TrajectorySpec`] it
    /// breaks.
    pub fn new(spec: TrajectorySpec) -> Result<Self, ModelError> {
        let t0 = finite(Field::T0, spec.t0)?;
        let tf = finite(Field::Tf, spec.tf)?;
        if tf - t0 < MIN_DURATION {
            return Err(ModelError::TooShort { t0, tf });
        }
        if spec.samples < 2 {
            return Err(ModelError::TooFewSamples(spec.samples));
        }
        spec.x.check(AxisName::X)?;
        spec.y.check(AxisName::Y)?;
        spec.psi.check(AxisName::Psi)?;
        Ok(Self {
            t0,
            tf,
            samples: spec.samples,
            x: spec.x,
            y: spec.y,
            psi: spec.psi,
        })
    }
    /// Number of samples N.
    pub fn samples(&self) -> usize {
        self.samples
    }
    /// Start and end time, s.
    pub fn span(&self) -> (f64, f64) {
        (self.t0, self.tf)
    }
    /// The axes `(x, y, psi)`.
    pub fn axes(&self) -> [Axis; 3] {
        [self.x, self.y, self.psi]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SPEC: TrajectorySpec = TrajectorySpec {
        t0: 0.5,
        tf: 2.5,
        samples: 21,
        x: Axis::RestToRest { from: 0.0, to: 0.3 },
        y: Axis::Quintic([1.0, 0.05, 0.0, 0.0, 0.0, 0.0]),
        psi: Axis::Constant(0.17),
    };

    #[test]
    fn a_trajectory_lasts_at_least_the_minimum_duration() {
        assert!(Trajectory::new(SPEC).is_ok());
        let at_least = TrajectorySpec {
            t0: 0.0,
            tf: MIN_DURATION,
            ..SPEC
        };
        assert!(Trajectory::new(at_least).is_ok());
        for (t0, tf) in [(0.0, 0.5e-9), (2.0, 2.0), (3.0, 1.0)] {
            assert_eq!(
                Trajectory::new(TrajectorySpec { t0, tf, ..SPEC }),
                Err(ModelError::TooShort { t0, tf })
            );
        }
        assert!(matches!(
            Trajectory::new(TrajectorySpec {
                tf: f64::NAN,
                ..SPEC
            }),
            Err(ModelError::NotFinite(Field::Tf, _))
        ));
    }

    #[test]
    fn a_trajectory_has_two_samples_and_finite_axes() {
        assert_eq!(
            Trajectory::new(TrajectorySpec { samples: 1, ..SPEC }),
            Err(ModelError::TooFewSamples(1))
        );
        assert!(Trajectory::new(TrajectorySpec { samples: 2, ..SPEC }).is_ok());
        let bad = Trajectory::new(TrajectorySpec {
            y: Axis::Quintic([1.0, 0.0, 0.0, f64::INFINITY, 0.0, 0.0]),
            ..SPEC
        });
        assert_eq!(
            bad,
            Err(ModelError::NotFinite(
                Field::Axis {
                    axis: AxisName::Y,
                    value: AxisValue::Coefficient(3)
                },
                f64::INFINITY
            ))
        );
        let bad = Trajectory::new(TrajectorySpec {
            psi: Axis::RestToRest {
                from: 0.0,
                to: f64::NAN,
            },
            ..SPEC
        });
        assert!(matches!(
            bad,
            Err(ModelError::NotFinite(
                Field::Axis {
                    axis: AxisName::Psi,
                    value: AxisValue::To
                },
                _
            ))
        ));
        let bad = Trajectory::new(TrajectorySpec {
            x: Axis::Constant(f64::NEG_INFINITY),
            ..SPEC
        });
        assert!(matches!(
            bad,
            Err(ModelError::NotFinite(
                Field::Axis {
                    axis: AxisName::X,
                    value: AxisValue::Constant
                },
                _
            ))
        ));
    }
}
