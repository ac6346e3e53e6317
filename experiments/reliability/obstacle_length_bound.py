#!/usr/bin/env python3
"""Issue 35, item 1: a loose upper bound on the obstacle task's success from its geometry alone.

The arm (10 cm, radius 0.5 cm) starts tangent to the obstacle's left side (disk of radius
1 cm at (1.5, 6) cm), so it can reach the targets beyond it (lateral 2.75-4, along 5-8 cm)
only over the obstacle's top, keeping the obstacle on its right. A target counts as
reachable when some point within the success radius (1 cm) of it has a shortest such path
from the base no longer than the arm: the disk grown by the arm's radius is wrapped by the
tangent-arc-tangent path. Curvature, torque, ramp and time are ignored, so no policy can
score above this share. Usage: obstacle_length_bound.py [targets] [seed].
"""
import math
import random
import sys

CENTRE = (1.5, 6.0)  # cm
ARM_CM = 10.0


def wrap_length(p, r):
    """Shortest path (cm) from (0, 0) to p with the disk (CENTRE, r) on its right."""
    (px, py), (cx, cy) = p, CENTRE
    if math.hypot(px - cx, py - cy) < r:
        return math.inf
    n = math.hypot(px, py)
    t = (cx * px + cy * py) / n
    cross = px * cy - py * cx  # > 0: the centre lies left of the straight line
    if t <= 0 or t >= n or (cross < 0 and abs(cross) / n >= r):
        return n

    def tangent(q, leaving):
        qx, qy = q
        d = math.hypot(qx - cx, qy - cy)
        base, a = math.atan2(qy - cy, qx - cx), math.acos(r / d)
        for f in (base + a, base - a):
            tx, ty = cx + r * math.cos(f), cy + r * math.sin(f)
            v = (qx - tx, qy - ty) if leaving else (tx - qx, ty - qy)
            if v[0] * math.sin(f) - v[1] * math.cos(f) > 0:  # along the clockwise turn
                return f, math.sqrt(d * d - r * r)
        raise ValueError(q)

    fa, la = tangent((0.0, 0.0), leaving=False)
    fb, lb = tangent(p, leaving=True)
    return la + r * ((fa - fb) % (2 * math.pi)) + lb


def main():
    targets = int(sys.argv[1]) if len(sys.argv) > 1 else 4000
    random.seed(int(sys.argv[2]) if len(sys.argv) > 2 else 1)
    goals = [(random.uniform(2.75, 4.0), random.uniform(5.0, 8.0)) for _ in range(targets)]
    for r in (1.5, 1.4, 1.3):  # the grown disk; smaller: the skin sinks in by 1-2 mm
        ok = sum(
            any(
                wrap_length((y + k / 12 * math.cos(a / 40 * math.tau), z + k / 12 * math.sin(a / 40 * math.tau)), r)
                <= ARM_CM
                for a in range(40)
                for k in range(13)
            )
            for y, z in goals
        )
        print(f"grown disk radius {r} cm: {100 * ok / targets:.1f} % of {targets} targets within the arm's length")


if __name__ == "__main__":
    main()
