#!/bin/bash
# Issue 22: baseline (main before the learner merge) vs current learner, alternating, one env thread, sync.
# (Binaries from before issue 29: today's bench-train has no --modes; one env thread is one worker.)
for r in 1 2 3; do
  for b in base:/work/wt/learner-baseline-bin new:/work/runs/cc-v3; do
    name=${b%%:*}; bin=${b#*:}
    for t in "planar_reach 2 102400" "block_push 5 61440"; do set -- $t
      echo "== round $r $name $1 N=$2"; head -1 /proc/stat
      nice -n -15 $bin bench-train --task $1 --segments $2 --threads 1 --modes sync --rounds 1 --steps $3 2>&1 | grep -v "^{" | grep -E "sync|main"
    done
  done
done
for r in 1 2; do nice -n -15 /work/runs/cc-v3 bench-update --task planar_reach --threads 1,2 2>&1 | head -3; nice -n -15 /work/runs/cc-v3 bench-update --task block_push --threads 1,2 2>&1 | head -3; done
echo finished
