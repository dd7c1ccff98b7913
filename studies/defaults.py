"""The defaults of dataclass fields and keyword arguments, read where they are defined.

The CLI's option defaults and the studies' notes take their values from here, so that a value
lives in one place: the dataclass field or the function signature that owns it.
"""

from __future__ import annotations

import dataclasses
import inspect
from collections.abc import Callable
from typing import Any


def field_default(cls: type, name: str) -> Any:
    """The default of the dataclass field ``cls.name`` (its ``default_factory`` called).

    The CLI takes its option defaults from here, so that ``--help`` shows the library's values.

    Raises:
        LookupError: ``cls`` has no such field, or the field has no default.
    """
    for f in dataclasses.fields(cls):
        if f.name != name:
            continue
        if f.default is not dataclasses.MISSING:
            return f.default
        if f.default_factory is not dataclasses.MISSING:
            return f.default_factory()
        break
    raise LookupError(f"{cls.__name__}.{name} is no dataclass field with a default")


def keyword_default(func: Callable[..., Any], name: str) -> Any:
    """The default of the keyword argument ``name`` of ``func``.

    Raises:
        LookupError: ``func`` has no such argument, or it has no default.
    """
    param = inspect.signature(func).parameters.get(name)
    if param is None or param.default is inspect.Parameter.empty:
        raise LookupError(f"{func.__name__}() has no argument {name!r} with a default")
    return param.default


__all__ = ["field_default", "keyword_default"]
