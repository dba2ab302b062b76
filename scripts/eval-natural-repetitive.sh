#!/usr/bin/env bash
# The committed BlocksWorld model ($MODELS/blocksworld-full.xnr, default results/models/)
# on natural repetitive sets (#25: three movers each, random sizes and rests, the
# designed per-mover plans as truth) beside the scripted repetitive sets of the same
# seeds, at camera noise 1; each with the natural chained set of its seed, which eval
# needs beside it; and the oracle (the rules on perfect perception) on the same sets.
# Writes $OUT/{,oracle-}seed<s>-{natural,scripted}/metrics.json and $OUT/summary.md
# (default results/natural/repetitive). Usage: scripts/eval-natural-repetitive.sh [SEED...]
# (default 201 to 208).
set -euo pipefail
cd "$(dirname "$0")/.."
SEEDS=${*:-201 202 203 204 205 206 207 208}
cargo build --release -p hil-sim -p trainer
HIL=target/release/hil-sim
TRAINER=target/release/trainer
M=${MODELS:-results/models}
OUT=${OUT:-results/natural/repetitive}
mkdir -p "$OUT"
for s in $SEEDS; do
  d=data/natural-repetitive/seed$s
  [ -f "$d/chained/frames.bin" ] || $HIL demos chained --seed "$s" --noise 1 --out "$d/chained" > /dev/null
  for style in natural scripted; do
    e=$d/$style
    mkdir -p "$e"
    [ -f "$e/repetitive/frames.bin" ] || $HIL demos repetitive --seed "$s" --noise 1 --style $style --out "$e/repetitive" > /dev/null
    ln -sfn ../chained "$e/chained"
    echo "== eval seed$s-$style"
    $TRAINER eval --artifact $M/blocksworld-full.xnr --demos "$e" --out "$OUT/seed$s-$style" > /dev/null
    rm -rf "$OUT/seed$s-$style/traces"
    # The rules on perfect perception (labels and true motion in place of the model).
    mkdir -p "$OUT/oracle-seed$s-$style"
    $TRAINER eval-oracle --demos "$e" > "$OUT/oracle-seed$s-$style/metrics.json"
  done
done
python3 scripts/natural-summary.py --repetitive "$OUT" > "$OUT/summary.md"
cat "$OUT/summary.md"
