//! The evaluation's settings (docs/model.md §2, §3): the weights of the index, how
//! it normalises, which dexterity and power it uses, the grasp matrix's
//! length scale (m), gravity (m/s², world frame), the IK branches and which
//! limit checks run.

use nalgebra::Vector2;

use super::error::{finite, non_negative, positive, Field, ModelError, Term};
use super::WEIGHT_SUM_TOLERANCE;

/// The weights `W1, W2, W3` of eq. (7), each at least 0, summing to one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weights {
    pub(crate) c: f64,
    pub(crate) d: f64,
    pub(crate) r: f64,
}

/// What [`Weights::new`] checks and builds the weights from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WeightsSpec {
    /// The weight of the grasp term `C`: finite, at least 0.
    pub c: f64,
    /// The weight of the dexterity term `D`: finite, at least 0.
    pub d: f64,
    /// The weight of the power term `R`: finite, at least 0.
    pub r: f64,
}

impl Weights {
    /// Equal weights, 1/3 each, as in the paper's runs.
    pub const EQUAL: Weights = Weights {
        c: 1.0 / 3.0,
        d: 1.0 / 3.0,
        r: 1.0 / 3.0,
    };

    /// The weights of `spec`: each finite and at least 0, summing to 1
    /// within [`WEIGHT_SUM_TOLERANCE`].
    pub fn new(spec: WeightsSpec) -> Result<Self, ModelError> {
        let c = non_negative(Field::Weight(Term::C), spec.c)?;
        let d = non_negative(Field::Weight(Term::D), spec.d)?;
        let r = non_negative(Field::Weight(Term::R), spec.r)?;
        let sum = c + d + r;
        if (sum - 1.0).abs() > WEIGHT_SUM_TOLERANCE {
            return Err(ModelError::WeightSum(sum));
        }
        Ok(Self { c, d, r })
    }
    /// The weight of `C`.
    pub fn c(&self) -> f64 {
        self.c
    }
    /// The weight of `D`.
    pub fn d(&self) -> f64 {
        self.d
    }
    /// The weight of `R`.
    pub fn r(&self) -> f64 {
        self.r
    }
}

/// How `D_max` and `P_max` are taken (docs/model.md §3).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Normalization {
    /// Over every feasible configuration and every sample.
    Global,
    /// Over every feasible configuration at the same sample.
    PerInstant,
}

/// Which `J*` the dexterity term uses (docs/model.md §2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dexterity {
    /// `J*_i = (G_i^T)^# J_i`: `D_i = det(J_i)^2`.
    Contact,
    /// `J*_i = (G G^T)^-1 G_i J_i`: `D_i = det(J_i)^2 / det(G G^T)^2`.
    Grasp,
}

/// How an arm's power is summed over its joints (docs/model.md §2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Power {
    /// `|qdot . tau|`, eq. (6).
    Net,
    /// `sum_j |qdot_j tau_j|`.
    Absolute,
}

/// The two closed-form RRR inverse-kinematics branches (docs/model.md §2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Branch {
    /// The `+` sign in the `theta1` formula.
    Positive,
    /// The `-` sign.
    Negative,
}

impl Branch {
    /// The branch's wire name.
    pub fn as_str(self) -> &'static str {
        match self {
            Branch::Positive => "positive",
            Branch::Negative => "negative",
        }
    }
    /// The sign of the square-root term in the `theta1` formula.
    pub fn sign(self) -> f64 {
        match self {
            Branch::Positive => 1.0,
            Branch::Negative => -1.0,
        }
    }
}

/// Which limit checks run: each may be switched off for a what-if study
/// (the actuator peaks are reported either way).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LimitChecks {
    /// Joint position limits (`joint_limit`).
    pub position: bool,
    /// Joint velocity limits (`velocity_limit`).
    pub velocity: bool,
    /// Joint torque limits (`torque_limit`).
    pub torque: bool,
}

impl LimitChecks {
    /// Every check on (the default).
    pub const ALL: LimitChecks = LimitChecks {
        position: true,
        velocity: true,
        torque: true,
    };
}

impl Default for LimitChecks {
    fn default() -> Self {
        Self::ALL
    }
}

/// The evaluation's settings, echoed in every answer.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    pub(crate) weights: Weights,
    pub(crate) normalization: Normalization,
    pub(crate) dexterity: Dexterity,
    pub(crate) power: Power,
    pub(crate) length_scale: f64,
    pub(crate) gravity: Vector2<f64>,
    pub(crate) branches: Vec<Branch>,
    pub(crate) limits: LimitChecks,
}

/// What [`Settings::new`] checks and builds the settings from. Its
/// [`Default`] is the model's: equal weights, `global`, `contact`, `net`, 1 m,
/// `(0, -9.81)` m/s², both branches, every limit checked.
#[derive(Debug, Clone, PartialEq)]
pub struct SettingsSpec {
    /// The weights of the index.
    pub weights: Weights,
    /// How the maxima are taken.
    pub normalization: Normalization,
    /// Which dexterity term.
    pub dexterity: Dexterity,
    /// How power is summed.
    pub power: Power,
    /// The length the grasp matrix's offsets are divided by, m: finite, at
    /// least [`super::MIN_POSITIVE`].
    pub length_scale: f64,
    /// Gravitational acceleration in the world frame, m/s²: finite.
    pub gravity: Vector2<f64>,
    /// The branches to evaluate: at least one, each once, in any order.
    pub branches: Vec<Branch>,
    /// Which limit checks run.
    pub limits: LimitChecks,
}

impl Default for SettingsSpec {
    fn default() -> Self {
        Self {
            weights: Weights::EQUAL,
            normalization: Normalization::Global,
            dexterity: Dexterity::Contact,
            power: Power::Net,
            length_scale: 1.0,
            gravity: Vector2::new(0.0, -9.81),
            branches: vec![Branch::Positive, Branch::Negative],
            limits: LimitChecks::ALL,
        }
    }
}

impl Settings {
    /// The settings of `spec`, the branches put in canonical order
    /// (positive first); or the first rule of [`SettingsSpec`] it breaks.
    pub fn new(spec: SettingsSpec) -> Result<Self, ModelError> {
        let length_scale = positive(Field::LengthScale, spec.length_scale)?;
        for (c, v) in spec.gravity.iter().enumerate() {
            finite(Field::Gravity(c), *v)?;
        }
        if spec.branches.is_empty() {
            return Err(ModelError::NoBranches);
        }
        for (index, b) in spec.branches.iter().enumerate() {
            if spec.branches[..index].contains(b) {
                return Err(ModelError::RepeatedBranch { index });
            }
        }
        let mut branches = spec.branches;
        branches.sort();
        Ok(Self {
            weights: spec.weights,
            normalization: spec.normalization,
            dexterity: spec.dexterity,
            power: spec.power,
            length_scale,
            gravity: spec.gravity,
            branches,
            limits: spec.limits,
        })
    }
    /// The weights of the index.
    pub fn weights(&self) -> Weights {
        self.weights
    }
    /// How the maxima are taken.
    pub fn normalization(&self) -> Normalization {
        self.normalization
    }
    /// Which dexterity term.
    pub fn dexterity(&self) -> Dexterity {
        self.dexterity
    }
    /// How power is summed.
    pub fn power(&self) -> Power {
        self.power
    }
    /// The length the grasp matrix's offsets are divided by, m.
    pub fn length_scale(&self) -> f64 {
        self.length_scale
    }
    /// Gravitational acceleration in the world frame, m/s².
    pub fn gravity(&self) -> Vector2<f64> {
        self.gravity
    }
    /// The requested branches: distinct, in canonical order (positive first).
    pub fn branches(&self) -> &[Branch] {
        &self.branches
    }
    /// Which limit checks run.
    pub fn limits(&self) -> LimitChecks {
        self.limits
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_are_non_negative_and_sum_to_one() {
        let w = |c, d, r| Weights::new(WeightsSpec { c, d, r });
        assert!(w(0.2, 0.5, 0.3).is_ok());
        assert!(w(1.0, 0.0, 0.0).is_ok());
        // Within the tolerance, and just outside it.
        assert!(w(0.5, 0.5, 0.5e-6).is_ok());
        assert_eq!(w(0.5, 0.5, 2e-6), Err(ModelError::WeightSum(1.000002)));
        assert_eq!(
            w(1.2, -0.2, 0.0),
            Err(ModelError::Negative(Field::Weight(Term::D), -0.2))
        );
        assert!(matches!(
            w(f64::NAN, 0.5, 0.5),
            Err(ModelError::NotFinite(Field::Weight(Term::C), _))
        ));
        let equal = Weights::EQUAL;
        assert!(w(equal.c(), equal.d(), equal.r()).is_ok());
    }

    #[test]
    fn settings_need_a_positive_scale_finite_gravity_and_distinct_branches() {
        let spec = SettingsSpec::default;
        assert!(Settings::new(spec()).is_ok());
        assert_eq!(
            Settings::new(SettingsSpec {
                length_scale: 0.0,
                ..spec()
            }),
            Err(ModelError::TooSmall(Field::LengthScale, 0.0))
        );
        assert_eq!(
            Settings::new(SettingsSpec {
                gravity: Vector2::new(f64::INFINITY, 0.0),
                ..spec()
            }),
            Err(ModelError::NotFinite(Field::Gravity(0), f64::INFINITY))
        );
        assert_eq!(
            Settings::new(SettingsSpec {
                branches: vec![],
                ..spec()
            }),
            Err(ModelError::NoBranches)
        );
        assert_eq!(
            Settings::new(SettingsSpec {
                branches: vec![Branch::Negative, Branch::Positive, Branch::Negative],
                ..spec()
            }),
            Err(ModelError::RepeatedBranch { index: 2 })
        );
        let reordered = Settings::new(SettingsSpec {
            branches: vec![Branch::Negative, Branch::Positive],
            ..spec()
        })
        .expect("valid");
        assert_eq!(reordered.branches(), [Branch::Positive, Branch::Negative]);
    }
}
