"""The report's folder: checked before any study runs, locked, built aside and swapped in when
complete; Ctrl-C stops the report and its workers within seconds and leaves the folder as it was;
a partial run (``--only``) never replaces a full report's index."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from spraybench.models.exceptions import EXIT_INPUT, EXIT_INTERRUPTED
from spraybench.studies.cli import main
from spraybench.studies.report import build
from spraybench.studies.report.build import PARTIAL_MARK, holds_full_report, run_report

REPORTS = Path(__file__).resolve().parent.parent / "reports"
#: Ctrl-C must end the report, its workers included, within this time [s] (generous: the test
#: machine is shared; before the fix the queued studies all ran, tens of seconds).
STOP_WITHIN_S = 8.0
#: The fast studies of the CLI tests (a few seconds each in quick mode).
FAST = ("model_checks", "law_study", "overlap")


def _report_cli(*args: str) -> list[str]:
    return [sys.executable, "-m", "spraybench.studies.cli", "report", "--quick", *args]


def _env() -> dict[str, str]:
    return {**os.environ, "MPLBACKEND": "Agg", "OPENBLAS_NUM_THREADS": "1",
            "OMP_NUM_THREADS": "1"}


def _snapshot(folder: Path) -> dict[str, bytes | None]:
    """Every entry below ``folder``: its bytes (a file) or None (a folder)."""
    return {str(p.relative_to(folder)): (p.read_bytes() if p.is_file() else None)
            for p in sorted(folder.rglob("*"))}


def _beside(folder: Path) -> list[str]:
    """What the report keeps beside its folder (lock, staging, backup): empty when done."""
    return sorted(p.name for p in folder.parent.iterdir() if p.name.startswith(f".{folder.name}."))


def _children(pid: int) -> list[int]:
    """The child processes of ``pid`` (from /proc)."""
    kids = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                kids.append(int(entry.name))
    return kids


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


class _Stderr:
    """Collect a process's stderr lines in a thread; wait for a line that starts so."""

    def __init__(self, proc: subprocess.Popen[str]) -> None:
        self.lines: list[str] = []
        self._cond = threading.Condition()
        self._thread = threading.Thread(target=self._read, args=(proc,), daemon=True)
        self._thread.start()

    def _read(self, proc: subprocess.Popen[str]) -> None:
        assert proc.stderr is not None
        for line in proc.stderr:
            with self._cond:
                self.lines.append(line)
                self._cond.notify_all()

    def wait_for(self, start: str, timeout: float = 120.0) -> None:
        with self._cond:
            ok = self._cond.wait_for(lambda: any(x.startswith(start) for x in self.lines),
                                     timeout)
        assert ok, f"no stderr line starting {start!r}: {self.lines}"

    def text(self) -> str:
        self._thread.join(timeout=10.0)
        return "".join(self.lines)


def _old_partial_report(folder: Path) -> None:
    """A folder holding an earlier partial report and a user's file."""
    (folder / "figures").mkdir(parents=True)
    (folder / "README.md").write_text(f"# spraybench report\n\n{PARTIAL_MARK} (old)\n")
    (folder / "model_checks.md").write_bytes(b"old model checks\n")
    (folder / "figures" / "old.png").write_bytes(b"\x89PNG old")
    (folder / "notes.txt").write_bytes(b"mine\n")


def test_ctrl_c_stops_the_report_and_its_workers_and_leaves_the_folder_as_it_was(
        tmp_path: Path) -> None:
    out = tmp_path / "D"
    _old_partial_report(out)
    before = _snapshot(out)
    args = [a for key in FAST for a in ("--only", key)]
    proc = subprocess.Popen(_report_cli("--jobs", "2", *args, "--out", str(out)),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=_env())
    err = _Stderr(proc)
    try:
        err.wait_for("[1/")  # the first study is done, the others run or wait
        workers = _children(proc.pid)
        assert workers, "the report runs its studies in worker processes"
        t0 = time.perf_counter()
        os.kill(proc.pid, signal.SIGINT)
        rc = proc.wait(timeout=120)
        took = time.perf_counter() - t0
    finally:
        if proc.poll() is None:
            proc.kill()
    assert rc == EXIT_INTERRUPTED, err.text()
    assert took < STOP_WITHIN_S, f"Ctrl-C took {took:.1f} s to stop the report"
    deadline = time.perf_counter() + 5.0
    while any(_alive(w) for w in workers) and time.perf_counter() < deadline:
        time.sleep(0.1)
    assert not [w for w in workers if _alive(w)], "worker processes outlive the report"
    assert "[2/" not in err.text()
    assert _snapshot(out) == before  # nothing of the new report, nothing removed
    assert _beside(out) == []


def test_a_second_report_into_a_locked_folder_says_so_and_exits_2(tmp_path: Path) -> None:
    out = tmp_path / "D"
    first = subprocess.Popen(_report_cli("--jobs", "1", "--only", "paths_study", "--out",
                                         str(out)),
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                             env=_env())
    err = _Stderr(first)
    try:
        err.wait_for("[1/1] ")  # the first report holds the lock
        second = subprocess.run(_report_cli("--only", "model_checks", "--out", str(out)),
                                capture_output=True, text=True, env=_env(), timeout=120)
        # Ctrl-C in the serial run too: the new folder is not left behind
        first.send_signal(signal.SIGINT)
        rc = first.wait(timeout=120)
    finally:
        if first.poll() is None:
            first.kill()
    assert second.returncode == EXIT_INPUT, second.stderr
    assert second.stderr.count("\n") == 1 and "[1/" not in second.stderr
    assert str(out) in second.stderr and "another report" in second.stderr
    assert f"pid {first.pid}" in second.stderr
    assert rc == EXIT_INTERRUPTED, err.text()
    assert not out.exists() and _beside(out) == []


def test_only_refuses_a_folder_that_holds_a_full_report(tmp_path: Path) -> None:
    out = tmp_path / "reports"
    shutil.copytree(REPORTS, out)
    before = _snapshot(out)
    proc = subprocess.run(_report_cli("--only", "paths_study", "--out", str(out)),
                          capture_output=True, text=True, env=_env(), timeout=120)
    assert proc.returncode == EXIT_INPUT, proc.stderr
    assert proc.stderr.count("\n") == 1 and "[1/" not in proc.stderr
    assert "report --only" in proc.stderr and "--out DIR" in proc.stderr
    assert _snapshot(out) == before and _beside(out) == []


def test_a_partial_report_says_so_and_keeps_the_files_it_does_not_write(tmp_path: Path) -> None:
    out = tmp_path / "D"
    _old_partial_report(out)
    (out / "performance.md").write_bytes(b"old timings\n")
    results = run_report(out, quick=True, only=["model_checks"])
    assert [r.name for r in results] == ["model_checks"]
    index = (out / "README.md").read_text()
    assert PARTIAL_MARK in index and "(model_checks.md)" in index
    assert holds_full_report(out) is False
    assert (out / "model_checks.md").read_bytes() != b"old model checks\n"  # replaced
    for kept, data in [("notes.txt", b"mine\n"), ("performance.md", b"old timings\n"),
                       ("figures/old.png", b"\x89PNG old")]:
        assert (out / kept).read_bytes() == data, kept
    assert _beside(out) == []


def test_holds_full_report(tmp_path: Path) -> None:
    assert holds_full_report(tmp_path) is False
    (tmp_path / "key_numbers.json").write_text("{}\n")
    assert holds_full_report(tmp_path) is True  # an index-less report counts as full
    (tmp_path / "README.md").write_text(f"# spraybench report\n\n{PARTIAL_MARK}\n")
    assert holds_full_report(tmp_path) is False
    (tmp_path / "README.md").write_text("# spraybench report\n")
    assert holds_full_report(tmp_path) is True
    assert holds_full_report(REPORTS) is True


def _bad_outs() -> list[pytest.param]:
    root = os.geteuid() == 0
    skip_root = pytest.mark.skipif(root, reason="root ignores permissions")
    return [
        pytest.param("file", "is a file", id="a-file"),
        pytest.param("file/sub/D", "is a file", id="under-a-file"),
        pytest.param("ro", "read-only", id="read-only", marks=skip_root),
        pytest.param("ro/D", "Permission denied", id="in-a-read-only-folder", marks=skip_root),
    ]


@pytest.mark.parametrize(("rel", "reason"), _bad_outs())
def test_a_bad_out_is_one_line_exit_2_before_any_study_runs(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str],
        rel: str, reason: str) -> None:
    (tmp_path / "file").write_text("a file\n")
    (tmp_path / "ro").mkdir()
    (tmp_path / "ro").chmod(0o555)
    started: list[str] = []
    monkeypatch.setattr(build, "_run_study", lambda mod, *a: started.append(mod))
    before = _snapshot(tmp_path)
    try:
        rc = main(["report", "--quick", "--only", "model_checks", "--out", str(tmp_path / rel)])
    finally:
        (tmp_path / "ro").chmod(0o755)
    err = capsys.readouterr().err
    assert rc == EXIT_INPUT and started == []
    assert err.count("\n") == 1 and err.startswith("spraybench: error: report --out: ")
    assert str(tmp_path / rel) in err and reason in err
    assert _snapshot(tmp_path) == before


def test_a_failing_study_leaves_the_folder_as_it_was(tmp_path: Path,
                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    out = tmp_path / "D"
    _old_partial_report(out)
    before = _snapshot(out)

    def half_written(mod_name: str, out_dir: str, quick: bool, quiet: bool) -> None:
        (Path(out_dir) / "model_checks.md").write_text("half")
        raise RuntimeError("a study fails")

    monkeypatch.setattr(build, "_run_study", half_written)
    with pytest.raises(RuntimeError, match="a study fails"):
        run_report(out, quick=True, only=["model_checks"])
    assert _snapshot(out) == before and _beside(out) == []
    with pytest.raises(RuntimeError, match="a study fails"):
        run_report(tmp_path / "new" / "D", quick=True, only=["model_checks"])
    assert not (tmp_path / "new").exists()  # the folders it created are removed too
