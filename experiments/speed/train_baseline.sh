#!/usr/bin/env bash
# bench-train: the learner against the physics on one thread, and the
# rollout modes on two threads (3 rounds each, modes alternating within a round).
#   train_baseline.sh BIN [LABEL]
set -euo pipefail
bin=$1; label=${2:-$(basename "$1")}
here=$(cd "$(dirname "$0")" && pwd)
"$here/quiet.sh" "$label r1 reach N=2 one thread sync" -- "$bin" bench-train --task planar_reach --segments 2 --threads 1 --modes sync --rounds 3 --steps 204800
for t in "planar_reach 2 409600" "planar_reach 15 204800" "block_push 5 204800" "block_push 10 102400"; do
  set -- $t
  "$here/quiet.sh" "$label r1 $1 N=$2 modes" -- "$bin" bench-train --task $1 --segments $2 --threads 2 --modes sync,workers,overlap --rounds 3 --steps $3
done
