#!/bin/sh
# usage: experiments/run.sh NAME CONFIG STEPS SEED
# Trains planar_reach at N=5 into /tmp/exp/NAME, evaluates 100 fresh episodes,
# and appends one line to experiments/results.csv. BIN=path overrides the binary
# (the comparison runs used a frozen copy, BIN=/tmp/exp/bin/cc).
set -e
NAME=$1; CFG=$2; STEPS=$3; SEED=${4:-0}
OUT=/tmp/exp/$NAME
rm -rf "$OUT"
L0=$(cut -d' ' -f1 /proc/loadavg)
START=$(date +%s.%N)
${BIN:-./target/release/complexity-curriculum} train --task planar_reach --segments 5 --steps "$STEPS" \
  --seed "$SEED" --config "$CFG" --out "$OUT" --threads ${THREADS:-2} > "$OUT.log" 2>&1
END=$(date +%s.%N)
L1=$(cut -d' ' -f1 /proc/loadavg)
EV=$(${BIN:-./target/release/complexity-curriculum} eval --run "$OUT" --segments 5 --episodes 100 --seed 12345 2>/dev/null | tail -1)
SR=$(echo "$EV" | sed -n 's/.*"success_rate":\([0-9.e-]*\).*/\1/p')
FD=$(echo "$EV" | sed -n 's/.*"mean_final_distance_cm":\([0-9.e-]*\).*/\1/p')
DT=$(grep -m1 physics_dt_s "$OUT/config.yaml" | awk '{print $2}')
LAST=$(tail -1 "$OUT/metrics.csv")
WALL=$(echo "$END - $START" | bc)
echo "$NAME,$CFG,$STEPS,$SEED,$WALL,$SR,$FD,$DT,$L0,$L1" >> experiments/results.csv
echo "$NAME wall=$WALL eval_success=$SR dist=$FD dt=$DT load=$L0->$L1"
tail -3 "$OUT.log"
