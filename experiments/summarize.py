#!/usr/bin/env python3
"""Per-run throughput summary from /tmp/exp/<name>/metrics.csv (or given dirs)."""
import csv, sys, glob, os
dirs = sys.argv[1:] or sorted(glob.glob('/tmp/exp/*/metrics.csv'))
for p in dirs:
    p = p if p.endswith('.csv') else os.path.join(p, 'metrics.csv')
    rows = list(csv.DictReader(open(p)))
    if not rows: continue
    last = rows[-1]
    sps = [float(r['steps_per_s']) for r in rows]
    ro = sum(float(r['rollout_s']) for r in rows); le = sum(float(r['learner_s']) for r in rows)
    print(f"{p.split('/')[-2]:24s} steps={last['step']:>7} wall={float(last['wall_s']):6.1f}s "
          f"avg={int(last['step'])/float(last['wall_s']):6.0f}/s max={max(sps):6.0f}/s "
          f"rollout-only={sum(int(rows[0]['step']) for _ in rows)/ro if ro else 0:6.0f}/s update_s/wall={le/float(last['wall_s']):.2f}")
