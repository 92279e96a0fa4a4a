"""Scaling of one large sweep (run by scripts/scale_bench.sh): the same
three-arm cooperate job on one replica, then on two replicas sharing one
PostgreSQL database, each replica with one engine thread and one job
worker; and the store's overhead per chunk (claim, lease renewals, result
stored) against the engine's own time per chunk, from each replica's
/metrics. Loopback only; prints a summary."""

import json
import os
import re
import sys
import time
import uuid

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import replicas as r  # noqa: E402  (the same helpers as the replicas test)

CANDIDATES = int(sys.argv[2]) if len(sys.argv) > 2 else 160


def body():
    s = r.scenario()
    s["candidates"] = [
        {"point": [-0.43 + (n % 20) * 0.024, -0.17 + (n // 20) * 0.018]} for n in range(CANDIDATES)
    ]
    return json.dumps({"kind": "cooperate", "scenario": s, "top": 50}).encode()


def metric(text, name, labels=""):
    m = re.search(rb"^" + re.escape(name.encode() + labels.encode()) + rb" ([0-9.e+-]+)$", text, re.M)
    return float(m.group(1)) if m else 0.0


def run(replicas):
    db = r.fresh_database()
    ports = [r.free_port() for _ in range(replicas)]
    servers = [r.start(p, db) for p in ports]
    try:
        t0 = time.time()
        job = r.call(ports[0], "POST", "/v1/jobs", body())["id"]
        view = r.wait("the job", lambda: r.finished(ports[0], job), 0.05)
        wall = time.time() - t0
        assert view["status"] == "succeeded", view
        stats = []
        for p in ports:
            text = r.request(p, "GET", "/metrics")[2]
            stats.append({
                "chunks": metric(text, "graspmap_job_chunks_completed_total"),
                "engine": metric(text, "graspmap_job_engine_seconds"),
                "prepare": metric(text, "graspmap_job_prepare_seconds"),
                **{op: metric(text, "graspmap_job_store_seconds", f'{{op="{op}"}}')
                   for op in ("claim", "renew", "complete")},
                **{op + "_calls": metric(text, "graspmap_job_store_calls_total", f'{{op="{op}"}}')
                   for op in ("claim", "renew", "complete")},
            })
        return wall, view, stats, r.canonical(view["result"])
    finally:
        for s in servers:
            r.stop(s)


def main():
    r.CHUNK = os.environ.get("CHUNK", r.CHUNK)
    r.LEASE = "15"
    print(f"scale bench: {CANDIDATES} candidates, 3 arms, chunk {r.CHUNK} configurations, "
          f"--threads 1 --job-workers 1 per replica; load average {os.getloadavg()[0]:.2f}")
    one = run(1)
    two = run(2)
    assert one[3] == two[3], "two replicas answered differently from one"
    total = one[1]["progress"]["total"]
    print()
    print(f"{'replicas':>8} {'wall s':>8} {'speed-up':>8} {'chunks per replica':>20}")
    for n, (wall, _, stats, _) in ((1, one), (2, two)):
        per = ", ".join(f"{s['chunks']:.0f}" for s in stats)
        print(f"{n:>8} {wall:>8.2f} {one[0] / wall:>8.2f} {per:>20}")
    print()
    for n, (wall, _, stats, _) in ((1, one), (2, two)):
        chunks = sum(s["chunks"] for s in stats)
        engine = sum(s["engine"] for s in stats)
        store = {op: sum(s[op] for s in stats) for op in ("claim", "renew", "complete")}
        overhead = sum(store.values())
        prepare = [s["prepare"] for s in stats]
        print(f"{n} replica(s): {chunks:.0f} chunks, engine {engine / chunks * 1e3:.1f} ms per chunk; "
              f"store per chunk {overhead / chunks * 1e3:.2f} ms (claim "
              f"{store['claim'] / chunks * 1e3:.2f}, renew {store['renew'] / chunks * 1e3:.2f}, "
              f"complete {store['complete'] / chunks * 1e3:.2f}) = "
              f"{overhead / engine * 100:.2f} % of the engine's time; prepare per replica "
              + ", ".join(f"{p:.2f} s" for p in prepare))
    print(f"\n{total} configurations; the same answer on one and two replicas.")


main()
