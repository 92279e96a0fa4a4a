#!/usr/bin/env bash
# Compares two graspmap binaries' answers, byte for byte, on examples/ and on
# scenarios generated from the paper's set-up (every mode, generated
# candidates, three cooperating arms, time series, the Pareto front, the map).
# For changes that must not change any answer (a refactoring):
#   scripts/same-answers.sh OLD_BINARY NEW_BINARY [RELATIVE]
# With RELATIVE (e.g. 1e-12, for a change that rounds differently), a JSON
# answer that differs byte for byte still passes when it has the same shape,
# the same strings, booleans and integers, and every other number within
# RELATIVE of the old one (relative to the larger magnitude); the line
# "within RELATIVE: ..." names the answers that passed so and the largest
# relative difference seen. The maps (SVG) likewise: the same text between
# their numbers, the numbers within RELATIVE.
# Exit 0 when every answer is the same; otherwise prints the first differences.
set -euo pipefail
cd "$(dirname "$0")/.."
old="$1" new="$2" relative="${3:-}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

python3 - "$work" <<'PY'
import copy, json, sys
out = sys.argv[1]
paper = json.load(open("examples/paper.json"))
def save(name, s):
    json.dump(s, open(f"{out}/{name}.json", "w"))
save("paper", paper)
for norm in ["global", "per_instant"]:
    for dex in ["contact", "grasp"]:
        for power in ["net", "absolute"]:
            s = copy.deepcopy(paper)
            s.update(normalization=norm, dexterity=dex, power=power)
            save(f"mode-{norm}-{dex}-{power}", s)
s = copy.deepcopy(paper); s["candidates"] = {"grid": {"spacing": 0.05}}; save("grid", s)
s = copy.deepcopy(paper); s["candidates"] = {"along_outline": {"spacing": 0.04}}; save("outline", s)
s = copy.deepcopy(paper); s["branches"] = ["negative"]; s["weights"] = {"c": 0.5, "d": 0.25, "r": 0.25}; save("one-branch", s)
s = copy.deepcopy(paper)
third = copy.deepcopy(s["manipulators"][0]); third["name"] = "C"; third["base"] = [0.2, -0.4]
s["manipulators"].append(third); s["candidates"] = s["candidates"][:8]; save("three-arms", s)
s = copy.deepcopy(paper); s["pareto"] = True; s["series"] = [{"id": "6", "branch": "negative"}]; save("extras", s)
PY

status=0
near() {  # old file, new file, name: within $relative (JSON, or text with numbers)?
  [ -n "$relative" ] || return 1
  python3 - "$1" "$2" "$relative" "$3" >> "$work/within" <<'PY'
import json, re, sys
a_text, b_text = open(sys.argv[1]).read(), open(sys.argv[2]).read()
tol, name = float(sys.argv[3]), sys.argv[4]
worst = 0.0
def close(a, b):
    global worst
    if a == b:
        return True
    scale = max(abs(a), abs(b))
    d = abs(a - b) / scale if scale else 0.0
    worst = max(worst, d)
    return d <= tol
def same(a, b):
    if isinstance(a, float) or isinstance(b, float):
        numbers = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in (a, b))
        return numbers and close(a, b)
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return isinstance(b, list) and len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    return type(a) is type(b) and a == b
try:
    ok = same(json.loads(a_text), json.loads(b_text))
except ValueError:
    # Not JSON (an SVG map): the same text between the numbers.
    number = r"(-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?)"
    a, b = re.split(number, a_text), re.split(number, b_text)
    ok = len(a) == len(b) and all(
        x == y if i % 2 == 0 else close(float(x), float(y)) for i, (x, y) in enumerate(zip(a, b))
    )
print(f"{name} {worst:.2e}")
sys.exit(0 if ok else 1)
PY
}
compare() {  # name, then the command's arguments after the binary
  local name="$1"; shift
  "$old" "$@" > "$work/$name.old" 2>&1 || true
  "$new" "$@" > "$work/$name.new" 2>&1 || true
  if ! cmp -s "$work/$name.old" "$work/$name.new"; then
    if near "$work/$name.old" "$work/$name.new" "$name"
    then
      return
    fi
    echo "DIFFERENT: $name ($*)"; diff <(head -c 4000 "$work/$name.old") <(head -c 4000 "$work/$name.new") | head -20
    status=1
  fi
}
for f in "$work"/*.json; do
  n="$(basename "$f" .json)"
  compare "$n-evaluate" evaluate "$f"
  compare "$n-pairs" pairs "$f" --top 50
done
compare "three-arms-cooperate" pairs "$work/three-arms.json" --arms A,B,C --top 50
for term in mag c d r; do
  "$old" map "$work/paper.json" -o "$work/old-$term.svg" --term "$term" > /dev/null 2>&1 || true
  "$new" map "$work/paper.json" -o "$work/new-$term.svg" --term "$term" > /dev/null 2>&1 || true
  cmp -s "$work/old-$term.svg" "$work/new-$term.svg" || near "$work/old-$term.svg" "$work/new-$term.svg" "map-$term" || { echo "DIFFERENT: map --term $term"; status=1; }
done
"$old" map "$work/paper.json" -o "$work/old-pairs.svg" --pairs > /dev/null 2>&1 || true
"$new" map "$work/paper.json" -o "$work/new-pairs.svg" --pairs > /dev/null 2>&1 || true
cmp -s "$work/old-pairs.svg" "$work/new-pairs.svg" || near "$work/old-pairs.svg" "$work/new-pairs.svg" map-pairs || { echo "DIFFERENT: map --pairs"; status=1; }
if [ -s "$work/within" ]; then
  echo "within $relative: $(wc -l < "$work/within") answers, largest relative difference $(sort -k2 -g "$work/within" | tail -1 | cut -d' ' -f2)"
fi
[ "$status" = 0 ] && echo "same answers: $(ls "$work"/*.old | wc -l) command-line answers and 5 maps"
exit "$status"
