#!/usr/bin/env bash
# Trains the cpu-profile models this repository's results come from: the BlocksWorld
# model in all four ablations and the robot model, then the robot model's pose
# regressor (on a robot set with 90 training demos per task; its 10 test demos per
# task are the paper set's). Data first (seeded, seconds). Logs and artifacts go to
# $OUT (default out/models). Usage: scripts/train-cpu.sh [OUT]
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-out/models}
mkdir -p "$OUT" data
cargo build --release -p hil-sim -p trainer
HIL=target/release/hil-sim
TRAINER=target/release/trainer
# Clean images: the models are trained without camera noise.
[ -f data/blocksworld64/frames.bin ] || $HIL dataset blocksworld --side 64 --seed 0 --noise 0 --out data/blocksworld64
# The robot sets of the 32-degree camera (2026-12-24) with near starts; the folder names
# say so, so an older set (data/robot64, the 26-degree camera) is never picked up.
[ -f data/robot64-near/frames.bin ] || $HIL demos robot --seed 0 --noise 0 --near-starts --out data/robot64-near
[ -f data/robot64-near-pose90/frames.bin ] || $HIL demos robot --seed 0 --noise 0 --near-starts --robot-train 90 --out data/robot64-near-pose90
run() { # name, then trainer arguments
  local name=$1; shift
  local resume=()
  [ -f "$OUT/$name.xnr.ckpt/state.json" ] && resume=(--resume)
  echo "== $name: $TRAINER train $* --out $OUT/$name.xnr ${resume[*]}"
  /usr/bin/time -v $TRAINER train "$@" --out "$OUT/$name.xnr" "${resume[@]}" > "$OUT/$name.log" 2> "$OUT/$name.err"
  grep -E "Elapsed|Maximum resident" "$OUT/$name.err" || true
}
run blocksworld-full --data data/blocksworld64 --profile cpu --ablation full --seed 1
# The robot relations are fitted almost at once: their term needs more weight to stay
# within a tenth of the largest; the object heads name the segmenter's objects, so they
# read z through (z, z^2) with the weight that made them good (docs/trainer.md, Balance).
run robot-full --data data/robot64-near --profile cpu --ablation full --seed 1 --epochs 6 --alpha 4 --gamma-obj 4000 --gamma-rel 100000 --object-heads quadratic
$TRAINER train-pose --artifact "$OUT/robot-full.xnr" --demos data/robot64-near-pose90 --seed 1 > "$OUT/robot-full.pose.log"
for a in no-r no-qobj no-r-no-qobj; do
  run blocksworld-$a --data data/blocksworld64 --profile cpu --ablation $a --seed 1
done
