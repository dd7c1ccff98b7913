"""Compile CasADi functions to C with gcc and cache the shared objects.

The cache lives in ``$SPRAYBENCH_CACHE_DIR`` (the Makefile points it at the ignored,
project-local ``.cache/spraybench``), else ``$XDG_CACHE_HOME/spraybench`` or
``~/.cache/spraybench``. A cache entry is keyed by the SHA-256 of the generated C source and
the compiler flags, so any change of the robot or the expression recompiles.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import casadi as ca

from spraybench.models.exceptions import SprayBenchError

CFLAGS: tuple[str, ...] = ("-O3", "-fPIC", "-shared", "-fno-math-errno")


class CodegenError(SprayBenchError):
    """gcc is missing or failed on generated code."""


def cache_dir() -> Path:
    """The directory that holds compiled CasADi code."""
    env = os.environ.get("SPRAYBENCH_CACHE_DIR")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "spraybench"


def compiler() -> str | None:
    """The C compiler used (``$CC`` or gcc), or ``None`` if none is on PATH."""
    return shutil.which(os.environ.get("CC", "gcc"))


def _compile(cc: str, flags: tuple[str, ...], src: Path, so: Path) -> None:
    """Compile ``src`` into a private temporary library next to ``so``, then rename it."""
    fd, tmp_so = tempfile.mkstemp(prefix=f".{so.stem}_", suffix=".so", dir=so.parent)
    os.close(fd)
    try:
        proc = subprocess.run([cc, *flags, str(src), "-o", tmp_so, "-lm"],
                              capture_output=True, text=True, check=False)
        if proc.returncode != 0:
            raise CodegenError(
                f"compiling {src.name} failed: {proc.stderr.strip().splitlines()[-1:]}")
        os.replace(tmp_so, so)
    finally:
        if os.path.exists(tmp_so):
            os.unlink(tmp_so)


def compile_function(f: ca.Function, *, flags: tuple[str, ...] = CFLAGS,
                     derivatives: bool = False) -> ca.Function:
    """Generate C for ``f``, compile it (cached) and load it as an external ``Function``.

    Args:
        f: the function to compile (keeps its name and its input/output names).
        flags: compiler flags.
        derivatives: also compile its first forward and reverse derivatives (the external
            function then differentiates in C, not by finite differences).

    Returns:
        A ``casadi.external`` function with the same signature as ``f``.

    Raises:
        CodegenError: if no compiler is found or compilation fails.
    """
    cc = compiler()
    if cc is None:
        raise CodegenError("no C compiler found (set CC or install gcc) to compile CasADi code")
    name = f.name()
    with tempfile.TemporaryDirectory() as tmp:
        cg = ca.CodeGenerator(f"{name}.c", {"with_header": False, "casadi_real": "double"})
        cg.add(f)
        if derivatives:
            cg.add(f.forward(1))
            cg.add(f.reverse(1))
        src_path = Path(cg.generate(tmp + os.sep))
        source = src_path.read_bytes()
        digest = hashlib.sha256(source + " ".join(flags).encode()).hexdigest()[:16]
        out_dir = cache_dir()
        out_dir.mkdir(parents=True, exist_ok=True)
        so = out_dir / f"{name}_{digest}.so"
        if not so.exists():
            # compile this process's own copy of the source into a private file, then rename:
            # processes that share the cache (the report runs studies in parallel) never see
            # a half-written source or library
            _compile(cc, flags, src_path, so)
            kept_src = out_dir / f"{name}_{digest}.c"
            fd, tmp_src = tempfile.mkstemp(prefix=f".{name}_", suffix=".c", dir=out_dir)
            with os.fdopen(fd, "wb") as fh:
                fh.write(source)
            os.replace(tmp_src, kept_src)
    return ca.external(name, str(so))
