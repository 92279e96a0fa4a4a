//! The engine's checked constructors refuse what the service's rules
//! refuse, at the same place: each case breaks one of the engine's
//! invariants in the paper's scenario, once as JSON (the service's error)
//! and once in the engine's own types (the constructor's error, placed by
//! `guard::field_error` under the pointer of the value it builds).

use nalgebra::Vector2;
use serde_json::{json, Value};

use super::super::guard::field_error;
use super::{errors, paper, paper_with, valid};
use graspmap_engine::model::{
    Arm, ArmSpec, Branch, JointLimit, Link, LinkSpec, ModelError, Object, ObjectSpec, Scenario,
    Settings, SettingsSpec, Trajectory, TrajectorySpec, Weights, WeightsSpec,
};

/// The spec of a valid arm, to change.
fn arm_spec(arm: &Arm) -> ArmSpec {
    ArmSpec {
        name: arm.name().to_owned(),
        base_in_world: arm.base_in_world(),
        grasp_angle: arm.grasp_angle(),
        links: arm.links().to_vec(),
        joint_limits: arm.joint_limits().map(<[_]>::to_vec),
    }
}

fn link_spec(link: &Link) -> LinkSpec {
    LinkSpec {
        length: link.length(),
        mass: link.mass(),
        com: link.com(),
        inertia: link.inertia(),
        velocity_limit: link.velocity_limit(),
        torque_limit: link.torque_limit(),
    }
}

fn object_spec(object: &Object) -> ObjectSpec {
    let [ixx, iyy, izz] = object.inertia();
    ObjectSpec {
        mass: object.mass(),
        ixx,
        iyy,
        izz,
        outline: object.outline().map(<[_]>::to_vec),
        holes: object.holes().to_vec(),
    }
}

fn trajectory_spec(trajectory: &Trajectory) -> TrajectorySpec {
    let [x, y, psi] = trajectory.axes();
    let (t0, tf) = trajectory.span();
    TrajectorySpec {
        t0,
        tf,
        samples: trajectory.samples(),
        x,
        y,
        psi,
    }
}

fn settings_spec(settings: &Settings) -> SettingsSpec {
    SettingsSpec {
        weights: settings.weights(),
        normalization: settings.normalization(),
        dexterity: settings.dexterity(),
        power: settings.power(),
        length_scale: settings.length_scale(),
        gravity: settings.gravity(),
        branches: settings.branches().to_vec(),
        limits: settings.limits(),
    }
}

/// A case: edits of the paper's JSON, the pointer of the engine value the
/// same change breaks, and the engine constructor's error.
type Case<'a> = (Vec<(&'a str, Value)>, &'a str, ModelError);

fn refused<T: std::fmt::Debug>(built: Result<T, ModelError>) -> ModelError {
    built.expect_err("the constructor refuses it")
}

#[test]
fn every_constructor_refuses_what_the_service_refuses_at_the_same_pointer() {
    let sc = valid(&paper());
    let arm = &sc.arms()[0];
    let link = |i: usize| link_spec(&arm.links()[i]);
    let scenario_with = |arms: Vec<Arm>, candidates| {
        Scenario::new(
            sc.object().clone(),
            arms,
            sc.trajectory().clone(),
            candidates,
            sc.settings().clone(),
        )
    };
    let mut renamed = arm_spec(&sc.arms()[1]);
    renamed.name = "A".into();
    let renamed = Arm::new(renamed).expect("valid");
    let mut candidates = sc.candidates().to_vec();
    candidates[3] =
        graspmap_engine::model::Candidate::new("1".into(), candidates[3].point_in_object())
            .expect("valid");
    let limits = json!([[-1.0, 1.0], [2.0, 1.0], [-1.0, 1.0]]);
    let cases: Vec<Case> = vec![
        (
            vec![("/manipulators/0/links/1/mass", json!(0))],
            "/manipulators/0/links/1",
            refused(Link::new(LinkSpec {
                mass: 0.0,
                ..link(1)
            })),
        ),
        (
            vec![("/manipulators/0/links/2/length", json!(1e-10))],
            "/manipulators/0/links/2",
            refused(Link::new(LinkSpec {
                length: 1e-10,
                ..link(2)
            })),
        ),
        (
            vec![("/manipulators/0/links/0/inertia", json!(-1))],
            "/manipulators/0/links/0",
            refused(Link::new(LinkSpec {
                inertia: -1.0,
                ..link(0)
            })),
        ),
        (
            vec![("/manipulators/0/joint_limits", limits)],
            "/manipulators/0/joint_limits/1",
            refused(JointLimit::new(2.0..=1.0)),
        ),
        (
            vec![(
                "/manipulators/0/joint_limits",
                json!([[-1.0, 1.0], [-1.0, 1.0]]),
            )],
            "/manipulators/0",
            refused(Arm::new(ArmSpec {
                joint_limits: Some(vec![JointLimit::new(-1.0..=1.0).expect("valid"); 2]),
                ..arm_spec(arm)
            })),
        ),
        (
            vec![(
                "/manipulators/1/links",
                json!([paper()["manipulators"][1]["links"][0]]),
            )],
            "/manipulators/1",
            refused(Arm::new(ArmSpec {
                links: arm.links()[..1].to_vec(),
                ..arm_spec(&sc.arms()[1])
            })),
        ),
        (
            vec![("/object/mass", json!(-3))],
            "/object",
            refused(Object::new(ObjectSpec {
                mass: -3.0,
                ..object_spec(sc.object())
            })),
        ),
        (
            vec![("/object/inertia/izz", json!(-0.1))],
            "/object",
            refused(Object::new(ObjectSpec {
                izz: -0.1,
                ..object_spec(sc.object())
            })),
        ),
        (
            vec![("/object/outline", json!([[0, 0], [1, 0]]))],
            "/object",
            refused(Object::new(ObjectSpec {
                outline: Some(vec![Vector2::zeros(), Vector2::new(1.0, 0.0)]),
                ..object_spec(sc.object())
            })),
        ),
        (
            vec![("/trajectory/tf", json!(0))],
            "/trajectory",
            refused(Trajectory::new(TrajectorySpec {
                tf: 0.0,
                ..trajectory_spec(sc.trajectory())
            })),
        ),
        (
            vec![("/trajectory/samples", json!(1))],
            "/trajectory",
            refused(Trajectory::new(TrajectorySpec {
                samples: 1,
                ..trajectory_spec(sc.trajectory())
            })),
        ),
        (
            vec![("/weights", json!({"c": 0.5, "d": 0.5, "r": 0.5}))],
            "/weights",
            refused(Weights::new(WeightsSpec {
                c: 0.5,
                d: 0.5,
                r: 0.5,
            })),
        ),
        (
            vec![("/weights", json!({"c": 0.6, "d": -0.1, "r": 0.5}))],
            "/weights",
            refused(Weights::new(WeightsSpec {
                c: 0.6,
                d: -0.1,
                r: 0.5,
            })),
        ),
        (
            vec![("/length_scale", json!(0))],
            "",
            refused(Settings::new(SettingsSpec {
                length_scale: 0.0,
                ..settings_spec(sc.settings())
            })),
        ),
        (
            vec![("/branches", json!([]))],
            "",
            refused(Settings::new(SettingsSpec {
                branches: vec![],
                ..settings_spec(sc.settings())
            })),
        ),
        (
            vec![("/branches", json!(["negative", "negative"]))],
            "",
            refused(Settings::new(SettingsSpec {
                branches: vec![Branch::Negative, Branch::Negative],
                ..settings_spec(sc.settings())
            })),
        ),
        (
            vec![("/manipulators/1/name", json!("A"))],
            "",
            refused(scenario_with(
                vec![arm.clone(), renamed],
                sc.candidates().to_vec(),
            )),
        ),
        (
            vec![("/candidates/3/id", json!("1"))],
            "",
            refused(scenario_with(sc.arms().to_vec(), candidates)),
        ),
        (
            vec![("/candidates", json!([]))],
            "",
            refused(scenario_with(sc.arms().to_vec(), vec![])),
        ),
        (
            vec![("/manipulators", json!([]))],
            "",
            refused(scenario_with(vec![], sc.candidates().to_vec())),
        ),
    ];
    for (edits, context, error) in cases {
        let service = errors(&paper_with(&edits));
        let engine = field_error(context, &error);
        assert!(
            service.iter().any(|e| e.pointer == engine.pointer),
            "{edits:?}: the engine refuses at {} ({}), the service at {service:?}",
            engine.pointer,
            engine.detail
        );
    }
}

#[test]
fn holes_without_an_outline_are_refused_by_both_at_the_holes() {
    let mut doc = paper();
    doc["object"]
        .as_object_mut()
        .expect("an object")
        .remove("outline");
    doc["object"]["holes"] = json!([[[0, 0], [0.01, 0], [0, 0.01]]]);
    let sc = valid(&paper());
    let error = refused(Object::new(ObjectSpec {
        outline: None,
        holes: vec![vec![
            Vector2::zeros(),
            Vector2::new(0.01, 0.0),
            Vector2::new(0.0, 0.01),
        ]],
        ..object_spec(sc.object())
    }));
    let engine = field_error("/object", &error);
    let service = errors(&doc);
    assert!(
        service.iter().any(|e| e.pointer == engine.pointer),
        "{service:?} vs {engine:?}"
    );
}
