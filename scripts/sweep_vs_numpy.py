#!/usr/bin/env python3
"""The planar pair sweep: graspmap against the numpy implementation.

Usage: sweep_vs_numpy.py BINARY [K] [SAMPLES] [REPEATS]

Builds the paper's set-up (examples/paper.json) with K candidates (default
1,000) drawn uniformly inside the object's outline (seed 1) and SAMPLES
samples (default 1,001), both branches on both arms, then times, in one run on
the same machine:

- `BINARY pairs FILE --top 10` (the whole command: start, parse, validate,
  sweep, print), best of REPEATS (default 3);
- scripts/mag_numpy.py's `pairs` on the same scenario (vectorised over
  candidates, branches and samples), best of REPEATS;

checks that both give the same top-10 ranking (ids, branches, and scores to
1e-9), and prints both times and their ratio.
"""

import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import mag_numpy  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def inside(poly, x, y):
    """Even-odd rule, vectorised over points."""
    n = len(poly)
    c = np.zeros_like(x, dtype=bool)
    for i in range(n):
        x1, y1 = poly[i]
        x2, y2 = poly[(i + 1) % n]
        crosses = (y1 > y) != (y2 > y)
        xi = x1 + (y - y1) * (x2 - x1) / np.where(y2 != y1, y2 - y1, 1.0)
        c ^= crosses & (x < xi)
    return c


def scenario(k, samples):
    doc = json.load(open(os.path.join(ROOT, "examples", "paper.json")))
    poly = np.array(doc["object"]["outline"])
    rng = np.random.default_rng(1)
    pts = []
    lo, hi = poly.min(axis=0), poly.max(axis=0)
    while len(pts) < k:
        p = rng.uniform(lo, hi, size=(4 * k, 2))
        keep = inside(poly, p[:, 0], p[:, 1])
        pts.extend(p[keep].tolist())
    doc["candidates"] = [{"id": str(i + 1), "point": pt} for i, pt in enumerate(pts[:k])]
    doc["trajectory"]["samples"] = samples
    return doc


def best_of(repeats, f):
    best, out = float("inf"), None
    for _ in range(repeats):
        t = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t)
    return best, out


def main():
    binary = sys.argv[1]
    k = int(sys.argv[2]) if len(sys.argv) > 2 else 1000
    samples = int(sys.argv[3]) if len(sys.argv) > 3 else 1001
    repeats = int(sys.argv[4]) if len(sys.argv) > 4 else 3
    doc = scenario(k, samples)
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "sweep.json")
        json.dump(doc, open(path, "w"))

        def run_graspmap():
            p = subprocess.run([binary, "pairs", path, "--top", "10"], capture_output=True, text=True, check=True)
            return json.loads(p.stdout)

        def run_numpy():
            return mag_numpy.pairs(mag_numpy.Scenario(doc), ["A", "B"], 10)

        t_gm, gm = best_of(repeats, run_graspmap)
        t_np, ref = best_of(repeats, run_numpy)
    same = all(
        x["ids"] == y["ids"] and x["branches"] == y["branches"] and abs(x["mag"] - y["mag"]) <= 1e-9
        for x, y in zip(ref["ranking"], gm["ranking"])
    ) and len(ref["ranking"]) == len(gm["ranking"])
    configurations = gm["evaluated"]
    print(f"k = {k}, T = {samples}: {configurations:,} configurations, {gm['feasible']:,} feasible")
    print(f"graspmap pairs (whole command): {t_gm:.3f} s")
    print(f"numpy:                          {t_np:.3f} s")
    print(f"ratio: {t_np / t_gm:.1f}x; same top 10: {same}")
    if not same:
        for x, y in zip(ref["ranking"], gm["ranking"]):
            print(x["ids"], x["branches"], x["mag"], "|", y["ids"], y["branches"], y["mag"])
        sys.exit(1)


if __name__ == "__main__":
    main()
