#!/usr/bin/env bash
# Issue 36's table re-measured with fresh random actions (the bench no longer
# replays a 64-action cycle): reaching and pushing at N = 2 / 5 / 10 / 20, one
# thread, resets included, the defaults, tasks and N alternating within every
# round, 3 rounds (ROUNDS=k for k; quiet.sh around every run):
#   planar_env.sh BIN
set -euo pipefail
bin=$1
here=$(cd "$(dirname "$0")" && pwd)
for r in $(seq 1 "${ROUNDS:-3}"); do
  for n in 2 5 10 20; do
    for t in planar_reach block_push; do
      steps=40000
      [ $n = 10 ] && steps=20000
      [ $n = 20 ] && steps=8000
      [ $t = planar_reach ] && steps=$((steps * 4))
      "$here/quiet.sh" "r$r $t N=$n" -- "$bin" bench-env --task $t --segments $n --threads 1 --rounds 1 --steps $steps | grep -v '^{'
    done
  done
done
