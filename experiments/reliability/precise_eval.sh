#!/usr/bin/env bash
# Every run of a compare folder evaluated again on one shared, large episode set:
#   precise_eval.sh COMPARE_DIR SEGMENTS EPISODES EVAL_SEED [CHECKPOINT_NAME]
# prints one JSON line per run (prefixed by its folder) and a markdown table with
# each share's binomial standard error. The runs' own final evaluations use
# 200 episodes on a per-seed episode set (eval seed 10000 + seed), so two
# policies' figures differ by the draw of targets as well as by the policies.
set -euo pipefail
dir=$1 n=$2 episodes=$3 eval_seed=$4 ckpt=${5:-best.safetensors}
bin=${BIN:-$(cd "$(dirname "$0")/../.." && pwd)/target/release/complexity-curriculum}
printf '| run | success at N=%s (%s episodes, eval seed %s) | standard error |\n|---|---|---|\n' "$n" "$episodes" "$eval_seed"
for run in "$dir"/*-seed*/; do
  run=${run%/}
  line=$("$bin" eval --run "$run" --checkpoint "$run/checkpoints/$ckpt" --segments "$n" \
    --episodes "$episodes" --seed "$eval_seed" 2>/dev/null | tail -1)
  echo "$(basename "$run") $line" >&2
  python3 - "$(basename "$run")" "$line" "$episodes" <<'PY'
import json, math, sys
name, line, episodes = sys.argv[1], json.loads(sys.argv[2]), int(sys.argv[3])
p = line["success_rate"]
print(f"| {name} | {100 * p:.1f} % | {100 * math.sqrt(p * (1 - p) / episodes):.1f} |")
PY
done
