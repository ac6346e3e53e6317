#!/usr/bin/env bash
# The whole test suite, as CI runs it: installs what is missing, checks that
# every dependency is used, and runs `cargo test --release` inside a one-node
# SLURM cluster on localhost (for tests/sweep_slurm.rs), which is stopped on
# exit, pass or fail. CC_NO_SLURM=1 skips the cluster (its tests then say
# SKIPPED). Then the Python package's tests (scripts/python-test.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
./scripts/check-deps.sh
if [ "${CC_NO_SLURM:-0}" != 1 ]; then
  state="$(mktemp -d /tmp/cc-slurm-test.XXXXXX)"
  trap './scripts/slurm-down.sh "$state"' EXIT
  ./scripts/slurm-up.sh "$state"
  . "$state/env"
  export CC_SLURM=1
fi
cargo test --release
./scripts/python-test.sh
