"""Reading jobs: GET /v1/jobs/{id} of a large pairs result (the whole page
and ?limit=1), /healthz while 20 clients poll that job, and GET
/v1/jobs?limit=1 with 200 stored jobs whose requests are large, on the
release binary, loopback only; the server's peak resident memory (VmHWM)
after the reads. The large result: the paper's set-up with k candidates
drawn with SplitMix64 seed 1 inside the outline (as scripts/job_bench.py),
T = 11, top = 100,000 (about 16 MB of ranking). The large requests: the
paper's scenario with 10,000 listed candidates, padding in the
candidates' ids (about 1 MB each; `notes` are bounded).
Usage: python3 scripts/job_read_bench.py BINARY [K] [RUNS]"""

import json
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time
import urllib.request

from job_bench import PAPER, points

BIN = sys.argv[1]
K = int(sys.argv[2]) if len(sys.argv) > 2 else 400
RUNS = int(sys.argv[3]) if len(sys.argv) > 3 else 9


def request(port, method, path, body=None):
    req = urllib.request.Request(f"http://127.0.0.1:{port}{path}", data=body, method=method)
    req.add_header("Content-Type", "application/json")
    t0 = time.perf_counter()
    with urllib.request.urlopen(req, timeout=120) as r:
        data = r.read()
    return time.perf_counter() - t0, data


def wait(port, job):
    while True:
        view = json.loads(request(port, "GET", f"/v1/jobs/{job}?limit=1")[1])
        if view["status"] == "succeeded":
            return
        assert view["status"] in ("queued", "running"), view
        time.sleep(0.05)


def submit(port, body):
    return json.loads(request(port, "POST", "/v1/jobs", json.dumps(body).encode())[1])["id"]


def peak_kib(pid):
    for line in open(f"/proc/{pid}/status"):
        if line.startswith("VmHWM:"):
            return int(line.split()[1])
    return 0


def main():
    tmp = tempfile.mkdtemp(prefix="graspmap-read-bench-")
    port = 19000 + os.getpid() % 1000
    server = subprocess.Popen(
        [BIN, "serve", "--addr", f"127.0.0.1:{port}", "--db", os.path.join(tmp, "bench.db"),
         "--job-workers", "1", "--max-job-samples", "1000000000", "--body-limit", "4194304",
         "--job-queue", "1000"],
        env={**os.environ, "RUST_LOG": "warn"})
    try:
        for _ in range(300):
            try:
                request(port, "GET", "/healthz")
                break
            except OSError:
                time.sleep(0.05)
        s = json.loads(json.dumps(PAPER))
        s["trajectory"]["samples"] = 11
        s["candidates"] = [{"point": p} for p in points(K)]
        big = submit(port, {"kind": "pairs", "scenario": s, "arms": ["A", "B"], "top": 100000})
        wait(port, big)
        page = request(port, "GET", f"/v1/jobs/{big}?limit=10000")[1]
        size, rows = len(page), json.loads(page)["page"]["rows"]
        print(f"result: k = {K}, {rows:,} rows; a page of 10,000: {size / 1e6:.1f} MB; "
              f"RSS peak so far "
              f"{peak_kib(server.pid) / 1024:.0f} MiB")
        for q in ("?limit=1", "?limit=10000"):
            times = [request(port, "GET", f"/v1/jobs/{big}{q}")[0] for _ in range(RUNS)]
            print(f"GET /v1/jobs/{{id}}{q}: median {statistics.median(times) * 1e3:.1f} ms "
                  f"(min {min(times) * 1e3:.1f}, max {max(times) * 1e3:.1f})")
        stop = threading.Event()

        def poll():
            while not stop.is_set():
                request(port, "GET", f"/v1/jobs/{big}?limit=1")

        pollers = [threading.Thread(target=poll) for _ in range(20)]
        for p in pollers:
            p.start()
        time.sleep(1)
        health = [request(port, "GET", "/healthz")[0] for _ in range(RUNS)]
        stop.set()
        for p in pollers:
            p.join()
        print(f"/healthz with 20 pollers: median {statistics.median(health) * 1e3:.1f} ms "
              f"(max {max(health) * 1e3:.1f})")
        print(f"RSS peak after the reads: {peak_kib(server.pid) / 1024:.0f} MiB")
        small = json.loads(json.dumps(PAPER))
        small["trajectory"]["samples"] = 3
        pad = "x" * 50
        small["candidates"] = [{"id": f"{i}{pad}", "point": p}
                               for i, p in enumerate(points(16) * 625)]
        body = {"kind": "evaluate", "scenario": small, "manipulator": "A"}
        print(f"request of each listed job: {len(json.dumps(body)) / 1e6:.2f} MB")
        for _ in range(200):
            submit(port, body)
        times = [request(port, "GET", "/v1/jobs?limit=1")[0] for _ in range(RUNS)]
        print(f"GET /v1/jobs?limit=1 with {200 + 1} jobs: median "
              f"{statistics.median(times) * 1e3:.1f} ms (max {max(times) * 1e3:.1f})")
    finally:
        server.send_signal(signal.SIGTERM)
        server.wait(timeout=60)


main()
