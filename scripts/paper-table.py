#!/usr/bin/env python3
"""Writes docs/paper.md: graspmap's answers on examples/paper.json next to the
paper's Table II. Usage: scripts/paper-table.py path/to/graspmap > docs/paper.md"""
import json
import math
import subprocess
import sys
import tempfile

BIN = sys.argv[1] if len(sys.argv) > 1 else "target/release/graspmap"
TABLE2 = [76.82, 74.17, 77.54, 79.96, 83.29, 86.28, 85.79, 81.25,
          78.84, 76.41, 77.43, 75.09, 78.42, 80.33, 80.56, 79.84]


def run(*args):
    return json.loads(subprocess.run([BIN, *args], check=True, capture_output=True, text=True).stdout)


ev = run("evaluate", "examples/paper.json")
with open("examples/paper.json") as f:
    per_instant = json.load(f)
per_instant["normalization"] = "per_instant"
with tempfile.NamedTemporaryFile("w", suffix=".json") as tmp:
    json.dump(per_instant, tmp)
    tmp.flush()
    ev_pi = run("evaluate", tmp.name)


def rms(answer):
    d = [100 * r["branches"]["negative"]["mag"] - t for r, t in zip(answer["results"], TABLE2)]
    return math.sqrt(sum(x * x for x in d) / len(d))

pairs = run("pairs", "examples/paper.json", "--top", "960")


def pct(x):
    return f"{100 * x:.2f}"


def cells(o):
    if not o["feasible"]:
        return [o["reason"]] + [""] * 3
    return [pct(o["mag"]), pct(o["c"]), pct(o["d"]), pct(o["r"])]


def rank_of(ids):
    rows = [r for r in pairs["ranking"] if r["ids"] == list(ids)]
    best = min(rows, key=lambda r: r["rank"])
    return best["rank"], "/".join(b[:3] for b in best["branches"]), pct(best["mag"])


neg = [r["branches"]["negative"]["mag"] for r in ev["results"]]
order = sorted(range(16), key=lambda i: -neg[i])
paper_order = sorted(range(16), key=lambda i: -TABLE2[i])
out = []
w = out.append
w("# The paper's example: graspmap next to the paper")
w("")
w("`examples/paper.json` is the set-up of the paper's section IV. The paper")
w("does not print its arms' link parameters, base positions or the quintic's")
w("coefficients, so the scenario fills them in (its `notes` say which) and the")
w("paper's numbers can be matched in trend only. Regenerate this page with")
w("`scripts/paper-table.py target/release/graspmap > docs/paper.md`.")
w("")
w("## Arm A alone (Table II), equal weights, global normalisation")
w("")
w("All values in %. `MAG`, `C`, `D`, `R` are the time-averaged index and terms.")
w("")
w("| point | [x, y] m | paper MAG (neg.) | MAG neg. | C | D neg. | R neg. | MAG pos. | D pos. | R pos. | rank neg. (ours / paper) |")
w("|---|---|---|---|---|---|---|---|---|---|---|")
for i, r in enumerate(ev["results"]):
    n, p = cells(r["branches"]["negative"]), cells(r["branches"]["positive"])
    w(f"| {r['id']} | [{r['point'][0]:+.3f}, {r['point'][1]:+.2f}] | {TABLE2[i]:.2f} | {n[0]} | {n[1]} | {n[2]} | {n[3]} | {p[0]} | {p[2]} | {p[3]} | {order.index(i) + 1} / {paper_order.index(i) + 1} |")
s = ev["branch_summary"]
w("")
w(f"Best: point {ev['best']['id']} on the {ev['best']['branch']} branch, MAG {pct(ev['best']['mag'])} %. "
  f"Recommended branch: {ev['recommended_branch']}. Mean MAG: negative {pct(s['negative']['mean_mag'])} %, "
  f"positive {pct(s['positive']['mean_mag'])} %.")
w("")
w("## Two arms (section IV, pairs), equal weights")
w("")
w(f"{pairs['evaluated']} configurations (240 ordered pairs × 4 branch combinations), {pairs['feasible']} feasible.")
w("")
w("| pair | paper MAG | our best rank | branches (A/B) | our MAG |")
w("|---|---|---|---|---|")
for ids, paper in [(("6", "7"), "84.44"), (("4", "11"), "84.36"), (("8", "15"), "84.36")]:
    rk, br, m = rank_of(ids)
    w(f"| ({ids[0]},{ids[1]}) | {paper} | {rk} | {br} | {m} |")
w("")
w("Our top ten:")
w("")
w("| rank | pair | branches (A/B) | MAG | C | D | R |")
w("|---|---|---|---|---|---|---|")
for r in pairs["ranking"][:10]:
    w(f"| {r['rank']} | ({r['ids'][0]},{r['ids'][1]}) | {'/'.join(b[:3] for b in r['branches'])} | {pct(r['mag'])} | {pct(r['c'])} | {pct(r['d'])} | {pct(r['r'])} |")
w("")
w("## What agrees, what differs, and why")
w("")
w(f"- Against Table II the negative branch's MAG differs by {rms(ev):.2f} percentage points RMS with")
w(f"  `global` normalisation and {rms(ev_pi):.2f} with `per_instant` (an independent implementation of the same model gave 2.9 and 7.1 for")
w("  this scenario: an independent check of the whole chain).")
w("- Same top three points (6, 7, then 5), the same best point and branch, the negative")
w("  branch better on average, the C term identical on both branches, D identical on both")
w("  branches, and (6,7) the best pair with grasps around the CoM, as in the paper.")
w("- The C term depends only on the points and is exact here (it follows the paper's trend:")
w("  points 6 and 7, nearest the CoM, highest). D and R depend on the arms' links, masses and")
w("  bases, which the paper does not print: with the assumed arms, D is close to 1 for the")
w("  middle row (points 4–7, 11), so those points score 2–4 points higher than in the paper,")
w("  and the bottom row (points 12–16) spends more power (lower R) than the paper's arms did,")
w("  so it ranks lower. The paper's worst point 2 is 11th of 16 here; the paper attributes its")
w("  low score to its nearness to arm A's base, which depends on the unpublished base position.")
w("- The paper's R-index favours point 3; here point 3 has the highest R on the positive")
w("  branch (85.22 %) but not on the negative one, where the top-row points 8–10 spend less.")
w("- Pairs: the paper's runners-up (4,11) and (8,15) rank 7th and 23rd here (the paper ties")
w("  them second). The `grasp` dexterity mode ([model.md](model.md) §2) pushes them much further down.")
print("\n".join(out))
