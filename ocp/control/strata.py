"""The seed's updating policy (4.1.1): concentric spherical strata from trace(J) along the radius.

The seed plots the trace of the inertia matrix J(q) as the arm moves from its most extended to
its most contracted position on a straight line (Fig. 4.1), approximates the curve by steps
(Fig. 4.2), and updates J and k only when the end effector crosses from one stratum (a
spherical shell around the robot) into another (Fig. 4.3). The seed gives no boundaries.

Our rule (configurable): the radius is the distance from the stratum centre (default: the
shoulder, frame-1 origin, so the radius measures the arm's extension) to the wrist point
(frame-6 origin). Starting at the outermost radius, a new stratum begins wherever trace(J) has
changed by more than a tolerance from its value at the stratum's outer edge.

- ``mode="absolute"`` (default, the seed's description): the tolerance is ``tol`` times the
  smallest trace of the sweep, the same number of kg m² in every stratum. trace(J) grows
  roughly as r² (joint 1 carries the whole arm), so d trace/dr grows outward and the strata
  get thinner as the arm extends, as the seed says.
- ``mode="relative"``: the tolerance is ``tol`` times the trace at the stratum's outer edge,
  which bounds the relative model error ``J⁻¹ΔJ``. Because trace ∝ r², the strata then come
  out nearly uniform (slightly thicker outward): the seed's picture is specific to an
  absolute criterion.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from spraybench.models.exceptions import IKUnsupported, InputError
from spraybench.models.robot.ik import Branch
from spraybench.models.robot.model import Robot
from spraybench.models.tolerances import SWEEP_REACH_TOL_M


@dataclass(frozen=True)
class TraceProfile:
    """trace(J) along a radial line (the data of seed Fig. 4.1).

    Attributes:
        radius_m: distance from the centre to the wrist point [m], decreasing.
        trace: trace of the mass matrix [kg m^2].
        q: the joint vectors along the line (N, 6) [rad].
    """

    radius_m: np.ndarray
    trace: np.ndarray
    q: np.ndarray


@dataclass(frozen=True)
class Strata:
    """Concentric spherical strata.

    Attributes:
        boundaries_m: increasing shell radii [m]; stratum index = number of boundaries below
            the radius.
        center_m: centre of the spheres in the base frame [m].
    """

    boundaries_m: tuple[float, ...]
    center_m: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        b = np.asarray(self.boundaries_m, dtype=float)
        if b.ndim != 1 or not np.all(np.isfinite(b)) or np.any(b <= 0):
            raise InputError("strata boundaries", "must be finite radii > 0 [m]")
        if not np.all(np.diff(b) > 0):
            raise InputError("strata boundaries", "must be strictly increasing")

    def index(self, radius_m: np.ndarray) -> np.ndarray:
        """Stratum index of each radius."""
        return np.searchsorted(np.asarray(self.boundaries_m), np.asarray(radius_m), side="right")

    def radius(self, wrist_points: np.ndarray) -> np.ndarray:
        """Distance of wrist point(s) from the centre [m]."""
        return np.linalg.norm(np.asarray(wrist_points) - np.asarray(self.center_m), axis=-1)


@dataclass(frozen=True)
class StrataRule:
    """How to derive strata from trace(J).

    Attributes:
        tol: largest change of trace(J) inside one stratum, as a fraction of the smallest
            trace of the sweep (``absolute``) or of the stratum's outer trace (``relative``).
        mode: ``"absolute"`` or ``"relative"`` (see the module docstring).
        elevation_rad: elevation of the radial line above the shoulder's horizontal [rad].
        r_min_m: innermost radius of the sweep [m] (default: 0.25 of the reach).
        r_max_m: outermost radius [m] (default: 0.98 of the reach).
        samples: points of the sweep.
        branch: IK branch for the sweep.
    """

    tol: float = 0.25
    mode: str = "absolute"
    elevation_rad: float = 0.0
    r_min_m: float | None = None
    r_max_m: float | None = None
    samples: int = 400
    branch: Branch = field(default_factory=lambda: Branch(0, -1, 1))

    def __post_init__(self) -> None:
        if not 0.0 < self.tol < 10.0:
            raise InputError("StrataRule.tol", f"must be in (0, 10), got {self.tol}")
        if self.mode not in ("absolute", "relative"):
            raise InputError("StrataRule.mode", f"must be 'absolute' or 'relative', got "
                             f"{self.mode!r}")
        if self.samples < 10:
            raise InputError("StrataRule.samples", f"must be >= 10, got {self.samples}")


def shoulder(robot: Robot) -> np.ndarray:
    """The shoulder point (frame-1 origin) in the base frame [m]."""
    return np.array(robot.origins(np.zeros(6)))[:, 1]


def trace_profile(robot: Robot, rule: StrataRule = StrataRule()) -> TraceProfile:
    """trace(J) as the wrist point moves in a straight line from extended to contracted.

    The wrist point moves along a ray from the shoulder at ``rule.elevation_rad`` in the
    x0–z0 plane; the gun axis stays along the ray (``sin q5 = 1``, far from the wrist
    singularity), as on the seed's "linear path".
    """
    reason = robot.params.ik_unsupported_reason()
    if reason is not None:  # the profile is walked by closed-form IK
        raise IKUnsupported(robot.name, reason)
    reach = robot.params.links[1].a + robot.params.links[2].a
    r_max = rule.r_max_m if rule.r_max_m is not None else 0.98 * reach
    r_min = rule.r_min_m if rule.r_min_m is not None else 0.25 * reach
    radii = np.linspace(r_max, r_min, rule.samples)
    c, s = np.cos(rule.elevation_rad), np.sin(rule.elevation_rad)
    ray = np.array([c, 0.0, s])
    tangent = np.array([-s, 0.0, c])
    T = np.zeros((rule.samples, 4, 4))
    T[:, 3, 3] = 1.0
    T[:, :3, 0] = tangent
    T[:, :3, 2] = ray
    T[:, :3, 1] = np.cross(ray, tangent)
    T[:, :3, 3] = shoulder(robot) + radii[:, None] * ray
    res = robot.ik_branch(T, rule.branch)
    ok = res["outside_m"] <= SWEEP_REACH_TOL_M
    if not np.all(ok):
        bad = radii[~ok]
        raise InputError("strata sweep", f"radii {bad.min():.3f}–{bad.max():.3f} m are out "
                         "of reach; narrow r_min_m/r_max_m")
    q = res["q"]
    tr = np.trace(robot.mass_matrix(q), axis1=1, axis2=2)
    return TraceProfile(radius_m=radii, trace=tr, q=q)


def derive_strata(robot: Robot, rule: StrataRule = StrataRule()) -> tuple[Strata, TraceProfile]:
    """Strata boundaries from trace(J) (the seed's Fig. 4.2 step approximation).

    Returns:
        The strata (centred on the shoulder) and the trace profile they came from.
    """
    prof = trace_profile(robot, rule)
    bounds = []
    ref = prof.trace[0]
    floor = float(np.min(prof.trace))
    for r, tr in zip(prof.radius_m, prof.trace, strict=True):
        scale = floor if rule.mode == "absolute" else abs(ref)
        if abs(tr - ref) > rule.tol * scale:
            bounds.append(float(r))
            ref = tr
    return Strata(tuple(sorted(bounds)), tuple(shoulder(robot).tolist())), prof  # type: ignore[arg-type]
