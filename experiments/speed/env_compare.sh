#!/usr/bin/env bash
# bench-env on one thread, two binaries alternating within every round, the
# skin and the segment capsules, 3 rounds (quiet.sh around every run):
#   env_compare.sh OLD_BIN NEW_BIN
set -euo pipefail
old=$1; new=$2
here=$(cd "$(dirname "$0")" && pwd)
caps=$(mktemp --suffix=.yaml); printf 'contact:\n  skin_spheres: 0\n' > "$caps"
for r in 1 2 3; do
  for n in 5 10 20; do
    steps=20000; [ $n = 20 ] && steps=6000
    for b in "old:$old" "new:$new"; do
      label=${b%%:*}; bin=${b#*:}
      "$here/quiet.sh" "$label r$r push N=$n skin" -- "$bin" bench-env --task block_push --segments $n --threads 1 --rounds 1 --steps $steps | grep -v '^{'
      "$here/quiet.sh" "$label r$r push N=$n capsules" -- "$bin" bench-env --task block_push --segments $n --threads 1 --rounds 1 --steps $steps --config "$caps" | grep -v '^{'
    done
  done
  for t in planar_reach planar_reach_obstacle; do
    for b in "old:$old" "new:$new"; do
      label=${b%%:*}; bin=${b#*:}
      "$here/quiet.sh" "$label r$r $t N=5" -- "$bin" bench-env --task $t --segments 5 --threads 1 --rounds 1 --steps 20000 | grep -v '^{'
    done
  done
done
rm -f "$caps"
