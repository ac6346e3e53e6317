#!/usr/bin/env bash
# Issue 33 (this stop): the contact islands' velocity stage cut to the rows'
# reference acceleration and their contacts copied from the scene's step
# (NEW, 115cf96) against the binary of 1d5d2dd (OLD), both at
# their defaults, one thread, random actions, resets included: the hand at
# N = 2 / 5 / 10 / 20 and pushing (whose resting block is an island) at
# N = 2 / 5, the two binaries alternating within every (task, N), 3 rounds
# (ROUNDS=k for k; quiet.sh around every run):
#   island_contacts.sh NEW_BIN OLD_BIN
# Medians: summarize.py island_contacts.log.
set -euo pipefail
new=$1 old=$2
here=$(cd "$(dirname "$0")" && pwd)
for r in $(seq 1 "${ROUNDS:-3}"); do
  for t in in_hand_manipulation block_push; do
    for n in 2 5 10 20; do
      [ $t = block_push ] && [ $n -gt 5 ] && continue
      steps=20000; [ $n = 20 ] && steps=8000
      "$here/pair.sh" "$new" "$old" "r$r $t N=$n" --task $t --segments $n --threads 1 --rounds 1 --steps $steps
    done
  done
done
