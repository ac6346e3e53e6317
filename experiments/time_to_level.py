#!/usr/bin/env python3
"""Wall time and steps until the smoothed (5 updates) normalized return first
reaches each level, per run of a `compare` folder, with compare's normalizer
(mean first smoothed return -> best smoothed return of any run).

    experiments/time_to_level.py runs/compare-reach-1m 0.3 0.5 0.7
"""
import csv, math, os, statistics, sys

def smoothed(path):
    rows = list(csv.DictReader(open(path)))
    out = []
    for i in range(len(rows)):
        xs = [float(r["mean_return"]) for r in rows[max(0, i - 4): i + 1]]
        xs = [x for x in xs if math.isfinite(x)]
        if xs:
            out.append((int(rows[i]["step"]), float(rows[i]["wall_s"]), sum(xs) / len(xs)))
    return out

root, levels = sys.argv[1], [float(x) for x in sys.argv[2:]] or [0.5]
runs = {d: smoothed(os.path.join(root, d, "metrics.csv"))
        for d in sorted(os.listdir(root)) if os.path.exists(os.path.join(root, d, "metrics.csv"))}
lo = statistics.mean(r[0][2] for r in runs.values())
hi = max(x[2] for r in runs.values() for x in r)
print(f"normalizer {lo:.1f} -> {hi:.1f}")
print("| run | " + " | ".join(f"wall to {l:.0%} (s) / steps" for l in levels) + " |")
print("|---|" + "---|" * len(levels))
per_arm = {}
for name, r in runs.items():
    cells = []
    for l in levels:
        hit = next(((s, w) for s, w, v in r if (v - lo) / (hi - lo) >= l), None)
        cells.append(f"{hit[1]:.0f} / {hit[0]}" if hit else "not reached")
        per_arm.setdefault((name.split("-")[0], l), []).append(hit[1] if hit else None)
    print(f"| {name} | " + " | ".join(cells) + " |")
for (arm, l), ws in sorted(per_arm.items()):
    got = [w for w in ws if w is not None]
    print(f"{arm} to {l:.0%}: {len(got)}/{len(ws)} reached, mean {statistics.mean(got):.0f} s" if got else f"{arm} to {l:.0%}: none reached")
