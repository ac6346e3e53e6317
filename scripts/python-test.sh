#!/usr/bin/env bash
# The Python package's tests (python/tests): a venv (python/.venv, kept
# between runs; CC_PY_VENV to put it elsewhere) with maturin, gymnasium,
# numpy, pytest, mcap and mujoco (the official package, which the committed
# scenes' test loads them in) from PyPI, the package built into it with
# `maturin develop --release` in the workspace's target dir, then pytest.
# The parity and recording tests compare against the CLI binary that
# `cargo test --release` builds (built here when missing).
#
# Cost: the package's dependency tree is compiled once more than the CLI's
# (pyo3's and numpy's features change shared crates' builds: syn, num-*),
# incremental afterwards.
set -euo pipefail
cd "$(dirname "$0")/.."
venv="${CC_PY_VENV:-python/.venv}"
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
fi
venv="$(cd "$venv" && pwd)"
"$venv/bin/python" -m pip install -q --disable-pip-version-check \
  "maturin>=1.7,<2" "gymnasium>=1.1" numpy pytest mcap mujoco
# The same build as scripts/test.sh's, so nothing is compiled when it ran.
cargo test --release --no-run
target_dir="$(cargo metadata --format-version 1 --no-deps |
  "$venv/bin/python" -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')"
export CC_BIN="$target_dir/release/complexity-curriculum"
(cd python && VIRTUAL_ENV="$venv" "$venv/bin/maturin" develop --release)
"$venv/bin/python" -m pytest python/tests -q "$@"
