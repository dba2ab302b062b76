#!/usr/bin/env python3
"""Summarises the metrics.json files under a results folder as a markdown page beside
issue #25's bars: scripts/eval-natural.sh's, or with --repetitive
scripts/eval-natural-repetitive.sh's. Usage: natural-summary.py [--repetitive] DIR"""
import json
import pathlib
import sys

PAPER_REP = {"left-right": 0.80, "front-behind": 0.88, "below-above": 0.91, "far-close": 0.86,
             "off-on": 0.76, "out-in": 0.56}
CHAINED_BAR = {"c-shape": 0.95, "off-on-off": 0.74, "jump-over": 0.95}
CHAINED = list(CHAINED_BAR)


def f(x):
    return "-" if x is None else f"{x:.2f}"


def row(name, m):
    ess8 = [m["essence"][b][-1] for b in CHAINED]
    rise = [max([0.0] + [v[i + 1] - v[i] for i in range(len(v) - 1)]) for v in (m["essence"][b] for b in CHAINED)]
    exact8 = [m["plan_exact"][b][-1] for b in CHAINED]
    rep = m["segmentation_alg1"]["repetitive"]
    above = sum(1 for g, p in PAPER_REP.items() if rep.get(g, 0) >= p)
    ch = m["segmentation_alg1"]["chained"]
    robot = m.get("robot_plans", {})
    return (f"| {name} | {' / '.join(f(x) for x in ess8)} | {' / '.join(f(x) for x in rise)} | "
            f"{' / '.join(f(x) for x in exact8)} | {above}/6 ({' '.join(f(rep.get(g)) for g in PAPER_REP)}) | "
            f"{' / '.join(f(ch.get(b)) for b in CHAINED)} | "
            f"{' / '.join(f(m['segmentation']['chained'].get(b)) for b in CHAINED)} | "
            f"{' / '.join(f(robot.get(t)) for t in ['on', 'facing', 'in'])} |")


def metrics_of(root):
    """(set name, metrics) of every set under root, by name."""
    sets = sorted(p.parent for p in root.glob("*/metrics.json"))
    return [(s.name, json.loads((s / "metrics.json").read_text())) for s in sets]


def repetitive_row(name, m):
    alg1 = m["segmentation_alg1"]["repetitive"]
    rule = m["segmentation"]["repetitive"]
    above = sum(1 for g, p in PAPER_REP.items() if alg1.get(g, 0) >= p)
    exact = m["repetitive_plan_exact"]
    ess = m["repetitive_essence"]
    return (f"| {name} | {above}/6 ({' '.join(f(alg1.get(g)) for g in PAPER_REP)}) | "
            f"{' '.join(f(rule.get(g)) for g in PAPER_REP)} | "
            f"{' '.join(f(exact[g][-1] if g in exact else None) for g in PAPER_REP)} | "
            f"{' '.join(f(ess[g][-1] if g in ess else None) for g in PAPER_REP)} |")


def repetitive_page(root):
    print("# The committed BlocksWorld model on natural and scripted repetitive sets\n")
    print("Made by `scripts/eval-natural-repetitive.sh` with `results/models/blocksworld-full.xnr`, "
          "camera noise 1. Natural: `hil-sim demos repetitive` (the default style, "
          "`hil-sim/world/src/demonstration/natural_repetitive.rs`); scripted: `--style scripted`, the sets every "
          "earlier repetitive figure came from. Nothing was chosen on these sets. Columns per group "
          "(left-right, front-behind, below-above, far-close, off-on, out-in): `segmentation_alg1` "
          "(groups at or above the paper's Table 2: 0.80 0.88 0.91 0.86 0.76 0.56), the project's "
          "rule (`segmentation`), `repetitive_plan_exact` after all 5 demos (the plan of each "
          "demo, filtered by the essence of the 5, equal to Y), `repetitive_essence` (eq. 3) after 5. "
          "`oracle-` rows: the same rules on perfect perception (`trainer eval-oracle`), what the "
          "sets allow at best.\n")
    print("| set | Alg. 1 | rule | plan_exact@5 | essence@5 |\n|---|---|---|---|---|")
    for name, m in metrics_of(root):
        print(repetitive_row(name, m))


def main():
    if sys.argv[1] == "--repetitive":
        return repetitive_page(pathlib.Path(sys.argv[2]))
    root = pathlib.Path(sys.argv[1])
    sets = metrics_of(root)
    print("# The committed models on demonstrations nobody shaped\n")
    print("Made by `scripts/eval-natural.sh`. Models: `shipped` and `clean` are the committed "
          "BlocksWorld model `results/models/blocksworld-full.xnr` (as before #25, trained on clean "
          "images); the robot figures of every page come from a robot model retrained on noise-1 robot "
          "demos (`results/natural/models/robot-full-noise1.xnr`, not shipped); `noise-trained` is a "
          "BlocksWorld model trained on noise-1 images (not shipped). Every set here is of a seed nobody looked at while "
          "choosing a rule, weight or threshold. Columns, per chained behaviour c-shape / "
          "off-on-off / jump-over: `essence` (eq. 3) after 8 demos; its largest rise from n to "
          "n + 1; `plan_exact` after 8; repetitive `segmentation_alg1` (groups at or above the "
          "paper's Table 2, then left-right, front-behind, below-above, far-close, off-on, out-in; "
          "paper 0.80 0.88 0.91 0.86 0.76 0.56); chained `segmentation_alg1` (bar 0.95 / 0.74 / "
          "0.95); chained `segmentation` (the project's rule); `robot_plans` on / facing / in.\n")
    print("Bars of #25: essence@8 <= 0.10 and no rise above 0.05; plan_exact@8 >= 0.8; "
          "Alg. 1 >= Table 2 on 5 of 6 groups and >= 0.95 / 0.74 / 0.95 chained.\n")
    print("| set | essence@8 | largest rise | plan_exact@8 | Alg. 1 repetitive | Alg. 1 chained | "
          "rule chained | robot plans |")
    print("|---|---|---|---|---|---|---|---|")
    for name, m in sets:
        print(row(name, m))
    print()
    for name, m in sets:
        steps = m.get("essence_steps", {})
        print(f"- {name}: essence after all 8 (explained | truth): " + "; ".join(
            f"{b} [{', '.join(v[0])}] | [{', '.join(v[1])}]" for b, v in steps.items()))


main()
