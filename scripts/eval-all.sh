#!/usr/bin/env bash
# Refits K on the trained models (no retraining) and evaluates them; writes results/.
# Per ablation: the evaluation on the seed-0 demo sets with camera noise (metrics.json,
# results.md, plots; the full model's per-demo traces), the training summary, loss curve
# and violin plots, inspect.txt. The full model also on the seed-0 sets without noise and
# on sets of seeds 101-120 (results/blocksworld-full/sets/); the oracle (the rules on
# perfect perception) on the same sets; results/README.md comparing all with the paper.
# Usage: scripts/eval-all.sh [MODELS] (default out/models: what scripts/train-cpu.sh
# wrote; the full and robot models default to the shipped results/models/ when MODELS
# lacks them).
set -euo pipefail
cd "$(dirname "$0")/.."
MODELS=${1:-out/models}
cargo build --release -p hil-sim -p trainer
HIL=target/release/hil-sim
TRAINER=target/release/trainer
# The models were trained on clean images (seed 0); K is refitted on the same data.
[ -f data/blocksworld64/frames.bin ] || $HIL dataset blocksworld --side 64 --seed 0 --noise 0 --out data/blocksworld64
[ -f data/robot64-near/frames.bin ] || $HIL demos robot --seed 0 --noise 0 --near-starts --out data/robot64-near
sets() { # dir, seed, noise
  for set in repetitive chained robot; do
    # Repetitive and chained: the scripted sets these figures came from (the default is
    # natural since #25: scripts/eval-natural.sh, scripts/eval-natural-repetitive.sh).
    style=$([ $set = robot ] || echo "--style scripted")
    [ -f "$1/$set/frames.bin" ] || $HIL demos $set --seed "$2" --noise "$3" --out "$1/$set" $style > /dev/null
  done
}
sets data/demos64 0 1
sets data/demos64-clean 0 0
for s in $(seq 101 120); do sets data/demos64-seed$s $s 1; done
mkdir -p out/refit results/models results/robot-full
model() { [ -f "$MODELS/$1.xnr" ] && echo "$MODELS/$1.xnr" || echo "results/models/$1.xnr"; }
$TRAINER refit-k --artifact "$(model robot-full)" --data data/robot64-near --out out/refit/robot-full.xnr > /dev/null
# The regressor's goal query sets c to K's label mean: refitting K moves those means,
# so the regressor is trained again on the refitted model.
[ -f data/robot64-near-pose90/frames.bin ] || $HIL demos robot --seed 0 --noise 0 --near-starts --robot-train 90 --out data/robot64-near-pose90
$TRAINER train-pose --artifact out/refit/robot-full.xnr --demos data/robot64-near-pose90 --seed 1 > /dev/null
$TRAINER inspect out/refit/robot-full.xnr > results/robot-full/inspect.txt
cp out/refit/robot-full.xnr.pose.json results/robot-full/robot-full.xnr.pose.json
for ext in summary.json loss.png violins.png; do
  r=$(model robot-full)
  [ -f "$r.$ext" ] && cp "$r.$ext" "results/robot-full/robot-full.xnr.$ext"
done
for a in full no-r no-qobj no-r-no-qobj; do
  m=$(model blocksworld-$a)
  [ -f "$m" ] || { echo "no model for $a ($m): skipped"; continue; }
  r=out/refit/blocksworld-$a.xnr
  $TRAINER refit-k --artifact "$m" --data data/blocksworld64 --out "$r" > /dev/null
  d=results/blocksworld-$a
  rm -rf "$d/traces"
  $TRAINER eval --artifact "$r" --robot-artifact out/refit/robot-full.xnr --demos data/demos64 --out "$d" > /dev/null
  # Traces are kept for the full model only (a few MB per model).
  [ "$a" = full ] || rm -rf "$d/traces"
  for ext in summary.json loss.png violins.png; do
    [ -f "$m.$ext" ] && cp "$m.$ext" "$d/blocksworld-$a.xnr.$ext"
  done
  $TRAINER inspect "$r" > "$d/inspect.txt"
done
for s in clean $(seq -f seed%g 101 120); do
  src=data/demos64-$s
  [ $s = clean ] && src=data/demos64-clean
  o=results/blocksworld-full/sets/$s
  $TRAINER eval --artifact out/refit/blocksworld-full.xnr --robot-artifact out/refit/robot-full.xnr --demos $src --out $o > /dev/null
  rm -rf "$o/traces"
done
$TRAINER eval-oracle --demos data/demos64 > results/oracle.json
# The two models the closed loop needs ship with the repository (about 1 MB each).
cp out/refit/blocksworld-full.xnr out/refit/robot-full.xnr results/models/
$TRAINER compare --results results > results/README.md
cat results/README.md
