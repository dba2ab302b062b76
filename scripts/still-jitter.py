#!/usr/bin/env python3
"""How much a still mover's c changes from frame to frame, from `trainer eval`'s traces.

Usage: scripts/still-jitter.py EVAL_OUT [EVAL_OUT ...]
Reads EVAL_OUT/traces/{repetitive,chained}/*.csv (written by `trainer eval --out EVAL_OUT`)
and prints, over the (mover, frame) pairs where the mover is still on both frames, the
median, 90th and 99th percentile of |c_t+1 - c_t| (Euclidean over the groups), and the
fraction of them the paper's Algorithm 1 (S_mov = I, S_stat = 0.1 I) calls moving. The
traces' c is the runtime's own (cleaned masks, smoothed c): docs/explanation.md, "The rule",
item 0, quotes these figures for seed 7's sets at camera noise 1. Standard library only.
"""
import csv
import glob
import math
import statistics
import sys


def still_changes(out):
    changes = []
    for f in sorted(glob.glob(f"{out}/traces/repetitive/*.csv") + glob.glob(f"{out}/traces/chained/*.csv")):
        by_target = {}
        for r in csv.DictReader(open(f)):
            by_target.setdefault(r["target"], []).append(r)
        for rows in by_target.values():
            cs = [[float(r[k]) for k in r if k.startswith("c_")] for r in rows]
            moving = [r["truth_moving"] == "1" for r in rows]
            for t in range(len(rows) - 1):
                if not moving[t] and not moving[t + 1]:
                    changes.append(math.dist(cs[t], cs[t + 1]) if cs[t] else 0.0)
            groups = len(cs[0]) if cs else 6
    return changes, groups


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    for out in sys.argv[1:]:
        d, groups = still_changes(out)
        if not d:
            print(f"{out}: no still frames in traces/")
            continue
        q = statistics.quantiles(d, n=100)
        # Algorithm 1 fires when |dc|^2 (1/0.1 - 1) / 2 > G ln(10) / 2.
        fires = sum(x * x * 4.5 > 0.5 * groups * math.log(10) for x in d) / len(d)
        print(f"{out}: {len(d)} still steps, |dc| median {statistics.median(d):.2f}, "
              f"p90 {q[89]:.2f}, p99 {q[98]:.2f}; Algorithm 1 calls {fires:.2f} of them moving")


if __name__ == "__main__":
    main()
