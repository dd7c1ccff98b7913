"""Files: atomic writes with the user's umask, and the decoding of users' text files.

**Writes.** Every file goes to a temporary name in the same directory, created with mode
``0o666`` so that the kernel applies the user's umask exactly as for a plain ``open(..., "w")``
(a file written under umask 022 is 0644, under 077 it is 0600), and is then renamed into place
with ``os.replace``. Nothing the workbench writes is ever left half-written. Used by the models
(knot files) and re-exported by :mod:`studies.io` for the report and the CLI: this is the one
implementation.

**Reads.** Users' files (knot CSV, robot TOML) are UTF-8, with or without the byte-order mark a
spreadsheet puts at the start of a "CSV UTF-8" file, and with LF or CRLF line ends
(:func:`decode_text`). :func:`visible` shows the invisible characters of a line in a one-line
message.
"""

from __future__ import annotations

import codecs
import os
import secrets
from pathlib import Path

#: Attempts at a fresh temporary name before giving up (names are 64 random bits).
TEMP_NAME_ATTEMPTS = 100
#: Byte-order marks of UTF-16 and UTF-32 text (what "Unicode text" exports start with).
WIDE_BOMS: tuple[tuple[bytes, str], ...] = (
    (codecs.BOM_UTF32_LE, "UTF-32"), (codecs.BOM_UTF32_BE, "UTF-32"),
    (codecs.BOM_UTF16_LE, "UTF-16"), (codecs.BOM_UTF16_BE, "UTF-16"),
)


def _create_temporary(path: Path) -> tuple[int, Path]:
    """Open a new temporary file beside ``path`` (mode 0o666 less the umask)."""
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0)
    for _ in range(TEMP_NAME_ATTEMPTS):
        tmp = path.parent / f".{path.name}.{secrets.token_hex(8)}.tmp"
        try:
            return os.open(tmp, flags, 0o666), tmp
        except FileExistsError:
            continue
    raise FileExistsError(f"no free temporary name beside {path}")


def atomic_write_bytes(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` via a temporary file and ``os.replace``.

    The file gets the mode a plain ``open(path, "wb")`` would give a new file: 0o666 less the
    user's umask.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = _create_temporary(path)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.replace(tmp, path)
    except BaseException:
        if tmp.exists():
            tmp.unlink()
        raise
    return path


def atomic_write_text(path: str | Path, text: str) -> Path:
    """Write UTF-8 text atomically (LF line endings)."""
    return atomic_write_bytes(path, text.encode("utf-8"))


def decode_text(data: bytes) -> str:
    """The text of a user's UTF-8 file: a leading byte-order mark removed, CRLF and CR as LF.

    Raises:
        UnicodeDecodeError: the bytes are not UTF-8; its ``reason`` is one line for the
            user (for UTF-16 or UTF-32 text, a wide byte-order mark, it says so) ending in
            how to fix it.
    """
    for bom, name in WIDE_BOMS:
        if data.startswith(bom):
            raise UnicodeDecodeError(name.lower(), data, 0, len(bom),
                                     f"the file is {name} text; save it as UTF-8 "
                                     "(for a spreadsheet: 'CSV UTF-8')")
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise UnicodeDecodeError(
            "utf-8", data, e.start, e.end,
            f"not UTF-8 text (byte 0x{data[e.start]:02x} at offset {e.start}: {e.reason}); "
            "save it as UTF-8") from None
    return text.replace("\r\n", "\n").replace("\r", "\n")


def visible(text: str) -> str:
    r"""``text`` with every character outside printable ASCII shown as a Python escape.

    A header that looks right but is not (a byte-order mark, a zero-width space, a
    non-breaking space, a look-alike letter, a tab) then shows what is in it: the text
    ``x,y`` preceded by a byte-order mark comes out as ``﻿x,y``.
    """
    return "".join(c if " " <= c <= "~" else c.encode("unicode_escape").decode("ascii")
                   for c in text)
