"""Shared fixtures: the CLI binary the parity and recording tests compare
against (``CC_BIN``, else the workspace's release build)."""

from __future__ import annotations

import os
import pathlib

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def cli_bin() -> pathlib.Path:
    """The ``complexity-curriculum`` binary. ``scripts/python-test.sh`` sets
    ``CC_BIN``; a ``CC_BIN`` that does not exist fails rather than skips."""
    given = os.environ.get("CC_BIN")
    if given:
        path = pathlib.Path(given)
        assert path.is_file(), f"CC_BIN={given} does not exist"
        return path
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    path = target / "release" / "complexity-curriculum"
    if not path.is_file():
        pytest.skip(f"no CLI binary at {path} (build it with cargo build --release, or set CC_BIN)")
    return path
