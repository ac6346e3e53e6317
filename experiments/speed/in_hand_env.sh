#!/usr/bin/env bash
# The hand's env speed (issue 33): one thread, random actions, resets
# included, the defaults (contact islands, physics.resting_island: each
# step's contacts solved over the cube and the fingers touching it alone)
# against Newton over the whole hand at every step (resting_island: false),
# alternating within every round, 5 rounds (ROUNDS=k for k; quiet.sh around
# every run):
#   in_hand_env.sh BIN
set -euo pipefail
bin=$1
here=$(cd "$(dirname "$0")" && pwd)
whole=$(mktemp --suffix=.yaml); printf 'physics:\n  resting_island: false\n' > "$whole"
for r in $(seq 1 "${ROUNDS:-5}"); do
  for n in 2 5 10 20; do
    steps=20000; [ $n = 20 ] && steps=8000
    "$here/quiet.sh" "island r$r hand N=$n" -- "$bin" bench-env --task in_hand_manipulation --segments $n --threads 1 --rounds 1 --steps $steps | grep -v '^{'
    "$here/quiet.sh" "whole-hand r$r hand N=$n" -- "$bin" bench-env --task in_hand_manipulation --segments $n --threads 1 --rounds 1 --steps $steps --config "$whole" | grep -v '^{'
  done
done
rm -f "$whole"
