"""The ``config`` argument shared by the single and the vector env."""

from __future__ import annotations

import json
import math
import os
from typing import Any, Mapping, Optional, Tuple, Union

ConfigArg = Union[None, str, "os.PathLike[str]", Mapping[str, Any]]


def _finite(value: Any, where: str) -> None:
    if isinstance(value, float) and not math.isfinite(value):
        raise ValueError(f"config field {where} = {value} is not finite")
    if isinstance(value, Mapping):
        for k, v in value.items():
            _finite(v, f"{where}.{k}" if where else str(k))


def split_config(config: ConfigArg) -> Tuple[Optional[str], Optional[str]]:
    """(yaml text, file path) for the Rust core: a mapping becomes JSON
    (which is YAML), merged over the task's defaults like a ``--config``
    file; a path is read by Rust with the CLI's rules."""
    if config is None:
        return None, None
    if isinstance(config, (str, os.PathLike)):
        return None, os.fspath(config)
    if isinstance(config, Mapping):
        _finite(config, "")
        try:
            return json.dumps(dict(config)), None
        except TypeError as e:
            raise ValueError(f"config: {e}") from e
    raise ValueError(
        f"config must be a path to a YAML file or a mapping, not {type(config).__name__}"
    )
