#!/usr/bin/env bash
# Compares two graspmap binaries' answers, byte for byte, on examples/ and on
# scenarios generated from the paper's set-up (every mode, generated
# candidates, three cooperating arms, time series, the Pareto front, the map).
# For changes that must not change any answer (a refactoring):
#   scripts/same-answers.sh OLD_BINARY NEW_BINARY
# Exit 0 when every answer is the same; otherwise prints the first differences.
set -euo pipefail
cd "$(dirname "$0")/.."
old="$1" new="$2"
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
compare() {  # name, then the command's arguments after the binary
  local name="$1"; shift
  "$old" "$@" > "$work/$name.old" 2>&1 || true
  "$new" "$@" > "$work/$name.new" 2>&1 || true
  if ! cmp -s "$work/$name.old" "$work/$name.new"; then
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
  cmp -s "$work/old-$term.svg" "$work/new-$term.svg" || { echo "DIFFERENT: map --term $term"; status=1; }
done
"$old" map "$work/paper.json" -o "$work/old-pairs.svg" --pairs > /dev/null 2>&1 || true
"$new" map "$work/paper.json" -o "$work/new-pairs.svg" --pairs > /dev/null 2>&1 || true
cmp -s "$work/old-pairs.svg" "$work/new-pairs.svg" || { echo "DIFFERENT: map --pairs"; status=1; }
[ "$status" = 0 ] && echo "same answers: $(ls "$work"/*.old | wc -l) command-line answers and 5 maps"
exit "$status"
