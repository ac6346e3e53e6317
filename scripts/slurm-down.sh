#!/usr/bin/env bash
# Stops the one-node SLURM cluster scripts/slurm-up.sh started: exactly the
# pids it recorded in STATE/pids (default /tmp/cc-slurm, or $1), nothing else.
set -uo pipefail
state="${1:-/tmp/cc-slurm}"
[ -s "$state/pids" ] || { echo "slurm-down: no cluster recorded in $state"; exit 0; }
sudo_cmd=""
[ "$(id -u)" -eq 0 ] || sudo_cmd="sudo"
pids=$(tac "$state/pids")
for pid in $pids; do
  kill -0 "$pid" 2>/dev/null && $sudo_cmd kill -TERM "$pid"
done
for _ in $(seq 100); do
  alive=""
  for pid in $pids; do kill -0 "$pid" 2>/dev/null && alive="$alive $pid"; done
  [ -z "$alive" ] && break
  sleep 0.1
done
for pid in $alive; do $sudo_cmd kill -KILL "$pid" 2>/dev/null; done
rm -f "$state/pids"
echo "slurm-down: stopped $(echo $pids)"
