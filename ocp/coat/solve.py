"""Solve the coat-optimal OCP from the best constant-speed raster and measure the result.

:func:`solve_coat` builds the start (:mod:`ocp.coat.start`), the NLP (:mod:`ocp.coat.nlp`),
solves it with IPOPT (limited-memory Hessian: the film couples every node), and rebuilds the
motion exactly between the nodes (the jerk hold: :func:`ocp.paint.evaluate.cubic_motion`).
The result is never worse than its start on the objective: if the solver ends above the
start's objective the status says so (``"not improved"``) and the start is what the solve
returns (the start is a jerk-hold motion, so it satisfies the dynamics rows exactly). The
film of the result is measured by the ordinary coat path elsewhere (:mod:`ocp.coat.measure`),
never by the NLP's own model alone.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from functools import lru_cache
from typing import Any

import casadi as ca
import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.paint.gun import SprayGun
from spraybench.models.parts.surface import SurfaceSamples
from spraybench.models.robot.limits import Limits
from spraybench.models.robot.model import Robot
from spraybench.models.trajectory import JointMotion
from spraybench.ocp.coat.nlp import CoatNLP, build_nlp
from spraybench.ocp.coat.part import CoatPart, coat_part
from spraybench.ocp.coat.problem import (
    GAUSS_NEWTON,
    PAINT,
    CoatConfig,
    CoatPhase,
    coat_phases,
    interval_lengths,
)
from spraybench.ocp.coat.start import (
    RAMP_S,
    TURN_S,
    RasterPlan,
    best_raster,
    robot_start,
)
from spraybench.ocp.paint.evaluate import DENSE_DT_S, cubic_motion

#: Grid of the ordinary coat path for the start's mean film (the default target) [m].
TARGET_RESOLUTION_M = 0.005
#: Pairs kept by IPOPT's limited-memory Hessian (its default 6 converges several times slower
#: on the film objective).
LBFGS_HISTORY = 30
#: Torque floor of a derived limit [N m] (a joint that carries almost nothing keeps room).
TORQUE_FLOOR_NM = 1.0


@dataclass(frozen=True)
class CoatSetup:
    """Everything of a coat-optimal OCP before its solve.

    Attributes:
        part: the part.
        config: the options.
        baseline: the best constant-speed raster.
        plan: the start's raster.
        phases: the phases.
        limits: the limits imposed.
        film: the film's sample points.
        target: target thickness H [m].
        nlp: the NLP.
        z0: the start's variable vector.
        build_s: time to build it [s].
    """

    part: CoatPart
    config: CoatConfig
    baseline: RasterPlan
    plan: RasterPlan
    phases: tuple[CoatPhase, ...]
    limits: Limits = field(repr=False)
    film: SurfaceSamples = field(repr=False)
    target: float
    nlp: CoatNLP = field(repr=False)
    z0: np.ndarray = field(repr=False)
    build_s: float


@dataclass(frozen=True)
class CoatSolution:
    """A solved coat-optimal OCP.

    Attributes:
        setup: the problem (:class:`CoatSetup`: part, options, start, limits, NLP).
        status: ``"success"``, the solver's status, or ``"not improved"``.
        iterations: IPOPT iterations.
        wall_s: solve time [s] (the NLP's build excluded).
        cpu_s: the solve's processor time [s] (on a shared machine closer to an idle core's
            wall time than ``wall_s``).
        objective_start: the objective at the start [-].
        objective: the objective at the result [-].
        terms: the result's deviation, overspray fraction and effort [-, -, N²m²s].
        film: the OCP's film at its sample points (P,) [m].
        x: node states (N + 1, 18).
        w: jerks (N, 6).
        durations: phase durations [s].
        offsets: pass offsets ``v`` [m].
        max_violation: largest row violation at the result (bounds included).
        binding: the name of the most violated row group ("none" if feasible).
    """

    setup: CoatSetup = field(repr=False)
    status: str
    iterations: int
    wall_s: float
    cpu_s: float
    objective_start: float
    objective: float
    terms: dict[str, float]
    film: np.ndarray = field(repr=False)
    x: np.ndarray = field(repr=False)
    w: np.ndarray = field(repr=False)
    durations: np.ndarray
    offsets: np.ndarray
    max_violation: float
    binding: str

    @property
    def part(self) -> CoatPart:
        """The part."""
        return self.setup.part

    @property
    def config(self) -> CoatConfig:
        """The options."""
        return self.setup.config

    @property
    def baseline(self) -> RasterPlan:
        """The best constant-speed raster."""
        return self.setup.baseline

    @property
    def plan(self) -> RasterPlan:
        """The start's raster."""
        return self.setup.plan

    @property
    def phases(self) -> tuple[CoatPhase, ...]:
        """The phases."""
        return self.setup.phases

    @property
    def limits(self) -> Limits:
        """The limits imposed."""
        return self.setup.limits

    @property
    def film_samples(self) -> SurfaceSamples:
        """The OCP's film sample points."""
        return self.setup.film

    @property
    def target(self) -> float:
        """Target thickness H [m]."""
        return self.setup.target

    @property
    def cycle_time_s(self) -> float:
        """Length of the motion [s]."""
        return float(self.durations.sum())

    def node_times(self) -> np.ndarray:
        """Physical node times (N + 1,) [s]."""
        return np.concatenate([[0.0], np.cumsum(interval_lengths(self.phases, self.durations))])

    def gun_windows(self) -> list[tuple[float, float]]:
        """The time windows where the gun is on (the passes) [s]."""
        t = np.concatenate([[0.0], np.cumsum(self.durations)])
        return [(float(t[i]), float(t[i + 1])) for i, p in enumerate(self.phases)
                if p.kind == PAINT]

    def motion(self, robot: Robot, dt: float = DENSE_DT_S) -> tuple[JointMotion, np.ndarray]:
        """The motion at ``dt`` with RNEA torques, and the gun state per sample."""
        tn = self.node_times()
        t = np.union1d(np.arange(int(tn[-1] / dt) + 1) * dt, [tn[-1]])
        q, qd, qdd = cubic_motion(tn, self.x, self.w, t)
        tau = robot.rnea(q, qd, qdd)
        on = np.zeros(t.size, dtype=bool)
        for a, b in self.gun_windows():
            on |= (t >= a) & (t <= b)
        return JointMotion("coat-optimal", t, q, qd, qdd, tau=tau), on

    def summary(self) -> dict[str, Any]:
        """The solver's side of the JSON of ``coat optimize``."""
        return {"status": self.status, "iterations": self.iterations, "wall_s": self.wall_s,
                "cpu_s": self.cpu_s,
                "build_s": self.setup.build_s, "objective_start": self.objective_start,
                "objective": self.objective, "deviation": self.terms["deviation"],
                "overspray_fraction_ocp": self.terms["overspray"],
                "target_um": self.target * 1e6, "cycle_time_s": self.cycle_time_s,
                "passes": self.plan.n_passes, "pass_offsets_m": self.offsets.tolist(),
                "pass_durations_s": [float(d) for p, d in zip(self.phases, self.durations,
                                                              strict=True) if p.kind == PAINT],
                "max_violation": self.max_violation, "binding": self.binding}


@lru_cache(maxsize=8)
def start_plan(part: CoatPart, gun: SprayGun, n_passes: int | None = None) -> RasterPlan:
    """The best constant-speed raster of a part (cached: it depends on part and gun only)."""
    return best_raster(part, gun, passes=(3, 4, 5) if n_passes is None else (n_passes,))


@lru_cache(maxsize=16)
def _mean_film(part: CoatPart, gun: SprayGun, plan: RasterPlan) -> float:
    """The mean film of a constant-speed raster over the part (the default target) [m].

    Cached: the Pareto front's solves share it.
    """
    return float(part.coat(plan.history(part), gun, TARGET_RESOLUTION_M).metrics.part.mean)


def _limits(robot: Robot, x: np.ndarray, config: CoatConfig) -> Limits:
    """The robot file's limits; a missing torque limit is ``torque_margin`` × the start's."""
    own = Limits.from_robot(robot)
    if own.torque is not None and np.all(np.isfinite(own.torque)):
        return own
    tau = robot.rnea(x[:, 0:6], x[:, 6:12], x[:, 12:18])
    derived = np.maximum(config.torque_margin * np.abs(tau).max(axis=0), TORQUE_FLOOR_NM)
    return Limits.from_robot(robot, torque=derived)


def _violation(nlp: CoatNLP, g: np.ndarray, z: np.ndarray) -> tuple[float, str]:
    """Largest violation of rows and variable bounds, and the row group it is in."""
    worst, name = 0.0, "none"
    for nm, sl in nlp.row_names:
        v = float(np.max(np.maximum(nlp.lbg[sl] - g[sl], g[sl] - nlp.ubg[sl]), initial=0.0))
        if v > worst:
            worst, name = v, nm
    vb = float(np.max(np.maximum(nlp.lbz - z, z - nlp.ubz)))
    if vb > worst:
        worst, name = vb, "phase duration bounds"
    return worst, name


def _effort(robot: Robot, phases: tuple[CoatPhase, ...], x: np.ndarray, D: np.ndarray
            ) -> float:
    """∫(τᵀτ + q̈ᵀq̈) dt of node states by the trapezoid rule [N²m²s]."""
    tau = robot.rnea(x[:, 0:6], x[:, 6:12], x[:, 12:18])
    h = interval_lengths(phases, D)
    hn = np.concatenate([[h[0] / 2], (h[:-1] + h[1:]) / 2, [h[-1] / 2]])
    return float(hn @ np.sum(tau ** 2 + x[:, 12:18] ** 2, axis=1))


def setup_coat(part: CoatPart | str, robot: Robot, gun: SprayGun | None = None,
               config: CoatConfig | None = None, *, baseline: RasterPlan | None = None
               ) -> CoatSetup:
    """The start, the limits, the film samples and the NLP of a part's coat-optimal OCP.

    Args:
        part: the part or its name (:data:`ocp.coat.part.PARTS`).
        robot: the robot.
        gun: the gun (default :class:`SprayGun`).
        config: the options.
        baseline: the best constant-speed raster if known (default: searched,
            :func:`start_plan`).

    Raises:
        InputError: bad options, an elliptical gun, or a part out of reach.
    """
    cfg = config or CoatConfig()
    gun = gun or SprayGun()
    part = coat_part(part) if isinstance(part, str) else part
    if gun.is_elliptical:
        raise InputError("coat optimize gun", "the coat-optimal OCP needs a circular pattern")
    t0 = time.perf_counter()
    baseline = start_plan(part, gun) if baseline is None else baseline
    if cfg.target_um is None:
        target = _mean_film(part, gun, baseline)
    else:
        target = cfg.target_um * 1e-6
    if cfg.n_passes is None:  # the best raster, or twice its passes if that is better
        plan = min(baseline, start_plan(part, gun, 2 * baseline.n_passes), key=lambda p: p.cv)
    else:
        plan = start_plan(part, gun, cfg.n_passes)
    n = plan.n_passes
    plan = replace(plan, speed=plan.speed * _mean_film(part, gun, plan) / target)  # at target
    lo, hi = target * plan.speed / cfg.speed_max, target * plan.speed / cfg.speed_min
    if not cfg.speed_min <= plan.speed <= cfg.speed_max:
        raise InputError("coat optimize: target_um", (
            f"{target * 1e6:.4g} µm needs a gun speed of {plan.speed:.3g} m/s on {n} passes, "
            f"outside the speed limits [{cfg.speed_min:g}, {cfg.speed_max:g}] m/s: the gun "
            f"cannot lay it; choose a target between {lo * 1e6:.3g} and {hi * 1e6:.3g} µm"))
    length = part.size[0] + 2 * plan.run_out
    phases = coat_phases(cfg, RAMP_S, np.full(plan.n_passes, length / plan.speed),
                         np.full(plan.n_passes - 1, TURN_S))
    x0, w0, D0 = robot_start(robot, part, plan, phases)
    limits = _limits(robot, x0, cfg)
    n_u = max(2, math.ceil(part.size[0] / cfg.film_step_u_m))
    n_v = max(2, math.ceil(part.size[1] / plan.spacing * cfg.film_points_per_pass))
    film = part.film_samples(n_u, n_v)
    nlp = build_nlp(robot, part, gun, film, phases, limits, cfg, q0=x0[0, 0:6], target=target,
                    effort_ref=_effort(robot, phases, x0, D0),
                    cycle_max_s=cfg.cycle_factor * float(D0.sum()))
    return CoatSetup(part=part, config=cfg, baseline=baseline, plan=plan, phases=phases,
                     limits=limits, film=film, target=float(target), nlp=nlp,
                     z0=nlp.pack(x0, w0, D0, plan.centres(part)),
                     build_s=time.perf_counter() - t0)


def solve_coat(part: CoatPart | str, robot: Robot, gun: SprayGun | None = None,
               config: CoatConfig | None = None, *, baseline: RasterPlan | None = None,
               warm: CoatSolution | None = None) -> CoatSolution:
    """Solve the coat-optimal OCP of a part (module docstring; arguments: :func:`setup_coat`).

    ``warm`` is a solution of the same problem with other weights: IPOPT starts from it (the
    never-worse check still compares with the raster start).

    Raises:
        InputError: bad options, an elliptical gun, or a part out of reach.
    """
    st = setup_coat(part, robot, gun, config, baseline=baseline)
    nlp, z0, cfg = st.nlp, st.z0, st.config
    J0 = float(ca.Function("f", [nlp.nlp["x"]], [nlp.nlp["f"]])(z0))
    scaled = {**nlp.nlp, "f": nlp.nlp["f"] / J0}  # the start's objective is 1
    hess = {"ipopt.hessian_approximation": "limited-memory",
            "ipopt.limited_memory_max_history": LBFGS_HISTORY,
            "ipopt.acceptable_tol": 1e-4, "ipopt.acceptable_iter": 10}
    solver = ca.nlpsol("coat", "ipopt", scaled, {
        "ipopt.max_iter": cfg.max_iter, "ipopt.tol": cfg.tol, "ipopt.print_level": 0,
        "ipopt.sb": "yes", "print_time": False,
        **(nlp.derivatives(J0) if cfg.hessian == GAUSS_NEWTON else hess)})
    t1, c1 = time.perf_counter(), time.process_time()
    first = z0 if warm is None else nlp.pack(warm.x, warm.w, warm.durations, warm.offsets)
    res = solver(x0=first, lbx=nlp.lbz, ubx=nlp.ubz, lbg=nlp.lbg, ubg=nlp.ubg)
    wall, cpu = time.perf_counter() - t1, time.process_time() - c1
    stats = solver.stats()
    z = np.asarray(res["x"]).ravel()
    J = float(res["f"]) * J0
    status = "success" if stats["success"] else str(stats["return_status"])
    if J > J0:
        status, z, J = "not improved", z0, J0
    g = np.asarray(ca.Function("g", [nlp.nlp["x"]], [nlp.nlp["g"]])(z)).ravel()
    viol, binding = _violation(nlp, g, z)
    dev, over, eff, T = (np.asarray(a).ravel() for a in nlp.terms(z))
    x, w, D, V = nlp.unpack(z)
    return CoatSolution(setup=st, status=status, iterations=int(stats["iter_count"]),
                        wall_s=wall, cpu_s=cpu,
                        objective_start=J0, objective=J,
                        terms={"deviation": float(dev[0]), "overspray": float(over[0]),
                               "effort": float(eff[0])},
                        film=T, x=x, w=w, durations=D, offsets=V, max_violation=viol,
                        binding=binding)


__all__ = ["CoatSetup", "CoatSolution", "setup_coat", "solve_coat", "start_plan"]
