"""Plain Python values from NumPy, enum and mapping values, for JSON and YAML outputs.

The scoring harness, the training CLI and the paper reproduction write results, configs and
suites with :func:`to_plain`, so that every output file is written by the same conversion
(``json.dumps`` and ``yaml.safe_dump`` accept only builtins).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from enum import Enum
from typing import Any

import numpy as np

__all__ = ["to_plain"]


def to_plain(value: Any, *, finite: bool = False) -> Any:
    """``value`` with builtins only: mappings -> dicts (``str`` keys), sequences and arrays -> lists,
    NumPy scalars -> ``int``/``float``/``bool``, enums -> their values.

    ``finite=True`` also turns non-finite floats into ``None``, for strict JSON (``NaN`` and
    ``Infinity`` are not JSON). Other values are returned as they are.
    """
    if isinstance(value, Enum):
        return to_plain(value.value, finite=finite)
    if isinstance(value, Mapping):
        return {str(k): to_plain(v, finite=finite) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_plain(v, finite=finite) for v in value]
    if isinstance(value, (np.ndarray, np.generic)):
        return to_plain(value.tolist(), finite=finite)
    if finite and isinstance(value, float) and not math.isfinite(value):
        return None
    return value
