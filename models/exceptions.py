"""One family of errors for the whole workbench.

Every error a user can cause derives from :class:`SprayBenchError`. Each carries the
failing object (a file, a field, a joint value, an arc length) and a message that says
what went wrong, where, and how to fix it. The CLI prints ``str(err)`` as one line and
exits non-zero; ``--debug`` shows the traceback.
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

    Args:
        distance_m: how far outside the reachable set the point lies [m].
        where: optional context, e.g. ``"arc length s = 0.412 m"`` or ``"knot row 7"``.
    """

    def __init__(self, distance_m: float, where: str = "", detail: str = "") -> None:
        self.distance_m = float(distance_m)
        self.where = where
        loc = f" at {where}" if where else ""
        extra = f" ({detail})" if detail else ""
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


class InputError(SprayBenchError):
    """Bad user input other than a robot file: a CLI option, a knot file, a config value.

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
