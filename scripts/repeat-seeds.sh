#!/usr/bin/env bash
# Repeat success on scenes of seeds nobody tuned on (the models issue's protocol):
# `hil-sim run --in-process MODEL --trials 20 --seed S` per seed, lockstep over
# iceoryx2; each run's per-trial lines and rates go to results/repeat/seed-S.txt, and a
# table of all of them to $DIR/README.md.
# Usage: [SOURCE=segmenter] scripts/repeat-seeds.sh [MODEL] [SEEDS...] (default the
# shipped robot model; seeds 101 102 103; SOURCE is the runtime's perception.source,
# default given; the segmenter's runs go to results/repeat-segmenter/).
set -euo pipefail
cd "$(dirname "$0")/.."
MODEL=${1:-results/models/robot-full.xnr}
shift || true
SEEDS=${*:-101 102 103}
SOURCE=${SOURCE:-given}
DIR=results/repeat
[ "$SOURCE" = given ] || DIR=results/repeat-$SOURCE
cargo build --release -p hil-sim
mkdir -p $DIR
{
  echo "# Repeat success on unseen seeds"
  echo
  echo "\`SOURCE=$SOURCE scripts/repeat-seeds.sh $MODEL $SEEDS\`: 20 lockstep trials per task per seed, the runtime's"
  echo "cycles in process over iceoryx2, retries within the default budget (3 attempts)."
  echo "First try: the relation held after the first release; after retries: at the end;"
  echo "self-judgement: the runtime's verdicts after releases against the labeller's."
  echo "Perception source: $SOURCE; frames cut by the image border: in each seed-S.json."
  echo
  echo "| seed | task | first try | after retries | attempts a trial |"
  echo "|---|---|---|---|---|"
} > $DIR/README.md
for s in $SEEDS; do
  f=$DIR/seed-$s.txt
  target/release/hil-sim run --in-process "$MODEL" --trials 20 --seed "$s" --prefix "xnr-seeds-$$-$s" \
    --perception-source "$SOURCE" --report "$DIR/seed-$s.json" > "$f"
  grep -E "^(on|facing|in): success" "$f" | sed -E "s/^([a-z]+): success ([0-9.]+) after retries, ([0-9.]+) first try, ([0-9.]+) attempts a trial/| $s | \1 | \3 | \2 | \4 |/" >> $DIR/README.md
  grep -E "^self-judgement" "$f" | sed "s/^/seed $s: /" >> $DIR/agreement.txt.tmp
done
echo >> $DIR/README.md
sed 's/$/  /' $DIR/agreement.txt.tmp >> $DIR/README.md
rm -f $DIR/agreement.txt.tmp
# `detection` of each report: the runtime's segmenter and tracker run beside it on the
# frames it was sent, against their exact instance images (whatever the source).
python3 - $DIR $SEEDS >> $DIR/README.md <<'PY'
import json, sys
d, seeds = sys.argv[1], sys.argv[2:]
print()
print("Detection on the repeats' frames (the segmenter beside the runtime, against each frame's exact instance image):")
print()
print("| seed | frames | mean IoU | recall | precision | id switches / 100 frames | colour | shape | grounding |")
print("|---|---|---|---|---|---|---|---|---|")
for s in seeds:
    x = json.load(open(f"{d}/seed-{s}.json")).get("detection") or {}
    a = x.get("attribute_accuracy", {})
    f = lambda v: "-" if v is None else f"{v:.3f}"
    print(f"| {s} | {x.get('frames', '-')} | {f(x.get('mean_iou'))} | {f(x.get('object_recall'))} | {f(x.get('object_precision'))} | {f(x.get('id_switches_per_100_frames'))} | {f(a.get('colour'))} | {f(a.get('shape'))} | {f(x.get('grounding_accuracy'))} |")
PY
cat $DIR/README.md
