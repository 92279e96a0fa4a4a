//! The engine's checked constructors as the second guard behind the
//! service's own rules: a [`ModelError`] becomes a [`FieldError`] at the
//! JSON pointer of the value it names.
//!
//! The service checks every rule itself first (with its own messages, and
//! rules of its own such as the magnitude bound and the size limits) and
//! builds an engine value only from values that passed; the constructors
//! refuse a subset of what the service refuses, so for a validated request
//! they never fire. Should they (a rule changed on one side only), the
//! request still gets a 422 naming the field, not a 500.

use super::validate::Report;
use super::FieldError;
use graspmap_engine::model::{AxisValue, Field, ModelError, Polygon, Term};

impl Report {
    /// The value a constructor built, or its error recorded at the pointer
    /// it names inside the value at `pointer`.
    pub(super) fn built<T>(&mut self, pointer: &str, built: Result<T, ModelError>) -> Option<T> {
        built
            .map_err(|error| self.errors.push(field_error(pointer, &error)))
            .ok()
    }
}

/// `error` as a field error, `pointer` being the pointer of the value whose
/// constructor refused it.
pub(super) fn field_error(pointer: &str, error: &ModelError) -> FieldError {
    FieldError {
        pointer: format!("{pointer}{}", suffix(error)),
        detail: error.to_string(),
    }
}

/// The pointer of what `error` is about, relative to the value refused.
fn suffix(error: &ModelError) -> String {
    match *error {
        ModelError::NotFinite(field, _)
        | ModelError::TooSmall(field, _)
        | ModelError::Negative(field, _)
        | ModelError::NotPositive(field, _) => field_suffix(field),
        ModelError::ReversedLimit { .. } | ModelError::WeightSum(_) => String::new(),
        ModelError::LinkCount(_) => "/links".to_owned(),
        ModelError::JointLimitCount { .. } => "/joint_limits".to_owned(),
        ModelError::TooFewVertices { polygon, .. } => polygon_suffix(polygon),
        ModelError::HolesWithoutOutline => "/holes".to_owned(),
        ModelError::TooShort { .. } => "/tf".to_owned(),
        ModelError::TooFewSamples(_) => "/samples".to_owned(),
        ModelError::NoBranches => "/branches".to_owned(),
        ModelError::RepeatedBranch { index } => format!("/branches/{index}"),
        ModelError::NoArms => "/manipulators".to_owned(),
        ModelError::RepeatedArmName { index, .. } => format!("/manipulators/{index}/name"),
        ModelError::NoCandidates => "/candidates".to_owned(),
        ModelError::RepeatedCandidateId { index, .. } => format!("/candidates/{index}/id"),
    }
}

fn polygon_suffix(polygon: Polygon) -> String {
    match polygon {
        Polygon::Outline => "/outline".to_owned(),
        Polygon::Hole(h) => format!("/holes/{h}"),
    }
}

fn field_suffix(field: Field) -> String {
    match field {
        Field::LinkLength => "/length".to_owned(),
        Field::LinkMass | Field::ObjectMass => "/mass".to_owned(),
        Field::LinkCom => "/com".to_owned(),
        Field::LinkInertia => "/inertia".to_owned(),
        Field::VelocityLimit => "/velocity_limit".to_owned(),
        Field::TorqueLimit => "/torque_limit".to_owned(),
        Field::LimitMin => "/0".to_owned(),
        Field::LimitMax => "/1".to_owned(),
        Field::Base(c) => format!("/base/{c}"),
        Field::GraspAngle => "/grasp_angle".to_owned(),
        Field::ObjectIxx => "/inertia/ixx".to_owned(),
        Field::ObjectIyy => "/inertia/iyy".to_owned(),
        Field::ObjectIzz => "/inertia/izz".to_owned(),
        Field::Vertex {
            polygon,
            vertex,
            coordinate,
        } => format!("{}/{vertex}/{coordinate}", polygon_suffix(polygon)),
        Field::T0 => "/t0".to_owned(),
        Field::Tf => "/tf".to_owned(),
        Field::Axis { axis, value } => {
            let axis = axis.as_str();
            match value {
                AxisValue::Constant => format!("/{axis}/constant"),
                AxisValue::Coefficient(i) => format!("/{axis}/quintic/{i}"),
                AxisValue::From => format!("/{axis}/rest_to_rest/from"),
                AxisValue::To => format!("/{axis}/rest_to_rest/to"),
            }
        }
        Field::Point(c) => format!("/point/{c}"),
        Field::Weight(Term::C) => "/c".to_owned(),
        Field::Weight(Term::D) => "/d".to_owned(),
        Field::Weight(Term::R) => "/r".to_owned(),
        Field::LengthScale => "/length_scale".to_owned(),
        Field::Gravity(c) => format!("/gravity/{c}"),
    }
}
