#!/usr/bin/env python3
"""Types a URDF arm's chain constants into Rust test fixtures for the engine.

    python3 scripts/urdf_fixture.py ROBOTS_DIR > crates/graspmap-engine/src/spatial/fixtures_data.rs

ROBOTS_DIR is `cmeel.prefix/share/example-robot-data/robots` of the PyPI
package `example-robot-data` (BSD-3-Clause). Only the standard library is
used: the XML is read with xml.etree and the off-chain bodies' transforms
are composed here with plain trigonometry, independently of the engine.
"""
import math
import sys
import xml.etree.ElementTree as ET

ROBOTS = [
    # (function, file, licence of the file, base_link, tip_link, locked joints)
    ("ur5", "ur_description/urdf/ur5_robot.urdf", "BSD (ros-industrial universal_robot)", "base_link", "tool0", {}),
    ("panda", "panda_description/urdf/panda.urdf", "Apache-2.0 (franka_ros)", "panda_link0", "panda_link8", {"panda_joint7": 0.785}),
    ("xarm7", "xarm_description/urdf/xarm7.urdf", "BSD-3-Clause (xarm_ros2)", "link_base", "link_eef", {"joint7": 0.0}),
    ("z1", "z1_description/urdf/z1.urdf", "MPL-2.0 (unitree_ros)", "link00", "gripperStator", {}),
    ("kinova", "kinova_description/robots/kinova.urdf", "BSD (kinova-ros)", "j2s6s200_link_base", "j2s6s200_end_effector", {}),
]


def floats(text, default):
    return [float(v) for v in text.split()] if text is not None else default


def rpy_matrix(r, p, y):
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    # Rz(y) Ry(p) Rx(r)
    return [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]


def axis_angle(a, q):
    n = math.sqrt(sum(v * v for v in a))
    x, y, z = (v / n for v in a)
    c, s, t = math.cos(q), math.sin(q), 1 - math.cos(q)
    return [
        [t * x * x + c, t * x * y - s * z, t * x * z + s * y],
        [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
        [t * x * z - s * y, t * y * z + s * x, t * z * z + c],
    ]


def mul(a, b):
    (ra, pa), (rb, pb) = a, b
    r = [[sum(ra[i][k] * rb[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
    p = [pa[i] + sum(ra[i][k] * pb[k] for k in range(3)) for i in range(3)]
    return r, p


IDENTITY = ([[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]], [0.0, 0.0, 0.0])


def origin(el):
    o = el.find("origin")
    xyz = floats(o.get("xyz") if o is not None else None, [0.0, 0.0, 0.0])
    rpy = floats(o.get("rpy") if o is not None else None, [0.0, 0.0, 0.0])
    return xyz, rpy


def lit(v):
    return repr(float(v))


def vec(v):
    return "[" + ", ".join(lit(x) for x in v) + "]"


def body(link):
    inertial = link.find("inertial")
    if inertial is None:
        return "Inertia::zero()"
    xyz, rpy = origin(inertial)
    mass = float(inertial.find("mass").get("value"))
    i = inertial.find("inertia")
    six = [float(i.get(k, "0")) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")]
    return f"body({lit(mass)}, {vec(xyz)}, {vec(rpy)}, {vec(six)})"


def fixture(name, robots, file, licence, base, tip, locked):
    root = ET.parse(robots + file).getroot()
    links = {l.get("name"): l for l in root.findall("link")}
    joints = root.findall("joint")
    by_child = {j.find("child").get("link"): j for j in joints}
    by_name = {j.get("name"): j for j in joints}
    chain = []
    link = tip
    while link != base:
        j = by_child[link]
        chain.append(j)
        link = j.find("parent").get("link")
    chain.reverse()
    chain_links = [base] + [j.find("child").get("link") for j in chain]

    def held(j):
        if j.get("name") in locked:
            return locked[j.get("name")]
        m = j.find("mimic")
        if m is not None:
            return held(by_name[m.get("joint")]) * float(m.get("multiplier", "1")) + float(m.get("offset", "0"))
        return 0.0

    def motion(j, q):
        a = floats(j.find("axis").get("xyz") if j.find("axis") is not None else None, [1.0, 0.0, 0.0])
        if j.get("type") in ("revolute", "continuous"):
            return axis_angle(a, q), [0.0, 0.0, 0.0]
        if j.get("type") == "prismatic":
            n = math.sqrt(sum(v * v for v in a))
            return IDENTITY[0], [v / n * q for v in a]
        return IDENTITY

    out = [f"/// `robots/{file}` of example-robot-data 6.0.0 (licence of the file: {licence}),",
           f"/// from `{base}` to `{tip}`" + (f", with {', '.join(f'`{k}` locked at {v}' for k, v in locked.items())}." if locked else "."),
           f"pub fn {name}() -> ChainSpec {{",
           "    ChainSpec {",
           "        world_from_base: Isometry3::identity(),",
           "        joints: vec!["]
    for j in chain:
        xyz, rpy = origin(j)
        a = floats(j.find("axis").get("xyz") if j.find("axis") is not None else None, [1.0, 0.0, 0.0])
        lim = j.find("limit")
        get = lambda k: float(lim.get(k, "0")) if lim is not None else 0.0
        opt = lambda k: f"Some({lit(get(k))})" if lim is not None and lim.get(k) is not None and get(k) > 0 else "None"
        kind = {"revolute": "Revolute", "continuous": "Continuous", "prismatic": "Prismatic", "fixed": "Fixed"}[j.get("type")]
        lock = f"Some({lit(locked[j.get('name')])})" if j.get("name") in locked else "None"
        out.append(f"            // {j.get('name')}")
        out.append(f"            joint(JointKind::{kind}, {vec(xyz)}, {vec(rpy)}, {vec(a)}, [{lit(get('lower'))}, {lit(get('upper'))}], {opt('velocity')}, {opt('effort')}, {lock}),")
    out.append("        ],")
    out.append("        links: vec![")
    for l in chain_links:
        out.append(f"            // {l}")
        out.append(f"            {body(links[l])},")
    out.append("        ],")
    out.append("        attached: vec![")
    # Every other link below base_link rides on its nearest chain ancestor.
    for lname, l in links.items():
        if lname in chain_links:
            continue
        pose = IDENTITY
        cur = lname
        while cur not in chain_links and cur in by_child:
            j = by_child[cur]
            xyz, rpy = origin(j)
            pose = mul(mul((rpy_matrix(*rpy), xyz), motion(j, held(j))), pose)
            cur = j.find("parent").get("link")
        if cur not in chain_links or chain_links.index(cur) == 0 and cur != base:
            continue
        # Links above base_link (e.g. `world`) do not descend from it.
        below = cur != base or lname in descendants(base, joints)
        if not below or l.find("inertial") is None:
            continue
        r, p = pose
        out.append(f"            // {lname} on {cur}")
        out.append(f"            attached({chain_links.index(cur)}, {vec(p)}, [{', '.join(vec(row) for row in r)}], {body(l)}),")
    out.append("        ],")
    out.append("        tip_from_tool: Isometry3::identity(),")
    out.append("    }")
    out.append("}")
    return "\n".join(out)


def descendants(base, joints):
    out, stack = set(), [base]
    while stack:
        p = stack.pop()
        for j in joints:
            if j.find("parent").get("link") == p:
                c = j.find("child").get("link")
                out.add(c)
                stack.append(c)
    return out


if __name__ == "__main__":
    robots = sys.argv[1].rstrip("/") + "/"
    print("// Generated by scripts/urdf_fixture.py from example-robot-data's URDFs; do not edit.")
    print("// The URDFs print rounded values of pi; they are data, kept as printed.")
    print('#![expect(clippy::approx_constant, reason = "rounded values of pi, as printed")]')
    print("use super::fixtures::{attached, body, joint};")
    print("use crate::spatial::chain::{ChainSpec, JointKind};")
    print("use crate::spatial::inertia::Inertia;")
    print("use nalgebra::Isometry3;")
    for r in ROBOTS:
        print()
        print(fixture(r[0], robots, *r[1:]))
