#!/usr/bin/env bash
# bench-train: the learner against the physics on one thread, and the
# rollout workers on two threads (3 rounds each).
#   train_baseline.sh BIN [LABEL]
# (train_modes_*.log were taken before issue 29 with `--modes sync,workers,overlap`;
# today's bench-train measures the one path, the rollout workers.)
set -euo pipefail
bin=$1; label=${2:-$(basename "$1")}
here=$(cd "$(dirname "$0")" && pwd)
"$here/quiet.sh" "$label r1 reach N=2 one thread" -- "$bin" bench-train --task planar_reach --segments 2 --threads 1 --rounds 3 --steps 204800
for t in "planar_reach 2 409600" "planar_reach 15 204800" "block_push 5 204800" "block_push 10 102400"; do
  set -- $t
  "$here/quiet.sh" "$label r1 $1 N=$2" -- "$bin" bench-train --task $1 --segments $2 --threads 2 --rounds 3 --steps $3
done
