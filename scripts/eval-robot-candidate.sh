#!/usr/bin/env bash
# Readies and measures a freshly trained robot model before it may replace the shipped
# one: K refitted on its training set, the pose regressor trained (as eval-all.sh does),
# the held-out heads (inspect), the runtime's verdict on missed placings (`hil-sim run
# --miss-by`: every first placing moved 6 cm, trial k toward k x 45 degrees; seeds 0 and
# 11), and the segmenter and heads on robot demo sets of seeds 401-403 (`hil-sim detect`).
# Usage: scripts/eval-robot-candidate.sh MODEL.xnr DATA POSE_DATA OUT
# (the closed-loop tests and the main job are run separately: they read
# results/models/robot-full.xnr, or `hil-sim demo --model`).
set -euo pipefail
cd "$(dirname "$0")/.."
MODEL=$1; DATA=$2; POSE=$3; OUT=$4
mkdir -p "$OUT"
HIL=target/release/hil-sim
TRAINER=target/release/trainer
name=$(basename "$MODEL" .xnr)
R="$OUT/$name.xnr"
$TRAINER refit-k --artifact "$MODEL" --data "$DATA" --out "$R" > /dev/null
$TRAINER train-pose --artifact "$R" --demos "$POSE" --seed 1 > "$OUT/$name.pose.log"
$TRAINER inspect "$R" > "$OUT/inspect.txt"
for seed in 0 11; do
  $HIL -q run --in-process "$R" --trials 8 --seed $seed --miss-by 0.06 --report "$OUT/miss-seed$seed.json" > "$OUT/miss-seed$seed.txt" 2>&1
  tail -n 4 "$OUT/miss-seed$seed.txt"
done
for s in 401 402 403; do $HIL detect robot --seed $s --model "$R" --out "$OUT/robot-seed$s.json" > /dev/null; done
python3 - "$OUT" <<'PY'
import json, os, sys
d = sys.argv[1]
for f in sorted(os.listdir(d)):
    if f.startswith("robot-seed") and f.endswith(".json"):
        r = json.load(open(os.path.join(d, f)))
        s = r["segmenter"]; a = s["attribute_accuracy"]
        print(f"{r['set']}: IoU {s['mean_iou']:.3f} recall {s['object_recall']:.3f} precision {s['object_precision']:.3f} "
              f"cut {s['truth_cut_frames']} colour {a.get('colour', 0):.3f} shape {a.get('shape', 0):.3f} grounding {s['grounding_accuracy']:.3f} "
              f"(given grounding {r['given']['grounding_accuracy']:.3f})")
PY
