"""The sweeps that the job tests (scripts/crash.py, scripts/replicas.py) run:
large enough to take several seconds and many chunks, small enough for CI."""

import json
import os

EXAMPLES = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "examples")


def planar():
    """Three arms (the paper's two and a third) on a 20 × 10 grid, T = 21."""
    s = json.load(open(os.path.join(EXAMPLES, "paper.json")))
    s["trajectory"]["samples"] = 21
    s["candidates"] = [
        {"point": [-0.43 + (n % 20) * 0.024, -0.17 + (n // 20) * 0.018]} for n in range(200)
    ]
    c = json.loads(json.dumps(s["manipulators"][0]))
    c.update(name="C", base=[0.3, -0.2], grasp_angle=1.5707963267948966)
    s["manipulators"].append(c)
    return s


def spatial():
    """The two UR5s of examples/ur5-pair.json, their URDFs inlined (HTTP never
    reads files), on a finer grid of the box's faces."""
    s = json.load(open(os.path.join(EXAMPLES, "ur5-pair.json")))
    for arm in s["manipulators"]:
        arm["urdf"] = open(os.path.join(EXAMPLES, arm.pop("urdf_file"))).read()
    s["candidates"]["box_faces"]["spacing"] = 0.03
    return s


def job_body(spatial_form):
    """The cooperative job's body, top 50, as bytes."""
    scenario = spatial() if spatial_form else planar()
    return json.dumps({"kind": "cooperate", "scenario": scenario, "top": 50}).encode()
