#!/usr/bin/env python3
"""The MAG index of planar RRR arms, written again in numpy from the model.

An independent implementation of what graspmap computes for planar scenarios
(docs/model.md, docs/scenario.md), sharing no code with it and organised
differently on purpose:

- joint rates and accelerations by solving with the 3 x 3 Jacobian, its
  derivative's product from the links' angular rates;
- torques by virtual work over the links' centres of mass (no Newton-Euler
  recursion, no mass matrix), with the object's share merged into the last
  link by the parallel-axis theorem;
- C from the eigenvalues of G G^T;
- participation of an arm configuration in a feasible set, and the maxima of
  the normalisation, by counting feasible partners.

It is vectorised over candidates, branches and samples the way a researcher
would write it in an afternoon, and serves two purposes: a cross-check of
graspmap's answers on random scenarios (scripts/mag_crosscheck.py), and the
baseline of the sweep benchmark (scripts/sweep_vs_numpy.py).

Usage: mag_numpy.py evaluate|pairs SCENARIO.json [--top N]  (listed
candidates only); prints JSON shaped like graspmap's answers.
"""

import json
import math
import sys

import numpy as np

BRANCHES = ("positive", "negative")
REASONS = ("unreachable", "singular", "joint_limit", "velocity_limit", "torque_limit")


def axis(spec, s):
    """Value, rate and acceleration of one trajectory axis at times s = t - t0."""
    if "constant" in spec:
        v = float(spec["constant"])
        return np.full_like(s, v), np.zeros_like(s), np.zeros_like(s)
    if "quintic" in spec:
        a = [float(x) for x in spec["quintic"]]
    else:
        raise ValueError("rest_to_rest needs the span")
    p = sum(a[k] * s**k for k in range(6))
    v = sum(k * a[k] * s ** (k - 1) for k in range(1, 6))
    acc = sum(k * (k - 1) * a[k] * s ** (k - 2) for k in range(2, 6))
    return p, v, acc


def axis_span(spec, s, span):
    if "rest_to_rest" in spec:
        v0 = float(spec["rest_to_rest"]["from"])
        v1 = float(spec["rest_to_rest"]["to"])
        d = v1 - v0
        # v0 + d (10 u^3 - 15 u^4 + 6 u^5), u = s / span
        a = [v0, 0.0, 0.0, 10 * d / span**3, -15 * d / span**4, 6 * d / span**5]
        return axis({"quintic": a}, s)
    return axis(spec, s)


def wrap(q):
    """Into (-pi, pi]."""
    w = np.mod(q + math.pi, 2 * math.pi) - math.pi
    return np.where(w == -math.pi, math.pi, w)


class Scenario:
    def __init__(self, doc):
        self.doc = doc
        tr = doc["trajectory"]
        self.t0, self.tf, self.n_samples = float(tr["t0"]), float(tr["tf"]), int(tr["samples"])
        k = np.arange(self.n_samples)
        self.t = self.t0 + k * (self.tf - self.t0) / (self.n_samples - 1)
        s = self.t - self.t0
        span = self.tf - self.t0
        self.x = axis_span(tr["x"], s, span)
        self.y = axis_span(tr["y"], s, span)
        self.psi = axis_span(tr["psi"], s, span)
        w = np.ones(self.n_samples)
        w[0] = w[-1] = 0.5
        self.w = w / (self.n_samples - 1)  # trapezoid weights of the mean over [t0, tf]
        obj = doc["object"]
        self.m_obj = float(obj["mass"])
        self.izz = float(obj["inertia"]["izz"])
        cands = doc["candidates"]
        self.ids = [c.get("id") or str(i + 1) for i, c in enumerate(cands)]
        self.points = np.array([c["point"] for c in cands], dtype=float)
        st = doc
        wts = st.get("weights") or {"c": 1 / 3, "d": 1 / 3, "r": 1 / 3}
        self.W = (float(wts["c"]), float(wts["d"]), float(wts["r"]))
        self.normalization = st.get("normalization") or "global"
        self.dexterity = st.get("dexterity") or "contact"
        self.power = st.get("power") or "net"
        self.gravity = np.array(st.get("gravity") or [0.0, -9.81], dtype=float)
        self.length_scale = float(st.get("length_scale") or 1.0)
        br = st.get("branches") or list(BRANCHES)
        self.branches = [b for b in BRANCHES if b in br]
        lim = st.get("limits") or {}
        self.checks = {k: (lim.get(k) is not False) for k in ("position", "velocity", "torque")}
        self.arms = {a["name"]: a for a in doc["manipulators"]}
        self.arm_order = [a["name"] for a in doc["manipulators"]]


def track(sc, arm, n_share):
    """Every candidate x branch of one arm along the task.

    Returns a dict of arrays indexed [branch, candidate, sample, ...]."""
    links = arm["links"]
    L = np.array([float(l["length"]) for l in links])
    m = np.array([float(l["mass"]) for l in links])
    rc = np.array([float(l["com"]) for l in links])
    inert = np.array([float(l["inertia"]) for l in links])
    base = np.array(arm["base"], dtype=float)
    phi = float(arm.get("grasp_angle") or 0.0)
    k = len(sc.points)
    T = sc.n_samples
    px, py = sc.points[:, 0][:, None], sc.points[:, 1][:, None]  # (k, 1)
    psi, psid, psidd = (a[None, :] for a in sc.psi)
    x, xd, xdd = (a[None, :] for a in sc.x)
    y, yd, ydd = (a[None, :] for a in sc.y)
    cps, sps = np.cos(psi), np.sin(psi)
    rx = cps * px - sps * py  # (k, T)
    ry = sps * px + cps * py
    ee = np.stack([x + rx, y + ry], axis=-1)
    vc = np.stack([xd - psid * ry, yd + psid * rx, np.broadcast_to(psid, rx.shape)], axis=-1)
    ac = np.stack(
        [
            xdd - psidd * ry - psid**2 * rx,
            ydd + psidd * rx - psid**2 * ry,
            np.broadcast_to(psidd, rx.shape),
        ],
        axis=-1,
    )
    a_ee = psi + phi  # (1, T)
    wx = ee[..., 0] - L[2] * np.cos(a_ee) - base[0]
    wy = ee[..., 1] - L[2] * np.sin(a_ee) - base[1]
    cc = (wx**2 + wy**2 + L[0] ** 2 - L[1] ** 2) / (2 * L[0])
    disc = wx**2 + wy**2 - cc**2
    unreachable = disc < 0
    root = np.sqrt(np.where(unreachable, 0.0, disc))

    # The object's share, merged into the last link (in link 3's frame: x along the link).
    m_o, i_o = sc.m_obj / n_share, sc.izz / n_share
    # object CoM from the contact, in the EE frame: -R(-phi) p
    ox = L[2] - (math.cos(phi) * px[:, 0] + math.sin(phi) * py[:, 0])
    oy = -(-math.sin(phi) * px[:, 0] + math.cos(phi) * py[:, 0])
    m3 = m[2] + m_o
    cx = (m[2] * rc[2] + m_o * ox) / m3
    cy = (m_o * oy) / m3
    i3 = inert[2] + m[2] * ((rc[2] - cx) ** 2 + cy**2) + i_o + m_o * ((ox - cx) ** 2 + (oy - cy) ** 2)
    r3 = np.hypot(cx, cy)  # (k,)
    delta = np.arctan2(cy, cx)

    out = {}
    vel_lim = [l.get("velocity_limit") for l in links]
    tor_lim = [l.get("torque_limit") for l in links]
    jl = arm.get("joint_limits")
    for bi, b in enumerate(sc.branches):
        sign = 1.0 if b == "positive" else -1.0
        th1 = np.arctan2(wy, wx) + sign * np.arctan2(root, cc)
        th2 = np.arctan2(wy - L[0] * np.sin(th1), wx - L[0] * np.cos(th1)) - th1
        th3 = a_ee - th1 - th2
        q = np.stack([th1, th2, th3], axis=-1)
        f1, f12, f123 = th1, th1 + th2, th1 + th2 + th3
        J = np.zeros(q.shape[:-1] + (3, 3))
        J[..., 0, 0] = -L[0] * np.sin(f1) - L[1] * np.sin(f12) - L[2] * np.sin(f123)
        J[..., 0, 1] = -L[1] * np.sin(f12) - L[2] * np.sin(f123)
        J[..., 0, 2] = -L[2] * np.sin(f123)
        J[..., 1, 0] = L[0] * np.cos(f1) + L[1] * np.cos(f12) + L[2] * np.cos(f123)
        J[..., 1, 1] = L[1] * np.cos(f12) + L[2] * np.cos(f123)
        J[..., 1, 2] = L[2] * np.cos(f123)
        J[..., 2, :] = 1.0
        sv = np.linalg.svd(J, compute_uv=False)
        singular = ~unreachable & (sv[..., 2] < 1e-9 * sv[..., 0])
        ok = ~unreachable & ~singular
        Jsafe = np.where(ok[..., None, None], J, np.eye(3))
        qd = np.linalg.solve(Jsafe, vc[..., None])[..., 0]
        w1, w12, w123 = qd[..., 0], qd[..., 0] + qd[..., 1], qd[..., 0] + qd[..., 1] + qd[..., 2]
        jdqd = np.stack(
            [
                -(L[0] * w1**2 * np.cos(f1) + L[1] * w12**2 * np.cos(f12) + L[2] * w123**2 * np.cos(f123)),
                -(L[0] * w1**2 * np.sin(f1) + L[1] * w12**2 * np.sin(f12) + L[2] * w123**2 * np.sin(f123)),
                np.zeros_like(w1),
            ],
            axis=-1,
        )
        qdd = np.linalg.solve(Jsafe, (ac - jdqd)[..., None])[..., 0]
        a1, a12, a123 = qdd[..., 0], qdd[..., 0] + qdd[..., 1], qdd[..., 0] + qdd[..., 1] + qdd[..., 2]
        ang = [f1, f12, f123 + delta[:, None]]
        angv = [w1, w12, w123]
        anga = [a1, a12, a123]
        dist = [rc[0], rc[1], r3[:, None]]
        masses = [m[0], m[1], m3]
        inertias = [inert[0], inert[1], i3[:, None]]
        link_ang = [f1, f12, f123]

        def perp(a):
            return np.stack([-np.sin(a), np.cos(a)], axis=-1)

        def para(a):
            return np.stack([np.cos(a), np.sin(a)], axis=-1)

        tau = np.zeros_like(q)
        for i in range(3):
            # acceleration of link i's CoM
            acc = np.zeros(q.shape[:-1] + (2,))
            for kk in range(i):
                acc += L[kk] * (anga[kk][..., None] * perp(link_ang[kk]) - angv[kk][..., None] ** 2 * para(link_ang[kk]))
            d_i = dist[i] if np.ndim(dist[i]) == 0 else dist[i][..., None]
            acc += d_i * (anga[i][..., None] * perp(ang[i]) - angv[i][..., None] ** 2 * para(ang[i]))
            mi = masses[i] if np.ndim(masses[i]) == 0 else masses[i][..., None]
            force = mi * (acc - sc.gravity)  # (k, T, 2)
            for j in range(i + 1):
                # d p_ci / d q_j
                dp = np.zeros(q.shape[:-1] + (2,))
                for kk in range(j, i):
                    dp += L[kk] * perp(link_ang[kk])
                dp += d_i * perp(ang[i])
                tau[..., j] += np.sum(dp * force, axis=-1) + inertias[i] * anga[i]
        qw = wrap(q)
        jl_fail = np.zeros(q.shape[:-1], dtype=bool)
        if jl and sc.checks["position"]:
            for j in range(3):
                lo, hi = float(jl[j][0]), float(jl[j][1])
                jl_fail |= (qw[..., j] < lo) | (qw[..., j] > hi)
        vel_ratio = np.full(q.shape[:-1], -np.inf)
        tor_ratio = np.full(q.shape[:-1], -np.inf)
        for j in range(3):
            if vel_lim[j] is not None:
                vel_ratio = np.maximum(vel_ratio, np.abs(qd[..., j]) / float(vel_lim[j]))
            if tor_lim[j] is not None:
                tor_ratio = np.maximum(tor_ratio, np.abs(tau[..., j]) / float(tor_lim[j]))
        vel_fail = np.zeros_like(jl_fail)
        tor_fail = np.zeros_like(jl_fail)
        for j in range(3):
            if vel_lim[j] is not None and sc.checks["velocity"]:
                vel_fail |= np.abs(qd[..., j]) > float(vel_lim[j])
            if tor_lim[j] is not None and sc.checks["torque"]:
                tor_fail |= np.abs(tau[..., j]) > float(tor_lim[j])
        fails = np.stack([unreachable, singular, ok & jl_fail, ok & vel_fail, ok & tor_fail], axis=-1)
        any_fail = fails.any(axis=-1)  # (k, T)
        feasible = ~any_fail.any(axis=-1)
        first = np.argmax(any_fail, axis=-1)
        reason = np.argmax(fails[np.arange(k), first], axis=-1)
        if sc.power == "net":
            P = np.abs(np.sum(qd * tau, axis=-1))
        else:
            P = np.sum(np.abs(qd * tau), axis=-1)
        detj = L[0] * L[1] * np.sin(th2)
        D = detj**2
        D = np.where(ok, D, 0.0)
        P = np.where(ok, P, 0.0)
        out[b] = dict(
            feasible=feasible,
            reason=reason,
            at=sc.t[first],
            D=D,
            P=P,
            q=qw,
            qd=qd,
            qdd=qdd,
            tau=tau,
            peak_v=np.where(np.isfinite(vel_ratio.max(axis=-1)), vel_ratio.max(axis=-1), np.nan),
            peak_t=np.where(np.isfinite(tor_ratio.max(axis=-1)), tor_ratio.max(axis=-1), np.nan),
            has_v=any(v is not None for v in vel_lim),
            has_t=any(v is not None for v in tor_lim),
        )
    return out


def gram_det_and_c(sc, pts_list):
    """det(G G^T) and C for contacts given as arrays of points (..., 2) each, at psi = 0."""
    ls = sc.length_scale
    shape = pts_list[0].shape[:-1]
    S = np.zeros(shape + (3, 3))
    for p in pts_list:
        rx, ry = p[..., 0] / ls, p[..., 1] / ls
        G = np.zeros(shape + (3, 3))
        G[..., 0, 0] = 1
        G[..., 1, 1] = 1
        G[..., 2, 0] = -ry
        G[..., 2, 1] = rx
        G[..., 2, 2] = 1
        S += G @ np.swapaxes(G, -1, -2)
    ev = np.linalg.eigvalsh(S)
    c = np.sqrt(np.maximum(ev[..., 0], 0.0) / ev[..., -1])
    return np.linalg.det(S), c


def ratio(num, den):
    return np.where(den > 0, num / np.where(den > 0, den, 1.0), 0.0)


def per_instant_max(stack):
    """Per-sample maxima (T,) with the 1e-12 floor relative to the largest."""
    mx = stack
    top = mx.max() if mx.size else 0.0
    return np.where(mx < 1e-12 * top, 0.0, mx)


def evaluate(sc, name):
    arm = sc.arms[name]
    tr = track(sc, arm, 1)
    k = len(sc.points)
    _, C = gram_det_and_c(sc, [sc.points])
    feas = np.stack([tr[b]["feasible"] for b in sc.branches])  # (B, k)
    D = np.stack([tr[b]["D"] for b in sc.branches])  # (B, k, T)
    P = np.stack([tr[b]["P"] for b in sc.branches])
    if sc.dexterity == "grasp":
        detg, _ = gram_det_and_c(sc, [sc.points])
        D = D / detg[None, :, None] ** 2
    Df = np.where(feas[..., None], D, 0.0)
    Pf = np.where(feas[..., None], P, 0.0)
    if sc.normalization == "global":
        dmax, pmax = Df.max(initial=0.0), Pf.max(initial=0.0)
        d = ratio(D, dmax)
        r = 1 - ratio(P, pmax)
    else:
        dmax = per_instant_max(Df.max(axis=(0, 1), initial=0.0))
        pmax = per_instant_max(Pf.max(axis=(0, 1), initial=0.0))
        d = ratio(D, dmax[None, None, :])
        r = 1 - ratio(P, pmax[None, None, :])
    W1, W2, W3 = sc.W
    dm = d @ sc.w
    rm = r @ sc.w
    mag = (W1 * C[None, :, None] + W2 * d + W3 * r) @ sc.w
    results = []
    for i in range(k):
        br = {}
        for bi, b in enumerate(sc.branches):
            t = tr[b]
            if feas[bi, i]:
                e = {"feasible": True, "mag": mag[bi, i], "c": C[i], "d": dm[bi, i], "r": rm[bi, i]}
                e["peak_velocity_ratio"] = float(t["peak_v"][i]) if t["has_v"] else None
                e["peak_torque_ratio"] = float(t["peak_t"][i]) if t["has_t"] else None
            else:
                e = {"feasible": False, "reason": REASONS[int(t["reason"][i])], "at": float(t["at"][i])}
            br[b] = e
        results.append({"id": sc.ids[i], "point": sc.points[i].tolist(), "branches": br})
    return {"manipulator": name, "results": results}


def pairs(sc, names, top):
    """The ranking of two cooperating arms (contact or grasp dexterity)."""
    A, Bn = names
    ta, tb = track(sc, sc.arms[A], 2), track(sc, sc.arms[Bn], 2)
    k = len(sc.points)
    nb = len(sc.branches)
    fa = np.stack([ta[b]["feasible"] for b in sc.branches])  # (B, k)
    fb = np.stack([tb[b]["feasible"] for b in sc.branches])
    Da = np.stack([ta[b]["D"] for b in sc.branches])  # (B, k, T)
    Db = np.stack([tb[b]["D"] for b in sc.branches])
    Pa = np.stack([ta[b]["P"] for b in sc.branches])
    Pb = np.stack([tb[b]["P"] for b in sc.branches])
    pa = sc.points[:, None, :].repeat(k, axis=1)
    pb = sc.points[None, :, :].repeat(k, axis=0)
    detg, C = gram_det_and_c(sc, [pa, pb])  # (k, k)
    distinct = ~np.eye(k, dtype=bool)
    # feasible[ba, bb, a, b]
    feas = fa[:, None, :, None] & fb[None, :, None, :] & distinct[None, None]
    W1, W2, W3 = sc.W
    if sc.dexterity == "contact":
        part_a = feas.any(axis=(1, 3))  # (B, k): arm A's configuration takes part
        part_b = feas.any(axis=(0, 2))
        if sc.normalization == "global":
            dmax_a = np.where(part_a[..., None], Da, 0.0).max(initial=0.0)
            dmax_b = np.where(part_b[..., None], Db, 0.0).max(initial=0.0)
            pmax_a = np.where(part_a[..., None], Pa, 0.0).max(initial=0.0)
            pmax_b = np.where(part_b[..., None], Pb, 0.0).max(initial=0.0)
        else:
            dmax_a = per_instant_max(np.where(part_a[..., None], Da, 0.0).max(axis=(0, 1), initial=0.0))
            dmax_b = per_instant_max(np.where(part_b[..., None], Db, 0.0).max(axis=(0, 1), initial=0.0))
            pmax_a = per_instant_max(np.where(part_a[..., None], Pa, 0.0).max(axis=(0, 1), initial=0.0))
            pmax_b = per_instant_max(np.where(part_b[..., None], Pb, 0.0).max(axis=(0, 1), initial=0.0))
        da = ratio(Da, dmax_a) @ sc.w  # (B, k)
        db = ratio(Db, dmax_b) @ sc.w
        ra = (1 - ratio(Pa, pmax_a)) @ sc.w
        rb = (1 - ratio(Pb, pmax_b)) @ sc.w
        d = (da[:, None, :, None] + db[None, :, None, :]) / 2
        r = (ra[:, None, :, None] + rb[None, :, None, :]) / 2
    else:
        # D_i = det(J_i)^2 / det(G G^T)^2: the maxima run over feasible pairs.
        g2 = detg**2  # (k, k)
        if sc.normalization == "global":
            ma = Da.max(axis=-1)  # (B, k)
            mb = Db.max(axis=-1)
            dmax_a = np.where(feas, ma[:, None, :, None] / g2, 0.0).max(initial=0.0)
            dmax_b = np.where(feas, mb[None, :, None, :] / g2, 0.0).max(initial=0.0)
            da = (Da @ sc.w)[:, None, :, None] / g2 / dmax_a if dmax_a > 0 else np.zeros(feas.shape)
            db = (Db @ sc.w)[None, :, None, :] / g2 / dmax_b if dmax_b > 0 else np.zeros(feas.shape)
            part_a = feas.any(axis=(1, 3))
            part_b = feas.any(axis=(0, 2))
            pmax_a = np.where(part_a[..., None], Pa, 0.0).max(initial=0.0)
            pmax_b = np.where(part_b[..., None], Pb, 0.0).max(initial=0.0)
            ra = (1 - ratio(Pa, pmax_a)) @ sc.w
            rb = (1 - ratio(Pb, pmax_b)) @ sc.w
        else:
            inv = np.where(feas, 1.0 / g2, 0.0)  # (Ba, Bb, k, k)
            best_a = inv.max(axis=(1, 3))  # (Ba, k): the best partner's 1/det^2
            best_b = inv.max(axis=(0, 2))  # (Bb, k)
            dmax_a = per_instant_max((Da * best_a[..., None]).max(axis=(0, 1), initial=0.0))
            dmax_b = per_instant_max((Db * best_b[..., None]).max(axis=(0, 1), initial=0.0))
            da = ratio(Da, dmax_a) @ sc.w
            db = ratio(Db, dmax_b) @ sc.w
            da = da[:, None, :, None] / g2
            db = db[None, :, None, :] / g2
            part_a = feas.any(axis=(1, 3))
            part_b = feas.any(axis=(0, 2))
            pmax_a = per_instant_max(np.where(part_a[..., None], Pa, 0.0).max(axis=(0, 1), initial=0.0))
            pmax_b = per_instant_max(np.where(part_b[..., None], Pb, 0.0).max(axis=(0, 1), initial=0.0))
            ra = (1 - ratio(Pa, pmax_a)) @ sc.w
            rb = (1 - ratio(Pb, pmax_b)) @ sc.w
        d = (da + db) / 2
        r = (ra[:, None, :, None] + rb[None, :, None, :]) / 2
    mag = W1 * C[None, None] + W2 * d + W3 * r
    idx = np.argwhere(feas)  # (ba, bb, a, b) in lexicographic order of the loops
    vals = mag[feas]
    # rank: mag descending; ties within 1e-12 go by a, b, then ba, bb
    order = sorted(
        range(len(vals)),
        key=lambda i: (-vals[i], idx[i][2], idx[i][3], idx[i][0], idx[i][1]),
    )
    rows = []
    for rank, i in enumerate(order[:top], start=1):
        ba, bb, a, b = idx[i]
        row = {
            "rank": rank,
            "ids": [sc.ids[a], sc.ids[b]],
            "branches": [sc.branches[ba], sc.branches[bb]],
            "mag": float(vals[i]),
            "c": float(C[a, b]),
            "d": float(d[ba, bb, a, b]),
            "r": float(r[ba, bb, a, b]),
        }
        pv = [ta[sc.branches[ba]]["peak_v"][a] if ta[sc.branches[ba]]["has_v"] else None,
              tb[sc.branches[bb]]["peak_v"][b] if tb[sc.branches[bb]]["has_v"] else None]
        pt = [ta[sc.branches[ba]]["peak_t"][a] if ta[sc.branches[ba]]["has_t"] else None,
              tb[sc.branches[bb]]["peak_t"][b] if tb[sc.branches[bb]]["has_t"] else None]
        row["peak_velocity_ratio"] = [None if v is None else float(v) for v in pv]
        row["peak_torque_ratio"] = [None if v is None else float(v) for v in pt]
        rows.append(row)
    infeasible = []
    for arm_name, t in ((A, ta), (Bn, tb)):
        for i in range(k):
            for b in sc.branches:
                if not t[b]["feasible"][i]:
                    infeasible.append({"arm": arm_name, "id": sc.ids[i], "branch": b,
                                       "reason": REASONS[int(t[b]["reason"][i])], "at": float(t[b]["at"][i])})
    return {
        "arms": [A, Bn],
        "evaluated": int(k * (k - 1) * nb * nb),
        "feasible": int(feas.sum()),
        "ranking": rows,
        "infeasible": infeasible,
    }


def main(argv):
    mode, path = argv[1], argv[2]
    top = 20
    if "--top" in argv:
        top = int(argv[argv.index("--top") + 1])
    doc = json.load(open(path))
    sc = Scenario(doc)
    if mode == "evaluate":
        out = evaluate(sc, sc.arm_order[0])
    else:
        out = pairs(sc, sc.arm_order[:2], top)

    def clean(o):
        if isinstance(o, dict):
            return {k: clean(v) for k, v in o.items()}
        if isinstance(o, list):
            return [clean(v) for v in o]
        if isinstance(o, (np.floating,)):
            return float(o)
        if isinstance(o, (np.bool_,)):
            return bool(o)
        return o

    json.dump(clean(out), sys.stdout)
    print()


if __name__ == "__main__":
    main(sys.argv)
