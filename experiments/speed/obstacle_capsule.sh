#!/usr/bin/env bash
# The obstacle as a cylinder (OLD) and as a capsule (NEW) against plain
# reaching, N=5, one thread, the binaries alternating, 3 rounds:
#   obstacle_capsule.sh OLD_BIN NEW_BIN
set -euo pipefail
old=$1; new=$2
here=$(cd "$(dirname "$0")" && pwd)
for r in 1 2 3; do
  for b in "cylinder:$old" "capsule:$new"; do
    label=${b%%:*}; bin=${b#*:}
    "$here/quiet.sh" "$label r$r planar_reach_obstacle N=5" -- "$bin" bench-env --task planar_reach_obstacle --segments 5 --threads 1 --rounds 1 --steps 20000 | grep -v '^{'
    "$here/quiet.sh" "$label r$r planar_reach N=5" -- "$bin" bench-env --task planar_reach --segments 5 --threads 1 --rounds 1 --steps 20000 | grep -v '^{'
  done
done
