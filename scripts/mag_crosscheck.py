#!/usr/bin/env python3
"""graspmap against scripts/mag_numpy.py on random planar scenarios.

Usage: mag_crosscheck.py BINARY [COUNT] [SEED]

Draws COUNT (default 60) random scenarios — arms, bases, candidates, rest-to-rest
and quintic trajectories, every setting (weights, global/per_instant,
contact/grasp, net/absolute, one or both branches, gravity, length scale),
joint limits and, where the binary accepts them, actuator velocity and torque
limits and their switches — runs `BINARY evaluate` and `BINARY pairs` on each,
and compares every answer field with the numpy implementation: feasibility,
reason and `at` exactly, every score and peak ratio to 1e-9 absolute, the
ranking's rows (ids, branches) wherever their scores are more than 1e-9
apart. Exits 1 on any difference.
"""

import json
import math
import os
import random
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import mag_numpy  # noqa: E402

TOL = 1e-9


def rand_arm(rng, name, base, grasp_angle, with_limits):
    links = []
    for _ in range(3):
        length = rng.uniform(0.3, 0.9)
        mass = rng.uniform(0.5, 4.0)
        link = {
            "length": length,
            "mass": mass,
            "com": length * rng.uniform(0.2, 0.8),
            "inertia": mass * length**2 / rng.uniform(8, 16),
        }
        if with_limits and rng.random() < 0.6:
            link["velocity_limit"] = rng.uniform(0.3, 3.0)
        if with_limits and rng.random() < 0.6:
            link["torque_limit"] = rng.uniform(3.0, 60.0)
        links.append(link)
    arm = {"name": name, "base": base, "grasp_angle": grasp_angle, "links": links}
    if rng.random() < 0.3:
        arm["joint_limits"] = [sorted([rng.uniform(-math.pi, 0.5), rng.uniform(-0.5, math.pi)]) for _ in range(3)]
    return arm


def rand_scenario(rng, with_limits):
    k = rng.randint(2, 7)
    cands = [{"id": f"c{i}", "point": [rng.uniform(-0.3, 0.3), rng.uniform(-0.2, 0.2)]} for i in range(k)]
    x0 = rng.uniform(-0.2, 0.2)
    traj = {
        "t0": rng.uniform(-1, 1),
        "samples": rng.randint(3, 41),  # two samples of a rest-to-rest task compare rounding noise
        "x": {"rest_to_rest": {"from": x0, "to": x0 + rng.uniform(-0.5, 0.5)}},
        "y": rng.choice(
            [
                {"constant": rng.uniform(0.8, 1.2)},
                {"quintic": [rng.uniform(0.8, 1.2), rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), 0.0, 0.0, 0.0]},
            ]
        ),
        "psi": {"rest_to_rest": {"from": rng.uniform(-0.3, 0.3), "to": rng.uniform(-0.3, 0.3)}},
    }
    traj["tf"] = traj["t0"] + rng.uniform(0.5, 3.0)
    w = [rng.random() for _ in range(3)]
    s = sum(w)
    doc = {
        "object": {"mass": rng.uniform(0.5, 8.0), "inertia": {"ixx": 0.1, "iyy": 0.2, "izz": rng.uniform(0.01, 0.5)}},
        "manipulators": [
            rand_arm(rng, "A", [rng.uniform(-0.6, -0.2), rng.uniform(-0.2, 0.2)], rng.uniform(-0.5, 0.5), with_limits),
            rand_arm(rng, "B", [rng.uniform(0.6, 1.2), rng.uniform(-0.2, 0.2)], math.pi + rng.uniform(-0.5, 0.5), with_limits),
        ],
        "trajectory": traj,
        "candidates": cands,
        "weights": {"c": w[0] / s, "d": w[1] / s, "r": 1 - w[0] / s - w[1] / s},
        "normalization": rng.choice(["global", "per_instant"]),
        "dexterity": rng.choice(["contact", "grasp"]),
        "power": rng.choice(["net", "absolute"]),
        "gravity": rng.choice([[0.0, -9.81], [rng.uniform(-3, 3), rng.uniform(-12, 0)]]),
        "length_scale": rng.choice([1.0, rng.uniform(0.2, 2.0)]),
        "branches": rng.choice([["positive", "negative"], ["positive"], ["negative"]]),
    }
    if doc["weights"]["r"] < 0:
        doc["weights"]["r"] = 0.0
    if with_limits and rng.random() < 0.4:
        doc["limits"] = {key: rng.random() < 0.7 for key in ("position", "velocity", "torque")}
    return doc


def run(binary, mode, path, top=None):
    cmd = [binary, mode, path] + (["--top", str(top)] if top else [])
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        return None, p.stderr
    return json.loads(p.stdout), None


def close(a, b):
    if a is None or b is None:
        return a is None and b is None
    if isinstance(a, list):
        return len(a) == len(b) and all(close(x, y) for x, y in zip(a, b))
    return abs(a - b) <= TOL


def compare_evaluate(ref, got, problems, tag):
    for x, y in zip(ref["results"], got["results"]):
        for br, p in x["branches"].items():
            q = y["branches"][br]
            where = f"{tag} evaluate {x['id']}/{br}"
            if p["feasible"] != q["feasible"]:
                problems.append(f"{where}: feasible {p} vs {q}")
            elif not p["feasible"]:
                if p["reason"] != q["reason"] or abs(p["at"] - q["at"]) > 1e-12:
                    problems.append(f"{where}: {p['reason']}@{p['at']} vs {q['reason']}@{q['at']}")
            else:
                for key in ("mag", "c", "d", "r", "peak_velocity_ratio", "peak_torque_ratio"):
                    if key in q or p.get(key) is not None:
                        if not close(p.get(key), q.get(key)):
                            problems.append(f"{where}: {key} {p.get(key)} vs {q.get(key)}")


def compare_pairs(ref, got, problems, tag):
    for key in ("evaluated", "feasible"):
        if ref[key] != got[key]:
            problems.append(f"{tag} pairs: {key} {ref[key]} vs {got[key]}")
    norm = lambda rows: sorted((r["arm"], r["id"], r["branch"], r["reason"], round(r["at"], 12)) for r in rows)
    if norm(ref["infeasible"]) != norm(got["infeasible"]):
        problems.append(f"{tag} pairs: infeasible lists differ")
    rr, gr = ref["ranking"], got["ranking"]
    if len(rr) != len(gr):
        problems.append(f"{tag} pairs: {len(rr)} vs {len(gr)} rows")
    for i, (x, y) in enumerate(zip(rr, gr)):
        if not close(x["mag"], y["mag"]):
            problems.append(f"{tag} pairs row {i + 1}: mag {x['mag']} vs {y['mag']}")
            continue
        neighbours_tied = any(abs(x["mag"] - z["mag"]) <= TOL for j, z in enumerate(rr) if j != i)
        if not neighbours_tied and (x["ids"] != y["ids"] or x["branches"] != y["branches"]):
            problems.append(f"{tag} pairs row {i + 1}: {x['ids']} {x['branches']} vs {y['ids']} {y['branches']}")
            continue
        if x["ids"] == y["ids"] and x["branches"] == y["branches"]:
            for key in ("c", "d", "r", "peak_velocity_ratio", "peak_torque_ratio"):
                if key in y and not close(x.get(key), y.get(key)):
                    problems.append(f"{tag} pairs row {i + 1}: {key} {x.get(key)} vs {y.get(key)}")


def main():
    binary = sys.argv[1]
    count = int(sys.argv[2]) if len(sys.argv) > 2 else 60
    seed = int(sys.argv[3]) if len(sys.argv) > 3 else 20091012
    rng = random.Random(seed)
    problems = []
    stats = {"scenarios": 0, "feasible": 0, "infeasible": 0, "reasons": {}}
    with tempfile.TemporaryDirectory() as tmp:
        probe = rand_scenario(random.Random(1), True)
        path = os.path.join(tmp, "probe.json")
        json.dump(probe, open(path, "w"))
        _, err = run(binary, "evaluate", path)
        with_limits = err is None
        if not with_limits:
            print("actuator limits not accepted by this binary; drawing scenarios without them")
        for n in range(count):
            doc = rand_scenario(rng, with_limits)
            path = os.path.join(tmp, f"s{n}.json")
            json.dump(doc, open(path, "w"))
            sc = mag_numpy.Scenario(doc)
            got, err = run(binary, "evaluate", path)
            if err:
                problems.append(f"scenario {n}: evaluate refused: {err.strip()}")
                continue
            ref = mag_numpy.evaluate(sc, "A")
            compare_evaluate(ref, got, problems, f"scenario {n}")
            for x in ref["results"]:
                for p in x["branches"].values():
                    if p["feasible"]:
                        stats["feasible"] += 1
                    else:
                        stats["infeasible"] += 1
                        stats["reasons"][p["reason"]] = stats["reasons"].get(p["reason"], 0) + 1
            got, err = run(binary, "pairs", path, top=1000)
            if err:
                problems.append(f"scenario {n}: pairs refused: {err.strip()}")
                continue
            ref = mag_numpy.pairs(sc, ["A", "B"], 1000)
            compare_pairs(ref, got, problems, f"scenario {n}")
            stats["scenarios"] += 1
    print(json.dumps(stats))
    for p in problems[:40]:
        print(p)
    if problems:
        print(f"{len(problems)} differences")
        sys.exit(1)
    print(f"graspmap agrees with the numpy implementation on {stats['scenarios']} random scenarios (tolerance {TOL})")


if __name__ == "__main__":
    main()
