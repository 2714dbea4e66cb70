"""JSON-ready values: the one helper every writer of a JSON file, a log's metadata or a
spec's settings goes through.

``plain(value)`` copies a value into dicts (string keys), lists, str, int, float, bool and
None: numpy arrays become lists, numpy scalars Python numbers, tuples lists. Floats keep
their value, NaN included, so that a setting reaches the C++ validation unchanged and a log's
metadata reads back as it was written (Python's json reads NaN).

``plain(value, strict=True)`` also turns every non-finite float into None: strict JSON, which
has no NaN or infinity, for files other programs read (timing.json). ``finite_or_none(x)``
does the same to one number (the improvements of Table III, undefined below a floor).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np


def finite_or_none(x: Any) -> Any:
    """None for a non-finite float, x otherwise."""
    return None if isinstance(x, float) and not math.isfinite(x) else x


def plain(value: Any, *, strict: bool = False) -> Any:
    """A copy of ``value`` made of JSON types only (see the module's doc); with ``strict``,
    non-finite floats become None."""
    if isinstance(value, np.ndarray):
        return plain(value.tolist(), strict=strict)
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float):
        return finite_or_none(value) if strict else value
    if isinstance(value, (list, tuple)):
        return [plain(v, strict=strict) for v in value]
    if isinstance(value, Mapping):
        return {str(k): plain(v, strict=strict) for k, v in value.items()}
    return value


def read_json(path: Path, command: str) -> Any:
    """The parsed file; ValueError (one line, naming the command and the file) when it is not
    valid JSON: a corrupted result directory."""
    try:
        return json.loads(Path(path).read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise ValueError(f"{command}: {path} is not valid JSON ({e}); the directory is corrupted: run the command again") from None
