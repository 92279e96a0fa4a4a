"""Client smoke test: a client generated from openapi/openapi.json by
openapi-python-client calls a running graspmap.

usage: python3 scripts/smoke.py BASE_URL SCENARIO GRASPMAP_BINARY

Evaluates the paper's example and ranks its pairs (each answer must equal the
command line's, value for value), then reads a 422 problem.
"""

import json
import subprocess
import sys

from graspmap_client import Client
from graspmap_client.api.grasps import evaluate, pairs
from graspmap_client.models import EvaluateRequest, EvaluateResponse, PairsRequest, Problem, RankingResponse


def cli(binary, *args):
    return json.loads(subprocess.run([binary, *args], check=True, capture_output=True).stdout)


def main(base_url, scenario_path, binary):
    client = Client(base_url=base_url, timeout=30.0)
    with open(scenario_path) as f:
        paper = json.load(f)

    r = evaluate.sync_detailed(client=client, body=EvaluateRequest.from_dict(paper))
    assert r.status_code == 200, (r.status_code, r.content)
    assert isinstance(r.parsed, EvaluateResponse), r.parsed
    assert len(r.parsed.results) == len(paper["candidates"])
    assert json.loads(r.content) == cli(binary, "evaluate", scenario_path), "evaluate differs from the CLI"
    print(f"evaluate: best {r.parsed.best.id} ({r.parsed.best.branch}) mag {r.parsed.best.mag:.4f}")

    r = pairs.sync_detailed(client=client, body=PairsRequest.from_dict({**paper, "top": 5}))
    assert r.status_code == 200, (r.status_code, r.content)
    assert isinstance(r.parsed, RankingResponse), r.parsed
    assert [row.rank for row in r.parsed.ranking] == [1, 2, 3, 4, 5]
    assert json.loads(r.content) == cli(binary, "pairs", scenario_path, "--top", "5"), "pairs differs from the CLI"
    best = r.parsed.ranking[0]
    print(f"pairs: {r.parsed.evaluated} configurations, best {best.ids} {best.branches} mag {best.mag:.4f}")

    bad = {**paper, "trajectory": {**paper["trajectory"], "samples": 1}}
    r = evaluate.sync_detailed(client=client, body=EvaluateRequest.from_dict(bad))
    assert r.status_code == 422, (r.status_code, r.content)
    assert r.headers["content-type"] == "application/problem+json"
    assert isinstance(r.parsed, Problem), r.parsed
    pointers = [e.pointer for e in r.parsed.errors]
    assert "/trajectory/samples" in pointers, pointers
    print(f"422: {r.parsed.title}: {pointers}")
    print("smoke: 3 passed, 0 failed")


if __name__ == "__main__":
    main(*sys.argv[1:4])
