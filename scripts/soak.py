"""Soak test (scripts/soak.sh): the release binary on a loopback port under
a mix of valid evaluations, pair rankings, invalid requests, job
submissions and job polls from many more clients than the service admits at
once, for SOAK_SECONDS (default 60), then a drain. Python stdlib only.

It checks, and exits 1 when any check fails:
- no 5xx but 503s that carry Retry-After (load shedding; a full job queue);
- load shedding happened (503s seen) and the answered requests' p99 stays
  under the request timeout (bounded, not queued without end);
- every invalid request got a 4xx application/problem+json (or, on the
  admission-limited routes, the shedding 503);
- every accepted job (202) succeeded after the drain;
- the server's resident memory (VmRSS, sampled every 0.5 s) stayed under
  SOAK_RSS_MIB (default 128: about five times the peak measured, which the
  admission limit and the job queue bound; see docs/correctness.md, Soak test);
- no connection failed.
It prints a table: requests per class, statuses, throughput, p50/p99, the
largest RSS, jobs accepted and finished.

usage: python3 scripts/soak.py BINARY   (SOAK_SECONDS, SOAK_CLIENTS, SOAK_RSS_MIB, SOAK_PORT)
"""

import http.client
import json
import os
import random
import shutil
import subprocess
import sys
import tempfile
import threading
import time

BIN = sys.argv[1]
ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
SECONDS = float(os.environ.get("SOAK_SECONDS", "60"))
CLIENTS = int(os.environ.get("SOAK_CLIENTS", "64"))
RSS_BOUND_MIB = float(os.environ.get("SOAK_RSS_MIB", "128"))
PORT = int(os.environ.get("SOAK_PORT", str(18600 + os.getpid() % 300)))
# The server: at most 8 evaluate/pairs requests in flight and 8 jobs queued
# or running, so that 64 clients overflow both; the default 30 s timeout.
MAX_IN_FLIGHT, JOB_QUEUE, REQUEST_TIMEOUT = 8, 8, 30
DRAIN_SECONDS = 180

PAPER = json.load(open(os.path.join(ROOT, "examples", "paper.json")))


def body(value):
    return json.dumps(value).encode()


def edited(**changes):
    s = json.loads(json.dumps(PAPER))
    for pointer, value in changes.items():
        node = s
        *path, last = pointer.split("__")
        for key in path:
            node = node[key]
        node[last] = value
    return s


JSON = {"Content-Type": "application/json"}
EVALUATE = body(PAPER)
PAIRS = body(dict(PAPER, top=5))
# A ranking of about 1.2 million configurations: a fraction of a second.
JOB = body({"kind": "pairs", "top": 10,
            "scenario": dict(PAPER, candidates={"grid": {"spacing": 0.02}})})
INVALID = [
    ("POST", "/v1/evaluate", b"{not json", JSON),
    ("POST", "/v1/evaluate", body(edited(object__mass=-5.0)), JSON),
    ("POST", "/v1/pairs", body(edited(trajectory__samples=1)), JSON),
    ("POST", "/v1/pairs", PAIRS, {"Content-Type": "text/plain"}),
    ("POST", "/v1/jobs", body({"kind": "sideways", "scenario": PAPER}), JSON),
    ("GET", "/v1/jobs/not-a-job-id", None, {}),
    ("GET", "/v1/nowhere", None, {}),
]
# Routes behind the admission limit: their invalid requests may be shed first.
ADMITTED = ("/v1/evaluate", "/v1/pairs")
# Class: (share of the mix).
MIX = [("evaluate", 40), ("pairs", 25), ("invalid", 15), ("job-submit", 5), ("job-poll", 15)]


class Stats:
    def __init__(self):
        self.lock = threading.Lock()
        self.latency = {c: [] for c, _ in MIX}
        self.statuses = {c: {} for c, _ in MIX}
        self.failures = []
        self.jobs = []
        self.connection_errors = 0

    def record(self, cls, status, seconds):
        with self.lock:
            self.latency[cls].append((status, seconds))
            self.statuses[cls][status] = self.statuses[cls].get(status, 0) + 1

    def fail(self, message):
        with self.lock:
            if len(self.failures) < 20:
                self.failures.append(message)
            else:
                self.failures[-1] = f"... and more, the last: {message}"


def client(stats, deadline, seed):
    rng = random.Random(seed)
    conn = http.client.HTTPConnection("127.0.0.1", PORT, timeout=REQUEST_TIMEOUT + 10)
    classes = [c for c, w in MIX for _ in range(w)]
    while time.time() < deadline:
        cls = rng.choice(classes)
        if cls == "evaluate":
            method, path, data, headers = "POST", "/v1/evaluate", EVALUATE, JSON
        elif cls == "pairs":
            method, path, data, headers = "POST", "/v1/pairs", PAIRS, JSON
        elif cls == "invalid":
            method, path, data, headers = rng.choice(INVALID)
        elif cls == "job-submit":
            method, path, data, headers = "POST", "/v1/jobs", JOB, JSON
        else:
            with stats.lock:
                ids = list(stats.jobs[-50:])
            if not ids:
                continue
            method, path, data, headers = "GET", f"/v1/jobs/{rng.choice(ids)}", None, {}
        start = time.time()
        try:
            conn.request(method, path, body=data, headers=headers)
            reply = conn.getresponse()
            payload = reply.read()
        except (OSError, http.client.HTTPException) as e:
            stats.connection_errors += 1
            stats.fail(f"{cls} {method} {path}: connection failed: {e!r}")
            conn.close()
            conn = http.client.HTTPConnection("127.0.0.1", PORT, timeout=REQUEST_TIMEOUT + 10)
            continue
        seconds = time.time() - start
        status = reply.status
        stats.record(cls, status, seconds)
        check(stats, cls, path, status, reply, payload)
        if reply.getheader("Connection", "").lower() == "close":
            conn.close()
            conn = http.client.HTTPConnection("127.0.0.1", PORT, timeout=REQUEST_TIMEOUT + 10)
    conn.close()


def check(stats, cls, path, status, reply, payload):
    kind = reply.getheader("Content-Type", "")
    where = f"{cls} {path} -> {status}"
    if status >= 500:
        if status != 503:
            stats.fail(f"{where}: a 5xx other than 503: {payload[:200]!r}")
        elif not reply.getheader("Retry-After"):
            stats.fail(f"{where}: a 503 without Retry-After")
        elif kind != "application/problem+json":
            stats.fail(f"{where}: a 503 that is not problem+json ({kind})")
        elif cls in ("evaluate", "pairs") or (cls == "invalid" and path in ADMITTED):
            if json.loads(payload).get("type") not in (
                    "urn:graspmap:problem:overloaded", "urn:graspmap:problem:timeout"):
                stats.fail(f"{where}: an unexpected 503: {payload[:200]!r}")
        return
    if cls == "invalid":
        if not 400 <= status < 500 or kind != "application/problem+json":
            stats.fail(f"{where}: not a 4xx problem+json ({kind}): {payload[:200]!r}")
        return
    if cls in ("evaluate", "pairs", "job-poll") and status != 200:
        stats.fail(f"{where}: {payload[:200]!r}")
    if cls == "job-submit":
        if status != 202:
            stats.fail(f"{where}: {payload[:200]!r}")
        else:
            with stats.lock:
                stats.jobs.append(json.loads(payload)["id"])


def rss_mib(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    return 0.0


def get(path):
    conn = http.client.HTTPConnection("127.0.0.1", PORT, timeout=10)
    conn.request("GET", path)
    reply = conn.getresponse()
    payload = reply.read()
    conn.close()
    return reply.status, payload


def percentile(values, q):
    if not values:
        return float("nan")
    values = sorted(values)
    return values[min(len(values) - 1, int(q * len(values)))]


def main():
    tmp = tempfile.mkdtemp(prefix="graspmap-soak-")
    server = subprocess.Popen(
        [BIN, "serve", "--addr", f"127.0.0.1:{PORT}", "--db", os.path.join(tmp, "jobs.db"),
         "--max-in-flight", str(MAX_IN_FLIGHT), "--job-queue", str(JOB_QUEUE),
         "--request-timeout", str(REQUEST_TIMEOUT)],
        env={**os.environ, "RUST_LOG": "warn"})
    failures = []
    try:
        end = time.time() + 30
        while True:
            try:
                if get("/healthz")[0] == 200:
                    break
            except OSError:
                pass
            if time.time() > end or server.poll() is not None:
                sys.exit("the server did not start")
            time.sleep(0.05)
        idle_rss = rss_mib(server.pid)
        samples = []
        stop = threading.Event()

        def sample():
            while not stop.is_set():
                samples.append(rss_mib(server.pid))
                stop.wait(0.5)

        sampler = threading.Thread(target=sample, daemon=True)
        sampler.start()
        stats = Stats()
        started = time.time()
        deadline = started + SECONDS
        clients = [threading.Thread(target=client, args=(stats, deadline, n)) for n in range(CLIENTS)]
        for c in clients:
            c.start()
        for c in clients:
            c.join()
        elapsed = time.time() - started
        # Drain: every accepted job must end, and succeed.
        drain_end = time.time() + DRAIN_SECONDS
        finished, unfinished = {}, list(stats.jobs)
        while unfinished and time.time() < drain_end:
            still = []
            for job in unfinished:
                status, payload = get(f"/v1/jobs/{job}")
                state = json.loads(payload).get("status") if status == 200 else f"HTTP {status}"
                if state in ("queued", "running"):
                    still.append(job)
                else:
                    finished[job] = state
            unfinished = still
            if unfinished:
                time.sleep(0.2)
        drained = time.time() - started - elapsed
        stop.set()
        sampler.join()
        ready = get("/readyz")[0]
    finally:
        server.terminate()
        try:
            code = server.wait(timeout=60)
        except subprocess.TimeoutExpired:
            server.kill()
            code = "killed after 60 s"
        shutil.rmtree(tmp, ignore_errors=True)

    # The table.
    total = sum(len(v) for v in stats.latency.values())
    print(f"\nsoak: {SECONDS:.0f} s of load, {CLIENTS} clients, max in flight {MAX_IN_FLIGHT}, "
          f"job queue {JOB_QUEUE}; {total} answers, {total / elapsed:.0f} requests/s")
    print(f"| class | requests | statuses | requests/s | p50 ms | p99 ms | p99 ms (not shed) |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    answered = []
    for cls, _ in MIX:
        lat = stats.latency[cls]
        served = [s for st, s in lat if st != 503]
        answered += served
        statuses = ", ".join(f"{k}: {v}" for k, v in sorted(stats.statuses[cls].items()))
        print(f"| {cls} | {len(lat)} | {statuses} | {len(lat) / elapsed:.0f} | "
              f"{percentile([s for _, s in lat], 0.5) * 1e3:.1f} | "
              f"{percentile([s for _, s in lat], 0.99) * 1e3:.1f} | "
              f"{percentile(served, 0.99) * 1e3:.1f} |")
    shed = sum(stats.statuses[c].get(503, 0) for c, _ in MIX)
    succeeded = sum(1 for s in finished.values() if s == "succeeded")
    max_rss = max(samples) if samples else float("nan")
    print(f"\nshed (503 with Retry-After): {shed}; connection errors: {stats.connection_errors}")
    print(f"jobs: {len(stats.jobs)} accepted, {succeeded} succeeded, "
          f"{len(finished) - succeeded} ended otherwise, {len(unfinished)} unfinished "
          f"after a drain of {drained:.1f} s")
    print(f"resident memory: {idle_rss:.1f} MiB idle, {max_rss:.1f} MiB at most "
          f"({len(samples)} samples; bound {RSS_BOUND_MIB:.0f} MiB)")
    print(f"/readyz after the drain: {ready}; exit status after SIGTERM: {code}")

    failures += stats.failures
    if shed == 0:
        failures.append("no request was shed: the load did not reach the admission limit")
    p99 = percentile(answered, 0.99)
    if not p99 < REQUEST_TIMEOUT:
        failures.append(f"p99 of answered requests {p99:.1f} s is not under the timeout")
    if not stats.jobs:
        failures.append("no job was accepted")
    if unfinished or succeeded != len(stats.jobs):
        failures.append(f"accepted jobs not succeeded: {len(stats.jobs) - succeeded} "
                        f"({sorted(set(finished.values()))}, {len(unfinished)} unfinished)")
    if not max_rss < RSS_BOUND_MIB:
        failures.append(f"resident memory reached {max_rss:.1f} MiB (bound {RSS_BOUND_MIB} MiB)")
    if ready != 200:
        failures.append(f"/readyz answered {ready} once idle")
    if code != 0:
        failures.append(f"the server exited with {code} on SIGTERM")
    if failures:
        print("\nsoak: FAILED")
        for f in failures:
            print(f"  - {f}")
        sys.exit(1)
    print("soak: passed")


main()
