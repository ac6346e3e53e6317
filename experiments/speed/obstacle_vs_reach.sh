#!/usr/bin/env bash
# Issue 35 item 4: the obstacle env against plain reaching, one thread, random actions, resets
# included, the two alternating within every round (quiet.sh around each run), 5 rounds:
#   obstacle_vs_reach.sh BIN
set -euo pipefail
bin=$1
here=$(cd "$(dirname "$0")" && pwd)
for r in 1 2 3 4 5; do
  for n in 5 10; do
    for task in planar_reach planar_reach_obstacle; do
      "$here/quiet.sh" "$task r$r N=$n" -- "$bin" bench-env --task $task --segments $n --threads 1 --rounds 1 --steps 20000 | grep -v '^{'
    done
  done
done
