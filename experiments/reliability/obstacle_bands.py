#!/usr/bin/env python3
"""Issue 35, item 2: where obstacle policies fail, against where the ceiling says a target can be reached.

Usage: obstacle_bands.py REACHABLE.csv DIAGNOSIS-episodes.csv
REACHABLE.csv is `reachable --csv` (lateral_cm, along_cm, constant_success, best_success); the
second is `diagnose --out PREFIX`'s PREFIX-episodes.csv. Prints success by band of the target
(along 5-6 / 6-7 / 7-8 cm, lateral nearer or farther than 3.375 cm) for the ceiling and every
run, then each run's success on the targets the ceiling reaches (its nearest ceiling target's
best share >= 0.5) and on those it does not, and the ceiling carried over to the runs' own
episodes: the mean over them of the nearest ceiling target's share (the yardstick a run's success is
read against on the same targets, free of the draw of targets), and how far each run's tip ends
from the reachable targets it misses.
"""
import csv
import sys
from collections import defaultdict


def band(z):
    return "5-6" if z < 6 else ("6-7" if z < 7 else "7-8")


def side(y):
    return "2.75-3.375" if y < 3.375 else "3.375-4"


def main():
    reach = [
        (float(r["lateral_cm"]), float(r["along_cm"]), float(r["best_success"]))
        for r in csv.DictReader(open(sys.argv[1]))
    ]
    eps = list(csv.DictReader(open(sys.argv[2])))
    shares = defaultdict(list)
    for y, z, b in reach:
        shares[(band(z), side(y))].append(b)
    runs = sorted({e["run"] for e in eps})
    print("| along (cm) | lateral (cm) | ceiling | " + " | ".join(r.rstrip("/").split("/")[-1] for r in runs) + " |")
    print("|---" * (3 + len(runs)) + "|")
    for bd in ["7-8", "6-7", "5-6"]:
        for sd in ["2.75-3.375", "3.375-4"]:
            row = [f"{100 * sum(shares[(bd, sd)]) / len(shares[(bd, sd)]):.0f} %"]
            for r in runs:
                xs = [
                    int(e["success"])
                    for e in eps
                    if e["run"] == r
                    and band(float(e["start_along_cm"])) == bd
                    and side(float(e["start_lateral_cm"])) == sd
                ]
                row.append(f"{100 * sum(xs) / max(1, len(xs)):.0f} % ({len(xs)})")
            print(f"| {bd} | {sd} | " + " | ".join(row) + " |")
    print()
    misses = {}
    for r in runs:
        counts = defaultdict(int)
        carried = []
        missed = []
        for e in eps:
            if e["run"] != r:
                continue
            y, z = float(e["start_lateral_cm"]), float(e["start_along_cm"])
            near = min(reach, key=lambda t: (t[0] - y) ** 2 + (t[1] - z) ** 2)
            counts[(near[2] >= 0.5, int(e["success"]))] += 1
            carried.append(near[2])
            if near[2] >= 0.5 and not int(e["success"]):
                missed.append(float(e["final_distance_cm"]))
        misses[r] = sorted(missed)
        ok, no = counts[(True, 1)], counts[(True, 0)]
        bad_ok, bad_no = counts[(False, 1)], counts[(False, 0)]
        print(
            f"{r}: {ok}/{ok + no} of the targets the ceiling reaches succeed, "
            f"{bad_ok}/{bad_ok + bad_no} of those it does not; success {100 * (ok + bad_ok) / len(carried):.1f} % "
            f"against the ceiling's {100 * sum(carried) / len(carried):.1f} % on the same targets"
        )

    edges = [1.1, 1.25, 1.5, 2.0, float("inf")]
    print()
    print("| run | reachable targets missed | final distance, median (cm) | <= 1.1 cm | 1.1-1.25 | 1.25-1.5 | 1.5-2 | > 2 |")
    print("|---" * 8 + "|")
    for r in runs:
        d = misses[r]
        lo = [0.0] + edges[:-1]
        cells = [str(sum(1 for x in d if a < x <= b)) for a, b in zip(lo, edges)]
        median = f"{d[len(d) // 2]:.2f}" if d else "-"
        print(f"| {r.rstrip('/').split('/')[-1]} | {len(d)} | {median} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
