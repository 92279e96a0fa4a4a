#!/usr/bin/env python3
"""The spatial sweep's figure: graspmap against a Pinocchio reference, in one run.

Usage: spatial_bench.py BINARY [CANDIDATES] [SAMPLES]

The set-up of examples/ur5-pair.json (two UR5s facing each other across a box
they lift and turn), its URDF inline, with CANDIDATES (default 100) contact
frames on a square grid over the box's top face (10 x 10 cells for 100; the
frames' z axes into the box, their x axes along the box's) and SAMPLES
(default 101) samples: the pair sweep of
every ordered pair of distinct candidates and every solution combination.
It times `BINARY pairs` (all cores, wall clock, best of 3) and then
scripts/mag_spatial.py on the same scenario — Pinocchio's C++ kinematics and
dynamics called per sample from Python, its IK search included — and prints
both times, their ratio, and whether the two top-20 rankings agree.
"""

import json
import math
import os
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import mag_spatial  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))


def scenario(count, samples):
    doc = json.load(open(os.path.join(HERE, "..", "examples", "ur5-pair.json")))
    urdf = open(os.path.join(HERE, "..", "examples", "urdf", "ur5.urdf")).read()
    for m in doc["manipulators"]:
        m.pop("urdf_file", None)
        m["urdf"] = urdf
    lx, ly, lz = doc["object"]["box"]["size"]
    n = math.isqrt(count)
    assert n * n == count, "CANDIDATES must be a square"
    doc["candidates"] = [
        {"id": str(i * n + j + 1), "point": [-lx / 2 + (i + 0.5) * lx / n, -ly / 2 + (j + 0.5) * ly / n, lz / 2],
         "rpy": [math.pi, 0.0, 0.0]}
        for i in range(n) for j in range(n)
    ]
    doc["trajectory"]["samples"] = samples
    return doc


def main():
    binary = sys.argv[1]
    count = int(sys.argv[2]) if len(sys.argv) > 2 else 100
    samples = int(sys.argv[3]) if len(sys.argv) > 3 else 101
    doc = scenario(count, samples)
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "sweep.json")
        with open(path, "w") as f:
            json.dump(doc, f)
        times = []
        for _ in range(3):
            t = time.perf_counter()
            p = subprocess.run([binary, "pairs", path, "--top", "20"], capture_output=True, text=True)
            times.append(time.perf_counter() - t)
            if p.returncode != 0:
                sys.exit(f"graspmap pairs failed: {p.stdout}{p.stderr}")
        got = json.loads(p.stdout)
        t = time.perf_counter()
        sc = mag_spatial.Scenario(doc, tmp)
        ref = mag_spatial.clean(mag_spatial.pairs(sc, ["left", "right"], 20))
        t_ref = time.perf_counter() - t
    g = min(times)
    same = [(r["ids"], r["solutions"]) for r in ref["ranking"]] == [(r["ids"], r["solutions"]) for r in got["ranking"]]
    worst = max((abs(a["mag"] - b["mag"]) for a, b in zip(ref["ranking"], got["ranking"])), default=0.0)
    print(json.dumps({
        "candidates": count, "samples": samples, "evaluated": got["evaluated"], "feasible": got["feasible"],
        "reference_evaluated": ref["evaluated"], "reference_feasible": ref["feasible"],
        "graspmap_s": round(g, 3), "graspmap_runs_s": [round(x, 3) for x in times],
        "pinocchio_reference_s": round(t_ref, 1), "ratio": round(t_ref / g, 1),
        "top20_same_rows": same, "top20_largest_mag_difference": worst,
    }, indent=1))


if __name__ == "__main__":
    main()
