"""How a stage model becomes an NLP: the transcription options and the JIT settings."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from spraybench.models.exceptions import InputError

METHODS: tuple[str, ...] = ("multiple-shooting", "collocation")
SCHEMES: tuple[str, ...] = ("legendre", "radau")
HESSIANS: tuple[str, ...] = ("stage-c", "stage", "casadi")
#: Compiler flags of the JIT-compiled stage functions.
JIT_FLAGS: tuple[str, ...] = ("-O2",)


@dataclass(frozen=True)
class TranscriptionOptions:
    """How the continuous problem becomes an NLP.

    Attributes:
        method: ``"multiple-shooting"`` (RK4) or ``"collocation"``.
        rk4_steps: RK4 steps per shooting interval.
        degree: collocation degree d (points per interval).
        scheme: ``"legendre"`` or ``"radau"`` collocation points.
        codegen: compile the stage functions to C (CasADi JIT; the NLP stays an MX graph
            around them) instead of evaluating in CasADi's virtual machine.
        expand: without codegen, expand the NLP to one SX graph (``expand=True`` of the
            solver, the default) or keep the MX graph of mapped SX stage functions.
        scale: scale variables, rows and cost (:mod:`ocp.nlp.scaling`); else all scales are 1.
        quadrature: cost quadrature of multiple shooting, ``"gauss2"`` (default),
            ``"gauss3"`` or ``"rk4"`` (:mod:`ocp.nlp.transcription.multiple_shooting`).
        parametric: make the signal samples and the boundary values Opti parameters, so that
            one built NLP can be re-solved at another time offset or from another initial
            state (:meth:`TranscribedOCP.set_time_offset`, :meth:`TranscribedOCP.set_boundary`;
            receding-horizon control) without rebuilding.
        path_inside: impose the path constraints also inside each interval — at its midpoint
            (shooting: the state of an RK4 half step from x_k) or at its collocation points —
            not only at the nodes. It roughly doubles the constraint work; the dense model
            check (:mod:`ocp.nlp.trajectory_eval`) shows when it is needed (∫τᵀτ, whose optimum
            chatters in the nearly cost-free wrist) and when not (∫uᵀu: smooth).
        hessian: where IPOPT's exact Hessian of the Lagrangian comes from: ``"casadi"``
            (default: CasADi's Hessian of the whole NLP graph), ``"stage-c"`` (the Hessian of
            one stage function, compiled to C once and cached, mapped over the intervals;
            :mod:`ocp.nlp.transcription.stage_hessian`; without a compiler it runs in the
            virtual machine) or ``"stage"`` (the same in the virtual machine). Multiple
            shooting only (collocation keeps CasADi's); fatrop always uses CasADi's.
        jit: compile the NLP's functions (objective, constraints, their derivatives, the
            Hessian) with CasADi's JIT when the solver is built (:func:`nlp_jit_options`).
            Meant for a small NLP solved many times (the NMPC; measured gains under load:
            docs/ocp.md); it costs minutes of gcc at the build, reported as build time.
    """

    method: str = "multiple-shooting"
    rk4_steps: int = 1
    degree: int = 3
    scheme: str = "legendre"
    codegen: bool = False
    expand: bool = True
    quadrature: str = "gauss2"
    scale: bool = True
    path_inside: bool = False
    parametric: bool = False
    hessian: str = "casadi"
    jit: bool = False

    @property
    def evaluation(self) -> str:
        """``"codegen"``, ``"sx-vm"`` (expanded) or ``"mx-vm"``: how the NLP is evaluated."""
        if self.codegen:
            return "codegen"
        return "sx-vm" if self.expand else "mx-vm"

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise InputError("TranscriptionOptions.method",
                             f"use one of {', '.join(METHODS)}, got {self.method!r}")
        if self.quadrature not in ("rk4", "gauss2", "gauss3"):
            raise InputError("TranscriptionOptions.quadrature",
                             f"use rk4, gauss2 or gauss3, got {self.quadrature!r}")
        if self.hessian not in HESSIANS:
            raise InputError("TranscriptionOptions.hessian",
                             f"use one of {', '.join(HESSIANS)}, got {self.hessian!r}")
        if self.scheme not in SCHEMES:
            raise InputError("TranscriptionOptions.scheme",
                             f"use one of {', '.join(SCHEMES)}, got {self.scheme!r}")
        for name in ("rk4_steps", "degree"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise InputError(f"TranscriptionOptions.{name}", f"must be an integer >= 1, "
                                 f"got {v!r}")


#: gcc flags of the whole-NLP JIT (-O1: -O2/-O3 multiply the gcc time for little speed).
NLP_JIT_FLAGS: tuple[str, ...] = ("-O1",)


def _shell_jit(flags: tuple[str, ...], what: str) -> dict[str, Any]:
    """CasADi's shell JIT with gcc and ``flags``, temporary files in the cache."""
    from spraybench.models.evaluation.codegen import cache_dir, compiler

    if compiler() is None:
        raise InputError(what, "no C compiler on PATH (install gcc or set CC), or solve "
                         f"without {what}")
    directory = cache_dir() / "jit"
    directory.mkdir(parents=True, exist_ok=True)
    return {"jit": True, "compiler": "shell", "jit_temp_suffix": True,
            "jit_options": {"flags": list(flags), "directory": str(directory) + "/"}}


def jit_options(name: str) -> dict[str, Any]:
    """CasADi JIT options of a stage function: gcc, flags :data:`JIT_FLAGS`.

    Derivative functions (two levels, for the exact Hessian) inherit the same options.
    """
    base = dict(_shell_jit(JIT_FLAGS, "codegen"), jit_name=name)
    level2 = dict(base)
    level1 = dict(base, der_options=level2)
    return dict(base, der_options=level1)


def nlp_jit_options() -> dict[str, Any]:
    """Nlpsol options that compile the NLP's functions: gcc, flags :data:`NLP_JIT_FLAGS`."""
    return _shell_jit(NLP_JIT_FLAGS, "jit")


__all__ = ["HESSIANS", "JIT_FLAGS", "METHODS", "NLP_JIT_FLAGS", "SCHEMES", "TranscriptionOptions",
           "jit_options", "nlp_jit_options"]
