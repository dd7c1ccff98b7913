"""Frozen dataclasses that hold NumPy arrays: store read-only copies once, after the checks."""

from __future__ import annotations

import numpy as np


def freeze(obj: object, **arrays: np.ndarray | None) -> None:
    """Store each array on a frozen dataclass instance, made read-only (``None`` stays ``None``).

    Called at the end of ``__post_init__``, after the arrays were checked, so that nobody
    changes a validated array in place.
    """
    for name, value in arrays.items():
        if value is not None:
            value.setflags(write=False)
        object.__setattr__(obj, name, value)
