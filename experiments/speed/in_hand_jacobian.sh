#!/usr/bin/env bash
# The hand's constraint solve under contact (issue 33): contact islands (the
# default) against the whole hand's Newton solve, each with MuJoCo's "auto"
# Jacobian (dense below 60 dofs: the whole hand at N <= 5) and a sparse one,
# on a trained policy's actions (~80 % of steps touching) and on random
# ones, one thread, alternating within every round, 3 rounds (quiet.sh
# around every run):
#   in_hand_jacobian.sh BIN RUN
set -euo pipefail
bin=$1; run=$2
here=$(cd "$(dirname "$0")" && pwd)
dir=$(mktemp -d)
printf 'physics:\n  resting_island: true\n  jacobian: auto\n' > "$dir/islands-auto.yaml"
printf 'physics:\n  resting_island: true\n  jacobian: sparse\n' > "$dir/islands-sparse.yaml"
printf 'physics:\n  resting_island: false\n  jacobian: auto\n' > "$dir/whole-auto.yaml"
printf 'physics:\n  resting_island: false\n  jacobian: sparse\n' > "$dir/whole-sparse.yaml"
for r in 1 2 3; do
  for n in 2 5 10; do
    for c in islands-auto islands-sparse whole-auto whole-sparse; do
      "$here/quiet.sh" "$c policy r$r hand N=$n" -- "$bin" bench-env --task in_hand_manipulation --segments $n --threads 1 --rounds 1 --run "$run" --config "$dir/$c.yaml" | grep -v '^{'
      "$here/quiet.sh" "$c random r$r hand N=$n" -- "$bin" bench-env --task in_hand_manipulation --segments $n --threads 1 --rounds 1 --steps 12000 --config "$dir/$c.yaml" | grep -v '^{'
    done
  done
done
rm -rf "$dir"
