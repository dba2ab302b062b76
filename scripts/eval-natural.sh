#!/usr/bin/env bash
# A BlocksWorld and a robot model ($MODELS, default the committed results/models/) on
# demonstrations nobody shaped
# (#25): per seed, the natural chained set with the repetitive and robot sets at camera
# noise 1 and at 3, the scripted chained set at noise 1, and the hand-written scripts
# file at noise 1 and 3; seeds never looked at while choosing anything. Writes
# $OUT/<set>/metrics.json and $OUT/README.md (default results/natural/shipped).
# Usage: scripts/eval-natural.sh [SEED...] (default 201 to 205). The committed pages were
# made with the robot model results/natural/models/robot-full-noise1.xnr in MODELS.
set -euo pipefail
cd "$(dirname "$0")/.."
SEEDS=${*:-201 202 203 204 205}
cargo build --release -p hil-sim -p trainer
HIL=target/release/hil-sim
TRAINER=target/release/trainer
# MODELS: the folder with blocksworld-full.xnr and robot-full.xnr; OUT: where to write.
M=${MODELS:-results/models}
OUT=${OUT:-results/natural/shipped}
mkdir -p "$OUT"
ev() { # name, demos dir
  echo "== eval $1"
  $TRAINER eval --artifact $M/blocksworld-full.xnr --robot-artifact $M/robot-full.xnr --demos "$2" --out "$OUT/$1" > /dev/null
  rm -rf "$OUT/$1/traces"
}
make_set() { # kind, seed, noise, out, extra...
  local kind=$1 seed=$2 noise=$3 out=$4; shift 4
  [ -f "$out/frames.bin" ] || $HIL demos "$kind" --seed "$seed" --noise "$noise" --out "$out" "$@" > /dev/null
}
for s in $SEEDS; do
  for noise in 1 3; do
    d=data/natural/seed$s-noise$noise
    # Repetitive: the scripted sets these pages came from (natural repetitive sets:
    # scripts/eval-natural-repetitive.sh).
    make_set repetitive "$s" $noise "$d/repetitive" --style scripted
    for set in chained robot; do make_set $set "$s" $noise "$d/$set"; done
    ev "seed$s-noise$noise" "$d"
  done
  d=data/natural/seed$s-scripted
  mkdir -p "$d"
  ln -sfn "../seed$s-noise1/repetitive" "$d/repetitive"
  ln -sfn "../seed$s-noise1/robot" "$d/robot"
  make_set chained "$s" 1 "$d/chained" --style scripted
  ev "seed$s-scripted" "$d"
done
# A scripts file written by hand (hil-sim/scripts/handmade.json), beside the first
# seed's repetitive and robot sets.
first=${SEEDS%% *}
for noise in 1 3; do
  d=data/natural/handmade-noise$noise
  mkdir -p "$d"
  ln -sfn "../seed$first-noise$noise/repetitive" "$d/repetitive"
  ln -sfn "../seed$first-noise$noise/robot" "$d/robot"
  make_set chained "$first" $noise "$d/chained" --scripts hil-sim/scripts/handmade.json
  ev "handmade-noise$noise" "$d"
done
python3 scripts/natural-summary.py "$OUT" > "$OUT/README.md"
cat "$OUT/README.md"
