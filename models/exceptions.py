"""One family of errors for the whole workbench.

Every error a user can cause derives from :class:`SprayBenchError`. Each carries the
failing object (a file, a field, a joint value, an arc length) and a message that says
what went wrong, where, and how to fix it. The CLI prints ``str(err)`` as one line and
exits non-zero; ``--debug`` shows the traceback.

Likely mistakes that are not errors (a value plausible only in another unit, a joint value
outside the robot file's limits) are warnings of the family :class:`SprayBenchWarning`,
issued with :func:`warnings.warn`; the CLI prints each as one line ``spraybench: warning: …``.
"""

from __future__ import annotations

from pathlib import Path


class SprayBenchError(Exception):
    """Base class of every user-facing spraybench error."""

    exit_code: int = 2


class RobotFileError(SprayBenchError):
    """A robot TOML file is malformed or physically invalid.

    Args:
        path: the file that failed to load.
        field: dotted name of the offending field, e.g. ``link[3].mass``.
        reason: what is wrong and how to fix it.
    """

    def __init__(self, path: str | Path | None, field: str, reason: str) -> None:
        self.path = str(path) if path is not None else "<robot>"
        self.field = field
        self.reason = reason
        super().__init__(f"{self.path}: {field}: {reason}")


class IKUnsupported(SprayBenchError):
    """The robot's DH structure is outside what the closed-form IK handles."""

    def __init__(self, robot_name: str, reason: str) -> None:
        self.robot_name = robot_name
        self.reason = reason
        super().__init__(
            f"robot '{robot_name}': closed-form IK unavailable: {reason} "
            "(FK and dynamics still work; use a seed-like DH structure for IK)"
        )


class UnreachablePose(SprayBenchError):
    """A wrist point lies outside the arm's workspace.

    The reachable set of the wrist point in the arm plane is an annulus about joint 2: a point
    can be beyond its outer radius ``a2 + a3`` (too far) or inside its inner void, the disc of
    radius ``|a2 - a3|`` (too close to the shoulder). The advice depends on which.

    Args:
        distance_m: how far outside the reachable set the point lies [m].
        where: optional context, e.g. ``"arc length s = 0.412 m"`` or ``"knot row 7"``.
        detail: optional extra explanation, shown in parentheses.
        inner: the point lies in the inner void (too close), not beyond the outer reach.
    """

    def __init__(self, distance_m: float, where: str = "", detail: str = "", *,
                 inner: bool = False) -> None:
        self.distance_m = float(distance_m)
        self.where = where
        self.inner = inner
        loc = f" at {where}" if where else ""
        extra = f" ({detail})" if detail else ""
        if inner:
            super().__init__(
                f"pose unreachable{loc}: the wrist point is {self.distance_m * 1000:.1f} mm "
                f"inside the inner void of the arm, nearer to joint 2 than |a2 - a3| "
                f"allows{extra}; move the target farther from the robot's shoulder"
            )
            return
        super().__init__(
            f"pose unreachable{loc}: the wrist point is {self.distance_m * 1000:.1f} mm outside "
            f"the workspace{extra}; move the target closer to the robot or reduce the standoff"
        )


class WristSingularity(SprayBenchError):
    """A pose or path meets the wrist singularity ``sin(q5) = 0``.

    At ``s5 = 0`` the axes of joints 2, 3, 4 and 6 are parallel and ``q234`` and ``q6`` are
    undetermined.
    """

    def __init__(self, sin_q5: float, tol: float, where: str = "") -> None:
        self.sin_q5 = float(sin_q5)
        self.tol = float(tol)
        self.where = where
        loc = f" at {where}" if where else ""
        super().__init__(
            f"wrist singularity{loc}: |sin q5| = {abs(self.sin_q5):.3g} < tolerance {tol:.3g}; "
            "tilt the gun axis away from joint 1's horizontal axis or move the target"
        )


class ShoulderSingularity(SprayBenchError):
    """The wrist point lies on the base axis, so ``q1`` is undetermined."""

    def __init__(self, radius_m: float, where: str = "") -> None:
        self.radius_m = float(radius_m)
        loc = f" at {where}" if where else ""
        super().__init__(
            f"shoulder singularity{loc}: the wrist point is {radius_m * 1000:.3g} mm from the "
            "base axis, so q1 is undetermined; move the target off the z0 axis"
        )


class InputError(SprayBenchError, ValueError):
    """Bad user input other than a robot file: an option, a knot file, an API array.

    A config value too. A :class:`ValueError` as well, so that callers that caught
    ``ValueError`` still work.

    Args:
        where: the option, file and row, or field name.
        reason: what is wrong and how to fix it.
    """

    def __init__(self, where: str, reason: str) -> None:
        self.where = where
        self.reason = reason
        super().__init__(f"{where}: {reason}")


class SolveFailed(SprayBenchError):
    """A numerical solve (NLP, integrator) did not succeed.

    The attached ``result`` is the solver's partial result object (status, iterations,
    largest violation) so callers can inspect it.
    """

    exit_code = 3

    def __init__(self, message: str, result: object | None = None) -> None:
        self.result = result
        super().__init__(message)


class SprayBenchWarning(UserWarning):
    """Base class of every spraybench warning: input that is accepted but likely a mistake."""


class UnitWarning(SprayBenchWarning, UserWarning):
    """A value is plausible only in another unit (radians given as degrees, mm given as m).

    The rules and their thresholds are stated in ``docs/robot-file.md``.
    """


class LimitWarning(SprayBenchWarning, UserWarning):
    """A value lies outside a limit of the robot file (e.g. a joint value given to ``fk``)."""
