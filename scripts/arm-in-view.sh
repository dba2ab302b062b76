#!/usr/bin/env bash
# The arm in the camera's view (#26): the robot sets rendered with the arm holding the
# moved object (`demos --arm`), a robot model trained on them (the shipped recipe,
# scripts/train-cpu.sh, on that set: about 20 minutes on 2 cores), and the repeats and
# detection with the arm in view (`run --arm`, `detect --arm`) for that model and the
# shipped one. Writes results/arm-in-view/*.json and prints the tables of its README.
# Usage: scripts/arm-in-view.sh [--train]   (without --train the committed model is used)
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=results/arm-in-view
mkdir -p "$OUT" data out/arm
cargo build --release -p hil-sim -p trainer
HIL=target/release/hil-sim
TRAINER=target/release/trainer
if [ "${1:-}" = "--train" ]; then
  [ -f data/robot64-near-arm/frames.bin ] || $HIL demos robot --seed 0 --noise 0 --near-starts --arm --out data/robot64-near-arm
  [ -f data/robot64-near-arm-pose90/frames.bin ] || $HIL demos robot --seed 0 --noise 0 --near-starts --arm --robot-train 90 --out data/robot64-near-arm-pose90
  $TRAINER train --data data/robot64-near-arm --profile cpu --ablation full --seed 1 --epochs 6 --alpha 4 --gamma-obj 4000 \
    --gamma-rel 100000 --object-heads quadratic --out out/arm/robot-arm.xnr > out/arm/robot-arm.log
  $TRAINER train-pose --artifact out/arm/robot-arm.xnr --demos data/robot64-near-arm-pose90 --seed 1 > out/arm/robot-arm.pose.log
  cp out/arm/robot-arm.xnr "$OUT/robot-arm.xnr"
fi
for m in arm shipped; do
  model=$OUT/robot-arm.xnr
  [ $m = shipped ] && model=results/models/robot-full.xnr
  for seed in 121 122 123 124 125; do
    $HIL -q run --in-process "$model" --arm --trials 10 --seed $seed --perception-source segmenter \
      --report "$OUT/repeat-$m-seed$seed.json" > /dev/null 2>&1
  done
  for seed in 401 402 403; do
    $HIL detect robot --arm --seed $seed --model "$model" --out "$OUT/detect-$m-seed$seed.json" > /dev/null
  done
done
python3 - "$OUT" <<'PY'
import json, sys
d = sys.argv[1]
print("| model | seed | on | facing | in | self-judgement | IoU | precision | id switches /100 | colour | shape | grounding |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|")
for m in ["arm", "shipped"]:
    for seed in [121, 122, 123, 124, 125]:
        r = json.load(open(f"{d}/repeat-{m}-seed{seed}.json"))
        s, x = r["success"], r["detection"]
        a = x["attribute_accuracy"]
        print(f"| {m} | {seed} | {s['on']:.2f} | {s['facing']:.2f} | {s['in']:.2f} | {r['self_judgement_agreement']:.2f} | "
              f"{x['mean_iou']:.3f} | {x['object_precision']:.3f} | {x['id_switches_per_100_frames']:.2f} | "
              f"{a.get('colour', 0):.3f} | {a.get('shape', 0):.3f} | {x['grounding_accuracy']:.3f} |")
print()
print("| model | demo set | IoU | recall | precision | id switches /100 | colour | shape | grounding | given grounding |")
print("|---|---|---|---|---|---|---|---|---|---|")
for m in ["arm", "shipped"]:
    for seed in [401, 402, 403]:
        r = json.load(open(f"{d}/detect-{m}-seed{seed}.json"))
        s = r["segmenter"]; a = s["attribute_accuracy"]
        print(f"| {m} | {seed} | {s['mean_iou']:.3f} | {s['object_recall']:.3f} | {s['object_precision']:.3f} | "
              f"{s['id_switches_per_100_frames']:.2f} | {a.get('colour', 0):.3f} | {a.get('shape', 0):.3f} | "
              f"{s['grounding_accuracy']:.3f} | {r['given']['grounding_accuracy']:.3f} |")
PY
