#!/bin/sh
# Learning per step with ppo.overlap on vs off (issue: both cores busy).
# usage: experiments/overlap/run.sh TASK STEPS SEEDS...   (BIN overrides the binary)
# Trains TASK at N=5 with each setting and seed into /tmp/overlap/, evaluates
# 500 fresh episodes at N=5 (seed 1), appends to experiments/overlap/results.csv.
set -e
TASK=$1; STEPS=$2; shift 2
BIN=${BIN:-./target/release/complexity-curriculum}
mkdir -p /tmp/overlap
for SEED in "$@"; do
  for MODE in off on; do
    OUT=/tmp/overlap/$TASK-$MODE-$SEED
    rm -rf "$OUT"
    L0=$(cut -d' ' -f1 /proc/loadavg)
    $BIN train --task "$TASK" --segments 5 --steps "$STEPS" --seed "$SEED" \
      --config experiments/configs/overlap_$MODE.yaml --out "$OUT" > "$OUT.log" 2>&1
    L1=$(cut -d' ' -f1 /proc/loadavg)
    SUMMARY=$(grep "steps in" "$OUT.log" | tail -1)
    EV=$($BIN eval --run "$OUT" --segments 5 --episodes 500 --seed 1 2>/dev/null | tail -1)
    SR=$(echo "$EV" | sed -n 's/.*"success_rate":\([0-9.e-]*\).*/\1/p')
    RET=$(echo "$EV" | sed -n 's/.*"mean_return":\([0-9.e-]*\).*/\1/p')
    WALL=$(echo "$SUMMARY" | sed -n 's/.* steps in \([0-9]*\) s.*/\1/p')
    echo "$TASK,$MODE,$SEED,$STEPS,$WALL,$SR,$RET,$L0,$L1" >> experiments/overlap/results.csv
    echo "$TASK overlap=$MODE seed=$SEED wall=${WALL}s success=$SR return=$RET load=$L0->$L1"
  done
done
