#!/usr/bin/env bash
# The hand's env speed on a trained policy's actions (issue 33/34: the
# contact a training run pays for, ~80 % of steps touching), one thread:
# contact islands (physics.resting_island, the default: each step's
# contacts over the cube and the fingers touching it) against Newton over
# the whole hand at every step, and against an older binary's default,
# alternating within every round, 3 rounds (quiet.sh around every run):
#   in_hand_policy.sh BIN OLD_BIN RUN
set -euo pipefail
bin=$1; old=$2; run=$3
here=$(cd "$(dirname "$0")" && pwd)
whole=$(mktemp --suffix=.yaml); printf 'physics:\n  resting_island: false\n' > "$whole"
for r in 1 2 3; do
  for n in 5 10 20; do
    "$here/quiet.sh" "islands r$r hand N=$n" -- "$bin" bench-env --task in_hand_manipulation --segments $n --threads 1 --rounds 1 --run "$run" | grep -v '^{'
    "$here/quiet.sh" "whole-hand r$r hand N=$n" -- "$bin" bench-env --task in_hand_manipulation --segments $n --threads 1 --rounds 1 --run "$run" --config "$whole" | grep -v '^{'
    "$here/quiet.sh" "old r$r hand N=$n" -- "$old" bench-env --task in_hand_manipulation --segments $n --threads 1 --rounds 1 --run "$run" | grep -v '^{'
  done
done
rm -f "$whole"
