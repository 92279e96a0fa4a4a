"""The HTTP edge's figures (docs/performance.md, *The HTTP edge*): the
release binary on a loopback port, attacked as an unfriendly client would,
with the server's open files, resident memory and /healthz latency measured
while it happens. Python stdlib only; it prints what it measures and asserts
nothing (the regression tests are in tests/; these are the numbers).

usage: python3 scripts/edge_figures.py BINARY [ATTACK ...]
  ATTACK: slow (3,000 connections that never finish their headers),
          term (SIGTERM with ten such connections open),
          bodies (1,200 job bodies of 2 MiB - 1 byte that stop short),
          series (16 series x 100,001 samples, plain and with gzip),
          unread (4 clients that ask for a large answer and never read it).
  Default: all of them. EDGE_PORT picks the port (default 18900 + pid % 90).
"""

import json
import os
import resource
import shutil
import socket
import subprocess
import sys
import tempfile
import threading
import time

BIN = sys.argv[1]
ATTACKS = sys.argv[2:] or ["slow", "term", "bodies", "series", "unread"]
ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
PAPER = json.load(open(os.path.join(ROOT, "examples", "paper.json")))
PORT = int(os.environ.get("EDGE_PORT", str(18900 + os.getpid() % 90)))
MIB = 1024 * 1024

# Room for thousands of client sockets in this process.
soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
resource.setrlimit(resource.RLIMIT_NOFILE, (hard, hard))


class Server:
    """`graspmap serve` on PORT with a scratch job store."""

    def __init__(self, *args):
        self.dir = tempfile.mkdtemp(prefix="graspmap-edge-")
        self.log = open(os.path.join(self.dir, "server.log"), "w+")
        self.proc = subprocess.Popen(
            [BIN, "serve", "--addr", f"127.0.0.1:{PORT}", "--db",
             os.path.join(self.dir, "jobs.db"), *args],
            stdout=subprocess.DEVNULL, stderr=self.log,
            env={**os.environ, "RUST_LOG": "warn"})
        end = time.time() + 30
        while time.time() < end:
            if healthz(timeout=1) is not None:
                return
            time.sleep(0.05)
        raise SystemExit("the server did not start")

    def status(self, field):
        """A /proc/PID/status field in MiB (VmRSS, VmHWM)."""
        with open(f"/proc/{self.proc.pid}/status") as f:
            for line in f:
                if line.startswith(field + ":"):
                    return int(line.split()[1]) / 1024
        return float("nan")

    def open_files(self):
        return len(os.listdir(f"/proc/{self.proc.pid}/fd"))

    def stop(self):
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()
        self.log.close()
        shutil.rmtree(self.dir, ignore_errors=True)


def healthz(timeout=10.0):
    """Seconds for GET /healthz on a new connection, or None (no answer)."""
    start = time.time()
    try:
        with socket.create_connection(("127.0.0.1", PORT), timeout=timeout) as s:
            s.sendall(b"GET /healthz HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n")
            data = b""
            while True:
                chunk = s.recv(4096)
                if not chunk:
                    break
                data += chunk
        if data.startswith(b"HTTP/1.1 200"):
            return time.time() - start
    except OSError:
        pass
    return None


def fmt(seconds):
    return "no answer" if seconds is None else f"{seconds * 1000:.1f} ms"


def still_open(sockets):
    """How many of `sockets` the server has not closed (no EOF, no reset)."""
    n = 0
    for s in sockets:
        try:
            s.setblocking(False)
            data = s.recv(1, socket.MSG_PEEK)
            if data:
                n += 1  # an answer is waiting: open
        except BlockingIOError:
            n += 1
        except OSError:
            pass
    return n


def slow_connections(n, head=b"GET /healthz HTTP/1.1\r\nHost: x\r\n"):
    """`n` connections that send the start of a head and never finish it."""
    out = []
    for _ in range(n):
        try:
            s = socket.create_connection(("127.0.0.1", PORT), timeout=5)
            s.sendall(head)
            out.append(s)
        except OSError as e:
            print(f"    connection {len(out) + 1} failed: {e}")
            break
    return out


def slow():
    server = Server()
    try:
        base = server.open_files()
        socks = slow_connections(3000)
        print(f"slow: {len(socks)} connections that never finish their headers "
              f"(the server had {base} files open before)")
        t0 = time.time()
        for at in [0, 15, 60]:
            time.sleep(max(0.0, at - (time.time() - t0)))
            print(f"  after {at:>2} s: server files open {server.open_files()}, "
                  f"still open {still_open(socks)}, /healthz {fmt(healthz())}, "
                  f"RSS {server.status('VmRSS'):.0f} MiB")
        for s in socks:
            s.close()
    finally:
        server.stop()


def term():
    server = Server()
    try:
        socks = slow_connections(10)
        start = time.time()
        server.proc.terminate()
        try:
            code = server.proc.wait(timeout=120)
            print(f"term: SIGTERM with 10 slow connections open: exit {code} after "
                  f"{time.time() - start:.2f} s")
        except subprocess.TimeoutExpired:
            print("term: SIGTERM with 10 slow connections open: still running after 120 s")
        for s in socks:
            s.close()
    finally:
        server.stop()


def bodies():
    server = Server()
    try:
        before = server.status("VmRSS")
        length = 2 * MIB
        socks, refused = [], 0
        chunk = b" " * (64 * 1024)
        for i in range(1200):
            try:
                s = socket.create_connection(("127.0.0.1", PORT), timeout=10)
                s.sendall(f"POST /v1/jobs HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
                          f"Content-Length: {length}\r\n\r\n".encode())
                left = length - 1
                while left > 0:
                    n = s.send(chunk[:min(left, len(chunk))])
                    left -= n
                socks.append(s)
            except OSError:
                refused += 1
        time.sleep(2)
        peak = server.status("VmHWM")
        held = server.status("VmRSS")
        print(f"bodies: 1,200 POST /v1/jobs of 2 MiB - 1 byte that stop short "
              f"({len(socks)} sent whole, {refused} cut off by the server): RSS before "
              f"{before:.0f} MiB, while held {held:.0f} MiB, peak {peak:.0f} MiB, "
              f"/healthz {fmt(healthz())}")
        for s in socks:
            s.close()
        time.sleep(5)
        print(f"  5 s after they closed: RSS {server.status('VmRSS'):.0f} MiB")
    finally:
        server.stop()


def series_body(samples=100_001):
    body = json.loads(json.dumps(PAPER))
    body["candidates"] = body["candidates"][:8]
    body["trajectory"]["samples"] = samples
    ids = [c.get("id", str(i + 1)) for i, c in enumerate(body["candidates"])]
    body["series"] = [{"id": i, "branch": b} for i in ids for b in ["positive", "negative"]]
    return json.dumps(body).encode()


def request(path, body, headers=b"", read=True, timeout=600):
    s = socket.create_connection(("127.0.0.1", PORT), timeout=timeout)
    s.sendall(b"POST " + path.encode() + b" HTTP/1.1\r\nHost: x\r\nConnection: close\r\n"
              b"Content-Type: application/json\r\n" + headers +
              f"Content-Length: {len(body)}\r\n\r\n".encode() + body)
    if not read:
        return s
    parts = []
    while True:
        chunk = s.recv(1 << 20)
        if not chunk:
            break
        parts.append(chunk)
    s.close()
    data = b"".join(parts)
    head, _, rest = data.partition(b"\r\n\r\n")
    return head.split(b" ")[1].decode(), len(rest), rest[:300]


def during(work, label, server):
    """Runs `work` on a thread, sampling /healthz and RSS until it ends."""
    result, worst, peak = {}, 0.0, 0.0
    t = threading.Thread(target=lambda: result.setdefault("r", work()))
    start = time.time()
    t.start()
    while t.is_alive():
        h = healthz(timeout=30)
        worst = max(worst, h if h is not None else 30.0)
        peak = max(peak, server.status("VmRSS"))
        time.sleep(0.2)
    status, size, head = result["r"]
    print(f"  {label}: {status}, {size:,} bytes in {time.time() - start:.1f} s; "
          f"worst /healthz {worst * 1000:.0f} ms, RSS peak {peak:.0f} MiB"
          + ("" if status == "200" else f": {head[:200]!r}"))


def series():
    server = Server("--request-timeout", "600", "--max-sync-samples", "10000000")
    try:
        body = series_body()
        print(f"series: 8 candidates, 16 series, 100,001 samples ({len(body):,} bytes of request)")
        during(lambda: request("/v1/evaluate", body), "plain", server)
        during(lambda: request("/v1/evaluate", body, b"Accept-Encoding: gzip\r\n"), "gzip", server)
    finally:
        server.stop()


def unread():
    # The largest answer the limits allow by default: one series of 100,001 samples.
    server = Server("--max-sync-samples", "10000000")
    try:
        body = json.loads(series_body())
        body["series"] = body["series"][:1]
        body = json.dumps(body).encode()
        files = server.open_files()
        socks = [request("/v1/evaluate", body, read=False) for _ in range(4)]
        start = time.time()
        peak = 0.0
        while time.time() - start < 10 and server.open_files() < files + len(socks):
            time.sleep(0.05)
        # The server's own count: a closed socket may still hold unread answer bytes here.
        while time.time() - start < 90 and server.open_files() > files:
            peak = max(peak, server.status("VmRSS"))
            time.sleep(0.5)
        left = server.open_files() - files
        print(f"unread: 4 clients that never read a one-series answer: RSS peak {peak:.0f} MiB, "
              f"{left} of them still open on the server after {time.time() - start:.0f} s, "
              f"RSS now {server.status('VmRSS'):.0f} MiB")
        for s in socks:
            s.close()
    finally:
        server.stop()


for attack in ATTACKS:
    globals()[attack]()
