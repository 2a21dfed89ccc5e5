"""The one JSON encoding of shimmy's results.

`to_json_data` turns results into plain JSON data: dicts (keys as strings), lists (from tuples and
numpy arrays), numbers (numpy scalars as Python numbers, bools as bools), complex numbers as
{"re": .., "im": ..}, non-finite floats as null (JSON has no NaN), objects with `to_dict()`
through it. Anything else raises TypeError, or goes through `default` where the caller gives one
(the report: `str`). `dumps` and `write_json` (atomic) use it; files and stdout alike.
"""
from __future__ import annotations

import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Callable

import numpy as np

from bikes.atomic_files import write_text


def to_json_data(obj: Any, default: Callable[[Any], Any] | None = None) -> Any:
    """Plain JSON data (see the module doc)."""
    if isinstance(obj, Mapping):
        return {str(k): to_json_data(v, default) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_json_data(v, default) for v in obj]
    if isinstance(obj, np.ndarray):
        return [to_json_data(v, default) for v in obj.tolist()]
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        x = float(obj)
        return x if math.isfinite(x) else None
    if isinstance(obj, (complex, np.complexfloating)):
        return {"re": to_json_data(obj.real), "im": to_json_data(obj.imag)}
    if obj is None or isinstance(obj, str):
        return obj
    if callable(getattr(obj, "to_dict", None)):
        return to_json_data(obj.to_dict(), default)
    if default is not None:
        return to_json_data(default(obj))
    raise TypeError(f"{type(obj).__name__} ({obj!r:.60}) is not JSON data")


def dumps(obj: Any, default: Callable[[Any], Any] | None = None, **kwargs) -> str:
    """JSON text of `obj` (`to_json_data`; keyword arguments go to `json.dumps`, e.g. indent)."""
    return json.dumps(to_json_data(obj, default), allow_nan=False, **kwargs)


def write_json(path, obj: Any, indent: int | None = 1, default: Callable[[Any], Any] | None = None) -> Path:
    """`obj` as a JSON file, written atomically (`bikes.atomic_files`)."""
    return write_text(Path(path), dumps(obj, default, indent=indent))
