"""Jobs against the engine: the time of a sweep as a job (submit to result,
polling every 5 ms) against the command line's time for the same work (the
engine's sweep plus parsing and printing), on the release binary, loopback
only. Scenarios: the engine benchmark's (crates/graspmap-engine/benches/common: the paper's
set-up, k candidates drawn with SplitMix64 seed 1 inside the outline),
a 1,000-candidate pair sweep at T = 1,001, a 100-candidate three-arm sweep
(a third arm of the same build below the object) at T = 101, and the
paper's 16-candidate pair sweep for the overhead on a tiny job.
Usage: python3 scripts/job_bench.py BINARY [RUNS]"""

import json
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.request

BIN = sys.argv[1]
RUNS = int(sys.argv[2]) if len(sys.argv) > 2 else 3
HERE = os.path.dirname(os.path.abspath(__file__))
PAPER = json.load(open(os.path.join(HERE, "..", "examples", "paper.json")))
M = (1 << 64) - 1


def splitmix(state):
    state = (state + 0x9E3779B97F4A7C15) & M
    z = state
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & M
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & M
    return state, ((z ^ (z >> 31)) >> 11) / float(1 << 53)


def inside(poly, x, y):
    # Even-odd rule; the benchmark's points never fall on the boundary.
    c = False
    for i in range(len(poly)):
        (x1, y1), (x2, y2) = poly[i], poly[i - 1]
        if (y1 > y) != (y2 > y) and x < (x2 - x1) * (y - y1) / (y2 - y1) + x1:
            c = not c
    return c


def points(k):
    # k points drawn with SplitMix64 seed 1 inside the paper's outline.
    seed, pts = 1, []
    while len(pts) < k:
        seed, u = splitmix(seed)
        seed, v = splitmix(seed)
        x, y = -0.44 + 0.75 * u, -0.18 + 0.40 * v
        if inside(PAPER["object"]["outline"], x, y):
            pts.append([x, y])
    return pts


def scenario(k, t, third_arm=False):
    s = json.loads(json.dumps(PAPER))
    s["trajectory"]["samples"] = t
    if k != 16:
        s["candidates"] = [{"point": p} for p in points(k)]
    if third_arm:
        c = json.loads(json.dumps(s["manipulators"][0]))
        c.update(name="C", base=[0.3, -0.2], grasp_angle=1.5707963267948966)
        s["manipulators"].append(c)
    return s


def get(port, path):
    with urllib.request.urlopen(f"http://127.0.0.1:{port}{path}", timeout=30) as r:
        return json.loads(r.read())


def job_time(port, body):
    req = urllib.request.Request(f"http://127.0.0.1:{port}/v1/jobs", data=body, method="POST")
    req.add_header("Content-Type", "application/json")
    t0 = time.perf_counter()
    with urllib.request.urlopen(req, timeout=30) as r:
        job = json.loads(r.read())["id"]
    while True:
        view = get(port, f"/v1/jobs/{job}")
        if view["status"] == "succeeded":
            return time.perf_counter() - t0
        assert view["status"] in ("queued", "running"), view
        time.sleep(0.005)


def cli_time(path, arms):
    t0 = time.perf_counter()
    subprocess.run([BIN, "pairs", path, "--top", "20", "--arms", ",".join(arms)],
                   check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main():
    tmp = tempfile.mkdtemp(prefix="graspmap-bench-")
    port = 19000 + os.getpid() % 1000
    server = subprocess.Popen(
        [BIN, "serve", "--addr", f"127.0.0.1:{port}", "--db", os.path.join(tmp, "bench.db"),
         "--job-workers", "1", "--max-job-samples", "100000000"],
        env={**os.environ, "RUST_LOG": "warn"})
    try:
        for _ in range(300):
            try:
                get(port, "/healthz")
                break
            except OSError:
                time.sleep(0.05)
        cases = [("pairs, k = 16, T = 101 (the paper's; tiny)", scenario(16, 101), ["A", "B"]),
                 ("pairs, k = 1,000, T = 1,001", scenario(1000, 1001), ["A", "B"]),
                 ("three arms, k = 100, T = 101", scenario(100, 101, True), ["A", "B", "C"])]
        print("| sweep | configurations | command line (engine) | job (submit to result) | overhead |")
        print("| --- | --- | --- | --- | --- |")
        for name, s, arms in cases:
            path = os.path.join(tmp, "case.json")
            json.dump(s, open(path, "w"))
            kind = "pairs" if len(arms) == 2 else "cooperate"
            body = json.dumps({"kind": kind, "scenario": s, "arms": arms}).encode()
            cli = statistics.median(cli_time(path, arms) for _ in range(RUNS))
            jobs = statistics.median(job_time(port, body) for _ in range(RUNS))
            k = len(s["candidates"])
            n = 1
            for i in range(len(arms)):
                n *= k - i
            configs = n * 2 ** len(arms)
            print(f"| {name} | {configs:,} | {cli * 1e3:.0f} ms | {jobs * 1e3:.0f} ms "
                  f"| {(jobs / cli - 1) * 100:+.0f} % ({(jobs - cli) * 1e3:+.0f} ms) |")
    finally:
        server.send_signal(signal.SIGTERM)
        server.wait(timeout=30)


if __name__ == "__main__":
    main()
