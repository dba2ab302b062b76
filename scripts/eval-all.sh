#!/usr/bin/env bash
# Evaluates the models scripts/train-cpu.sh made and writes results/: per ablation the
# evaluation (metrics.json, results.md, plots), the training summary, loss curve and
# violin plots; the robot model's pose report; and results/README.md comparing the
# ablations with the paper. Usage: scripts/eval-all.sh [MODELS] (default out/models)
set -euo pipefail
cd "$(dirname "$0")/.."
MODELS=${1:-out/models}
cargo build --release -p hil-sim -p trainer
HIL=target/release/hil-sim
TRAINER=target/release/trainer
mkdir -p data/demos64
for set in repetitive chained; do
  [ -f data/demos64/$set/frames.bin ] || $HIL demos $set --seed 0 --out data/demos64/$set
done
# The robot set is the one the robot model trained on (train-cpu.sh); its test demos
# are unseen.
[ -f data/robot64/frames.bin ] || $HIL demos robot --seed 0 --out data/robot64
[ -e data/demos64/robot ] || ln -s ../robot64 data/demos64/robot
$TRAINER train-pose --artifact "$MODELS/robot-full.xnr" --demos data/robot64 --seed 1 > /dev/null
mkdir -p results/robot-full
cp "$MODELS"/robot-full.xnr.{summary.json,pose.json,loss.png,violins.png} results/robot-full/
$TRAINER inspect "$MODELS/robot-full.xnr" > results/robot-full/inspect.txt
for a in full no-r no-qobj no-r-no-qobj; do
  m="$MODELS/blocksworld-$a.xnr"
  $TRAINER eval --artifact "$m" --robot-artifact "$MODELS/robot-full.xnr" --demos data/demos64 --out results/blocksworld-$a > /dev/null
  cp "$m".{summary.json,loss.png,violins.png} results/blocksworld-$a/
  $TRAINER inspect "$m" > results/blocksworld-$a/inspect.txt
done
# The two models the closed loop needs ship with the repository (about 1 MB each).
mkdir -p results/models
cp "$MODELS/blocksworld-full.xnr" "$MODELS/robot-full.xnr" results/models/
$TRAINER compare --results results > results/README.md
cat results/README.md
