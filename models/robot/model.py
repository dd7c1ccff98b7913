"""The :class:`Robot`: CasADi model functions with NumPy wrappers that batch.

Every wrapper takes one state (arrays of shape (6,)) or a batch (arrays of shape (N, 6)) and
returns (…) or (N, …); it checks its input first (:mod:`models.validate`: shapes, finite
values, rigid poses) and raises :class:`models.exceptions.InputError` in one line.
A batch is one call of a CasADi ``map`` of the function through the buffer interface
(:mod:`models.evaluation.batch`), never a Python loop. The underlying ``casadi.Function``
objects, with named inputs and outputs, are in :attr:`Robot.functions` for OCP work.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np

from spraybench.models.evaluation.batch import BatchEvaluator
from spraybench.models.evaluation.codegen import compile_function
from spraybench.models.exceptions import IKUnsupported, InputError, UnknownName
from spraybench.models.robot.checks.lagrange import build_lagrange
from spraybench.models.robot.dynamics import build_dynamics
from spraybench.models.robot.ik import (
    ALL_BRANCHES,
    DEFAULT_SIN_Q5_TOL,
    REACH_TOL_M,
    Branch,
    branch_solution,
    ik_all,
    shift_into_limits_batch,
    wrist_pose_from_paint_point,
)
from spraybench.models.robot.ik.follow import BranchFollower, ik_near
from spraybench.models.robot.ik.numeric import (
    Kinematics,
    all_solutions,
    batched_kinematics,
    ik_numeric,
    solutions_by_branch,
)
from spraybench.models.robot.kinematics import build_kinematics
from spraybench.models.robot.robot_file import RobotParams, read_robot_file
from spraybench.models.robot.summary import robot_summary
from spraybench.models.robot.urdf import robot_to_urdf
from spraybench.models.validate import (
    batch_size,
    pose_matrix,
    positive,
    vector_batch,
    within_joint_limits,
)

#: The IK methods of :class:`Robot` (``ik_method``).
IK_METHODS = ("auto", "closed-form", "numeric")


class Robot:
    """A 6R robot of the seed's structure.

    Args:
        params: validated robot parameters.
        codegen: evaluate through generated C code compiled with gcc (cached on disk) instead
            of CasADi's virtual machine. Same results; faster for large batches.
        sin_q5_tol: wrist-singularity tolerance of :meth:`ik` (``|sin q5|`` below it raises).
        ik_method: ``"auto"`` (the closed form where the structure is the seed's, else the
            numerical search), ``"closed-form"`` or ``"numeric"`` (:data:`IK_METHODS`; see
            docs/ik.md).
    """

    def __init__(self, params: RobotParams, *, codegen: bool = False,
                 sin_q5_tol: float = DEFAULT_SIN_Q5_TOL, ik_method: str = "auto") -> None:
        if ik_method not in IK_METHODS:
            raise InputError("ik_method", f"must be one of {', '.join(IK_METHODS)}, got "
                                          f"{ik_method!r}")
        self.ik_method = ik_method
        self._kin: Kinematics | None = None
        self._follower: BranchFollower | None = None
        self.params = params
        self._limits = params.limits  # (6, 2) [rad], for the limit warnings of fk
        self.codegen = codegen
        self.sin_q5_tol = sin_q5_tol
        self._symbolic: dict[str, ca.Function] | None = None
        self._lagrange: dict[str, ca.Function] | None = None
        self._compiled: dict[str, ca.Function] = {}
        self._batch: dict[tuple[str, bool], BatchEvaluator] = {}

    # ------------------------------------------------------------------ functions
    @property
    def name(self) -> str:
        """Robot name from the file."""
        return self.params.name

    @property
    def functions(self) -> dict[str, ca.Function]:
        """Symbolic (SX) CasADi functions: kinematics and N–E dynamics, by name."""
        if self._symbolic is None:
            funcs = build_kinematics(self.params)
            funcs.update(build_dynamics(self.params))
            self._symbolic = funcs
        return self._symbolic

    @property
    def lagrange(self) -> dict[str, ca.Function]:
        """The independent Lagrangian derivation, built on demand.

        See :mod:`models.robot.checks.lagrange` (any robot, DH or URDF, with its drives).
        """
        if self._lagrange is None:
            self._lagrange = build_lagrange(self.params)
        return self._lagrange

    def function(self, name: str, *, compiled: bool | None = None) -> ca.Function:
        """A model function by name, symbolic or compiled.

        Args:
            name: a key of :attr:`functions` or :attr:`lagrange`.
            compiled: force compiled C (True) or the VM (False); default: ``self.codegen``.
        """
        use_c = self.codegen if compiled is None else compiled
        f = self.functions.get(name)
        if f is None:
            f = self.lagrange.get(name)
        if f is None:
            raise UnknownName(f"Robot.function({name!r})",
                              f"no such model function; choose one of {sorted(self.functions)}")
        if not use_c:
            return f
        if name not in self._compiled:
            self._compiled[name] = compile_function(f)
        return self._compiled[name]

    def batch(self, name: str, *, compiled: bool | None = None) -> BatchEvaluator:
        """The batched NumPy evaluator of a model function (one ``map`` call per batch)."""
        use_c = self.codegen if compiled is None else compiled
        key = (name, use_c)
        ev = self._batch.get(key)
        if ev is None:
            ev = BatchEvaluator(self.function(name, compiled=False), compiled=use_c)
            self._batch[key] = ev
        return ev

    def _eval(self, name: str, *args: Any) -> Any:
        """Evaluate model function ``name`` on one state or a batch, after checking the input.

        This is the one place where the wrappers check their arrays: each must be one vector
        (n,) or a batch (N, n) of finite numbers, and the batches must agree in N.
        """
        f = self.function(name, compiled=False)
        where = f"Robot.{name}"
        arrs = [vector_batch(a, f"{where}: {f.name_in(k)}", f.size1_in(k))
                for k, a in enumerate(args)]
        batch_size({f.name_in(k): a for k, a in enumerate(arrs)}, where)
        n_out = f.n_out()
        if not any(a.ndim == 2 for a in arrs):
            res = self.function(name)(*arrs)
            res = res if isinstance(res, tuple) else (res,)
            outs = []
            for k, r in enumerate(res):
                arr = np.array(r)
                outs.append(arr.ravel() if f.size2_out(k) == 1 else arr)
            return outs[0] if n_out == 1 else tuple(outs)
        outs = self.batch(name)(*arrs)
        outs = [o[:, 0] if o.ndim == 2 and o.shape[1] == 1 else o for o in outs]
        return outs[0] if n_out == 1 else tuple(outs)

    # ------------------------------------------------------------------ kinematics
    def fk(self, q: np.ndarray) -> np.ndarray:
        """Frame-6 pose ``T = [t b n P]`` in the base frame (3.2): (4, 4) or (N, 4, 4).

        Warns (:class:`models.exceptions.LimitWarning`) when a joint value lies outside the
        robot file's limits, and (:class:`models.exceptions.UnitWarning`) when one exceeds 2π:
        degrees given as radians.
        """
        T = self._eval("fk", q)
        within_joint_limits(np.asarray(q, dtype=float), self._limits, "Robot.fk: q",
                            stacklevel=2)
        return T

    def fk_nozzle(self, q: np.ndarray) -> np.ndarray:
        """Nozzle pose (frame 6 moved ``tool.length`` along z6): (4, 4) or (N, 4, 4)."""
        return self._eval("fk_nozzle", q)

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """Geometric Jacobian of the frame-6 origin, rows ``[v; ω]`` in the base frame."""
        return self._eval("jacobian", q)

    def jacobian_nozzle(self, q: np.ndarray) -> np.ndarray:
        """Geometric Jacobian of the nozzle point, rows ``[v; ω]`` in the base frame."""
        return self._eval("jacobian_nozzle", q)

    def origins(self, q: np.ndarray) -> np.ndarray:
        """Origins of frames 0…6 and the nozzle, (3, 8) or (N, 3, 8) [m], for drawing."""
        return self._eval("origins", q)

    @property
    def closed_form(self) -> bool:
        """:meth:`ik` uses the closed form (else the numerical search, docs/ik.md)."""
        if self.ik_method == "auto":
            return self.params.ik_unsupported_reason() is None
        return self.ik_method == "closed-form"

    def _require_ik(self) -> None:
        reason = self.params.ik_unsupported_reason()
        if reason is not None and self.ik_method == "closed-form":
            raise IKUnsupported(self.name, reason)

    def kinematics(self) -> Kinematics:
        """Batched FK and Jacobian in one call: ``q`` (M, 6) -> ``T`` (M, 4, 4), ``J`` (M, 6, 6)."""
        if self._kin is None:
            self._kin = batched_kinematics(self.functions, self.codegen)
        return self._kin

    def ik(self, T: np.ndarray, *, near: np.ndarray | None = None, respect_limits: bool = True,
           where: str = "") -> np.ndarray:
        """All IK solutions of a frame-6 pose, closed-form or numerical (:attr:`closed_form`).

        The closed form is (3.4–3.25, errata applied); the numerical search is the multi-start
        Levenberg–Marquardt of :mod:`models.robot.ik.numeric` (docs/ik.md).

        Args:
            T: one pose (4, 4), or a batch (N, 4, 4).
            near: a start (6,) or one per pose (N, 6) [rad]: return only the solution the
                Levenberg–Marquardt iterations reach from it (either method).
            respect_limits: drop (single pose) or NaN out (batch) solutions outside limits.
            where: context for error messages (single pose).

        Returns:
            For one pose: (k, 6), k <= 8 for the closed form, distinct solutions; with
            ``near``, (6,). For a batch: (N, 8, 6) in the order of
            :data:`models.robot.ik.ALL_BRANCHES` (numerically: each branch's first solution),
            NaN where a branch is unreachable, singular or outside the limits (a batch never
            raises for one bad pose); with ``near``, (N, 6), NaN where not reached.

        Raises:
            InputError: ``T`` is not finite rigid transforms of shape (4, 4) or (N, 4, 4).
            UnreachablePose, WristSingularity, ShoulderSingularity: single pose only.
            IKUnsupported: ``ik_method = "closed-form"`` and the DH structure is not the seed's.
        """
        T = pose_matrix(T, "Robot.ik: T")
        if near is not None:
            return ik_near(self.kinematics(), T, vector_batch(near, "Robot.ik: near", 6),
                           self.params.limits, respect_limits, where)
        self._require_ik()
        return self._ik(T, respect_limits, where)

    def _ik(self, T: np.ndarray, respect_limits: bool, where: str) -> np.ndarray:
        """:meth:`ik` of checked poses."""
        lim = self.params.limits
        if not self.closed_form:
            if T.ndim == 2:
                return ik_numeric(self.kinematics(), T, lim, respect_limits=respect_limits,
                                  where=where)
            sols = all_solutions(self.kinematics(), T, lim, respect_limits=respect_limits)[0]
            return solutions_by_branch(sols, T)
        if T.ndim == 2:
            return ik_all(self.params, T, sin_q5_tol=self.sin_q5_tol,
                          respect_limits=respect_limits, where=where)
        out = np.full((T.shape[0], len(ALL_BRANCHES), 6), np.nan)
        for k, br in enumerate(ALL_BRANCHES):
            res = branch_solution(self.params, T, br)
            q = res["q"]
            ok = (res["outside_m"] <= REACH_TOL_M) & (np.abs(res["sin_q5"]) >= self.sin_q5_tol)
            if respect_limits:
                q, inside = shift_into_limits_batch(q, lim)
                ok &= inside
            out[ok, k] = q[ok]
        return out

    def ik_branch(self, T: np.ndarray, branch: Branch) -> dict[str, np.ndarray]:
        """One IK branch for a batch of poses, vectorised (closed form) or continued.

        Numerically, the branch is continued from pose to pose in the order given
        (:mod:`models.robot.ik.follow`). See :func:`models.robot.ik.branch_solution`.
        """
        self._require_ik()
        T = pose_matrix(T, "Robot.ik_branch: T")
        if not self.closed_form:
            T = T[None] if T.ndim == 2 else T
            if self._follower is None:
                self._follower = BranchFollower(self.kinematics(), self.params.limits)
            return self._follower.branch(T, ALL_BRANCHES.index(branch))
        return branch_solution(self.params, T, branch)

    def ik_paint(self, point: np.ndarray, tangent: np.ndarray, normal: np.ndarray, *,
                 standoff: float | None = None, tool_length: float | None = None,
                 respect_limits: bool = True) -> np.ndarray:
        """IK in paint-point form: surface point plus tool frame, as in (3.4).

        The wrist point is ``point - (standoff + tool length) * normal`` and the hand frame is
        ``[t, n × t, n]``. Returns what :meth:`ik` returns.
        """
        where = "Robot.ik_paint"
        vecs = {k: vector_batch(v, f"{where}: {k}", 3)
                for k, v in (("point", point), ("tangent", tangent), ("normal", normal))}
        n = batch_size(vecs, where)
        p, t, nrm = (v if n is None else np.broadcast_to(v, (n, 3)) for v in vecs.values())
        if standoff is not None:
            standoff = positive(standoff, f"{where}: standoff", unit="m")
        if tool_length is not None:
            tool_length = positive(tool_length, f"{where}: tool_length", unit="m",
                                   allow_zero=True)
        self._require_ik()
        T = wrist_pose_from_paint_point(self.params, p, t, nrm, standoff, tool_length)
        return self._ik(pose_matrix(T, f"{where}: tangent and normal"), respect_limits, "")

    # ------------------------------------------------------------------ dynamics
    def rnea(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray,
             f_tool: np.ndarray | None = None) -> np.ndarray:
        """Inverse dynamics ``tau`` [N m] by recursive Newton–Euler (3.56)–(3.104).

        Args:
            q: joint positions [rad].
            qd: joint rates [rad/s].
            qdd: joint accelerations [rad/s^2].
            f_tool: force on the gun at the nozzle, frame 6 [N]; default the file's thrust,
                ``(0, 0, -thrust)``.
        """
        if f_tool is None:
            f_tool = np.array([0.0, 0.0, -self.params.tool.thrust])
        return self._eval("rnea", q, qd, qdd, f_tool)

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Inertia matrix ``J(q)`` of (3.37) [kg m^2]: (6, 6) or (N, 6, 6)."""
        return self._eval("mass_matrix", q)

    def coriolis(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Coriolis/centrifugal vector ``f(q, qd)`` of (3.37) [N m]."""
        return self._eval("coriolis", q, qd)

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """Gravity vector ``g(q)`` of (3.37) [N m]."""
        return self._eval("gravity", q)

    def hand(self, q: np.ndarray) -> np.ndarray:
        """Hand term ``h(q)`` of (3.37) from the paint thrust [N m]."""
        return self._eval("hand", q)

    def bias(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """The seed's ``k = f + g + h`` [N m]."""
        return self._eval("bias", q, qd)

    def forward_dynamics(self, q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """``qdd = J⁻¹(tau − f − g − h)`` [rad/s^2], by the articulated-body algorithm."""
        return self._eval("forward_dynamics", q, qd, tau)

    def energy(self, q: np.ndarray, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Kinetic and potential energy [J]."""
        return self._eval("energy", q, qd)

    # ------------------------------------------------------------------ misc
    def to_urdf(self) -> str:
        """A URDF with links ``link1``…``link6`` (``link6`` is frame 6) and ``tool``.

        It carries the limits, the drives' friction and simple geometry; reading it back
        (base ``link0``, tip ``link6``) gives the same robot (:mod:`models.robot.urdf.export`).
        """
        return robot_to_urdf(self.params)

    def summary(self) -> dict[str, Any]:
        """A JSON-friendly description of the robot (:func:`models.robot.summary.robot_summary`)."""
        p = self.params
        origins = None if p.chain is None else np.array(self.origins(np.zeros(6)))
        return robot_summary(p, "closed-form" if self.closed_form else "numeric", origins)

    def __repr__(self) -> str:
        return f"Robot(name={self.name!r}, source={self.params.source!r})"


def load_robot(path: str | Path | None = None, *, codegen: bool = False,
               sin_q5_tol: float = DEFAULT_SIN_Q5_TOL, ik_method: str = "auto") -> Robot:
    """Load a robot from a TOML file.

    Args:
        path: robot file; ``None`` loads the seed robot (``models/data/paint6r.toml``).
        codegen: evaluate through compiled C code (see :class:`Robot`).
        sin_q5_tol: wrist-singularity tolerance of :meth:`Robot.ik`.
        ik_method: ``"auto"``, ``"closed-form"`` or ``"numeric"`` (see :class:`Robot`).

    Raises:
        RobotFileError: the file is missing or invalid (names the file, field and reason).
    """
    return Robot(read_robot_file(path), codegen=codegen, sin_q5_tol=sin_q5_tol,
                 ik_method=ik_method)


__all__ = ["IK_METHODS", "Branch", "Robot", "load_robot"]
