"""Checks the deployment examples in deploy/ against the schemas and the binary.

usage: python3 scripts/deploy-check.py GRASPMAP_BINARY
       (needs PyYAML, kubernetes-validate and check-jsonschema from PyPI)

- the Kubernetes manifests validate strictly against Kubernetes' own schemas,
  and the compose file against the Compose specification's;
- every GRASPMAP_* setting they use is one `graspmap serve` reads;
- the probes are the real endpoints (readiness /readyz, liveness /healthz, on
  the container's port, which is GRASPMAP_ADDR's);
- the binary starts with the manifest's settings (the database URL from
  GRASPMAP_TEST_POSTGRES_URL when set, else a scratch SQLite file, and a
  loopback address) and answers both probes 200.
"""

import os
import re
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request

import yaml

DEPLOY = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "deploy")


def fail(message):
    print(f"deploy-check: {message}", file=sys.stderr)
    sys.exit(1)


def run(*args):
    result = subprocess.run(args, capture_output=True, text=True)
    if result.returncode != 0:
        fail(f"{' '.join(args)} failed:\n{result.stdout}{result.stderr}")
    return result.stdout


def settings_of(binary):
    """The GRASPMAP_* variables `graspmap serve --help` names."""
    return set(re.findall(r"env: (GRASPMAP_[A-Z0-9_]+)", run(binary, "serve", "--help")))


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def get(url):
    try:
        with urllib.request.urlopen(url, timeout=2) as r:
            return r.status
    except urllib.error.HTTPError as e:
        return e.code
    except OSError:
        return None


def container_of(manifests):
    deployments = [m for m in manifests if m["kind"] == "Deployment" and m["metadata"]["name"] == "graspmap"]
    if len(deployments) != 1:
        fail("deploy/k8s/graspmap.yaml must hold one Deployment named graspmap")
    deployment = deployments[0]
    if deployment["spec"]["replicas"] < 2:
        fail("the example Deployment must run several replicas")
    [container] = deployment["spec"]["template"]["spec"]["containers"]
    return container


def check_probes(container, env):
    port = int(env["GRASPMAP_ADDR"].rsplit(":", 1)[1])
    ports = {p["name"]: p["containerPort"] for p in container["ports"]}
    if ports.get("http") != port:
        fail(f"the container's http port {ports.get('http')} is not GRASPMAP_ADDR's {port}")
    expected = {"readinessProbe": "/readyz", "livenessProbe": "/healthz", "startupProbe": "/healthz"}
    for probe, path in expected.items():
        got = container[probe]["httpGet"]
        if got["path"] != path or got["port"] not in ("http", port):
            fail(f"{probe} is {got}, expected {path} on the http port")
    if container["env"][[e["name"] for e in container["env"]].index("GRASPMAP_DB")].get("valueFrom", {}).get(
        "secretKeyRef"
    ) is None:
        fail("GRASPMAP_DB must come from a Secret")
    for key in ("cpu", "memory"):
        if key not in container["resources"]["requests"]:
            fail(f"the container has no {key} request")


def start_with(binary, env):
    """Starts the binary with the manifest's settings on loopback; both probes must answer 200."""
    with tempfile.TemporaryDirectory() as work:
        port = free_port()
        run_env = {k: v for k, v in os.environ.items() if not k.startswith("GRASPMAP_")}
        run_env.update(env)
        run_env["GRASPMAP_ADDR"] = f"127.0.0.1:{port}"
        run_env["GRASPMAP_DB"] = os.environ.get("GRASPMAP_TEST_POSTGRES_URL") or os.path.join(work, "jobs.db")
        run_env["RUST_LOG"] = "warn"
        server = subprocess.Popen([binary, "serve"], env=run_env)
        try:
            base = f"http://127.0.0.1:{port}"
            for _ in range(100):
                if get(base + "/readyz") == 200:
                    break
                if server.poll() is not None:
                    fail(f"graspmap serve exited with {server.returncode} on the manifest's settings")
                time.sleep(0.1)
            for path in ("/readyz", "/healthz"):
                status = get(base + path)
                if status != 200:
                    fail(f"{path} answered {status} on the manifest's settings")
        finally:
            server.terminate()
            server.wait(timeout=30)
    db = "PostgreSQL" if os.environ.get("GRASPMAP_TEST_POSTGRES_URL") else "SQLite (GRASPMAP_TEST_POSTGRES_URL unset)"
    print(f"deploy-check: the binary serves on the manifest's settings with {db}; /readyz and /healthz 200")


def main(binary):
    k8s = sorted(os.path.join(DEPLOY, "k8s", f) for f in os.listdir(os.path.join(DEPLOY, "k8s")))
    run("kubernetes-validate", "--strict", "--quiet", *k8s)
    compose_path = os.path.join(DEPLOY, "compose.yaml")
    run("check-jsonschema", "--builtin-schema", "vendor.compose-spec", compose_path)

    manifests = [m for path in k8s for m in yaml.safe_load_all(open(path)) if m]
    container = container_of(manifests)
    k8s_env = {e["name"]: e.get("value") for e in container["env"]}
    with open(compose_path) as f:
        compose = yaml.safe_load(f)
    compose_env = compose["services"]["graspmap"]["environment"]

    known = settings_of(binary)
    for where, env in (("deploy/k8s/graspmap.yaml", k8s_env), ("deploy/compose.yaml", compose_env)):
        unknown = sorted(k for k in env if k.startswith("GRASPMAP_") and k not in known)
        if unknown:
            fail(f"{where} sets {unknown}, which graspmap serve does not read")
    if not compose_env["GRASPMAP_DB"].startswith("postgres://"):
        fail("the compose file's replicas must share PostgreSQL")
    if compose["services"]["graspmap"]["deploy"]["replicas"] < 2:
        fail("the compose file must run several replicas")
    check_probes(container, k8s_env)
    print(f"deploy-check: {len(manifests)} Kubernetes objects and the compose file validate; settings and probes agree")
    start_with(binary, {k: v for k, v in k8s_env.items() if v is not None})


if __name__ == "__main__":
    main(sys.argv[1])
