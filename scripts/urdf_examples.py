#!/usr/bin/env python3
"""Writes examples/urdf/*.urdf from example-robot-data's URDFs.

    python3 scripts/urdf_examples.py ROBOTS_DIR OUT_DIR

ROBOTS_DIR is `cmeel.prefix/share/example-robot-data/robots` of the PyPI
package `example-robot-data` (BSD-3-Clause). Each file is copied with its
`<visual>` and `<collision>` elements (the meshes graspmap never loads)
removed and a comment naming its source and licence after the XML
declaration; every other line is kept exactly, so the numbers are as
printed upstream. Only the standard library is used.
"""
import os
import re
import sys

VERSION = "6.0.0"
ROBOTS = [
    # (output, file under ROBOTS_DIR, the licence its package's README.md states, upstream)
    ("ur5.urdf", "ur_description/urdf/ur5_robot.urdf", "BSD",
     "https://github.com/ros-industrial/universal_robot/tree/kinetic-devel/ur_description"),
    ("panda.urdf", "panda_description/urdf/panda.urdf", "Apache-2.0 (panda_description/LICENSE)",
     "https://github.com/frankaemika/franka_ros/tree/noetic-devel/franka_description"),
    ("xarm7.urdf", "xarm_description/urdf/xarm7.urdf", "BSD-3-Clause",
     "https://github.com/xArm-Developer/xarm_ros2"),
    ("z1.urdf", "z1_description/urdf/z1.urdf", "MPL-2.0",
     "https://github.com/unitreerobotics/unitree_ros/tree/master/robots/z1_description"),
    ("kinova.urdf", "kinova_description/robots/kinova.urdf", "BSD",
     "https://github.com/Kinovarobotics/kinova-ros/tree/melodic-devel/kinova_description"),
]

# A whole <visual>…</visual> or <collision>…</collision> element with the
# white space before it and the line break after it.
MESHES = re.compile(r"[ \t]*<(visual|collision)\b.*?</\1>[ \t]*\n?", re.S)


def header(source, licence, upstream):
    return (
        "<!-- graspmap example arm: "
        f"robots/{source} of the PyPI package example-robot-data {VERSION} (BSD-3-Clause),\n"
        f"     upstream {upstream}\n"
        f"     licence of this file: {licence}, as example-robot-data states it.\n"
        "     Modified by graspmap's scripts/urdf_examples.py: the <visual> and <collision>\n"
        "     elements (meshes, which graspmap never loads) are removed; every other line is\n"
        "     the original's. -->\n"
    )


def main():
    robots, out = sys.argv[1], sys.argv[2]
    for name, source, licence, upstream in ROBOTS:
        with open(os.path.join(robots, source), encoding="utf-8") as f:
            text = f.read()
        stripped = MESHES.sub("", text)
        note = header(source, licence, upstream)
        if stripped.startswith("<?xml"):
            end = stripped.index("?>") + 2
            end = stripped.index("\n", end) + 1
            stripped = stripped[:end] + note + stripped[end:]
        else:
            stripped = note + stripped
        with open(os.path.join(out, name), "w", encoding="utf-8") as f:
            f.write(stripped)


if __name__ == "__main__":
    main()
