#!/usr/bin/env bash
# The spatial engine's test data regenerate from their sources: the fixture
# arms from example-robot-data's URDFs (exactly, after rustfmt) and the
# reference numbers from Pinocchio (to 1e-12 relative, number by number):
# kinematics and dynamics at fixed states, and a UR5's track along a task.
# Needs the PyPI packages `example-robot-data` and `pin` (pinned below).
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m pip install --quiet --disable-pip-version-check "example-robot-data==6.0.0" "pin==4.1.0"
robots="$(python3 - <<'PY'
import os, site
for d in site.getsitepackages():
    p = os.path.join(d, "cmeel.prefix", "share", "example-robot-data", "robots")
    if os.path.isdir(p):
        print(p)
        break
PY
)"
[ -n "$robots" ] || { echo "example-robot-data's robots/ not found" >&2; exit 1; }
dir="crates/graspmap-engine/src/spatial"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
python3 scripts/urdf_fixture.py "$robots" > "$tmp/fixtures_data.rs"
rustfmt --edition 2021 "$tmp/fixtures_data.rs"
diff -u "$dir/fixtures_data.rs" "$tmp/fixtures_data.rs" \
  || { echo "$dir/fixtures_data.rs differs from the URDFs: rerun scripts/urdf_fixture.py" >&2; exit 1; }
# Pinocchio's numbers: the kinematics and dynamics at fixed states, and a track.
agree() {  # committed file, regenerated file
  python3 - "$1" "$2" <<'PY'
import re, sys
num = re.compile(r"-?\d+\.\d+(?:e-?\d+)?")
a, b = (num.findall(open(p).read()) for p in sys.argv[1:])
if len(a) != len(b):
    sys.exit(f"{sys.argv[1]}: {len(a)} numbers committed, {len(b)} regenerated")
bad = [(x, y) for x, y in zip(a, b) if abs(float(x) - float(y)) > 1e-12 * max(1.0, abs(float(y)))]
if bad:
    sys.exit(f"{sys.argv[1]}: {len(bad)} numbers differ from Pinocchio's, e.g. {bad[:3]}")
print(f"{sys.argv[1]}: {len(a)} reference numbers agree with Pinocchio's")
PY
}
python3 scripts/pinocchio_reference.py "$robots" > "$tmp/pinocchio_data.rs"
agree "$dir/pinocchio_data.rs" "$tmp/pinocchio_data.rs"
python3 scripts/pinocchio_tracking.py "$robots" > "$tmp/pinocchio_tracking_data.rs"
agree "$dir/pinocchio_tracking_data.rs" "$tmp/pinocchio_tracking_data.rs"
echo "spatial test data regenerate from their sources"
