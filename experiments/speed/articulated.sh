#!/usr/bin/env bash
# Issue 36 item 3 (and issue 33's hand): the step without the mass matrix
# (the articulated-body solve wherever no whole-scene row needs M; pushing's
# block on its own contact island) against the binary before it, both at
# their defaults, one thread, random actions, resets included, the two
# binaries alternating within every (task, N), tasks and N alternating
# within every round, 3 rounds (ROUNDS=k for k; quiet.sh around every run):
#   articulated.sh NEW_BIN OLD_BIN
# Prints one `== LABEL` line and one `env steps/s` line per run; the
# medians are `summarize.py articulated.log`.
set -euo pipefail
new=$1 old=$2
here=$(cd "$(dirname "$0")" && pwd)
for r in $(seq 1 "${ROUNDS:-3}"); do
  for n in 2 5 10 20; do
    for t in planar_reach block_push in_hand_manipulation; do
      steps=40000
      [ $n = 10 ] && steps=20000
      [ $n = 20 ] && steps=8000
      [ $t = planar_reach ] && steps=$((steps * 4))
      "$here/pair.sh" "$new" "$old" "r$r $t N=$n" --task $t --segments $n --threads 1 --rounds 1 --steps $steps
    done
  done
done
