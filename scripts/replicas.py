"""Several replicas share one PostgreSQL database (run by scripts/replicas.sh).

Run 1: three release binaries on loopback ports, one worker thread each,
share a three-arm planar sweep of many chunks; each replica's /metrics shows chunks
it completed; one replica is killed with kill -9 mid-run; the job finishes
on the others with exactly the single-process (SQLite) answer, its stolen
chunks show more than one attempt, and an event stream on a replica that
did not take the job sees its progress to the end.
Run 2: two replicas; PostgreSQL is stopped mid-job: /readyz answers 503 and
a submission 503 with Retry-After while it is down; it is started again and
the job finishes with the same answer. Then a job running on both is
cancelled on one: the chunks on both stop within a second.
Loopback only, every wait bounded."""

import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import threading
import time
import urllib.error
import urllib.request
import uuid

from job_scenarios import job_body

BIN = sys.argv[1]
URL = os.environ["GRASPMAP_TEST_POSTGRES_URL"]
PG_DIR = os.environ.get("PG_DIR", "")
HERE = os.path.dirname(os.path.abspath(__file__))
DEADLINE = 300  # s, for each wait
CHUNK = "524288"  # configurations per chunk: 121 chunks of 65,536 assignments
LEASE = "2"  # s: a dead replica's chunks return quickly


BODY = job_body(False)


def request(port, method, path, body=None, timeout=10):
    req = urllib.request.Request(f"http://127.0.0.1:{port}{path}", data=body, method=method)
    if body is not None:
        req.add_header("Content-Type", "application/json")
    try:
        with urllib.request.urlopen(req, timeout=timeout) as r:
            return r.status, dict(r.headers), r.read()
    except urllib.error.HTTPError as e:
        return e.code, dict(e.headers), e.read()


def call(port, method, path, body=None):
    status, _, text = request(port, method, path, body)
    assert status in (200, 202), f"{method} {path} on :{port}: {status} {text[:300]!r}"
    return json.loads(text)


def free_port():
    import socket
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start(port, db, *extra):
    proc = subprocess.Popen(
        [BIN, "serve", "--addr", f"127.0.0.1:{port}", "--db", db, "--threads", "1",
         "--job-workers", "1", "--job-chunk", CHUNK, "--job-lease",
         LEASE, *extra],
        env={**os.environ, "RUST_LOG": "warn"},
    )
    end = time.time() + 60
    while time.time() < end:
        try:
            if request(port, "GET", "/healthz")[0] == 200:
                return proc
        except OSError:
            pass
        time.sleep(0.05)
    proc.kill()
    sys.exit(f"the server on :{port} did not start")


def stop(proc):
    if proc.poll() is None:
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=60)


def wait(what, until, every=0.05):
    end = time.time() + DEADLINE
    while time.time() < end:
        got = until()
        if got:
            return got
        time.sleep(every)
    sys.exit(f"timed out waiting for {what}")


def finished(port, job):
    view = call(port, "GET", f"/v1/jobs/{job}")
    return view if view["status"] in ("succeeded", "failed", "cancelled") else None


def chunks_completed(port):
    _, _, text = request(port, "GET", "/metrics")
    m = re.search(rb"^graspmap_job_chunks_completed_total (\d+)", text, re.M)
    return int(m.group(1)) if m else 0


def owner(port):
    """The replica's name in the chunks' leases."""
    _, _, text = request(port, "GET", "/metrics")
    return re.search(rb'^graspmap_job_owner_info\{owner="([^"]+)"\}', text, re.M).group(1).decode()


def psql(db_url, query):
    return subprocess.run(["psql", db_url, "-tA", "-v", "ON_ERROR_STOP=1", "-c", query],
                          check=True, capture_output=True, text=True).stdout.strip()


def fresh_database():
    name = f"graspmap_replicas_{uuid.uuid4().hex[:12]}"
    psql(URL, f"CREATE DATABASE {name}")
    return URL.rsplit("/", 1)[0] + "/" + name


def canonical(result):
    # Python's floats round-trip f64 exactly: equal text means equal bits.
    return json.dumps(result, sort_keys=True)


def single_process_answer():
    tmp = tempfile.mkdtemp(prefix="graspmap-replicas-")
    port = free_port()
    server = start(port, os.path.join(tmp, "single.db"))
    try:
        t0 = time.time()
        job = call(port, "POST", "/v1/jobs", BODY)["id"]
        view = wait("the single-process job", lambda: finished(port, job), 0.2)
        assert view["status"] == "succeeded", view
        print(f"single process (SQLite): {view['progress']['total']} configurations "
              f"in {time.time() - t0:.1f} s")
        return canonical(view["result"])
    finally:
        stop(server)


def watch_events(port, job, seen):
    """Reads the job's event stream until its end event."""
    req = urllib.request.Request(f"http://127.0.0.1:{port}/v1/jobs/{job}/events")
    with urllib.request.urlopen(req, timeout=DEADLINE) as r:
        event = None
        for line in r:
            line = line.decode().rstrip("\n")
            if line.startswith("event:"):
                event = line.split(":", 1)[1].strip()
            elif line.startswith("data:") and event:
                view = json.loads(line.split(":", 1)[1])
                seen.append((event, view["status"], view["progress"]["done"]))
                if event == "end":
                    return


def check_chunks(db, job, total):
    count = int(psql(db, f"SELECT chunk_count FROM jobs WHERE id = '{job}'"))
    rows, distinct, done, evaluated = psql(
        db, f"SELECT COUNT(*), COUNT(DISTINCT seq), COUNT(*) FILTER (WHERE status = 'done'), "
            f"SUM(evaluated) FROM chunks WHERE job_id = '{job}'").split("|")
    assert int(rows) == int(distinct) == int(done) == count, \
        f"chunks: {rows} rows, {distinct} distinct, {done} done of {count}"
    assert int(evaluated) == total, f"chunk results add up to {evaluated}, not {total}"
    stored = int(psql(db, f"SELECT done FROM jobs WHERE id = '{job}'"))
    assert stored == total, f"progress counted {stored} of {total}"
    retried = int(psql(db, f"SELECT COUNT(*) FROM chunks WHERE job_id = '{job}' AND attempts > 1"))
    return count, retried


def run_kill(expected):
    db = fresh_database()
    ports = [free_port() for _ in range(3)]
    servers = [start(p, db) for p in ports]
    try:
        job = call(ports[0], "POST", "/v1/jobs", BODY)["id"]
        seen = []
        events = threading.Thread(target=watch_events, args=(ports[1], job, seen), daemon=True)
        events.start()
        counts = wait("every replica to complete a chunk",
                      lambda: (lambda c: c if min(c) > 0 else None)(
                          [chunks_completed(p) for p in ports]), 0.1)
        view = call(ports[0], "GET", f"/v1/jobs/{job}")
        total = view["progress"]["total"]
        assert view["progress"]["done"] < total, "finished before the kill; make it larger"
        print(f"job {job}: {total} configurations; chunks completed by the replicas so far "
              f"{counts}")
        # Kill the third replica while it holds a chunk: its lease, frozen by
        # the kill, must be taken over. A kill that fell between two of its
        # chunks is tried again with a fresh third replica.
        for attempt in range(5):
            held = f"SELECT COUNT(*) FROM chunks WHERE job_id = '{job}' AND status = 'leased' " \
                   f"AND owner = '{owner(ports[2])}'"
            wait("the third replica to hold a chunk", lambda: psql(db, held) == "1", 0.01)
            os.kill(servers[2].pid, signal.SIGKILL)
            servers[2].wait()
            if psql(db, held) == "1":
                break
            print("the kill fell between two chunks; again with a fresh third replica")
            servers[2] = start(ports[2], db)
        else:
            sys.exit("could not kill the third replica while it held a chunk")
        print("kill -9 the third replica while it holds a chunk")
        t0 = time.time()
        view = wait("the job on the surviving replicas", lambda: finished(ports[1], job), 0.2)
        assert view["status"] == "succeeded", view
        print(f"finished on the survivors {time.time() - t0:.1f} s after the kill")
        after = [chunks_completed(p) for p in ports[:2]]
        count, retried = check_chunks(db, job, total)
        print(f"chunks: {count}, each done once; completed per surviving replica {after}; "
              f"chunks claimed more than once: {retried}")
        assert all(c > 0 for c in after)
        assert retried >= 1, "no chunk was stolen from the killed replica"
        for port in ports[:2]:
            assert canonical(call(port, "GET", f"/v1/jobs/{job}")["result"]) == expected, \
                f"the answer on :{port} differs from the single process's"
        events.join(timeout=30)
        assert seen and seen[-1][0] == "end" and seen[-1][1] == "succeeded", seen[-3:]
        progress = [done for _, _, done in seen]
        assert progress == sorted(progress) and progress[-1] == total, progress
        assert len(seen) >= 3, f"the event stream saw too little: {seen}"
        print(f"event stream on a replica that did not take the job: {len(seen)} events, "
              f"ending succeeded at {progress[-1]}")
    finally:
        for s in servers:
            stop(s)


def run_restart(expected):
    db = fresh_database()
    ports = [free_port() for _ in range(2)]
    servers = [start(p, db) for p in ports]
    try:
        job = call(ports[0], "POST", "/v1/jobs", BODY)["id"]
        wait("chunks on both replicas",
             lambda: all(chunks_completed(p) > 0 for p in ports), 0.1)
        view = call(ports[1], "GET", f"/v1/jobs/{job}")
        total = view["progress"]["total"]
        assert view["progress"]["done"] < total, "finished before the restart; make it larger"
        print(f"job {job}: at {view['progress']['done']} of {total}; stopping PostgreSQL")
        subprocess.run([os.path.join(HERE, "pg.sh"), "pause", PG_DIR], check=True)
        t_down = time.time()
        for port in ports:
            status = wait(f"/readyz on :{port} to answer 503",
                          lambda: (lambda s: s if s == 503 else None)(
                              request(port, "GET", "/readyz")[0]), 0.2)
            assert status == 503
        status, headers, text = request(ports[0], "POST", "/v1/jobs", BODY)
        retry = {k.lower(): v for k, v in headers.items()}.get("retry-after")
        assert status == 503 and retry, f"a submission while down: {status} {retry} {text[:200]!r}"
        print(f"database down: /readyz 503 on both, a submission 503 with Retry-After {retry}")
        time.sleep(max(0.0, 4 - (time.time() - t_down)))
        subprocess.run([os.path.join(HERE, "pg.sh"), "resume", PG_DIR], check=True)
        print(f"PostgreSQL started again after {time.time() - t_down:.1f} s")
        view = wait("the job after the restart", lambda: finished(ports[1], job), 0.2)
        assert view["status"] == "succeeded", view
        for port in ports:
            assert request(port, "GET", "/readyz")[0] == 200, f"/readyz on :{port} after"
            assert canonical(call(port, "GET", f"/v1/jobs/{job}")["result"]) == expected, \
                f"the answer on :{port} differs from the single process's"
        count, retried = check_chunks(db, job, total)
        print(f"chunks: {count}, each done once; claimed more than once: {retried}")
        run_cancel(db, ports)
    finally:
        for s in servers:
            stop(s)


def run_cancel(db, ports):
    """A job running on both replicas, cancelled on one: the chunks on both stop."""
    job = call(ports[0], "POST", "/v1/jobs", BODY)["id"]
    leased = f"SELECT COUNT(DISTINCT owner) FROM chunks WHERE job_id = '{job}' AND status = 'leased'"
    wait("chunks of the job leased on both replicas", lambda: psql(db, leased) == "2", 0.05)
    t0 = time.time()
    view = call(ports[1], "POST", f"/v1/jobs/{job}/cancel", b"")
    assert view["status"] == "cancelled", view
    wait("the leases to be given up", lambda: psql(db, leased) == "0", 0.02)
    stopped = time.time() - t0
    done = psql(db, f"SELECT done FROM jobs WHERE id = '{job}'")
    time.sleep(0.5)
    assert psql(db, f"SELECT done FROM jobs WHERE id = '{job}'") == done, "progress after cancel"
    print(f"cancelled on one replica: the chunks on both stopped {stopped:.2f} s later")
    assert stopped < 1.0, f"the chunks stopped {stopped:.2f} s after the cancel"


def main():
    expected = single_process_answer()
    run_kill(expected)
    print("replicas, kill -9: passed")
    run_restart(expected)
    print("replicas, PostgreSQL restart and a cancel across replicas: passed")


if __name__ == "__main__":
    main()
