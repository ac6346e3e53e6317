#!/usr/bin/env bash
# Stops the one-node SLURM cluster scripts/slurm-up.sh started: exactly the
# processes it recorded in STATE/pids (default /tmp/cc-slurm, or $1), each
# only while its pid still runs the program recorded with it; nothing else.
set -uo pipefail
state="${1:-/tmp/cc-slurm}"
[ -s "$state/pids" ] || { echo "slurm-down: no cluster recorded in $state"; exit 0; }
sudo_cmd=""
[ "$(id -u)" -eq 0 ] || sudo_cmd="sudo"
ours() { [ "$(cat "/proc/$1/comm" 2>/dev/null)" = "$2" ]; }
# slurmd, slurmctld, then munged: the reverse of the start order.
mapfile -t lines < <(tac "$state/pids")
for line in "${lines[@]}"; do
  read -r pid name <<<"$line"
  ours "$pid" "$name" && $sudo_cmd kill -TERM "$pid"
done
for _ in $(seq 100); do
  alive=0
  for line in "${lines[@]}"; do
    read -r pid name <<<"$line"
    ours "$pid" "$name" && alive=1
  done
  [ "$alive" -eq 0 ] && break
  sleep 0.1
done
for line in "${lines[@]}"; do
  read -r pid name <<<"$line"
  ours "$pid" "$name" && $sudo_cmd kill -KILL "$pid"
done
rm -f "$state/pids"
echo "slurm-down: stopped $(printf '%s ' "${lines[@]}")"
