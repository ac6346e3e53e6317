#!/usr/bin/env bash
# The hand's env speed (issue 33): one thread, random actions, resets
# included, the defaults (Newton throughout) against CG while only the cube
# rests on the palm's ring (physics.resting_solver: cg), alternating within
# every round, 3 rounds (quiet.sh around every run):
#   in_hand_env.sh BIN
set -euo pipefail
bin=$1
here=$(cd "$(dirname "$0")" && pwd)
cg=$(mktemp --suffix=.yaml); printf 'physics:\n  resting_solver: cg\n' > "$cg"
newton=$(mktemp --suffix=.yaml); printf 'physics:\n  resting_solver: null\n' > "$newton"
for r in 1 2 3; do
  for n in 2 5 10 20; do
    steps=20000; [ $n = 20 ] && steps=6000
    "$here/quiet.sh" "newton r$r hand N=$n" -- "$bin" bench-env --task in_hand_manipulation --segments $n --threads 1 --rounds 1 --steps $steps --config "$newton" | grep -v '^{'
    "$here/quiet.sh" "cg-resting r$r hand N=$n" -- "$bin" bench-env --task in_hand_manipulation --segments $n --threads 1 --rounds 1 --steps $steps --config "$cg" | grep -v '^{'
  done
done
rm -f "$cg" "$newton"
