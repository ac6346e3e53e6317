#!/usr/bin/env python3
"""Variants against a baseline on the same seeds, paired: each sweep's compare.csv, one arm.

Usage: paired_levers.py BASE_SWEEP VARIANT_SWEEP... [--arm curriculum]
Prints per seed the final top-N success of every sweep, then each sweep's mean, worst (seed), and
its mean paired difference from BASE over the seeds both finished, with the seeds where it is
lower. Every run of one seed is evaluated on the same episodes (compare's eval seed 10000 + seed),
so the differences carry no draw of targets, only the policies (and the action noise).
"""
import csv
import sys


def finals(sweep, arm):
    out = {}
    for r in csv.DictReader(open(f"{sweep}/compare.csv")):
        if r["arm"] == arm:
            out[int(r["seed"])] = 100 * float(r["final_success_top_n"])
    return out


def main():
    args = sys.argv[1:]
    arm = "curriculum"
    if "--arm" in args:
        i = args.index("--arm")
        arm = args[i + 1]
        del args[i : i + 2]
    sweeps = args
    table = {s: finals(s, arm) for s in sweeps}
    seeds = sorted(set().union(*table.values()))
    name = lambda s: s.rstrip("/").split("/")[-1]
    print("| sweep | " + " | ".join(str(x) for x in seeds) + " | mean | worst (seed) | vs the first, paired mean (lower on) |")
    print("|---" * (len(seeds) + 4) + "|")
    base = table[sweeps[0]]
    for s in sweeps:
        v = table[s]
        cells = [f"{v[x]:.1f}" if x in v else "-" for x in seeds]
        mean = sum(v.values()) / len(v)
        worst = min(v, key=v.get)
        shared = [x for x in v if x in base]
        diff = sum(v[x] - base[x] for x in shared) / len(shared)
        lower = sum(1 for x in shared if v[x] < base[x])
        paired = "-" if s == sweeps[0] else f"{diff:+.1f} ({lower} of {len(shared)})"
        print(f"| {name(s)} | " + " | ".join(cells) + f" | {mean:.1f} | {v[worst]:.1f} ({worst}) | {paired} |")


if __name__ == "__main__":
    main()
