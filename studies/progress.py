"""Progress reporting: a tqdm bar on a terminal, plain lines otherwise (CI, logs)."""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterable, Iterator
from typing import Any, TypeVar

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


def progress_callback(desc: str, *, enabled: bool = True) -> Callable[[int, int], None]:
    """A ``callback(done, total)`` for library loops that report progress themselves.

    On a TTY it drives a tqdm bar; elsewhere it prints a plain line at every 10 % step.
    """
    state: dict[str, Any] = {"bar": None, "tenth": -1}

    def update(done: int, total: int) -> None:
        if not enabled or QUIET or total <= 0:
            return
        if sys.stderr.isatty():
            from tqdm import tqdm

            if state["bar"] is None:
                state["bar"] = tqdm(total=total, desc=desc, leave=False)
            bar = state["bar"]
            bar.update(done - bar.n)
            if done >= total:
                bar.close()
            return
        tenth = 10 * done // total
        if tenth != state["tenth"]:
            state["tenth"] = tenth
            print(f"{desc}: {done}/{total}", file=sys.stderr, flush=True)

    return update
