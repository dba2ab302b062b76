#!/usr/bin/env bash
# The robot's own segmenter (#26, part) against the simulator's truth, beside the
# masks an external segmenter sends: robot demo sets of seeds 301-303 (thresholds were
# chosen looking at seed 0 only) at camera noise 1 and 3, and the
# BlocksWorld chained and repetitive sets of seed 301 as a second figure. On robot sets
# the shipped robot model's object heads name what was found (attributes, grounding).
# Writes results/segmenter/*.json and prints a table.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p hil-sim
HIL=target/release/hil-sim
OUT=results/segmenter
mkdir -p $OUT
# 401-403: the seeds no choice looked at (the robot model's epochs were chosen on 301-303);
# 511-513: never looked at before the fragment colour tolerance, the probabilistic
# grounding and the tracker's pieces (2026-12-24, chosen looking at 301 and trials of 102, 103, 112).
for s in 301 302 303 401 402 403 511 512 513; do $HIL detect robot --seed $s --out $OUT/robot-seed$s.json > /dev/null; done
for s in 301 302 303; do $HIL detect robot --seed $s --noise 3 --out $OUT/robot-seed$s-noise3.json > /dev/null; done
for k in chained repetitive; do $HIL detect $k --seed 301 --out $OUT/$k-seed301.json > /dev/null; done
python3 - "$OUT" <<'PY'
import json, os, sys
d = sys.argv[1]
reports = [(f, json.load(open(os.path.join(d, f)))) for f in sorted(os.listdir(d)) if f.endswith(".json")]
print("| set | frames | segmenter mean IoU | recall | precision | id switches / 100 frames | faulted frames | truth cut by the border (frames) | false border alarms | given masks mean IoU | given, id switches |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for _, r in reports:
    s, g = r["segmenter"], r["given"]
    faults = ", ".join(f"{k} {v}" for k, v in s["faults"].items()) or "0"
    print(f"| {r['set']} | {s['frames']} | {s['mean_iou']:.3f} | {s['object_recall']:.3f} | {s['object_precision']:.3f} | {s['id_switches_per_100_frames']:.2f} | {faults} | {s['truth_cut_frames']} | {s['border_false_alarms']} | {g['mean_iou']:.3f} | {g['id_switches_per_100_frames']:.2f} |")
print()
print("| set | source | colour | shape | size | grounding |")
print("|---|---|---|---|---|---|")
for _, r in reports:
    for name in ("segmenter", "given"):
        s = r[name]
        a = s["attribute_accuracy"]
        if a:
            cell = lambda k: f"{a[k]:.3f}" if k in a else "-"
            print(f"| {r['set']} | {name} | {cell('colour')} | {cell('shape')} | {cell('size')} | {s['grounding_accuracy']:.3f} |")
print()
print("| set | behaviour (segmenter) | frames | mean IoU | recall | precision | faulted frames |")
print("|---|---|---|---|---|---|---|")
for f, r in reports:
    if f.startswith("robot"):
        for b, s in r["by_behaviour"].items():
            print(f"| {r['set']} | {b} | {s['frames']} | {s['mean_iou']:.3f} | {s['object_recall']:.3f} | {s['object_precision']:.3f} | {sum(s['faults'].values())} |")
PY
