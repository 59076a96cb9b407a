"""JSON-safe values: what `json.dumps(..., allow_nan=False)` accepts (the CLI's `--json` and the HTML reports)."""

from __future__ import annotations

import math
from typing import Any


def json_safe(obj: Any) -> Any:
    """`obj` with dicts and lists/tuples walked, numpy arrays and scalars as Python lists and numbers, and
    non-finite floats (NaN, +/-inf) as None (JSON has no NaN)."""
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, dict):
        return {k: json_safe(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [json_safe(v) for v in obj]
    if hasattr(obj, "tolist"):
        return json_safe(obj.tolist())
    return obj
