"""Progress reporting: a tqdm bar on a terminal, plain lines otherwise (CI, logs)."""

from __future__ import annotations

import sys
from collections.abc import Iterable, Iterator
from typing import TypeVar

T = TypeVar("T")

#: Set in the report's worker processes: their inner loops stay silent (the parent shows one
#: bar or line per study).
QUIET = False


def progress(items: Iterable[T], *, desc: str, total: int | None = None,
             enabled: bool = True) -> Iterator[T]:
    """Iterate over ``items`` showing progress on stderr.

    On a TTY this is a tqdm bar; elsewhere one plain line per item (``desc: k/total``).
    """
    if not enabled or QUIET:
        yield from items
        return
    if total is None and hasattr(items, "__len__"):
        total = len(items)  # type: ignore[arg-type]
    if sys.stderr.isatty():
        from tqdm import tqdm

        yield from tqdm(items, desc=desc, total=total, leave=False)
        return
    for k, item in enumerate(items, start=1):
        print(f"{desc}: {k}/{total if total is not None else '?'}", file=sys.stderr, flush=True)
        yield item
