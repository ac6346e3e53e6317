#!/usr/bin/env bash
# As articulated.sh, on trained policies' actions (the contact a training
# run pays for: the arm on the block, the fingers on the cube): pushing and
# the hand at N = 5 / 10 / 20, the binary without the mass matrix against
# the binary before it, alternating within every (task, N), 3 rounds
# (quiet.sh around every run). A pushing run folder written before the
# block's island keeps `resting_island: false` in its config, so the new
# binary is given the island over it (the new default):
#   articulated_policy.sh NEW_BIN OLD_BIN PUSH_RUN HAND_RUN
set -euo pipefail
new=$1 old=$2 push=$3 hand=$4
here=$(cd "$(dirname "$0")" && pwd)
island=$(mktemp --suffix=.yaml); printf 'physics:\n  resting_solver: null\n  resting_island: true\n' > "$island"
for r in $(seq 1 "${ROUNDS:-3}"); do
  for n in 5 10 20; do
    "$here/quiet.sh" "new r$r push-policy N=$n" -- "$new" bench-env --task block_push --segments $n --threads 1 --rounds 1 --run "$push" --config "$island" | grep -v '^{'
    "$here/quiet.sh" "old r$r push-policy N=$n" -- "$old" bench-env --task block_push --segments $n --threads 1 --rounds 1 --run "$push" | grep -v '^{'
    "$here/quiet.sh" "new r$r hand-policy N=$n" -- "$new" bench-env --task in_hand_manipulation --segments $n --threads 1 --rounds 1 --run "$hand" | grep -v '^{'
    "$here/quiet.sh" "old r$r hand-policy N=$n" -- "$old" bench-env --task in_hand_manipulation --segments $n --threads 1 --rounds 1 --run "$hand" | grep -v '^{'
  done
done
rm -f "$island"
