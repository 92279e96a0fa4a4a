"""Client smoke test: a client generated from openapi/openapi.json by
openapi-python-client calls a running graspmap.

usage: python3 scripts/smoke.py BASE_URL SCENARIO GRASPMAP_BINARY

Evaluates the paper's example and ranks its pairs (each answer must equal the
command line's, value for value), reads a 422 problem, then evaluates the
two-UR5 example (the spatial shapes of the document).
"""

import json
import os
import subprocess
import sys

from graspmap_client import Client
from graspmap_client.api.grasps import evaluate, pairs
from graspmap_client.models import (
    EvaluateResponse,
    PlanarEvaluateRequest,
    PlanarPairsRequest,
    Problem,
    RankingResponse,
    SpatialEvaluateRequest,
    SpatialEvaluateResponse,
)


def cli(binary, *args):
    return json.loads(subprocess.run([binary, *args], check=True, capture_output=True).stdout)


def main(base_url, scenario_path, binary):
    client = Client(base_url=base_url, timeout=30.0)
    with open(scenario_path) as f:
        paper = json.load(f)

    r = evaluate.sync_detailed(client=client, body=PlanarEvaluateRequest.from_dict(paper))
    assert r.status_code == 200, (r.status_code, r.content)
    assert isinstance(r.parsed, EvaluateResponse), r.parsed
    assert len(r.parsed.results) == len(paper["candidates"])
    assert json.loads(r.content) == cli(binary, "evaluate", scenario_path), "evaluate differs from the CLI"
    print(f"evaluate: best {r.parsed.best.id} ({r.parsed.best.branch}) mag {r.parsed.best.mag:.4f}")

    r = pairs.sync_detailed(client=client, body=PlanarPairsRequest.from_dict({**paper, "top": 5}))
    assert r.status_code == 200, (r.status_code, r.content)
    assert isinstance(r.parsed, RankingResponse), r.parsed
    assert [row.rank for row in r.parsed.ranking] == [1, 2, 3, 4, 5]
    assert json.loads(r.content) == cli(binary, "pairs", scenario_path, "--top", "5"), "pairs differs from the CLI"
    best = r.parsed.ranking[0]
    print(f"pairs: {r.parsed.evaluated} configurations, best {best.ids} {best.branches} mag {best.mag:.4f}")

    bad = {**paper, "trajectory": {**paper["trajectory"], "samples": 1}}
    r = evaluate.sync_detailed(client=client, body=PlanarEvaluateRequest.from_dict(bad))
    assert r.status_code == 422, (r.status_code, r.content)
    assert r.headers["content-type"] == "application/problem+json"
    assert isinstance(r.parsed, Problem), r.parsed
    pointers = [e.pointer for e in r.parsed.errors]
    assert "/trajectory/samples" in pointers, pointers
    print(f"422: {r.parsed.title}: {pointers}")

    # A spatial scenario: the two UR5s, their URDFs inlined (HTTP never reads files).
    ur5_path = os.path.join(os.path.dirname(scenario_path), "ur5-pair.json")
    with open(ur5_path) as f:
        ur5 = json.load(f)
    for arm in ur5["manipulators"]:
        with open(os.path.join(os.path.dirname(ur5_path), arm.pop("urdf_file"))) as f:
            arm["urdf"] = f.read()
    r = evaluate.sync_detailed(client=client, body=SpatialEvaluateRequest.from_dict(ur5))
    assert r.status_code == 200, (r.status_code, r.content)
    assert isinstance(r.parsed, SpatialEvaluateResponse), r.parsed
    assert json.loads(r.content) == cli(binary, "evaluate", ur5_path), "spatial evaluate differs from the CLI"
    print(f"spatial evaluate: best {r.parsed.best.id} (solution {r.parsed.best.solution}) mag {r.parsed.best.mag:.4f}")
    # The best solution's time series, read by the generated client.
    ur5["series"] = [{"id": r.parsed.best.id, "solution": r.parsed.best.solution}]
    r = evaluate.sync_detailed(client=client, body=SpatialEvaluateRequest.from_dict(ur5))
    assert r.status_code == 200, (r.status_code, r.content)
    assert isinstance(r.parsed, SpatialEvaluateResponse), r.parsed
    series = r.parsed.series[0]
    samples = ur5["trajectory"]["samples"]
    assert series.feasible and len(series.t) == samples and len(series.tau[0]) == 6, series
    assert len(series.limits.velocity) == 6, series.limits
    print(f"spatial series: {len(series.t)} samples of {len(series.q[0])} joints, peak |tau| "
          f"{max(abs(x) for row in series.tau for x in row):.2f} N m")
    print("smoke: 5 passed, 0 failed")


if __name__ == "__main__":
    main(*sys.argv[1:4])
