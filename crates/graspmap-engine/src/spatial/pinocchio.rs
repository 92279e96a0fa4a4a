//! The engine's kinematics and dynamics against Pinocchio, an independent
//! library: `pinocchio_data.rs` holds its numbers for fixed states of the
//! fixture arms, printed by `scripts/pinocchio_reference.py` (which builds
//! each arm from its URDF with Pinocchio's own parser).

use nalgebra::{Matrix3, Vector3};

use super::chain::Chain;
use super::dynamics::inverse_dynamics;
use super::fixtures;
use super::inertia::Inertia;
use super::kinematics::{drift, frames, jacobian_of, Joints};
use super::pinocchio_data::{
    CASES, GRAVITY, PAYLOAD_COM, PAYLOAD_MASS, PAYLOAD_POSE, PAYLOAD_TENSOR, TOOL,
};

/// One state of one arm and Pinocchio's answers, in the base link's frame.
pub struct Case {
    pub robot: &'static str,
    pub q: [f64; 6],
    pub qd: [f64; 6],
    pub qdd: [f64; 6],
    pub tool_rotation: [[f64; 3]; 3],
    pub tool_translation: [f64; 3],
    pub jacobian: [[f64; 6]; 6],
    pub drift: [f64; 6],
    pub tau: [f64; 6],
}

#[test]
fn kinematics_and_torques_equal_pinocchios_on_every_fixture_arm() {
    let payload = Inertia::new(
        PAYLOAD_MASS,
        Vector3::from(PAYLOAD_COM),
        Matrix3::from_row_slice(&PAYLOAD_TENSOR.concat()),
    )
    .expect("a valid payload");
    let tip_from_payload = fixtures::pose(PAYLOAD_POSE.0, PAYLOAD_POSE.1);
    for case in CASES {
        let mut spec = fixtures::by_name(case.robot);
        spec.tip_from_tool = fixtures::pose(TOOL.0, TOOL.1);
        let chain = Chain::new(&spec).expect("a valid fixture");
        let (q, qd, qdd) = (
            Joints::from(case.q),
            Joints::from(case.qd),
            Joints::from(case.qdd),
        );
        let f = frames(&chain, &q);
        let rot = Matrix3::from_row_slice(&case.tool_rotation.concat());
        let name = case.robot;
        assert!(
            (f.tool.rotation.matrix() - rot).abs().max() < 1e-12,
            "{name} R"
        );
        let p = Vector3::from(case.tool_translation);
        assert!(
            (f.tool.translation.vector - p).abs().max() < 1e-12,
            "{name} p"
        );
        let j = jacobian_of(&chain, &f);
        for r in 0..6 {
            for c in 0..6 {
                let e = case.jacobian[r][c];
                assert!(
                    (j[(r, c)] - e).abs() < 1e-12,
                    "{name} J[{r},{c}] {} vs {e}",
                    j[(r, c)]
                );
            }
        }
        let d = drift(&chain, &q, &qd);
        let bodies = chain.bodies_with_payload(&payload, &tip_from_payload);
        let tau = inverse_dynamics(&chain, &bodies, &q, &qd, &qdd, &Vector3::from(GRAVITY));
        for k in 0..6 {
            assert!(
                (d[k] - case.drift[k]).abs() < 1e-11,
                "{name} drift[{k}] {} vs {}",
                d[k],
                case.drift[k]
            );
            assert!(
                (tau[k] - case.tau[k]).abs() < 1e-10,
                "{name} tau[{k}] {} vs {}",
                tau[k],
                case.tau[k]
            );
        }
    }
}
