#!/usr/bin/env python3
"""Reference tracks from Pinocchio (PyPI `pin`, BSD-2-Clause) for the engine's
spatial tracking, printed as Rust data:

    python3 scripts/pinocchio_tracking.py ROBOTS_DIR > crates/graspmap-engine/src/spatial/pinocchio_tracking_data.rs

ROBOTS_DIR is `cmeel.prefix/share/example-robot-data/robots` of the PyPI
package `example-robot-data`. A UR5 (from its URDF, by Pinocchio's own
parser) with a tool frame grasps a box at a contact frame while the box
lifts, slides, rolls, pitches and turns; the arm carries half the box (mass
m/2, tensor I/2 about the box's CoM) welded to its tip link. Written from
the model's formulas with Pinocchio's kinematics and dynamics, in the arm's
base frame (the Newton steps J⁻¹ e are the same in any frame):

- the box's pose from its six polynomial axes, `R = Rz(yaw) Ry(pitch)
  Rx(roll)`, `omega = E(eta) etadot`, `alpha` by differentiating `E(eta)
  etadot`; the contact's target, twist `(v + omega × r, omega)` and its
  derivative `(a + alpha × r + omega × (omega × r), alpha)`;
- at t0, Newton's method from a seed near one elbow-up solution; at each
  later sample, Newton's method from the predictor `q + qdot Δt + qddot
  Δt²/2`: `q ← q + J⁻¹ (p* − p, log3(R* Rᵀ))` until both norms are at most
  1e-11;
- `qdot = J⁻¹ V`, `qddot = J⁻¹ (A − Jdot qdot)` (Pinocchio's classical
  acceleration of the tool frame at zero joint acceleration), `tau` by
  Pinocchio's recursive Newton-Euler with gravity.

It prints every sample's q, qdot, qddot, tau and det J.
"""
import math
import sys

import numpy as np
import pinocchio as pin

URDF = "ur_description/urdf/ur5_robot.urdf"
BASE, TIP = "base_link", "tool0"
WORLD_FROM_BASE = ((-0.6, 0.05, 0.0), (0.0, 0.0, 0.1))
TOOL = ((0.0, 0.01, 0.05), (0.0, 0.0, 0.3))
# object_from_contact: on the top face of the box, approaching downwards.
CONTACT = ((-0.12, 0.03, 0.15), (math.pi, 0.0, 0.2))
OBJECT_MASS = 2.0
OBJECT_TENSOR = ((0.03, 0.002, 0.0), (0.002, 0.04, 0.001), (0.0, 0.001, 0.05))
ARMS = 2
GRAVITY = (0.0, 0.0, -9.81)
T0, TF, SAMPLES = 0.0, 2.0, 21
# x, y, z, roll, pitch, yaw: ("rest", from, to) or ("quintic", c0..c5 in t - t0).
AXES = [
    ("rest", 0.0, 0.04),
    ("rest", -0.05, 0.05),
    ("rest", 0.2, 0.3),
    ("quintic", 0.0, 0.08, -0.02, 0.0, 0.0, 0.0),
    ("quintic", 0.05, -0.06, 0.01, 0.0, 0.0, 0.0),
    ("rest", 0.0, 0.3),
]
SEED = (0.0, -1.0, 1.5, -2.0, -1.57, 0.0)


def se3(xyz, rpy):
    return pin.SE3(pin.rpy.rpyToMatrix(*rpy), np.array(xyz))


def axis(spec, s):
    """Value, rate and acceleration at s = t - t0."""
    if spec[0] == "rest":
        h, span = spec[2] - spec[1], TF - T0
        c = [spec[1], 0.0, 0.0, 10 * h / span**3, -15 * h / span**4, 6 * h / span**5]
    else:
        c = list(spec[1:])
    p = sum(c[i] * s**i for i in range(6))
    v = sum(i * c[i] * s ** (i - 1) for i in range(1, 6))
    a = sum(i * (i - 1) * c[i] * s ** (i - 2) for i in range(2, 6))
    return p, v, a


def e_matrix(pitch, yaw):
    cy, sy, cp, sp = math.cos(yaw), math.sin(yaw), math.cos(pitch), math.sin(pitch)
    return np.array([[cy * cp, -sy, 0.0], [sy * cp, cy, 0.0], [-sp, 0.0, 1.0]])


def e_rate(pitch, yaw, pd, yd):
    cy, sy, cp, sp = math.cos(yaw), math.sin(yaw), math.cos(pitch), math.sin(pitch)
    return np.array(
        [
            [-sy * yd * cp - cy * sp * pd, -cy * yd, 0.0],
            [cy * yd * cp - sy * sp * pd, -sy * yd, 0.0],
            [-cp * pd, 0.0, 0.0],
        ]
    )


def motion(t, contact):
    """The contact's target pose, twist and its derivative, in the world."""
    ax = [axis(a, t - T0) for a in AXES]
    pos = np.array([ax[i][0] for i in range(3)])
    vel = np.array([ax[i][1] for i in range(3)])
    acc = np.array([ax[i][2] for i in range(3)])
    eta = np.array([ax[i][0] for i in range(3, 6)])
    etad = np.array([ax[i][1] for i in range(3, 6)])
    etadd = np.array([ax[i][2] for i in range(3, 6)])
    rot = pin.rpy.rpyToMatrix(*eta)
    e = e_matrix(eta[1], eta[2])
    omega = e @ etad
    alpha = e @ etadd + e_rate(eta[1], eta[2], etad[1], etad[2]) @ etad
    r = rot @ contact.translation
    target = pin.SE3(rot @ contact.rotation, pos + r)
    twist = np.concatenate([vel + np.cross(omega, r), omega])
    dtwist = np.concatenate([acc + np.cross(alpha, r) + np.cross(omega, np.cross(omega, r)), alpha])
    return target, twist, dtwist


def main():
    robots = sys.argv[1].rstrip("/") + "/"
    model = pin.buildModelFromUrdf(robots + URDF)
    assert model.nq == 6 and model.nv == 6, (model.nq, model.nv)
    fid = model.getFrameId(TIP, pin.BODY)
    fb = model.getFrameId(BASE, pin.BODY)
    parent = model.frames[fid].parentJoint
    tip_in_joint = model.frames[fid].placement
    tool_frame = model.addFrame(pin.Frame("tool", parent, fid, tip_in_joint * se3(*TOOL), pin.FrameType.OP_FRAME))
    contact = se3(*CONTACT)
    tip_from_object = se3(*TOOL) * contact.inverse()
    share = pin.Inertia(OBJECT_MASS / ARMS, np.zeros(3), np.array(OBJECT_TENSOR) / ARMS)
    model.appendBodyToJoint(parent, share, tip_in_joint * tip_from_object)
    data = model.createData()
    q = pin.neutral(model)
    pin.framesForwardKinematics(model, data, q)
    model_from_base = data.oMf[fb]
    # Everything in the base link's frame: world_from_base places it.
    base_from_world = se3(*WORLD_FROM_BASE).inverse()
    rbw = base_from_world.rotation
    model.gravity.linear = model_from_base.rotation @ rbw @ np.array(GRAVITY)

    def in_base(target, twist, dtwist):
        rot6 = np.kron(np.eye(2), model_from_base.rotation @ rbw)
        return model_from_base * base_from_world * target, rot6 @ twist, rot6 @ dtwist

    def newton(target, q):
        for step in range(51):
            pin.framesForwardKinematics(model, data, q)
            at = data.oMf[tool_frame]
            ep = target.translation - at.translation
            er = pin.log3(target.rotation @ at.rotation.T)
            if np.linalg.norm(ep) <= 1e-11 and np.linalg.norm(er) <= 1e-11:
                return q
            if step == 50:
                sys.exit("Newton did not converge")
            jac = pin.computeFrameJacobian(model, data, q, tool_frame, pin.LOCAL_WORLD_ALIGNED)
            q = q + np.linalg.solve(jac, np.concatenate([ep, er]))
        return q

    dt = (TF - T0) / (SAMPLES - 1)
    rows = []
    q = np.array(SEED)
    qd = qdd = None
    for k in range(SAMPLES):
        t = T0 + k * dt
        target, twist, dtwist = in_base(*motion(t, contact))
        start = q if k == 0 else q + qd * dt + qdd * (0.5 * dt * dt)
        q = newton(target, start)
        if k > 0 and np.max(np.abs(q - start)) > 0.5:
            sys.exit(f"tracking jumped at sample {k}")
        jac = pin.computeFrameJacobian(model, data, q, tool_frame, pin.LOCAL_WORLD_ALIGNED)
        qd = np.linalg.solve(jac, twist)
        pin.forwardKinematics(model, data, q, qd, np.zeros(6))
        pin.updateFramePlacements(model, data)
        drift = pin.getFrameClassicalAcceleration(model, data, tool_frame, pin.LOCAL_WORLD_ALIGNED)
        qdd = np.linalg.solve(jac, dtwist - np.concatenate([drift.linear, drift.angular]))
        tau = pin.rnea(model, data, q, qd, qdd)
        rows.append((t, q.copy(), qd.copy(), qdd.copy(), tau.copy(), np.linalg.det(jac)))

    num = lambda x: "std::f64::consts::PI" if x == math.pi else repr(float(x))
    fmt = lambda xs: "[" + ", ".join(num(x) for x in xs) + "]"
    pair = lambda p: f"({fmt(p[0])}, {fmt(p[1])})"
    print("// Generated by scripts/pinocchio_tracking.py from Pinocchio; do not edit.")
    print("use super::pinocchio_tracking::TrackSample;")
    print()
    print(f"pub const WORLD_FROM_BASE: ([f64; 3], [f64; 3]) = {pair(WORLD_FROM_BASE)};")
    print(f"pub const TOOL: ([f64; 3], [f64; 3]) = {pair(TOOL)};")
    print(f"pub const CONTACT: ([f64; 3], [f64; 3]) = {pair(CONTACT)};")
    print(f"pub const OBJECT_MASS: f64 = {OBJECT_MASS!r};")
    print(f"pub const OBJECT_TENSOR: [[f64; 3]; 3] = [{', '.join(fmt(r) for r in OBJECT_TENSOR)}];")
    print(f"pub const ARMS: usize = {ARMS};")
    print(f"pub const GRAVITY: [f64; 3] = {fmt(GRAVITY)};")
    print(f"pub const T0: f64 = {T0!r};")
    print(f"pub const TF: f64 = {TF!r};")
    print(f"pub const SAMPLES: usize = {SAMPLES};")
    print("pub const SAMPLES_OF_PINOCCHIO: &[TrackSample] = &[")
    for t, q, qd, qdd, tau, det in rows:
        print(f"    TrackSample {{ t: {t!r}, q: {fmt(q)}, qdot: {fmt(qd)},")
        print(f"        qddot: {fmt(qdd)}, tau: {fmt(tau)}, det_jacobian: {float(det)!r} }},")
    print("];")


if __name__ == "__main__":
    main()
