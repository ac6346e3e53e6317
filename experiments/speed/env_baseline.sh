#!/usr/bin/env bash
# bench-env on one thread, binaries and contact settings alternating, 3 rounds:
#   env_baseline.sh BIN [LABEL]
set -euo pipefail
bin=$1; label=${2:-$(basename "$1")}
here=$(cd "$(dirname "$0")" && pwd)
caps=$(mktemp --suffix=.yaml); printf 'contact:\n  skin_spheres: 0\n' > "$caps"
for r in 1 2 3; do
  for n in 5 10 20; do
    steps=20000; [ $n = 20 ] && steps=6000
    "$here/quiet.sh" "$label r$r push N=$n skin" -- "$bin" bench-env --task block_push --segments $n --threads 1 --rounds 1 --steps $steps | grep -v '^{'
    "$here/quiet.sh" "$label r$r push N=$n capsules" -- "$bin" bench-env --task block_push --segments $n --threads 1 --rounds 1 --steps $steps --config "$caps" | grep -v '^{'
  done
  for t in planar_reach planar_reach_obstacle; do
    "$here/quiet.sh" "$label r$r $t N=5" -- "$bin" bench-env --task $t --segments 5 --threads 1 --rounds 1 --steps 20000 | grep -v '^{'
  done
done
rm -f "$caps"
