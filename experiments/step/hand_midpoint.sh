#!/bin/bash
# The hand's step judge under another spring-midpoint correction c (issue 33):
#   experiments/step/hand_midpoint.sh BIN C N SEED DT
# prints one line: the fingers' RMS / max error (mm), the cube's, the yaw's (deg) and the verdict
# against the 0.1 ms reference (which has no correction: the same physics for every c).
# The logs beside it were made with
#   for c in ..; for n in ..; for s in 0 20 100 200 300 400; hand_midpoint.sh BIN $c $n $s $dt
# two at a time (`xargs -P 2`; a judge's figures do not depend on the machine's load).
set -euo pipefail
bin=$1; c=$2; n=$3; s=$4; dt=$5
cfg=$(mktemp --suffix=.yaml)
trap 'rm -f "$cfg"' EXIT
printf "physics:\n  spring_midpoint: %s\n  physics_dt_s: %s\n" "$c" "$dt" > "$cfg"
"$bin" fidelity --task in_hand_manipulation --segments "$n" --dt "$dt" --seed "$s" --config "$cfg" 2>/dev/null |
  grep '^{' | python3 -c '
import json, sys
d = json.load(sys.stdin)
print("c=%s N=%s seed=%s dt=%s fingers %.3f / %.3f mm, cube %.3f / %.3f mm, yaw %.3f / %.3f deg, faithful %s" % (
    sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], d["backbone_rms_mm"], d["backbone_max_mm"],
    d["block_rms_mm"], d["block_max_mm"], d["yaw_rms_deg"], d["yaw_max_deg"], d["faithful"]))' "$c" "$n" "$s" "$dt"
