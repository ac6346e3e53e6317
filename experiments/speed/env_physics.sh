#!/usr/bin/env bash
# Pushing's physics before and after issue 28 (mj_step's order with the
# [0.9, 0.95] skin against the damping folded in with [0.95, 0.99]), one
# binary, the two configs alternating within every round, one thread,
# 3 rounds (quiet.sh around every run); random actions and a trained
# policy's (RUN, a pushing run folder); the segment capsules under the new
# physics; reaching and the obstacle at N=5:
#   env_physics.sh BIN RUN
set -euo pipefail
bin=$1; run=$2
here=$(cd "$(dirname "$0")" && pwd)
old=$(mktemp --suffix=.yaml); printf 'physics:\n  fold_damping: false\ncontact:\n  impedance: [0.9, 0.95]\n' > "$old"
caps=$(mktemp --suffix=.yaml); printf 'contact:\n  skin_spheres: 0\n' > "$caps"
for r in 1 2 3; do
  for n in 5 10 20; do
    steps=20000; [ $n = 20 ] && steps=6000
    "$here/quiet.sh" "mjstep r$r push N=$n skin" -- "$bin" bench-env --task block_push --segments $n --threads 1 --rounds 1 --steps $steps --config "$old" | grep -v '^{'
    "$here/quiet.sh" "folded r$r push N=$n skin" -- "$bin" bench-env --task block_push --segments $n --threads 1 --rounds 1 --steps $steps | grep -v '^{'
    "$here/quiet.sh" "folded r$r push N=$n capsules" -- "$bin" bench-env --task block_push --segments $n --threads 1 --rounds 1 --steps $steps --config "$caps" | grep -v '^{'
    "$here/quiet.sh" "mjstep r$r push N=$n policy" -- "$bin" bench-env --task block_push --run "$run" --segments $n --threads 1 --rounds 1 --steps $steps --config "$old" | grep -v '^{'
    "$here/quiet.sh" "folded r$r push N=$n policy" -- "$bin" bench-env --task block_push --run "$run" --segments $n --threads 1 --rounds 1 --steps $steps | grep -v '^{'
  done
  for t in planar_reach planar_reach_obstacle; do
    "$here/quiet.sh" "r$r $t N=5" -- "$bin" bench-env --task $t --segments 5 --threads 1 --rounds 1 --steps 20000 | grep -v '^{'
  done
done
rm -f "$old" "$caps"
