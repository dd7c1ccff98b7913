"""Atomic writes keep the user's umask; users' text files decode with or without a BOM."""

from __future__ import annotations

import os
import stat
from collections.abc import Iterator
from pathlib import Path

import pytest

from spraybench.models import fileio
from spraybench.models.fileio import atomic_write_bytes, atomic_write_text, decode_text, visible
from spraybench.studies import io as studies_io


@pytest.fixture
def umask() -> Iterator[object]:
    """Set the process umask for one test, then restore it."""
    old = os.umask(0o022)
    try:
        yield os.umask
    finally:
        os.umask(old)


def _mode(path: Path) -> int:
    return stat.S_IMODE(path.stat().st_mode)


@pytest.mark.parametrize(("mask", "mode"), [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664),
                                            (0o000, 0o666)], ids=["022", "077", "002", "000"])
def test_written_files_get_the_umask_mode(tmp_path: Path, umask, mask: int, mode: int) -> None:
    umask(mask)
    a = atomic_write_text(tmp_path / "a.txt", "hello\n")
    b = atomic_write_bytes(tmp_path / "sub" / "b.bin", b"\x00\x01")
    c = studies_io.write_csv(tmp_path / "c.csv", ["x"], [[1.0]])
    plain = tmp_path / "plain.txt"
    plain.write_text("reference")  # what open(..., "w") gives
    assert _mode(plain) == mode
    for f in (a, b, c):
        assert _mode(f) == mode, f"{f.name}: {oct(_mode(f))}"
    assert a.read_text() == "hello\n" and b.read_bytes() == b"\x00\x01"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt", "c.csv", "plain.txt", "sub"]


def test_a_figure_gets_the_umask_mode(tmp_path: Path, umask) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    umask(0o022)
    fig = plt.figure()
    try:
        png = studies_io.save_figure(fig, tmp_path / "f.png")
    finally:
        plt.close(fig)
    assert _mode(png) == 0o644


def test_a_failed_write_leaves_nothing(tmp_path: Path, monkeypatch) -> None:
    target = tmp_path / "t.txt"
    target.write_text("old")

    def fail(src: object, dst: object) -> None:
        raise OSError("disk full")

    monkeypatch.setattr(fileio.os, "replace", fail)
    with pytest.raises(OSError, match="disk full"):
        atomic_write_text(target, "new")
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["t.txt"]


def test_there_is_one_atomic_write() -> None:
    """studies.io re-exports the models' atomic writes and does not repeat them."""
    assert studies_io.atomic_write_bytes is fileio.atomic_write_bytes
    assert studies_io.atomic_write_text is fileio.atomic_write_text
    src = Path(studies_io.__file__).read_text()
    assert "os.replace" not in src and "mkstemp" not in src


@pytest.mark.parametrize(("data", "text"), [
    (b"a,b\nc\n", "a,b\nc\n"),
    (b"\xef\xbb\xbfa,b\r\nc\r\n", "a,b\nc\n"),
    (b"a\rb", "a\nb"),
    ("\u00e9\n".encode(), "\u00e9\n"),
])
def test_decode_text(data: bytes, text: str) -> None:
    assert decode_text(data) == text


@pytest.mark.parametrize(("data", "match"), [
    ("a\n".encode("utf-16"), "UTF-16 text; save it as UTF-8"),
    ("a\n".encode("utf-32"), "UTF-32 text; save it as UTF-8"),
    (b"a\xe9b", r"not UTF-8 text \(byte 0xe9 at offset 1"),
])
def test_decode_text_names_the_encoding_problem(data: bytes, match: str) -> None:
    with pytest.raises(UnicodeDecodeError) as exc:
        decode_text(data)
    import re

    assert re.search(match, exc.value.reason), exc.value.reason


def test_visible_shows_what_cannot_be_seen() -> None:
    assert visible("x,y") == "x,y"
    assert visible("\ufeffx,\u200by\t\xa0") == r"\ufeffx,\u200by\t\xa0"
    assert visible("n\u0443") == r"n\u0443"
