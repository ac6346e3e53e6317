#!/usr/bin/env bash
# The quiet-machine protocol (EXPERIMENTS.md, "Speed, measured on a quiet machine"):
#   quiet.sh LABEL -- COMMAND ARGS...
# Prints the machine's idle share over 3 s before, runs COMMAND once, then
# prints the CPU time the rest of the machine used while it ran (all CPUs'
# busy jiffies from /proc/stat minus the command's own user+sys): a figure
# measured beside other work says so here.
set -euo pipefail
label=$1; shift; [ "$1" = "--" ] && shift
busy() { awk '/^cpu /{print $2+$3+$4+$7+$8+$9, $5+$6}' /proc/stat; }
hz=$(getconf CLK_TCK)
read -r b0 i0 < <(busy); sleep 3; read -r b1 i1 < <(busy)
idle_before=$(awk -v b=$((b1-b0)) -v i=$((i1-i0)) 'BEGIN{printf "%.1f", 100*i/(b+i)}')
read -r s0 _ < <(busy)
t0=$(date +%s.%N)
own=$( { /usr/bin/time -f '%U %S' "$@" >/tmp/quiet.$$.out 2>/tmp/quiet.$$.err; } 2>&1 | tail -1 ) || true
tail -n1 /tmp/quiet.$$.err | grep -qE '^[0-9.]+ [0-9.]+$' && own=$(tail -n1 /tmp/quiet.$$.err)
t1=$(date +%s.%N)
read -r s1 _ < <(busy)
other=$(awk -v s=$((s1-s0)) -v hz=$hz -v own="$own" -v w=$(awk -v a=$t0 -v b=$t1 'BEGIN{print b-a}') \
  'BEGIN{split(own,o," "); printf "%.1f", 100*(s/hz-(o[1]+o[2]))/w}')
echo "== $label | idle before: ${idle_before}% | other work during: ${other}% of a core | $(date -u +%H:%M:%S)"
cat /tmp/quiet.$$.out
grep -v -E '^[0-9.]+ [0-9.]+$' /tmp/quiet.$$.err | tail -n 5 >&2 || true
rm -f /tmp/quiet.$$.out /tmp/quiet.$$.err
