"""Argument checks shared by the single and the vector env: each failure is
a ``ValueError`` that names the argument."""

from __future__ import annotations

import numbers
from typing import Any, Tuple

import numpy as np


def integer(value: Any, name: str) -> int:
    """``value`` as an int, refusing bools, floats and strings."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ValueError(f"{name} = {value!r} must be an integer")
    return int(value)


def actions(value: Any, shape: Tuple[int, ...], name: str) -> np.ndarray:
    """A C-contiguous float32 copy (or view) of ``value``, which must be a
    real floating array of ``shape``; finiteness is checked in Rust."""
    a = np.asarray(value)
    if a.dtype.kind != "f":
        raise ValueError(
            f"{name} has dtype {a.dtype}, expected a floating dtype (float32) in [-1, 1]"
        )
    if a.shape != shape:
        raise ValueError(f"{name} has shape {a.shape}, expected {shape}")
    return np.ascontiguousarray(a, dtype=np.float32)
