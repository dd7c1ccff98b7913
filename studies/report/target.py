"""The report's target folder: checked first, locked, built aside, swapped in when complete.

A report is never written into its target folder directly. :func:`staged_folder`

1. checks the target before any work starts: it must be a folder or not exist yet, be
   writable, and its parent must be creatable and writable (the lock and the staging folder
   live there). Each problem is an :class:`~models.exceptions.InputError` naming the folder
   and the reason;
2. locks the target: an ``fcntl.flock`` on ``.<name>.lock`` beside it, non-blocking, so that a
   second report into the same folder fails at once, naming the holder's pid;
3. yields a staging folder ``.<name>.staging-<pid>`` beside the target (the same parent: the
   swap is a rename on one file system);
4. when the body completes, carries the target's files that the new report did not write over
   into the staging folder (hard links, so the target stays untouched until the swap: the
   benchmark's ``performance.*`` when it is skipped, a user's own files), then swaps: target →
   backup, staging → target, backup removed. Ctrl-C is deferred during the swap;
5. on an interrupt or an error, removes the staging folder (and the parent folders it
   created): the target stays as it was, file for file and byte for byte.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import shutil
import signal
import stat
from collections.abc import Iterator
from pathlib import Path

from spraybench.models.exceptions import InputError

#: The library's name of the report folder in its input errors (the CLI maps it to ``--out``).
FIELD = "out_dir"
_DEFERRED = {signal.SIGINT, signal.SIGTERM}


def _refuse(target: Path, reason: str) -> InputError:
    return InputError(FIELD, f"{target}: {reason}")


def _beside(target: Path, kind: str) -> Path:
    """A hidden sibling of the target: ``.<name>.<kind>``."""
    return target.parent / f".{target.name}.{kind}"


@contextlib.contextmanager
def _signals_deferred() -> Iterator[None]:
    """Hold SIGINT and SIGTERM until the block is done (a swap or a clean-up is never cut)."""
    old = signal.pthread_sigmask(signal.SIG_BLOCK, _DEFERRED)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def _make_parents(target: Path) -> list[Path]:
    """Create the target's missing parent folders; return them, deepest first."""
    missing = [p for p in target.parents if not p.exists()]
    existing = next(p for p in target.parents if p.exists())
    if not existing.is_dir():
        raise _refuse(target, f"cannot create it: {existing} is a file, not a folder")
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise _refuse(target, f"cannot create its folder {target.parent}: "
                              f"{err.strerror or err}") from err
    return missing


def _check_target(target: Path) -> None:
    """Refuse a target that is not a folder, is read-only or holds the current folder."""
    if target.parent == target:
        raise _refuse(target, "the root folder cannot be a report folder; give a subfolder")
    if target.exists() and not target.is_dir():
        raise _refuse(target, "is a file, not a folder; give a folder (existing or new)")
    if target.is_dir() and not os.access(target, os.W_OK | os.X_OK):
        raise _refuse(target, "is read-only; make it writable or give another folder")
    cwd = Path.cwd().resolve()
    if cwd == target or target in cwd.parents:
        raise _refuse(target, "holds the current folder, and the report replaces the folder "
                              "when it is complete; run from elsewhere or give another folder")


def _read_pid(fd: int) -> int | None:
    os.lseek(fd, 0, os.SEEK_SET)
    text = os.read(fd, 32).decode("ascii", "replace").strip()
    return int(text) if text.isdigit() else None


@contextlib.contextmanager
def _locked(target: Path) -> Iterator[None]:
    """Hold the exclusive lock of ``target``; refuse at once when another run holds it."""
    path = _beside(target, "lock")
    while True:
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
        except OSError as err:
            raise _refuse(target, f"cannot write beside it in {target.parent} (the lock and "
                                  f"the staging folder go there): {err.strerror or err}") from err
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            pid = _read_pid(fd)
            os.close(fd)
            holder = f" (pid {pid})" if pid else ""
            raise _refuse(target, f"another report is writing this folder{holder}, "
                                  f"locked by {path}; wait for it to finish or give another "
                                  "folder") from None
        with contextlib.suppress(FileNotFoundError):
            if os.stat(path).st_ino == os.fstat(fd).st_ino:
                break  # else the holder removed the file between our open and our lock
        os.close(fd)
    try:
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode("ascii"))
        yield
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(path)  # while holding the lock, so that no one locks a removed file
        os.close(fd)


def _carry_over(old: Path, new: Path) -> None:
    """Link every entry of ``old`` that ``new`` lacks into ``new`` (recursively)."""
    for entry in os.scandir(old):
        dst = new / entry.name
        if entry.is_dir(follow_symlinks=False):
            if not os.path.lexists(dst):
                dst.mkdir()
                shutil.copymode(entry.path, dst)
            if dst.is_dir() and not dst.is_symlink():
                _carry_over(Path(entry.path), dst)
        elif not os.path.lexists(dst):
            try:
                os.link(entry.path, dst, follow_symlinks=False)
            except OSError:
                shutil.copy2(entry.path, dst, follow_symlinks=False)


def _swap(staging: Path, target: Path) -> None:
    """Put the complete ``staging`` in the place of ``target`` (two renames)."""
    if not target.exists():
        os.rename(staging, target)
        return
    _carry_over(target, staging)
    os.chmod(staging, stat.S_IMODE(target.stat().st_mode))
    backup = _beside(target, f"backup-{os.getpid()}")
    os.rename(target, backup)
    try:
        os.rename(staging, target)
    except BaseException:
        os.rename(backup, target)
        raise
    shutil.rmtree(backup, ignore_errors=True)


def _recover(target: Path) -> None:
    """Clear what a killed run left beside the target (called under the lock).

    A staging folder is removed; a backup is put back when the target is missing (a run
    killed between the two renames of the swap), else removed.
    """
    for left in sorted(target.parent.glob(f".{target.name}.staging-*")):
        shutil.rmtree(left, ignore_errors=True)
    for left in sorted(target.parent.glob(f".{target.name}.backup-*")):
        if not target.exists():
            os.rename(left, target)
        else:
            shutil.rmtree(left, ignore_errors=True)


@contextlib.contextmanager
def staged_folder(out_dir: str | Path) -> Iterator[Path]:
    """Check and lock the folder ``out_dir``, yield a staging folder, swap it in at the end.

    Args:
        out_dir: the target folder (created when missing; a symbolic link is followed).

    Yields:
        The empty staging folder beside the target, into which the body writes everything.

    Raises:
        InputError: (``out_dir``) the target is a file, read-only, cannot be created, holds the
            current folder, or another run holds its lock; raised before the body runs.
    """
    target = Path(out_dir).expanduser().absolute()
    try:
        target = target.resolve()
        _check_target(target)
        created = _make_parents(target)
    except (OSError, RuntimeError) as err:  # a folder on the way that we may not read
        raise _refuse(target, f"cannot check it: {getattr(err, 'strerror', None) or err}"
                      ) from err
    try:
        with _locked(target):
            _recover(target)
            staging = _beside(target, f"staging-{os.getpid()}")
            try:
                staging.mkdir()
            except OSError as err:
                raise _refuse(target, f"cannot create the staging folder {staging}: "
                                      f"{err.strerror or err}") from err
            try:
                yield staging
                with _signals_deferred():
                    _swap(staging, target)
            finally:
                with _signals_deferred():
                    shutil.rmtree(staging, ignore_errors=True)
    except BaseException:
        with _signals_deferred():
            for folder in created:
                with contextlib.suppress(OSError):
                    folder.rmdir()  # only when still empty
        raise
