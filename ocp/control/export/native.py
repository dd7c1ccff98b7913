"""Build the exported library with its Makefile and call it from Python through ctypes.

Used by the tests (the library against the Python controller) and the benchmark (the timing
harness). The build runs ``make`` in the export directory, so it needs gcc and make.
"""

from __future__ import annotations

import ctypes
import json
import shutil
import subprocess
from pathlib import Path
from typing import Any

import numpy as np

from spraybench.models.evaluation.codegen import CodegenError

#: The return codes of ``sb_controller.h``.
SB_OK, SB_ERR_NONFINITE, SB_ERR_HORIZON, SB_ERR_RESULT = 0, 1, 2, 3
_VEC = ctypes.POINTER(ctypes.c_double)


class UpdatingState(ctypes.Structure):
    """``sb_updating_state`` of ``sb_controller_updating.h``."""

    _fields_ = [("M", ctypes.c_double * 36), ("h", ctypes.c_double * 6),
                ("stratum", ctypes.c_int), ("updated", ctypes.c_int),
                ("updates", ctypes.c_ulong)]


def make(directory: str | Path, *targets: str) -> str:
    """Run ``make -C directory targets…`` and return its standard output.

    Raises:
        CodegenError: if make or the compiler is missing, or the build fails.
    """
    if shutil.which("make") is None:
        raise CodegenError("make is not on PATH: cannot build the exported library")
    proc = subprocess.run(["make", "-s", "-C", str(directory), *targets], capture_output=True,
                          text=True, check=False)
    if proc.returncode != 0:
        tail = (proc.stderr or proc.stdout).strip().splitlines()[-3:]
        raise CodegenError(f"make {' '.join(targets) or 'all'} in {directory} failed: {tail}")
    return proc.stdout


def run_bench(directory: str | Path, mode: str = "controller", count: int = 100_000,
              states: np.ndarray | None = None) -> dict[str, Any]:
    """Build and run the timing harness ``sb_bench`` and parse its JSON line.

    Args:
        directory: the export directory.
        mode: ``controller``, ``updating`` or ``dynamics``.
        count: ticks or states.
        states: optional (count, 30) ticks (q, qd, q_ref, qd_ref, qdd_ref) for the loop modes.
    """
    make(directory, "sb_bench")
    cmd = [str(Path(directory) / "sb_bench"), mode, str(count)]
    if states is not None:
        path = Path(directory) / "states.bin"
        np.ascontiguousarray(states[:count], dtype=float).tofile(path)
        cmd.append(str(path))
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        raise CodegenError(f"sb_bench {mode} failed: {proc.stderr.strip()}")
    result: dict[str, Any] = json.loads(proc.stdout)
    return result


def _ptr(a: np.ndarray) -> Any:
    return a.ctypes.data_as(_VEC)


def _vec(x: np.ndarray | float) -> np.ndarray:
    return np.ascontiguousarray(x, dtype=float)


class NativeController:
    """The built shared library ``libsb_controller.so``, called through ctypes.

    Args:
        library: path of the shared library.
    """

    def __init__(self, library: str | Path) -> None:
        self.lib = ctypes.CDLL(str(library))
        d = ctypes.c_double
        self.lib.sb_controller.argtypes = [_VEC] * 5 + [d, _VEC]
        self.lib.sb_controller_updating.argtypes = ([ctypes.POINTER(UpdatingState)]
                                                    + [_VEC] * 5 + [d, _VEC])
        self.lib.sb_updating_init.argtypes = [ctypes.POINTER(UpdatingState)]
        self.lib.sb_updating_init.restype = None
        for name in ("sb_forward_dynamics", "sb_rnea"):
            getattr(self.lib, name).argtypes = [_VEC] * 4
        self.lib.sb_mass_matrix.argtypes = [_VEC] * 2

    def controller(self, q: np.ndarray, qd: np.ndarray, q_ref: np.ndarray,
                   qd_ref: np.ndarray, qdd_ref: np.ndarray, T: float,
                   tau: np.ndarray | None = None) -> tuple[int, np.ndarray]:
        """``sb_controller``: the return code and tau [N m] (``tau`` is written in place)."""
        out = np.zeros(6) if tau is None else tau
        args = [_vec(v) for v in (q, qd, q_ref, qd_ref, qdd_ref)]
        rc = self.lib.sb_controller(*map(_ptr, args), float(T), _ptr(out))
        return int(rc), out

    def new_state(self) -> UpdatingState:
        """A fresh ``sb_updating_state`` (nothing held)."""
        state = UpdatingState()
        self.lib.sb_updating_init(ctypes.byref(state))
        return state

    def controller_updating(self, state: UpdatingState, q: np.ndarray, qd: np.ndarray,
                            q_ref: np.ndarray, qd_ref: np.ndarray, qdd_ref: np.ndarray,
                            T: float, tau: np.ndarray | None = None) -> tuple[int, np.ndarray]:
        """``sb_controller_updating`` on ``state``: the return code and tau [N m]."""
        out = np.zeros(6) if tau is None else tau
        args = [_vec(v) for v in (q, qd, q_ref, qd_ref, qdd_ref)]
        rc = self.lib.sb_controller_updating(ctypes.byref(state), *map(_ptr, args), float(T),
                                             _ptr(out))
        return int(rc), out

    def forward_dynamics(self, q: np.ndarray, qd: np.ndarray, tau: np.ndarray
                         ) -> tuple[int, np.ndarray]:
        """``sb_forward_dynamics``: the return code and qdd [rad/s²]."""
        out = np.zeros(6)
        args = [_vec(v) for v in (q, qd, tau)]
        rc = self.lib.sb_forward_dynamics(*map(_ptr, args), _ptr(out))
        return int(rc), out
