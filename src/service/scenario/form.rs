//! Planar or spatial: a scenario has one form, never both. It is spatial
//! when a manipulator carries `urdf` (or, on the command line, `urdf_file`),
//! planar otherwise; each field that belongs to the other form is reported
//! at its pointer.
//!
//! [`FORM_FIELDS`] is the one table of the fields that belong to one form
//! only; the OpenAPI document splits the wire types' schemas by it (the
//! planar and the spatial shape of each), and `misplaced` reports by it.
//! A field in no row belongs to both forms. `gravity` and a candidate's
//! `point` belong to both with a length of their form's (2 or 3 numbers).

use super::body::Fields;
use super::candidates::{WireCandidates, WireGenerator};
use super::validate::Report;
use super::wire::{WireArm, WireInertia, WireObject, WireTrajectory};
use super::FieldError;

/// A scenario's form.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Form {
    /// Three-link arms in the plane.
    Planar,
    /// Serial arms from URDF, in space.
    Spatial,
}

impl Form {
    fn as_str(self) -> &'static str {
        match self {
            Form::Planar => "planar",
            Form::Spatial => "spatial",
        }
    }

    /// How many numbers a point or gravity has in this form.
    pub fn dimensions(self) -> usize {
        match self {
            Form::Planar => 2,
            Form::Spatial => 3,
        }
    }
}

/// Where a form's field lives: which wire object holds it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Place {
    /// The scenario's (or a request's) top level.
    Scenario,
    /// A manipulator.
    Arm,
    /// `object`.
    Object,
    /// `object.inertia`.
    Inertia,
    /// `trajectory`.
    Trajectory,
    /// A listed candidate.
    Candidate,
    /// A candidate generator (its key).
    Generator,
}

/// The fields of one form only (docs/scenario.md's table of which field
/// belongs to which form, without `gravity` and `point`, whose length says
/// their form).
pub const FORM_FIELDS: &[(Place, &str, Form)] = &[
    (Place::Scenario, "branches", Form::Planar),
    (Place::Scenario, "angular_rates", Form::Spatial),
    (Place::Arm, "base", Form::Planar),
    (Place::Arm, "grasp_angle", Form::Planar),
    (Place::Arm, "links", Form::Planar),
    (Place::Arm, "joint_limits", Form::Planar),
    (Place::Arm, "urdf", Form::Spatial),
    (Place::Arm, "urdf_file", Form::Spatial),
    (Place::Arm, "base_link", Form::Spatial),
    (Place::Arm, "tip_link", Form::Spatial),
    (Place::Arm, "base_pose", Form::Spatial),
    (Place::Arm, "tool", Form::Spatial),
    (Place::Arm, "locked_joints", Form::Spatial),
    (Place::Arm, "branch_signs", Form::Spatial),
    (Place::Arm, "branches", Form::Spatial),
    (Place::Object, "outline", Form::Planar),
    (Place::Object, "holes", Form::Planar),
    (Place::Object, "box", Form::Spatial),
    (Place::Inertia, "ixy", Form::Spatial),
    (Place::Inertia, "ixz", Form::Spatial),
    (Place::Inertia, "iyz", Form::Spatial),
    (Place::Trajectory, "psi", Form::Planar),
    (Place::Trajectory, "z", Form::Spatial),
    (Place::Trajectory, "roll", Form::Spatial),
    (Place::Trajectory, "pitch", Form::Spatial),
    (Place::Trajectory, "yaw", Form::Spatial),
    (Place::Candidate, "rpy", Form::Spatial),
    (Place::Generator, "grid", Form::Planar),
    (Place::Generator, "along_outline", Form::Planar),
    (Place::Generator, "box_faces", Form::Spatial),
];

/// The form of the scenario `fields` hold.
pub(super) fn of(fields: &Fields<'_>) -> Form {
    let spatial = fields
        .manipulators
        .iter()
        .any(|a| a.urdf.is_some() || a.urdf_file.is_some());
    if spatial {
        Form::Spatial
    } else {
        Form::Planar
    }
}

/// Whether the field `name` of `place` is given.
fn given(fields: &Fields<'_>, place: Place, name: &str, index: usize) -> bool {
    let arm = |a: &WireArm| match name {
        "base" => a.base.is_some(),
        "grasp_angle" => a.grasp_angle.is_some(),
        "links" => a.links.is_some(),
        "joint_limits" => a.joint_limits.is_some(),
        "urdf" => a.urdf.is_some(),
        "urdf_file" => a.urdf_file.is_some(),
        "base_link" => a.base_link.is_some(),
        "tip_link" => a.tip_link.is_some(),
        "base_pose" => a.base_pose.is_some(),
        "tool" => a.tool.is_some(),
        "locked_joints" => a.locked_joints.is_some(),
        "branch_signs" => a.branch_signs.is_some(),
        "branches" => a.branches.is_some(),
        _ => false,
    };
    let object = |o: &WireObject| match name {
        "outline" => o.outline.is_some(),
        "holes" => o.holes.is_some(),
        "box" => o.r#box.is_some(),
        _ => false,
    };
    let inertia = |i: &WireInertia| match name {
        "ixy" => i.ixy.is_some(),
        "ixz" => i.ixz.is_some(),
        "iyz" => i.iyz.is_some(),
        _ => false,
    };
    let trajectory = |t: &WireTrajectory| match name {
        "psi" => t.psi.is_some(),
        "z" => t.z.is_some(),
        "roll" => t.roll.is_some(),
        "pitch" => t.pitch.is_some(),
        "yaw" => t.yaw.is_some(),
        _ => false,
    };
    match place {
        Place::Scenario => match name {
            "branches" => fields.branches.is_some(),
            "angular_rates" => fields.angular_rates.is_some(),
            _ => false,
        },
        Place::Arm => fields.manipulators.get(index).is_some_and(arm),
        Place::Object => object(fields.object),
        Place::Inertia => inertia(&fields.object.inertia),
        Place::Trajectory => trajectory(fields.trajectory),
        Place::Candidate => match fields.candidates {
            WireCandidates::List(list) => list
                .get(index)
                .is_some_and(|c| name == "rpy" && c.rpy.is_some()),
            WireCandidates::Generated(_) => false,
        },
        Place::Generator => match fields.candidates {
            WireCandidates::Generated(g) => {
                let key = match g {
                    WireGenerator::Grid(_) => "grid",
                    WireGenerator::AlongOutline(_) => "along_outline",
                    WireGenerator::BoxFaces(_) => "box_faces",
                };
                key == name
            }
            WireCandidates::List(_) => false,
        },
    }
}

/// Reports every field of the other form than `form`, each at its pointer
/// (under `base`), and a `gravity` or candidate `point` of the other form's
/// length.
pub(super) fn misplaced(report: &mut Report, fields: &Fields<'_>, form: Form, base: &str) {
    let why = match form {
        Form::Planar => "its manipulators carry no `urdf`",
        Form::Spatial => "its manipulators carry `urdf`",
    };
    let detail = |other: Form| {
        format!(
            "is a field of {} scenarios; this scenario is {} ({why})",
            other.as_str(),
            form.as_str()
        )
    };
    let candidates = match fields.candidates {
        WireCandidates::List(list) => list.len(),
        WireCandidates::Generated(_) => 0,
    };
    for &(place, name, field_form) in FORM_FIELDS {
        if field_form == form {
            continue;
        }
        let (count, at): (usize, Box<dyn Fn(usize) -> String>) = match place {
            Place::Scenario => (1, Box::new(|_| format!("{base}/{name}"))),
            Place::Arm => (
                fields.manipulators.len(),
                Box::new(|i| format!("{base}/manipulators/{i}/{name}")),
            ),
            Place::Object => (1, Box::new(|_| format!("{base}/object/{name}"))),
            Place::Inertia => (1, Box::new(|_| format!("{base}/object/inertia/{name}"))),
            Place::Trajectory => (1, Box::new(|_| format!("{base}/trajectory/{name}"))),
            Place::Candidate => (
                candidates,
                Box::new(|i| format!("{base}/candidates/{i}/{name}")),
            ),
            Place::Generator => (1, Box::new(|_| format!("{base}/candidates/{name}"))),
        };
        for i in 0..count {
            if given(fields, place, name, i) {
                report.push(&at(i), detail(field_form));
            }
        }
    }
    let dimensions = form.dimensions();
    let length = |what: &str, got: usize| {
        format!(
            "has {got} numbers; a {} scenario's {what} has {dimensions} ({why})",
            form.as_str()
        )
    };
    if let Some(g) = fields.gravity {
        if g.dimensions() != dimensions {
            report.push(
                &format!("{base}/gravity"),
                length("gravity", g.dimensions()),
            );
        }
    }
    if let WireCandidates::List(list) = fields.candidates {
        for (i, c) in list.iter().enumerate() {
            if c.point.dimensions() != dimensions {
                report.push(
                    &format!("{base}/candidates/{i}/point"),
                    length("candidate point", c.point.dimensions()),
                );
            }
        }
    }
}

/// The refusal of a valid spatial scenario by a call that answers planar
/// scenarios only (the planar-only `validate` of the request bodies, for
/// callers that take the planar work alone).
pub(super) fn planar_only(base: &str) -> FieldError {
    FieldError {
        pointer: format!("{base}/manipulators"),
        detail: "describe a valid spatial scenario (their manipulators carry `urdf`), which this \
                 call does not answer yet: it answers planar scenarios only"
            .to_owned(),
    }
}

impl Report {
    /// Records that the required field at `pointer` is missing (the words a
    /// missing field gets when the JSON is read), and gives nothing.
    pub(super) fn required<T>(&mut self, pointer: &str) -> Option<T> {
        self.push(pointer, "is required but missing");
        None
    }
}
