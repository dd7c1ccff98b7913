"""Write the exported controller: CasADi-generated C, the wrappers, the Makefile and harnesses.

:func:`write_library` generates ``sb_casadi.c``/``.h`` from :mod:`ocp.control.export.functions`
with CasADi's code generator and copies the hand-written wrappers (the package's ``*.c``,
``*.h`` and ``Makefile.in``, with the robot's numbers filled in). The wrappers call the
generated functions through CasADi's work-array API with stack arrays sized from the generated
``*_SZ_*`` macros, so the library has no heap allocation and no mutable global state.

CasADi's generated code leaves some parameters unused (``iw``, ``w``, ``mem``); to build with
``-Wall -Wextra -Werror``, :func:`mark_unused_parameters` adds a ``(void)`` use of every
parameter at the top of each function definition (a no-op for the compiler).
"""

from __future__ import annotations

import re
import tempfile
from dataclasses import dataclass
from importlib import metadata, resources
from pathlib import Path

import casadi as ca

from spraybench.models.fileio import atomic_write_text
from spraybench.models.robot.model import Robot
from spraybench.ocp.control.export.functions import (
    LawGains,
    controller_functions,
    gain_constants,
)
from spraybench.ocp.control.strata import Strata, derive_strata

#: The hand-written files copied (with substitutions) into the output directory.
TEMPLATES: tuple[str, ...] = (
    "sb_controller.h", "sb_controller.c", "sb_controller_updating.h",
    "sb_controller_updating.c", "sb_dynamics.h", "sb_dynamics.c", "sb_internal.h",
    "sb_internal.c", "sb_bench.c", "sb_closed_loop.c",
)
GENERATED = "sb_casadi"
_DEFINITION = re.compile(r"^(?!\s)(?:static\s+)?[A-Za-z_][\w\s\*]*?\b\w+\(([^()]*)\)\s*\{",
                         re.MULTILINE)
_SIZE = re.compile(r"#define \w+_SZ_(ARG|RES|IW|W) (\d+)")


@dataclass(frozen=True)
class ExportedLibrary:
    """What :func:`write_library` wrote.

    Attributes:
        directory: the output directory.
        files: the files written, relative to ``directory``.
        strata: the strata of the updating variant.
        gains: the gain constants (kp = kp_T2/T², kd = kd_T/T).
        work_sizes: the work-array sizes ``{"ARG", "RES", "IW", "W"}`` of the wrappers.
    """

    directory: Path
    files: tuple[str, ...]
    strata: Strata
    gains: LawGains
    work_sizes: dict[str, int]

    @property
    def stack_bytes(self) -> int:
        """An upper bound of the stack one call's work arrays and buffers take [bytes]."""
        s = self.work_sizes
        return 8 * (s["ARG"] + s["RES"] + s["IW"] + s["W"]) + 8 * (36 + 6 + 6 + 1)


def _parameter_names(params: str) -> list[str]:
    names = []
    for p in params.split(","):
        p = p.strip()
        if p and p != "void":
            names.append(re.findall(r"\w+", p)[-1])
    return names


def mark_unused_parameters(source: str) -> str:
    """Add ``(void)name;`` for every parameter at the top of every function definition.

    Args:
        source: C source from CasADi's code generator.

    Returns:
        The same code, free of ``-Wunused-parameter`` warnings.
    """
    def add(match: re.Match[str]) -> str:
        names = _parameter_names(match.group(1))
        return match.group(0) + "".join(f" (void){n};" for n in names)

    return _DEFINITION.sub(add, source)


def generate_casadi(functions: dict[str, ca.Function]) -> tuple[str, str, dict[str, int]]:
    """C source, header and the largest work sizes of the given functions.

    Returns:
        ``(source, header, sizes)`` with ``sizes`` the maxima (at least 1) of the generated
        ``<name>_SZ_ARG/RES/IW/W`` macros.
    """
    with tempfile.TemporaryDirectory() as tmp:
        cg = ca.CodeGenerator(f"{GENERATED}.c", {"with_header": True, "casadi_real": "double",
                                                 "with_export": False})
        for f in functions.values():
            cg.add(f)
        cg.generate(tmp + "/")
        source = Path(tmp, f"{GENERATED}.c").read_text()
        header = Path(tmp, f"{GENERATED}.h").read_text()
    sizes = {k: 1 for k in ("ARG", "RES", "IW", "W")}
    for kind, value in _SIZE.findall(header):
        sizes[kind] = max(sizes[kind], int(value))
    return mark_unused_parameters(source), header, sizes


def _template(name: str) -> str:
    return resources.files("spraybench.ocp.control.export").joinpath(name).read_text()


def _substitutions(robot: Robot, strata: Strata, gains: LawGains,
                   sizes: dict[str, int], stack_bytes: int) -> dict[str, str]:
    bounds = ", ".join(f"{b:.6g}" for b in strata.boundaries_m) or "none"
    return {
        "ROBOT": robot.name + (f" ({Path(robot.params.source).name})"
                               if robot.params.source else ""),
        "VERSION": metadata.version("spraybench"),
        "CASADI": ca.__version__,
        "KP_T2": f"{gains.kp_T2:.17g}",
        "KD_T": f"{gains.kd_T:.17g}",
        "STACK_BYTES": str(stack_bytes),
        "CENTER": ", ".join(f"{c:.6g}" for c in strata.center_m),
        "N_BOUNDARIES": str(len(strata.boundaries_m)),
        "BOUNDARIES": bounds,
        **{f"SZ_{k}": str(v) for k, v in sizes.items()},
    }


def fill(text: str, values: dict[str, str]) -> str:
    """Replace every ``@KEY@`` of ``text`` by ``values[KEY]``."""
    return re.sub(r"@([A-Z_0-9]+)@", lambda m: values[m.group(1)], text)


def write_library(robot: Robot, out_dir: str | Path, *, strata: Strata | None = None
                  ) -> ExportedLibrary:
    """Write the C library of the controller of ``robot`` into ``out_dir``.

    Args:
        robot: the controller's nominal robot.
        out_dir: the output directory (created if missing; files in it are replaced).
        strata: the strata of the updating variant (default: :func:`derive_strata`, as the
            simulator's ``strata`` policy).

    Returns:
        The :class:`ExportedLibrary`.
    """
    if strata is None:
        strata, _ = derive_strata(robot)
    gains = gain_constants()
    source, header, sizes = generate_casadi(controller_functions(robot, strata))
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    lib = ExportedLibrary(out, (), strata, gains, sizes)
    values = _substitutions(robot, strata, gains, sizes, lib.stack_bytes)
    texts = {f"{GENERATED}.c": source, f"{GENERATED}.h": header,
             "Makefile": fill(_template("Makefile.in"), values)}
    texts.update({name: fill(_template(name), values) for name in TEMPLATES})
    for name, text in texts.items():
        atomic_write_text(out / name, text)
    return ExportedLibrary(out, tuple(sorted(texts)), strata, gains, sizes)
