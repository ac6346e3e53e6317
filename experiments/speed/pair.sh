#!/usr/bin/env bash
# One alternation of the speed scripts: the same bench-env run with NEW then
# OLD, each under quiet.sh, labelled "new LABEL" / "old LABEL":
#   pair.sh NEW_BIN OLD_BIN LABEL BENCH_ENV_ARGS...
set -euo pipefail
new=$1 old=$2 label=$3; shift 3
here=$(cd "$(dirname "$0")" && pwd)
for which in new old; do
  bin=$new; [ "$which" = old ] && bin=$old
  "$here/quiet.sh" "$which $label" -- "$bin" bench-env "$@" | grep -v '^{'
done
