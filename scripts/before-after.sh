#!/usr/bin/env bash
# Old binaries against new on the same inputs (#27's "behaviour unchanged" check,
# results/main-job/before-after-27.md). Usage, from the repository's root:
#   scripts/before-after.sh OLD_BIN_DIR NEW_BIN_DIR [WORK_DIR]
# where each BIN_DIR holds hil-sim, runtime and trainer built with
# `cargo build --release -p hil-sim -p runtime -p trainer` at the two revisions.
# Prints "same" or "DIFF" per output; about 20 minutes on 2 cores (two main jobs).
set -u
[ $# -ge 2 ] || { sed -n 2,7p "$0"; exit 2; }
export W="${3:-/tmp/before-after}"
mkdir -p "$W" && ln -sfn "$(realpath "$1")" "$W/old" && ln -sfn "$(realpath "$2")" "$W/new"
for v in old new; do
  B=$W/$v; D=$W/out-$v; rm -rf $D; mkdir -p $D
  $B/hil-sim demos robot --seed 7 --arm --out $D/robot-arm > /dev/null 2>&1
  $B/hil-sim demos chained --seed 3 --out $D/chained > /dev/null 2>&1
  $B/hil-sim demos chained --style scripted --seed 3 --out $D/chained-scripted > /dev/null 2>&1
  $B/hil-sim demos repetitive --seed 5 --out $D/rep > /dev/null 2>&1
  $B/hil-sim demos repetitive --style scripted --seed 5 --out $D/rep-scripted > /dev/null 2>&1
  $B/hil-sim demos chained --scripts hil-sim/scripts/handmade.json --out $D/handmade > /dev/null 2>&1
  $B/hil-sim dataset blocksworld --scenes 50 --seed 2 --out $D/bw > /dev/null 2>&1
  $B/hil-sim detect --seed 301 --arm > $D/detect.txt 2>&1
  $B/trainer inspect results/models/robot-full.xnr > $D/inspect.txt 2>&1
  $B/trainer compare --results results > $D/compare.md 2>&1
  $B/trainer train --help > $D/train-help.txt 2>&1
  $B/runtime --print-config > $D/print-config.toml 2>&1
done
for d in robot-arm chained chained-scripted rep rep-scripted handmade bw; do
  for f in frames.bin demos.json summary.json preview.png; do
    [ -f $W/out-old/$d/$f ] || continue
    cmp -s $W/out-old/$d/$f $W/out-new/$d/$f && echo "same  $d/$f" || echo "DIFF  $d/$f"
  done
done
for f in detect.txt inspect.txt compare.md train-help.txt print-config.toml; do
  cmp -s $W/out-old/$f $W/out-new/$f && echo "same  $f" || echo "DIFF  $f"
done
O=$W/out-old; N=$W/out-new
$W/new/hil-sim dataset blocksworld --scenes 40 --seed 3 --side 32 --out $W/bw32 > /dev/null 2>&1
mkdir -p $W/evaldemos && ln -sfn $N/rep $W/evaldemos/repetitive && ln -sfn $N/chained $W/evaldemos/chained
for v in old new; do
  B=$W/$v; D=$W/out-$v
  $B/trainer train --profile smoke --seed 3 --data $W/bw32 --out $D/smoke/m.xnr > $D/smoke.log 2>&1
  $B/trainer inspect $D/smoke/m.xnr > $D/smoke-inspect.txt 2>&1
  cp results/models/robot-full.xnr $D/pose-in.xnr
  $B/trainer train-pose --artifact $D/pose-in.xnr --demos $D/robot-arm --out $D/pose-out.xnr --epochs 2 > $D/pose.json 2>$D/pose.log
  $B/trainer eval --artifact results/models/blocksworld-full.xnr --demos $W/evaldemos --out $D/eval > $D/eval.log 2>&1
  $B/hil-sim faults --out $D/faults > $D/faults.log 2>&1
  $B/hil-sim demo --out $D/demo > $D/demo.log 2>&1
done
echo "== smoke CSV (loss columns; time columns dropped)"
python3 - <<'PY'
import csv, os
w = os.environ['W']
# Every loss and share column; the step's time and throughput are the machine's.
keys = ['step', 'epoch', 'total', 'r', 'kl_z', 'kl_c', 'q_obj', 'q_rel',
        'share_r', 'share_kl_z', 'share_kl_c', 'share_q_obj', 'share_q_rel']
a = list(csv.DictReader(open(w + '/out-old/smoke/m.xnr.metrics.csv')))
b = list(csv.DictReader(open(w + '/out-new/smoke/m.xnr.metrics.csv')))
same = len(a) == len(b) and all(x[k] == y[k] for x, y in zip(a, b) for k in keys)
print('steps', len(a), len(b), 'losses equal' if same else 'DIFFER')
PY
diff <(grep -v source "$W/out-old/smoke-inspect.txt") <(grep -v source $W/out-new/smoke-inspect.txt) > /dev/null && echo "same  smoke inspect (but source)" || echo "DIFF  smoke inspect"
python3 - <<'PY'
import json, os
w = os.environ['W']
for name,p,drop in [('pose','pose.json',['artifact']),('eval metrics','eval/metrics.json',[]),('faults','faults/faults.json',[]),('demo report','demo/report.json',['model','timing'])]:
    try:
        a=json.load(open(w+'/out-old/'+p)); b=json.load(open(w+'/out-new/'+p))
    except Exception as e:
        print('ERROR', name, e); continue
    def strip(x):
        if isinstance(x,dict):
            return {k:strip(v) for k,v in x.items() if k not in drop and not k.endswith('_ns') and 'seconds' not in k and k not in ('perception_ms','timings')}
        if isinstance(x,list): return [strip(v) for v in x]
        return x
    sa,sb=strip(a),strip(b)
    if sa==sb: print('same ', name)
    else:
        # first differing key
        def diff(x,y,path=''):
            if type(x)!=type(y): return [path]
            if isinstance(x,dict):
                out=[]
                for k in set(x)|set(y):
                    if k not in x or k not in y: out.append(path+'/'+k)
                    else: out+=diff(x[k],y[k],path+'/'+k)
                return out
            if isinstance(x,list):
                if len(x)!=len(y): return [path+'[len]']
                out=[]
                for i,(u,v) in enumerate(zip(x,y)): out+=diff(u,v,path+f'[{i}]')
                return out
            return [] if x==y else [path]
        d=diff(sa,sb); print('DIFF ', name, len(d), d[:12])
PY
