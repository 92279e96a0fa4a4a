"""Crash test for jobs (run by scripts/crash.sh BINARY [spatial]): start the
release binary with a fresh database, submit a three-arm sweep of several
seconds (with `spatial`, the two UR5s' sweep on a fine grid of the box),
kill -9 the server mid-run, start it again on the same file, and check that
the job finishes with the result of an uninterrupted run and that no chunk
result is duplicated (sqlite3 on the database file). Loopback only, bounded
in time."""

import json
import os
import signal
import subprocess
import sys
import tempfile
import time
import urllib.request

from job_scenarios import job_body

BIN = sys.argv[1]
DEADLINE = 180  # s, for each wait
SPATIAL = len(sys.argv) > 2 and sys.argv[2] == "spatial"
BODY = job_body(SPATIAL)


def call(port, method, path, body=None):
    req = urllib.request.Request(f"http://127.0.0.1:{port}{path}", data=body, method=method)
    if body is not None:
        req.add_header("Content-Type", "application/json")
    with urllib.request.urlopen(req, timeout=10) as r:
        return json.loads(r.read()), r.read


def raw(port, path):
    with urllib.request.urlopen(f"http://127.0.0.1:{port}{path}", timeout=10) as r:
        return r.read()


def start(port, db):
    proc = subprocess.Popen(
        [BIN, "serve", "--addr", f"127.0.0.1:{port}", "--db", db, "--threads", "1",
         "--job-chunk", "1048576"],
        env={**os.environ, "RUST_LOG": "warn"},
    )
    end = time.time() + 30
    while time.time() < end:
        try:
            raw(port, "/healthz")
            return proc
        except OSError:
            time.sleep(0.05)
    proc.kill()
    sys.exit("the server did not start")


def wait(port, job, until):
    end = time.time() + DEADLINE
    while time.time() < end:
        view, _ = call(port, "GET", f"/v1/jobs/{job}")
        if until(view):
            return view
        time.sleep(0.05)
    sys.exit(f"timed out waiting for job {job}: {view}")


def result_text(port, job):
    # The answer's raw text: the stored bytes, not a re-encoding.
    body = raw(port, f"/v1/jobs/{job}").decode()
    return json.loads(body)["result"], body


def sql(db, query):
    return subprocess.run(["sqlite3", db, query], check=True, capture_output=True,
                          text=True).stdout.strip()


def main():
    tmp = tempfile.mkdtemp(prefix="graspmap-crash-")
    crashed_db, clean_db = os.path.join(tmp, "crashed.db"), os.path.join(tmp, "clean.db")
    port = 18000 + os.getpid() % 1000

    server = start(port, crashed_db)
    job = call(port, "POST", "/v1/jobs", BODY)[0]["id"]
    view = wait(port, job, lambda v: v["progress"]["done"] > 0)
    total = view["progress"]["total"]
    print(f"job {job}: {total} configurations; killing at {view['progress']['done']}")
    assert view["progress"]["done"] < total, "the sweep finished before the kill; make it larger"
    os.kill(server.pid, signal.SIGKILL)
    server.wait()
    done_at_kill = int(sql(crashed_db, f"SELECT done FROM jobs WHERE id = '{job}'"))
    print(f"after kill -9: {done_at_kill} configurations stored, status "
          + sql(crashed_db, f"SELECT status FROM jobs WHERE id = '{job}'"))

    server = start(port, crashed_db)
    t0 = time.time()
    view = wait(port, job, lambda v: v["status"] in ("succeeded", "failed", "cancelled"))
    assert view["status"] == "succeeded", view
    print(f"resumed and finished in {time.time() - t0:.1f} s")
    resumed, _ = result_text(port, job)
    server.send_signal(signal.SIGTERM)
    server.wait(timeout=30)

    server = start(port, clean_db)
    t0 = time.time()
    clean_job = call(port, "POST", "/v1/jobs", BODY)[0]["id"]
    wait(port, clean_job, lambda v: v["status"] == "succeeded")
    print(f"uninterrupted run: {time.time() - t0:.1f} s")
    clean, _ = result_text(port, clean_job)
    server.send_signal(signal.SIGTERM)
    server.wait(timeout=30)

    assert json.dumps(resumed, sort_keys=True) == json.dumps(clean, sort_keys=True), \
        "the resumed job's result differs from the uninterrupted run's"
    chunks = int(sql(crashed_db, f"SELECT chunk_count FROM jobs WHERE id = '{job}'"))
    rows, distinct, done, evaluated = sql(
        crashed_db,
        f"SELECT COUNT(*), COUNT(DISTINCT seq), SUM(status = 'done'), SUM(evaluated) "
        f"FROM chunks WHERE job_id = '{job}'").split("|")
    attempts = sql(crashed_db, f"SELECT MAX(attempts) FROM chunks WHERE job_id = '{job}'")
    print(f"chunks: {chunks}; rows {rows}, distinct {distinct}, done {done}, "
          f"configurations {evaluated} of {total}; most attempts {attempts}")
    assert int(rows) == int(distinct) == int(done) == chunks, "a chunk is missing or duplicated"
    assert int(evaluated) == total, "chunk results do not add up to the total exactly once"
    stored = int(sql(crashed_db, f"SELECT done FROM jobs WHERE id = '{job}'"))
    assert stored == total, f"progress counted {stored} of {total}"
    print("crash test: passed")


main()
