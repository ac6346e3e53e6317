#!/usr/bin/env bash
# Issue 35: the defaults and five learner levers on tuning seeds 1-8, the
# curriculum arm, 1000 evaluation episodes per run (a 1.6-point standard error
# at 40 %), one sweep after another:
#   obstacle_levers.sh [LEVER...]     (default: default hold10 logstd05 ent envs64 lambda099;
#   LEVER is a configs/obstacle_LEVER.yaml, or default)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bin=${BIN:-$root/target/release/complexity-curriculum}
levers=("$@"); [ ${#levers[@]} -gt 0 ] || levers=(default hold10 logstd05 ent envs64 lambda099)
for lever in "${levers[@]}"; do
  config=(); [ "$lever" = default ] || config=(--config "$root/experiments/reliability/configs/obstacle_$lever.yaml")
  "$bin" compare --task planar_reach_obstacle --arms curriculum --seeds 1-8 --steps 2500000 \
    --episodes 1000 "${config[@]}" --out "$root/runs/tune-obstacle-lever-$lever"
done
