#!/usr/bin/env python3
"""Summarises scripts/eval-natural-repetitive.sh's metrics.json files as a markdown page:
per seed and style, the repetitive figures beside the paper's Table 2.
Usage: repetitive-summary.py DIR"""
import json
import pathlib
import sys

PAPER_REP = {"left-right": 0.80, "front-behind": 0.88, "below-above": 0.91, "far-close": 0.86,
             "off-on": 0.76, "out-in": 0.56}


def f(x):
    return "-" if x is None else f"{x:.2f}"


def row(name, m):
    alg1 = m["segmentation_alg1"]["repetitive"]
    rule = m["segmentation"]["repetitive"]
    above = sum(1 for g, p in PAPER_REP.items() if alg1.get(g, 0) >= p)
    exact = m["repetitive_plan_exact"]
    ess = m["repetitive_essence"]
    return (f"| {name} | {above}/6 ({' '.join(f(alg1.get(g)) for g in PAPER_REP)}) | "
            f"{' '.join(f(rule.get(g)) for g in PAPER_REP)} | "
            f"{' '.join(f(exact[g][-1] if g in exact else None) for g in PAPER_REP)} | "
            f"{' '.join(f(ess[g][-1] if g in ess else None) for g in PAPER_REP)} |")


def main():
    root = pathlib.Path(sys.argv[1])
    sets = sorted(p.parent for p in root.glob("*/metrics.json"))
    print("# The committed BlocksWorld model on natural and scripted repetitive sets\n")
    print("Made by `scripts/eval-natural-repetitive.sh` with `results/models/blocksworld-full.xnr`, "
          "camera noise 1. Natural: `hil-sim demos repetitive` (the default style, "
          "`hil-sim/src/natural_repetitive.rs`); scripted: `--style scripted`, the sets every "
          "earlier repetitive figure came from. Nothing was chosen on these sets. Columns per group "
          "(left-right, front-behind, below-above, far-close, off-on, out-in): `segmentation_alg1` "
          "(groups at or above the paper's Table 2: 0.80 0.88 0.91 0.86 0.76 0.56), the project's "
          "rule (`segmentation`), `repetitive_plan_exact` after all 5 demos (the plan of each "
          "demo, filtered by the essence of the 5, equal to Y), `repetitive_essence` (eq. 3) after 5. "
          "`oracle-` rows: the same rules on perfect perception (`trainer eval-oracle`), what the "
          "sets allow at best.\n")
    print("| set | Alg. 1 | rule | plan_exact@5 | essence@5 |\n|---|---|---|---|---|")
    for s in sets:
        print(row(s.name, json.loads((s / "metrics.json").read_text())))


if __name__ == "__main__":
    main()
