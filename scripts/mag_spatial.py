#!/usr/bin/env python3
"""The spatial MAG index written again on Pinocchio, from the model alone.

An independent implementation of what graspmap computes for spatial scenarios
(docs/model.md, docs/scenario.md): arms read from URDF, the 6 x 6n grasp
matrix, every inverse-kinematics solution at t0, tracking along the task,
the reasons, D, power, normalisation and the answers of `evaluate` and
`pairs`. It shares no code with graspmap and is organised differently:

- the URDF is read with ElementTree only to settle what the model says the
  file means (the chain, active, locked and held joints, limits); the text
  handed to Pinocchio is the same file with its axes normalised, continuous
  joints made revolute without limits and <mimic> removed, and Pinocchio's
  own URDF reader builds the tree. Every joint but the six active ones is
  locked by pinocchio.buildReducedModel at its held value, which merges the
  links riding on it into the bodies;
- forward kinematics, the tool Jacobian, the drift term (the tool origin's
  classical acceleration at zero joint acceleration) and the torques
  (recursive Newton-Euler with gravity and the object's share as a body on
  the last joint) are Pinocchio's;
- every IK solution at t0 by an exhaustive numerical search: 4,096 fixed
  pseudo-random starts over the joints' periods (seeded, so deterministic),
  a damped Newton step batched over all starts in numpy on the same chain
  (its transforms taken from Pinocchio's model and checked against it), then
  every start that converged polished by plain Newton on Pinocchio's
  kinematics to 1e-11 and deduplicated modulo 2 pi. The search is shown to
  be complete on the example arms by `--self-check` (8 solutions for a UR5 at
  interior poses, the same set from 8 times as many starts, the known joint
  vector among them);
- the normalisation over a pair set by counting each arm configuration's
  feasible partners, as scripts/mag_numpy.py does in the plane.

Usage:
  mag_spatial.py evaluate SCENARIO.json [--manipulator NAME]
  mag_spatial.py pairs SCENARIO.json [--arms A,B] [--top N]
  mag_spatial.py --self-check EXAMPLES_DIR   (the URDFs under EXAMPLES_DIR/urdf)
prints JSON shaped like graspmap's answers (urdf_file read relative to the
scenario file).
"""

import functools
import itertools
import json
import math
import os
import sys
import xml.etree.ElementTree as ET

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
import numpy as np  # noqa: E402
import pinocchio as pin  # noqa: E402

REASONS = ("unreachable", "singular", "joint_limit", "velocity_limit", "torque_limit")
TWO_PI = 2 * math.pi
NEWTON_TOL = 1e-11
SOLUTION_TOL = 1e-10
SINGULAR = 1e-9
SAME = 1e-7
EQUAL = 1e-9
LIMIT_SLACK = 1e-9
JUMP = 0.5
SEARCH_STARTS = 4096


# --- small geometry ---------------------------------------------------------------


def rpy_matrix(rpy):
    r, p, y = (float(v) for v in rpy)
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1.0]])
    ry = np.array([[cp, 0, sp], [0, 1.0, 0], [-sp, 0, cp]])
    rx = np.array([[1.0, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return rz @ ry @ rx


def pose(spec):
    """An {"xyz", "rpy"} object (absent: identity) as a pin.SE3."""
    spec = spec or {}
    return pin.SE3(rpy_matrix(spec.get("rpy") or [0, 0, 0]), np.array(spec.get("xyz") or [0, 0, 0], dtype=float))


def cross(a, b):
    """a x b of two 3-vectors (np.cross costs microseconds on vectors this small)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def skew(v):
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0.0]])


def zyx_rpy(R):
    c = math.hypot(R[0, 0], R[1, 0])
    pitch = math.atan2(-R[2, 0], c)
    if c > 1e-9:
        return [math.atan2(R[2, 1], R[2, 2]), pitch, math.atan2(R[1, 0], R[0, 0])]
    return [math.atan2(-R[1, 2], R[1, 1]), pitch, 0.0]


# --- the trajectory -----------------------------------------------------------------


def axis_series(spec, s, span):
    """Value, rate, acceleration of one axis at s = t - t0 (arrays)."""
    spec = spec or {"constant": 0.0}
    if "constant" in spec:
        v = float(spec["constant"])
        return np.full_like(s, v), np.zeros_like(s), np.zeros_like(s)
    if "rest_to_rest" in spec:
        v0, v1 = float(spec["rest_to_rest"]["from"]), float(spec["rest_to_rest"]["to"])
        d = v1 - v0
        a = [v0, 0.0, 0.0, 10 * d / span**3, -15 * d / span**4, 6 * d / span**5]
    else:
        a = [float(x) for x in spec["quintic"]]
    p = sum(a[k] * s**k for k in range(6))
    v = sum(k * a[k] * s ** (k - 1) for k in range(1, 6))
    acc = sum(k * (k - 1) * a[k] * s ** (k - 2) for k in range(2, 6))
    return p, v, acc


class Task:
    """The object's motion at the samples: position, rotation, twist and its derivative."""

    def __init__(self, tr):
        self.t0, self.tf, self.n = float(tr["t0"]), float(tr["tf"]), int(tr["samples"])
        k = np.arange(self.n)
        self.t = self.t0 + k * (self.tf - self.t0) / (self.n - 1)
        s = self.t - self.t0
        span = self.tf - self.t0
        ax = {name: axis_series(tr.get(name), s, span) for name in ("x", "y", "z", "roll", "pitch", "yaw")}
        self.c = np.stack([ax[a][0] for a in "xyz"], axis=-1)
        self.v = np.stack([ax[a][1] for a in "xyz"], axis=-1)
        self.a = np.stack([ax[a][2] for a in "xyz"], axis=-1)
        eta = np.stack([ax[a][0] for a in ("roll", "pitch", "yaw")], axis=-1)
        etad = np.stack([ax[a][1] for a in ("roll", "pitch", "yaw")], axis=-1)
        etadd = np.stack([ax[a][2] for a in ("roll", "pitch", "yaw")], axis=-1)
        self.pitch = eta[:, 1]
        self.R = np.array([rpy_matrix(e) for e in eta])
        self.omega = np.zeros((self.n, 3))
        self.alpha = np.zeros((self.n, 3))
        for i in range(self.n):
            _, p, y = eta[i]
            _, pd, yd = etad[i]
            cp, sp, cy, sy = math.cos(p), math.sin(p), math.cos(y), math.sin(y)
            E = np.array([[cy * cp, -sy, 0.0], [sy * cp, cy, 0.0], [-sp, 0.0, 1.0]])
            Ed = np.array(
                [
                    [-sy * cp * yd - cy * sp * pd, -cy * yd, 0.0],
                    [cy * cp * yd - sy * sp * pd, -sy * yd, 0.0],
                    [-cp * pd, 0.0, 0.0],
                ]
            )
            self.omega[i] = E @ etad[i]
            self.alpha[i] = E @ etadd[i] + Ed @ etad[i]
        w = np.ones(self.n)
        w[0] = w[-1] = 0.5
        self.w = w / (self.n - 1)

    def contact(self, point, R_c):
        """Target tool poses and the contact twist and its derivative for one candidate."""
        p = np.asarray(point, dtype=float)
        r = self.R @ p  # (n, 3)
        pos = self.c + r
        rot = self.R @ R_c
        om, al = self.omega, self.alpha
        V = np.concatenate([self.v + np.cross(om, r), om], axis=-1)
        A = np.concatenate([self.a + np.cross(al, r) + np.cross(om, np.cross(om, r)), al], axis=-1)
        return pos, rot, V, A


# --- the arm from URDF --------------------------------------------------------------


class UrdfArm:
    """One spatial manipulator: Pinocchio's reduced model of its six active joints."""

    def __init__(self, man, scenario_dir):
        self.name = man["name"]
        text = man.get("urdf")
        if text is None:
            with open(os.path.join(scenario_dir, man["urdf_file"]), encoding="utf-8") as f:
                text = f.read()
        root = ET.fromstring(text)
        links = [e.get("name") for e in root if e.tag == "link"]
        joints = {}
        for e in root:
            if e.tag != "joint":
                continue
            j = {"name": e.get("name"), "type": e.get("type")}
            j["parent"] = e.find("parent").get("link")
            j["child"] = e.find("child").get("link")
            lim = e.find("limit")
            g = (lambda k: float(lim.get(k)) if lim is not None and lim.get(k) is not None else None)
            j["lower"], j["upper"] = g("lower") or 0.0, g("upper") or 0.0
            vel, eff = g("velocity"), g("effort")
            j["velocity"] = vel if vel is not None and vel > 0 else None
            j["effort"] = eff if eff is not None and eff > 0 else None
            mim = e.find("mimic")
            if mim is not None:
                j["mimic"] = (
                    mim.get("joint"),
                    float(mim.get("multiplier") or 1.0),
                    float(mim.get("offset") or 0.0),
                )
            joints[j["name"]] = j
        by_child = {j["child"]: j for j in joints.values()}
        root_link = next(l for l in links if l not in by_child)
        self.base_link = man.get("base_link") or root_link
        self.tip_link = man["tip_link"]
        chain = []
        link = self.tip_link
        while link != self.base_link:
            j = by_child[link]
            chain.append(j["name"])
            link = j["parent"]
        chain.reverse()
        locked = {k: float(v) for k, v in (man.get("locked_joints") or {}).items()}
        movable = [n for n in chain if joints[n]["type"] != "fixed"]
        self.active = [n for n in movable if n not in locked]
        assert len(self.active) == 6, f"{self.name}: {len(self.active)} active joints"
        self.joints = [joints[n] for n in self.active]
        # Held values: locked, else a mimic's master times multiplier plus offset, else 0.
        held = {}

        def value(name, depth=0):
            if name in locked:
                return locked[name]
            jj = joints[name]
            if "mimic" in jj and depth < 64:
                master, mult, off = jj["mimic"]
                return value(master, depth + 1) * mult + off
            return 0.0

        for n, jj in joints.items():
            if jj["type"] != "fixed" and n not in self.active:
                held[n] = value(n)
        # The text Pinocchio reads.
        for e in root:
            if e.tag != "joint":
                continue
            ax = e.find("axis")
            if e.get("type") in ("revolute", "continuous", "prismatic"):
                xyz = np.array([float(v) for v in ax.get("xyz").split()]) if ax is not None else np.array([1.0, 0, 0])
                xyz = xyz / np.linalg.norm(xyz)
                if ax is None:
                    ax = ET.SubElement(e, "axis")
                ax.set("xyz", " ".join(repr(float(v)) for v in xyz))
            if e.get("type") == "continuous":
                e.set("type", "revolute")
                lim = e.find("limit")
                if lim is None:
                    lim = ET.SubElement(e, "limit")
                lim.set("lower", "-1e9")
                lim.set("upper", "1e9")
                lim.set("effort", lim.get("effort") or "0")
                lim.set("velocity", lim.get("velocity") or "0")
            for m in e.findall("mimic"):
                e.remove(m)
        for e in list(root):
            if e.tag not in ("link", "joint"):
                root.remove(e)
        full = pin.buildModelFromXML(ET.tostring(root, encoding="unicode"))
        q_full = pin.neutral(full)
        lock_ids = []
        for jid in range(1, full.njoints):
            n = full.names[jid]
            if n in self.active:
                continue
            lock_ids.append(jid)
            q_full[full.joints[jid].idx_q] = held.get(n, 0.0)
        model = pin.buildReducedModel(full, lock_ids, q_full)
        assert list(model.names)[1:] == self.active, (list(model.names), self.active)
        self.model = model
        self.data = model.createData()
        tip = model.frames[model.getFrameId(self.tip_link)]
        assert tip.parentJoint == 6
        self.joint_from_tip = tip.placement
        self.joint_from_tool = tip.placement * pose(man.get("tool"))
        pin.framesForwardKinematics(model, self.data, pin.neutral(model))
        universe_from_base = self.data.oMf[model.getFrameId(self.base_link)]
        self.world_from_universe = pose(man.get("base_pose")) * universe_from_base.inverse()
        self.Rwu = self.world_from_universe.rotation.copy()
        self.last_inertia = pin.Inertia(model.inertias[6])
        self.revolute = [j["type"] in ("revolute", "continuous") for j in self.joints]
        self.limited = [j["type"] in ("revolute", "prismatic") for j in self.joints]
        self.lower = np.array([j["lower"] for j in self.joints])
        self.upper = np.array([j["upper"] for j in self.joints])
        self.mid = np.array(
            [(j["lower"] + j["upper"]) / 2 if j["type"] == "revolute" else 0.0 for j in self.joints]
        )
        self.vel_limit = [j["velocity"] for j in self.joints]
        self.tor_limit = [j["effort"] for j in self.joints]
        self.branch_signs = list(man.get("branch_signs") or [])
        self.branches = man.get("branches")
        self._chain_for_search()

    # Pinocchio's kinematics, in the world frame.

    def fk(self, q):
        """World pose of the tool (p, R) and its 6 x 6 Jacobian (linear rows first)."""
        m, d = self.model, self.data
        pin.computeJointJacobians(m, d, q)
        oMj = d.oMi[6]
        oMt = oMj * self.joint_from_tool
        Jj = pin.getJointJacobian(m, d, 6, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        lin = Jj[:3] - skew(oMt.translation - oMj.translation) @ Jj[3:]
        J = np.vstack([self.Rwu @ lin, self.Rwu @ Jj[3:]])
        w = self.world_from_universe * oMt
        return w.translation.copy(), w.rotation.copy(), J

    def drift(self, q, qd):
        """Jdot qdot: the tool origin's classical acceleration and the angular one at qddot = 0."""
        m, d = self.model, self.data
        pin.forwardKinematics(m, d, q, qd, np.zeros(6))
        v, a = d.v[6], d.a[6]
        r = self.joint_from_tool.translation
        w = v.angular
        lin = a.linear + cross(a.angular, r) + cross(w, v.linear + cross(w, r))
        R = self.Rwu @ d.oMi[6].rotation
        return np.concatenate([R @ lin, R @ a.angular])

    def set_share(self, joint_from_object, mass, inertia):
        body = pin.Inertia(mass, np.zeros(3), inertia)
        self.model.inertias[6] = self.last_inertia + joint_from_object.act(body)

    def set_gravity(self, g_world):
        self.model.gravity = pin.Motion(self.Rwu.T @ np.asarray(g_world, dtype=float), np.zeros(3))

    def rnea(self, q, qd, qdd):
        return pin.rnea(self.model, self.data, q, qd, qdd).copy()

    # The same chain in numpy, batched over many starts (the IK search only).

    def _chain_for_search(self):
        m, d = self.model, self.data
        q = pin.neutral(m)
        pin.computeJointJacobians(m, d, q)
        self.placements = []
        self.axes = []
        for i in range(1, 7):
            M = m.jointPlacements[i]
            col = pin.getJointJacobian(m, d, i, pin.ReferenceFrame.LOCAL)[:, i - 1]
            self.placements.append((M.rotation.copy(), M.translation.copy()))
            self.axes.append(col[3:].copy() if self.revolute[i - 1] else col[:3].copy())
        self.tool_R = self.joint_from_tool.rotation.copy()
        self.tool_t = self.joint_from_tool.translation.copy()

    def fk_batch(self, Q):
        """fk for a batch of joint vectors (B, 6): tool positions, rotations, Jacobians."""
        B = Q.shape[0]

        def rmul(R, M):  # (B, 3, 3) @ constant (3, 3)
            return (R.reshape(B * 3, 3) @ M).reshape(B, 3, 3)

        def rvec(R, v):  # (B, 3, 3) @ constant (3,)
            return (R.reshape(B * 3, 3) @ v).reshape(B, 3)

        R = np.broadcast_to(self.Rwu, (B, 3, 3)).copy()
        p = np.broadcast_to(self.world_from_universe.translation, (B, 3)).copy()
        zs, os_ = [], []
        for i in range(6):
            Rp, tp = self.placements[i]
            p = p + rvec(R, tp)
            R = rmul(R, Rp)
            ax = self.axes[i]
            z = rvec(R, ax)
            zs.append(z)
            if self.revolute[i]:
                c, s = np.cos(Q[:, i]), np.sin(Q[:, i])
                K = skew(ax)
                os_.append(p)
                R = R + s[:, None, None] * rmul(R, K) + (1 - c)[:, None, None] * rmul(R, K @ K)
            else:
                os_.append(None)
                p = p + z * Q[:, i : i + 1]
        pt = p + rvec(R, self.tool_t)
        Rt = rmul(R, self.tool_R)
        J = np.zeros((B, 6, 6))
        for i in range(6):
            if self.revolute[i]:
                J[:, :3, i] = np.cross(zs[i], pt - os_[i])
                J[:, 3:, i] = zs[i]
            else:
                J[:, :3, i] = zs[i]
        return pt, Rt, J


def rot_error(Rt, R):
    """log3(Rt R^T) as a vector, batched or not."""
    if Rt.ndim == 2 and R.ndim == 2:
        return pin.log3(Rt @ R.T)
    E = Rt @ np.swapaxes(R, -1, -2)
    v = 0.5 * np.stack([E[..., 2, 1] - E[..., 1, 2], E[..., 0, 2] - E[..., 2, 0], E[..., 1, 0] - E[..., 0, 1]], -1)
    cos = np.clip((np.trace(E, axis1=-2, axis2=-1) - 1) / 2, -1, 1)
    ang = np.arccos(cos)
    s = np.linalg.norm(v, axis=-1)
    f = np.where(s > 1e-12, ang / np.maximum(s, 1e-300), 1.0)
    return v * f[..., None]


def sv_ratio(J):
    s = np.linalg.svd(J, compute_uv=False)
    return s[-1] / s[0] if s[0] > 0 else 0.0


def newton(arm, q, p_t, R_t, steps=50):
    """The model's Newton iteration (docs/model.md): tested before each step and after the last; returns (q, converged, J)."""
    q = q.copy()
    for it in range(steps + 1):
        p, R, J = arm.fk(q)
        ep = p_t - p
        eR = pin.log3(R_t @ R.T)
        if np.linalg.norm(ep) <= NEWTON_TOL and np.linalg.norm(eR) <= NEWTON_TOL:
            return q, True, J
        if it == steps:
            return q, False, J
        try:
            q = q + np.linalg.solve(J, np.concatenate([ep, eR]))
        except np.linalg.LinAlgError:
            return q, False, J
    return q, False, J


# --- every IK solution at t0 -----------------------------------------------------------


def search_starts(arm, count, seed=14):
    rng = np.random.default_rng(seed)
    Q = np.empty((count, 6))
    for j in range(6):
        if arm.revolute[j]:
            Q[:, j] = rng.uniform(-math.pi, math.pi, count)
        else:
            Q[:, j] = rng.uniform(arm.lower[j], arm.upper[j], count)
    return Q


def ik_search(arm, p_t, R_t, starts=SEARCH_STARTS):
    """Every joint vector that reaches (p_t, R_t); returns (nonsingular list, any singular found)."""
    Q = search_starts(arm, starts)
    done = []
    for it in range(60):
        p, R, J = arm.fk_batch(Q)
        e = np.concatenate([p_t[None] - p, rot_error(R_t[None], R)], axis=-1)
        err = np.linalg.norm(e, axis=-1)
        conv = err < 1e-9
        done.append(Q[conv])
        Q, J, e = Q[~conv], J[~conv], e[~conv]
        if not len(Q):
            break
        lam = 1e-2 if it < 20 else 1e-7  # damped while far, then Newton's step
        JT = np.swapaxes(J, 1, 2)
        dq = (JT @ np.linalg.solve(J @ JT + (lam**2) * np.eye(6)[None], e[..., None]))[..., 0]
        n = np.linalg.norm(dq, axis=-1, keepdims=True)
        Q = Q + dq * np.minimum(1.0, 0.4 / np.maximum(n, 1e-300))
    if len(Q):
        p, R, J = arm.fk_batch(Q)
        err = np.linalg.norm(p_t[None] - p, axis=-1) + np.linalg.norm(rot_error(R_t[None], R), axis=-1)
        done.append(Q[err < 1e-6])  # slow convergence: next to a singular solution
    conv_Q = np.concatenate(done)
    found = []
    singular = False
    rev = np.array(arm.revolute)
    pool = conv_Q.copy()
    pool[:, rev] = np.arctan2(np.sin(pool[:, rev]), np.cos(pool[:, rev]))
    while len(pool):
        q = pool[0]
        q2, ok, Jq = newton(arm, q, p_t, R_t)
        q2 = wrap_revolute(arm, q2)
        d = pool - q2[None]
        d[:, rev] = (d[:, rev] + math.pi) % TWO_PI - math.pi
        near = np.max(np.abs(d), axis=1) < 1e-3
        near[0] = True
        pool = pool[~near]
        if not ok:
            # Newton stalls only next to a singular pose; tell it from a miss by its residual.
            pp, RR, Jq = arm.fk(q2)
            if np.linalg.norm(p_t - pp) < 1e-8 and sv_ratio(Jq) < 1e-6:
                singular = True
            continue
        if any(np.max(np.abs(angle_diff(arm, q2, f))) < SAME for f in found):
            continue
        if sv_ratio(Jq) < SINGULAR:
            singular = True
            continue
        if not all(
            arm.lower[j] - LIMIT_SLACK <= q2[j] <= arm.upper[j] + LIMIT_SLACK for j in range(6) if not arm.revolute[j]
        ):
            continue
        found.append(q2)
    return found, singular


def wrap_revolute(arm, q):
    q = q.copy()
    for j in range(6):
        if arm.revolute[j]:
            q[j] = math.atan2(math.sin(q[j]), math.cos(q[j]))
    return q


def angle_diff(arm, a, b):
    d = a - b
    for j in range(6):
        if arm.revolute[j]:
            d[j] = (d[j] + math.pi) % TWO_PI - math.pi
    return d


def representative(arm, q):
    """A solution's representative (docs/model.md): mid + w, w reduced into [-pi, pi), lowered by 2 pi above pi - 1e-9."""
    rep = q.copy()
    w = np.zeros(6)
    for j in range(6):
        if arm.revolute[j]:
            x = q[j] - arm.mid[j]
            x = x - TWO_PI * math.floor((x + math.pi) / TWO_PI)
            if x >= math.pi:
                x -= TWO_PI
            if x > math.pi - 1e-9:
                x -= TWO_PI
            w[j] = x
            rep[j] = arm.mid[j] + x
        else:
            w[j] = q[j]
    return rep, w


def lex_cmp(a, b):
    for x, y in zip(a, b):
        if abs(x - y) <= EQUAL:
            continue
        return -1 if x < y else 1
    return 0


def solutions_at_t0(arm, p_t, R_t, starts=SEARCH_STARTS):
    """Listed solutions in order: [(rep, w)], and whether any singular solution exists."""
    found, singular = ik_search(arm, p_t, R_t, starts)
    reps = [representative(arm, q) for q in found]
    reps.sort(key=functools.cmp_to_key(lambda x, y: lex_cmp(x[0], y[0])))
    return reps, singular


def branch_label(arm, w):
    if not arm.branch_signs:
        return "all"
    return "".join("+" if w[arm.active.index(n)] > -1e-9 else "-" for n in arm.branch_signs)


# --- tracking ---------------------------------------------------------------------------


class Track:
    """One arm configuration along the task (kinematics; torques per share)."""

    def __init__(self, arm, task, target, rep, checks, euler):
        pos, rot, V, A = target
        n = task.n
        self.q = np.zeros((n, 6))
        self.qd = np.zeros((n, 6))
        self.qdd = np.zeros((n, 6))
        self.detJ = np.zeros(n)
        self.fail = None  # (sample, reason index) of the share-independent checks
        q = rep.copy()
        prev_det = None
        dt = (task.tf - task.t0) / (n - 1)
        for k in range(n):
            reason = None
            if k == 0:
                q, ok, J = newton(arm, q, pos[0], rot[0])
                if not ok:
                    reason = 0
            else:
                pred = self.q[k - 1] + self.qd[k - 1] * dt + self.qdd[k - 1] * dt * dt / 2
                q, ok, J = newton(arm, pred, pos[k], rot[k])
                if not ok or np.max(np.abs(q - pred)) > JUMP:
                    reason = 0
            if reason is None:
                det = np.linalg.det(J)
                if (prev_det is not None and det * prev_det < 0) or sv_ratio(J) < SINGULAR:
                    reason = 1
                elif euler and abs(math.cos(task.pitch[k])) < 1e-6:
                    reason = 1
                prev_det = det
            if reason is None and checks["position"]:
                for j in range(6):
                    if arm.limited[j] and (q[j] < arm.lower[j] - LIMIT_SLACK or q[j] > arm.upper[j] + LIMIT_SLACK):
                        reason = 2
            if reason is None:
                qd = np.linalg.solve(J, V[k])
                qdd = np.linalg.solve(J, A[k] - arm.drift(q, qd))
                self.q[k], self.qd[k], self.qdd[k], self.detJ[k] = q, qd, qdd, det
                if checks["velocity"] and any(
                    lim is not None and abs(qd[j]) > lim for j, lim in enumerate(arm.vel_limit)
                ):
                    reason = 3
            if reason is not None:
                self.fail = (k, reason)
                self.end = k
                return
        self.end = n

    def with_share(self, arm, share, checks, power):
        """Torques up to the first failure; returns a dict of the configuration's series."""
        arm.set_share(*share)
        n_ok = self.end  # samples with rates (the failing sample has none)
        tau = np.zeros((len(self.q), 6))
        fail = self.fail
        for k in range(n_ok):
            tau[k] = arm.rnea(self.q[k], self.qd[k], self.qdd[k])
            if checks["torque"] and any(
                lim is not None and abs(tau[k, j]) > lim for j, lim in enumerate(arm.tor_limit)
            ):
                fail = (k, 4)
                break
        out = {"fail": fail}
        if fail is None:
            qd = self.qd
            out["q"], out["qd"], out["qdd"], out["tau"] = self.q, qd, self.qdd, tau
            out["D"] = self.detJ**2
            out["P"] = np.abs(np.sum(qd * tau, -1)) if power == "net" else np.sum(np.abs(qd * tau), -1)
            vr = [np.max(np.abs(qd[:, j])) / lim for j, lim in enumerate(arm.vel_limit) if lim is not None]
            tr = [np.max(np.abs(tau[:, j])) / lim for j, lim in enumerate(arm.tor_limit) if lim is not None]
            out["peak_v"] = max(vr) if vr else None
            out["peak_t"] = max(tr) if tr else None
        return out


# --- the scenario -----------------------------------------------------------------------


def box_faces(box, gen):
    lx, ly, lz = (float(v) for v in box["size"])
    spacing = float(gen["spacing"])
    rolls = [float(r) for r in (gen.get("rolls") or [0.0])]
    size = {0: lx, 1: ly, 2: lz}
    out = []
    for axis_i, sign in ((0, 1), (0, -1), (1, 1), (1, -1), (2, 1), (2, -1)):
        inplane = [a for a in range(3) if a != axis_i]
        z = np.zeros(3)
        z[axis_i] = -sign  # into the object
        x = np.array([0, 0, 1.0]) if axis_i != 2 else np.array([1.0, 0, 0])
        y = np.cross(z, x)
        R0 = np.stack([x, y, z], axis=1)
        ea, eb = size[inplane[0]], size[inplane[1]]
        na = max(1, math.floor(ea / spacing + 1e-9))
        nb = max(1, math.floor(eb / spacing + 1e-9))
        for i in range(na):
            for j in range(nb):
                p = np.zeros(3)
                p[axis_i] = sign * size[axis_i] / 2
                p[inplane[0]] = -ea / 2 + (i + 0.5) * ea / na
                p[inplane[1]] = -eb / 2 + (j + 0.5) * eb / nb
                for r in rolls:
                    Rr = np.array([[math.cos(r), -math.sin(r), 0], [math.sin(r), math.cos(r), 0], [0, 0, 1.0]])
                    out.append((p.copy(), R0 @ Rr))
    return [{"id": str(i + 1), "point": p.tolist(), "R": R, "rpy": zyx_rpy(R)} for i, (p, R) in enumerate(out)]


class Scenario:
    def __init__(self, doc, scenario_dir="."):
        self.doc = doc
        self.task = Task(doc["trajectory"])
        obj = doc["object"]
        self.m_obj = float(obj["mass"])
        it = obj["inertia"]
        g = lambda k: float(it.get(k) or 0.0)
        self.I_obj = np.array(
            [[g("ixx"), g("ixy"), g("ixz")], [g("ixy"), g("iyy"), g("iyz")], [g("ixz"), g("iyz"), g("izz")]]
        )
        cands = doc["candidates"]
        if isinstance(cands, dict):
            self.cands = box_faces(obj["box"], cands["box_faces"])
        else:
            self.cands = []
            for i, c in enumerate(cands):
                rpy = [float(v) for v in (c.get("rpy") or [0.0, 0.0, 0.0])]
                cid = c.get("id")
                self.cands.append(
                    {"id": str(i + 1) if cid is None else cid, "point": [float(v) for v in c["point"]],
                     "R": rpy_matrix(rpy), "rpy": rpy}
                )
        wts = doc.get("weights") or {"c": 1 / 3, "d": 1 / 3, "r": 1 / 3}
        self.W = (float(wts["c"]), float(wts["d"]), float(wts["r"]))
        self.normalization = doc.get("normalization") or "global"
        self.dexterity = doc.get("dexterity") or "contact"
        self.power = doc.get("power") or "net"
        self.gravity = [float(v) for v in (doc.get("gravity") or [0.0, 0.0, -9.81])]
        self.length_scale = float(doc.get("length_scale") or 1.0)
        self.euler = (doc.get("angular_rates") or "velocity") == "euler"
        lim = doc.get("limits") or {}
        self.checks = {k: (lim.get(k) is not False) for k in ("position", "velocity", "torque")}
        self.arm_docs = {m["name"]: m for m in doc["manipulators"]}
        self.arm_order = [m["name"] for m in doc["manipulators"]]
        self.dir = scenario_dir
        self.targets = [self.task.contact(c["point"], c["R"]) for c in self.cands]
        self._arms = {}
        self._sol = {}
        self._tracks = {}
        self._shares = {}
        # cos(pitch)^2, the Euler reading's factor of D
        self.cos2 = np.cos(self.task.pitch) ** 2 if self.euler else np.ones(self.task.n)

    def arm(self, name):
        if name not in self._arms:
            a = UrdfArm(self.arm_docs[name], self.dir)
            a.set_gravity(self.gravity)
            self._arms[name] = a
        return self._arms[name]

    def solutions(self, name):
        """Per candidate: (listed [(number, label, rep, w)] on requested branches, all labels, no-solution reason)."""
        if name in self._sol:
            return self._sol[name]
        arm = self.arm(name)
        out = []
        for pos, rot, _, _ in self.targets:
            reps, singular = solutions_at_t0(arm, pos[0], rot[0])
            listed = [(i, branch_label(arm, w), rep, w) for i, (rep, w) in enumerate(reps)]
            out.append({"all": listed, "none": None if reps else ("singular" if singular else "unreachable")})
        labels = sorted({l for c in out for (_, l, _, _) in c["all"]})
        requested = arm.branches if arm.branches is not None else labels
        for c in out:
            c["listed"] = [s for s in c["all"] if s[1] in requested]
        self._sol[name] = (out, list(requested))
        return self._sol[name]

    def configs(self, name, n_share):
        """Arm configurations (candidate, solution): their series for the object's share m/n."""
        key = (name, n_share)
        if key in self._shares:
            return self._shares[key]
        arm = self.arm(name)
        sols, _ = self.solutions(name)
        res = {}
        for ci, c in enumerate(sols):
            Rc = self.cands[ci]["R"]
            object_from_contact = pin.SE3(Rc, np.array(self.cands[ci]["point"]))
            joint_from_object = arm.joint_from_tool * object_from_contact.inverse()
            share = (joint_from_object, self.m_obj / n_share, self.I_obj / n_share)
            for number, label, rep, w in c["listed"]:
                tk = (name, ci, number)
                if tk not in self._tracks:
                    self._tracks[tk] = Track(arm, self.task, self.targets[ci], rep, self.checks, self.euler)
                res[(ci, number)] = self._tracks[tk].with_share(arm, share, self.checks, self.power)
                res[(ci, number)]["label"] = label
        self._shares[key] = res
        return res

    def gram(self, points_R):
        """G G^T (velocity reading) of contacts at world offsets r (list of (n, 3) arrays)."""
        S = np.zeros((self.task.n, 6, 6))
        for r in points_R:
            G = np.zeros((self.task.n, 6, 6))
            G[:, :3, :3] = np.eye(3)
            G[:, 3:, 3:] = np.eye(3)
            rs = r / self.length_scale
            G[:, 3:, :3] = np.array([skew(x) for x in rs])
            S += G @ np.swapaxes(G, 1, 2)
        return S

    def c_and_detg(self, cis):
        """C per sample and det(G G^T) (velocity reading) for contacts at candidates cis."""
        rs = [self.task.R @ np.array(self.cands[ci]["point"]) for ci in cis]
        S = self.gram(rs)
        detg = np.linalg.det(S[0])
        if self.euler:
            # diag(I, (R S_obj)^T) G G^T diag(I, R S_obj)
            task = self.task
            Se = np.zeros_like(S)
            for k in range(task.n):
                Dm = np.eye(6)
                Dm[3:, 3:] = (task.R[k] @ self._s_obj(k)).T
                Se[k] = Dm @ S[k] @ Dm.T
            S = Se
        ev = np.linalg.eigvalsh(S)
        C = np.sqrt(np.maximum(ev[:, 0], 0.0) / ev[:, -1])
        return C, detg

    def _s_obj(self, k):
        tr = self.doc["trajectory"]
        if not hasattr(self, "_eta"):
            s = self.task.t - self.task.t0
            span = self.task.tf - self.task.t0
            self._eta = np.stack([axis_series(tr.get(a), s, span)[0] for a in ("roll", "pitch", "yaw")], -1)
        roll, pitch, _ = self._eta[k]
        return np.array(
            [
                [1, 0, -math.sin(pitch)],
                [0, math.cos(roll), math.cos(pitch) * math.sin(roll)],
                [0, -math.sin(roll), math.cos(pitch) * math.cos(roll)],
            ]
        )


# --- normalisation and the answers ---------------------------------------------------------


def ratio(num, den):
    den = np.asarray(den, dtype=float)
    return np.where(den > 0, num / np.where(den > 0, den, 1.0), 0.0)


def floor_per_instant(mx):
    top = mx.max() if mx.size else 0.0
    return np.where(mx < 1e-12 * top, 0.0, mx)


def maxima(series, normalization, T):
    """D or P maxima over a list of (T,) series: a scalar (global) or (T,) (per instant)."""
    if not series:
        return 0.0 if normalization == "global" else np.zeros(T)
    st = np.stack(series)
    if normalization == "global":
        return float(st.max())
    return floor_per_instant(st.max(axis=0))


def reason_of(fail, task):
    k, r = fail
    return REASONS[r], float(task.t[k])


def better(x, best):
    return best is None or x > best + 1e-12


def series_limits(sc, arm):
    """The limits a series is checked against, per active joint: null where none or its check is off."""
    on = sc.checks
    return {
        "position": [[float(arm.lower[j]), float(arm.upper[j])] if arm.limited[j] and on["position"] else None
                     for j in range(6)],
        "velocity": [v if on["velocity"] else None for v in arm.vel_limit],
        "torque": [t if on["torque"] else None for t in arm.tor_limit],
    }


def evaluate(sc, name, series=()):
    """The one-arm answer; with `series` [(candidate id, solution number)], their time series."""
    arm = sc.arm(name)
    sols, requested = sc.solutions(name)
    cfg = sc.configs(name, 1)
    task = sc.task
    feas = {k: v for k, v in cfg.items() if v["fail"] is None}
    Dser = {k: v["D"] / sc.cos2 for k, v in feas.items()}
    dmax = maxima(list(Dser.values()), sc.normalization, task.n)
    pmax = maxima([v["P"] for v in feas.values()], sc.normalization, task.n)
    W1, W2, W3 = sc.W
    results = []
    best = None
    for ci, c in enumerate(sols):
        cand = sc.cands[ci]
        C, _ = sc.c_and_detg([ci])
        entries = []
        best_sol, best_sol_mag = None, None
        branch_mag = {}
        for number, label, rep, w in c["listed"]:
            v = cfg[(ci, number)]
            e = {"solution": number, "branch": label, "q0": [float(x) for x in rep]}
            if v["fail"] is None:
                d = ratio(Dser[(ci, number)], dmax)
                r = 1 - ratio(v["P"], pmax)
                cm, dm, rm = float(C @ task.w), float(d @ task.w), float(r @ task.w)
                mag = float((W1 * C + W2 * d + W3 * r) @ task.w)
                e.update(feasible=True, mag=mag, c=cm, d=dm, r=rm,
                         peak_velocity_ratio=v["peak_v"], peak_torque_ratio=v["peak_t"])
                if better(mag, best_sol_mag):
                    best_sol, best_sol_mag = number, mag
                if label not in branch_mag or mag > branch_mag[label]:
                    branch_mag[label] = mag
                if best is None or mag > best["mag"] + 1e-12:
                    best = {"id": cand["id"], "solution": number, "branch": label, "mag": mag}
            else:
                reason, at = reason_of(v["fail"], task)
                e.update(feasible=False, reason=reason, at=at)
            entries.append(e)
        best_branch, bm = None, None
        for label in sorted(branch_mag):
            if better(branch_mag[label], bm):
                best_branch, bm = label, branch_mag[label]
        res = {"id": cand["id"], "point": cand["point"], "rpy": cand["rpy"], "solutions": entries,
               "best_solution": best_sol, "best_branch": best_branch, "_branch_mag": branch_mag}
        if c["none"]:
            res["reason"], res["at"] = c["none"], float(task.t0)
        results.append(res)
    summary = {}
    for label in requested:
        mags = [r["_branch_mag"][label] for r in results if label in r["_branch_mag"]]
        summary[label] = {"feasible": len(mags), "mean_mag": float(np.mean(mags)) if mags else None,
                          "best_mag": max(mags) if mags else None}
    common = [r for r in results if requested and all(l in r["_branch_mag"] for l in requested)]
    recommended, rm_best = None, None
    if common:
        for label in sorted(requested):
            m = float(np.mean([r["_branch_mag"][label] for r in common]))
            if better(m, rm_best):
                recommended, rm_best = label, m
    for r in results:
        del r["_branch_mag"]
    out = {"manipulator": name, "joints": list(arm.active), "results": results, "best": best,
           "recommended_branch": recommended, "branch_summary": summary}
    if series:
        out["series"] = []
        for cid, number in series:
            ci = [c["id"] for c in sc.cands].index(cid)
            v = cfg[(ci, number)]
            e = {"id": cid, "solution": number, "branch": v["label"], "feasible": v["fail"] is None}
            if v["fail"] is None:
                C, _ = sc.c_and_detg([ci])
                e.update(t=task.t, q=v["q"], qdot=v["qd"], qddot=v["qdd"], tau=v["tau"], power=v["P"], c=C,
                         d=ratio(Dser[(ci, number)], dmax), r=1 - ratio(v["P"], pmax))
            else:
                e["reason"], e["at"] = reason_of(v["fail"], task)
            e["limits"] = series_limits(sc, arm)
            out["series"].append(e)
    return out


def pairs(sc, names, top):
    """The ranking of n cooperating arms (n >= 2): every assignment of distinct candidates
    to the arms times every combination of their listed solutions."""
    task = sc.task
    T = task.n
    n = len(names)
    k = len(sc.cands)
    cfg = [sc.configs(name, n) for name in names]
    sols = [sc.solutions(name)[0] for name in names]
    feas = [{key: v for key, v in c.items() if v["fail"] is None} for c in cfg]
    by_cand = [{} for _ in range(n)]  # arm -> candidate -> [solution numbers], feasible
    for i in range(n):
        for (ci, number) in sorted(feas[i]):
            by_cand[i].setdefault(ci, []).append(number)
    assignments = [a for a in itertools.permutations(range(k), n) if all(a[i] in by_cand[i] for i in range(n))]
    c_mean, g2 = {}, {}
    for a in assignments:
        C, detg = sc.c_and_detg(list(a))
        c_mean[a] = float(C @ task.w)
        g2[a] = detg**2
    # An arm configuration takes part when some feasible assignment puts its arm at its candidate;
    # inv_best: the largest 1 / det(G G^T)^2 over those assignments (grasp dexterity).
    inv_best = [{} for _ in range(n)]
    for a in assignments:
        for i in range(n):
            inv_best[i][a[i]] = max(inv_best[i].get(a[i], 0.0), 1.0 / g2[a])
    part = [{key: v for key, v in feas[i].items() if key[0] in inv_best[i]} for i in range(n)]
    W1, W2, W3 = sc.W
    dterm, rterm = [], []
    for i in range(n):
        Dser = {key: v["D"] / sc.cos2 for key, v in part[i].items()}
        pmax = maxima([v["P"] for v in part[i].values()], sc.normalization, T)
        if sc.dexterity == "contact":
            dmax = maxima(list(Dser.values()), sc.normalization, T)
            dterm.append({key: float(ratio(Dser[key], dmax) @ task.w) for key in part[i]})
        elif sc.normalization == "global":
            # D of an assignment: D_raw / det(G G^T)^2; its maximum over the feasible assignments.
            dmax = max([float(Dser[key].max()) * inv_best[i][key[0]] for key in part[i]], default=0.0)
            dterm.append({key: (float(Dser[key] @ task.w) / dmax if dmax > 0 else 0.0) for key in part[i]})
        else:
            dmax = maxima([Dser[key] * inv_best[i][key[0]] for key in part[i]], "per_instant", T)
            dterm.append({key: float(ratio(Dser[key], dmax) @ task.w) for key in part[i]})
        rterm.append({key: float((1 - ratio(part[i][key]["P"], pmax)) @ task.w) for key in part[i]})
    rows = []
    grasp = sc.dexterity == "grasp"
    for a in assignments:
        c = c_mean[a]
        f = 1.0 / g2[a] if grasp else 1.0
        for combo in itertools.product(*[by_cand[i][a[i]] for i in range(n)]):
            keys = [(a[i], combo[i]) for i in range(n)]
            d = sum(dterm[i][keys[i]] for i in range(n)) * f / n
            r = sum(rterm[i][keys[i]] for i in range(n)) / n
            rows.append((-(W1 * c + W2 * d + W3 * r), a, combo, c, d, r))
    rows.sort(key=lambda x: (x[0], x[1], x[2]))
    ranking = []
    for rank, (neg, a, combo, c, d, r) in enumerate(rows[:top], start=1):
        vs = [cfg[i][(a[i], combo[i])] for i in range(n)]
        ranking.append({
            "rank": rank, "ids": [sc.cands[x]["id"] for x in a], "points": [sc.cands[x]["point"] for x in a],
            "solutions": list(combo), "branches": [v["label"] for v in vs],
            "mag": -neg, "c": c, "d": d, "r": r,
            "peak_velocity_ratio": [v["peak_v"] for v in vs], "peak_torque_ratio": [v["peak_t"] for v in vs],
        })
    infeasible = []
    for i, name in enumerate(names):
        for ci, c in enumerate(sols[i]):
            if c["none"]:
                infeasible.append({"arm": name, "id": sc.cands[ci]["id"], "solution": None, "branch": None,
                                   "reason": c["none"], "at": float(task.t0)})
                continue
            for number, label, _, _ in c["listed"]:
                v = cfg[i][(ci, number)]
                if v["fail"] is not None:
                    reason, at = reason_of(v["fail"], task)
                    infeasible.append({"arm": name, "id": sc.cands[ci]["id"], "solution": number, "branch": label,
                                       "reason": reason, "at": at})
    counts = [[len(c["listed"]) for c in s] for s in sols]
    evaluated = sum(math.prod(counts[i][a[i]] for i in range(n)) for a in itertools.permutations(range(k), n))
    return {"arms": list(names), "evaluated": evaluated, "feasible": len(rows), "ranking": ranking,
            "infeasible": infeasible}


def clean(o):
    if isinstance(o, dict):
        return {k: clean(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [clean(v) for v in o]
    if isinstance(o, np.floating):
        return float(o)
    if isinstance(o, np.integer):
        return int(o)
    if isinstance(o, np.bool_):
        return bool(o)
    return o


def self_check(examples_dir):
    """The implementation's own checks, derived independently of it (finite differences,
    energy balance, the object's pose, the IK's completeness against a search 8 times as dense)."""
    failures = []

    def check(ok, what):
        print(("ok   " if ok else "FAIL ") + what)
        if not ok:
            failures.append(what)

    rng = np.random.default_rng(2009)
    ur5 = {"name": "ur5", "urdf_file": "urdf/ur5.urdf", "base_link": "base_link", "tip_link": "tool0",
           "base_pose": {"xyz": [0.1, -0.5, 0.2], "rpy": [0.2, -0.1, 1.2]}, "tool": {"xyz": [0.0, 0.01, 0.05],
                                                                                    "rpy": [0.1, 0.0, 0.3]}}
    panda = {"name": "panda", "urdf_file": "urdf/panda.urdf", "base_link": "panda_link0", "tip_link": "panda_link8",
             "base_pose": {"xyz": [0.0, -0.45, 0.0], "rpy": [0.0, 0.0, 1.57]}, "tool": {"xyz": [0.0, 0.0, 0.1034]},
             "locked_joints": {"panda_joint7": 0.785}}
    xarm = {"name": "xarm", "urdf_file": "urdf/xarm7.urdf", "base_link": "link_base", "tip_link": "link_eef",
            "locked_joints": {"joint2": 0.3}}
    for man in (ur5, panda, xarm):
        arm = UrdfArm(man, examples_dir)
        arm.set_gravity([0.3, -0.2, -9.81])
        nm = man["name"]
        for trial in range(3):
            q = rng.uniform(-1.5, 1.5, 6)
            qd = rng.uniform(-1, 1, 6)
            p, R, J = arm.fk(q)
            pb, Rb, Jb = arm.fk_batch(q[None])
            check(max(np.abs(p - pb[0]).max(), np.abs(R - Rb[0]).max(), np.abs(J - Jb[0]).max()) < 1e-12,
                  f"{nm}: the search's numpy chain is Pinocchio's kinematics")
            h = 1e-6
            Jfd = np.zeros((6, 6))
            for j in range(6):
                dq = np.zeros(6)
                dq[j] = h
                p1, R1, _ = arm.fk(q + dq)
                p0, R0, _ = arm.fk(q - dq)
                Jfd[:3, j] = (p1 - p0) / (2 * h)
                Jfd[3:, j] = pin.log3(R1 @ R0.T) / (2 * h)
            check(np.abs(J - Jfd).max() < 1e-8, f"{nm}: J against central differences of FK ({np.abs(J - Jfd).max():.1e})")
            J1 = arm.fk(q + h * qd)[2]
            J0 = arm.fk(q - h * qd)[2]
            dfd = (J1 - J0) / (2 * h) @ qd
            dr = arm.drift(q, qd)
            check(np.abs(dr - dfd).max() < 1e-7, f"{nm}: Jdot qdot against differences of J along the motion")
            # the object's share: world_from_object from the tool frame, and the energy balance
            Rc = rpy_matrix(rng.uniform(-1, 1, 3))
            pc = rng.uniform(-0.1, 0.1, 3)
            obj = pin.SE3(Rc, pc)
            jfo = arm.joint_from_tool * obj.inverse()
            arm.set_share(jfo, 0.7, np.diag([0.01, 0.02, 0.015]) + 0.002)
            pin.forwardKinematics(arm.model, arm.data, q)
            w_obj = arm.world_from_universe * arm.data.oMi[6] * jfo
            w_tool = pin.SE3(R, p)
            expect = w_tool * obj.inverse()
            check(np.abs(w_obj.homogeneous - expect.homogeneous).max() < 1e-12,
                  f"{nm}: the share sits at world_from_tool (object_from_contact)^-1")
            A0, om = rng.uniform(-0.5, 0.5, 6), rng.uniform(0.5, 2, 6)

            def state(t):
                return q + A0 * np.sin(om * t), A0 * om * np.cos(om * t), -A0 * om**2 * np.sin(om * t)

            def energy(t):
                qq, vv, _ = state(t)
                return pin.computeKineticEnergy(arm.model, arm.data, qq, vv) + pin.computePotentialEnergy(
                    arm.model, arm.data, qq)

            qq, vv, aa = state(0.3)
            power = vv @ arm.rnea(qq, vv, aa)
            dE = (energy(0.3 + 1e-5) - energy(0.3 - 1e-5)) / 2e-5
            check(abs(power - dE) < 1e-6 * max(1.0, abs(dE)), f"{nm}: qdot . tau = dE/dt ({power:.6f}, {dE:.6f})")
        # every IK solution: FK to 1e-10, the known vector among them, the same set from 8x the starts
        for trial in range(4 if nm == "ur5" else 2):
            if nm == "ur5":
                q = np.array([rng.uniform(-2, 2), rng.uniform(-2, -0.6), rng.uniform(0.6, 2.2),
                              rng.uniform(-2, 2), rng.uniform(0.5, 2.5), rng.uniform(-2, 2)])
            else:
                q = np.array([rng.uniform(max(l, -2.0), min(u, 2.0)) for l, u in zip(arm.lower, arm.upper)])
            p, R, _ = arm.fk(q)
            sols, _ = ik_search(arm, p, R)
            dense, _ = ik_search(arm, p, R, 8 * SEARCH_STARTS)
            fk_ok = all(np.linalg.norm(arm.fk(s)[0] - p) <= SOLUTION_TOL and
                        np.linalg.norm(pin.log3(R @ arm.fk(s)[1].T)) <= SOLUTION_TOL for s in sols)
            check(fk_ok, f"{nm}: {len(sols)} solutions, each reaches the pose within 1e-10")
            check(min(np.abs(angle_diff(arm, s, q)).max() for s in sols) < 1e-8, f"{nm}: the known vector is one")
            same = len(sols) == len(dense) and all(
                min(np.abs(angle_diff(arm, s, d)).max() for d in dense) < SAME for s in sols)
            check(same, f"{nm}: {len(dense)} solutions from {8 * SEARCH_STARTS} starts, the same set")
            if nm == "ur5":
                check(len(sols) == 8, f"{nm}: 8 solutions at an interior pose")
    # the task: omega from differences of R, alpha from differences of omega, the contact twist
    task = Task({"t0": 0.5, "tf": 2.5, "samples": 2001, "x": {"quintic": [0.1, 0.2, -0.3, 0.1, 0.0, 0.01]},
                 "y": {"constant": 0.2}, "z": {"rest_to_rest": {"from": 0.3, "to": 0.5}},
                 "roll": {"rest_to_rest": {"from": 0.1, "to": -0.4}}, "pitch": {"quintic": [0.2, 0.3, -0.2, 0, 0, 0]},
                 "yaw": {"rest_to_rest": {"from": 0.0, "to": 1.0}}})
    dt = task.t[1] - task.t[0]
    k = 700
    W = (task.R[k + 1] - task.R[k - 1]) / (2 * dt) @ task.R[k].T
    om = np.array([W[2, 1], W[0, 2], W[1, 0]])
    check(np.abs(om - task.omega[k]).max() < 1e-5, "task: omega = E(eta) etadot against differences of R")
    al = (task.omega[k + 1] - task.omega[k - 1]) / (2 * dt)
    check(np.abs(al - task.alpha[k]).max() < 1e-5, "task: alpha against differences of omega")
    pos, rot, V, A = task.contact([0.1, -0.05, 0.07], rpy_matrix([0.3, 0.2, 0.1]))
    check(np.abs((pos[k + 1] - pos[k - 1]) / (2 * dt) - V[k, :3]).max() < 1e-5, "task: the contact velocity")
    check(np.abs((V[k + 1] - V[k - 1]) / (2 * dt) - A[k]).max() < 1e-5, "task: the contact acceleration")
    print(f"{len(failures)} failures")
    return 1 if failures else 0


def main(argv):
    if argv[1] == "--self-check":
        sys.exit(self_check(argv[2]))
    mode, path = argv[1], argv[2]
    opt = lambda flag: argv[argv.index(flag) + 1] if flag in argv else None
    with open(path) as f:
        doc = json.load(f)
    sc = Scenario(doc, os.path.dirname(os.path.abspath(path)))
    if mode == "evaluate":
        name = opt("--manipulator") or doc.get("manipulator") or sc.arm_order[0]
        out = evaluate(sc, name)
    else:
        arms = opt("--arms")
        names = arms.split(",") if arms else (doc.get("arms") or sc.arm_order[:2])
        top = int(opt("--top") or doc.get("top") or 20)
        out = pairs(sc, names, top)
    json.dump(clean(out), sys.stdout)
    print()


if __name__ == "__main__":
    main(sys.argv)
