#!/usr/bin/env bash
# Installs the PyPI package example-robot-data (pinned) and prints its
# robots/ directory, for GRASPMAP_EXAMPLE_ROBOT_DATA (tests/service/urdf.rs) and
# scripts/urdf_examples.py:
#   export GRASPMAP_EXAMPLE_ROBOT_DATA="$(scripts/example-robot-data.sh)"
set -euo pipefail
python3 -m pip install --quiet --disable-pip-version-check "example-robot-data==6.0.0" >&2
python3 - <<'PY'
import os, site, sys
for d in site.getsitepackages():
    p = os.path.join(d, "cmeel.prefix", "share", "example-robot-data", "robots")
    if os.path.isdir(p):
        print(p)
        break
else:
    sys.exit("example-robot-data's robots/ not found")
PY
