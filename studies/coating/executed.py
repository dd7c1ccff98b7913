"""The seed's plate as taught and as executed: coat the robot's own gun-pose history.

Sources of the gun-pose history (``spraybench coat plate --source …``):

- ``ideal``: the ideal raster (straight passes, perpendicular gun, exact speed;
  :func:`studies.coating.plate.coat_ideal`);
- ``reference``: the teach-in trajectory of the ``teach-plate`` scenario (44 knots, overlapped
  cubics) through the robot's forward kinematics — what the planner asks for;
- ``closed-loop``: the computed-torque closed loop along that reference, started from rest as
  the seed's robot (:mod:`ocp.control.simulate`) — what the robot does;
- ``ocp``: the painting OCP's optimised trajectory (:mod:`ocp`), when available.

The gun is triggered on the passes only: the flow is on while the spray spot (nozzle +
standoff along the gun axis) lies within :data:`TRIGGER_BAND_M` of a pass centre line, and off
on the connecting strokes at the plate's short edges. The plate is the scenario's plate in the
base frame (:func:`models.paths.scenarios.teach_plate`), sampled for the deposition model at the
requested resolution.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.paint.coating import CoatingResult
from spraybench.models.paint.gun import SprayGun
from spraybench.models.paint.gun_history import GunHistory
from spraybench.models.parts.plate import RectangularPlate
from spraybench.models.paths.plate_raster import PLATE_PASSES, pass_spacing
from spraybench.models.robot.model import Robot

SOURCES = ("ideal", "reference", "closed-loop", "ocp")
#: Half-width of the band around a pass centre line in which the gun sprays [m].
TRIGGER_BAND_M = 0.01
#: Time step of the gun-pose history taken from a joint trajectory [s].
HISTORY_DT_S = 0.001


def available_sources() -> tuple[str, ...]:
    """The robot sources that can be coated here (``ocp`` needs the painting OCP module)."""
    import importlib.util

    robot_sources = ["reference", "closed-loop"]
    if importlib.util.find_spec("spraybench.ocp.paint.solve") is not None:
        robot_sources.append("ocp")
    return tuple(robot_sources)


def pass_trigger(plate: RectangularPlate, spots: np.ndarray, passes: int = PLATE_PASSES,
                 band: float = TRIGGER_BAND_M) -> np.ndarray:
    """Flow fraction (M,): 1 while the spray spot is within ``band`` of a pass centre line."""
    local = plate.to_local(spots)
    d = pass_spacing(plate, passes)
    lines = np.arange(passes) * d
    near = np.min(np.abs(local[:, 1:2] - lines[None, :]), axis=1) <= band
    inside = (local[:, 0] >= -band) & (local[:, 0] <= plate.size[0] + band)
    return (near & inside).astype(float)


def history_from_joints(robot: Robot, t: np.ndarray, q: np.ndarray, plate: RectangularPlate,
                        standoff: float | None = None, trigger: str = "passes",
                        planned: np.ndarray | None = None) -> GunHistory:
    """Gun-pose history of a joint history through the robot's FK, triggered on the passes.

    Args:
        robot: the robot (its FK gives the nozzle frames).
        t: times (M,) [s].
        q: joint angles (M, 6) [rad].
        plate: the plate in the base frame.
        standoff: nozzle-to-spot distance for the trigger [m] (default: the robot file's).
        trigger: ``"passes"`` (spray on the passes only) or ``"always"``.
        planned: where the source plans to paint (M,) bool (default: everywhere); the gun
            is off elsewhere in both trigger modes (the OCP's ramp-up and turnarounds).
    """
    if trigger not in ("passes", "always"):
        raise InputError("coat plate --trigger", f"must be 'passes' or 'always', got {trigger!r}")
    frames = robot.fk_nozzle(q)
    h = robot.params.tool.standoff if standoff is None else standoff
    spots = frames[:, :3, 3] + h * frames[:, :3, 2]
    flow = pass_trigger(plate, spots) if trigger == "passes" else np.ones(len(t))
    if planned is not None:
        flow = flow * np.asarray(planned, dtype=float)
    return GunHistory.from_nozzle_frames(t, frames, pattern_column=1, trigger=flow)


def motion_errors(robot: Robot, t: np.ndarray, q: np.ndarray, plate: RectangularPlate,
                  speed: float = 0.5, planned: np.ndarray | None = None) -> dict[str, float]:
    """How far an executed gun motion is from the painting rules, while the gun sprays.

    Returns the largest standoff error (nozzle to plate plane along the gun axis, against the
    robot file's standoff) [mm], gun tilt from the plate normal [deg] and relative spot-speed
    error against ``speed`` [-], over the samples where the gun is triggered on the passes
    (and, with ``planned``, where the source plans to paint). These are the inputs of the
    coating sensitivity study, measured on the robot's motion.
    """
    frames = robot.fk_nozzle(q)
    p, n = frames[:, :3, 3], frames[:, :3, 2]
    normal = plate.normal
    # distance along the gun axis from the nozzle to the plate plane
    depth = ((np.asarray(plate.origin) - p) @ normal) / (n @ normal)
    spots = p + depth[:, None] * n
    on = pass_trigger(plate, spots) > 0
    if planned is not None:
        on &= np.asarray(planned, dtype=bool)
    tilt = np.degrees(np.arccos(np.clip(-(n @ normal), -1.0, 1.0)))
    v = np.gradient(spots, t, axis=0)
    spot_speed = np.linalg.norm(v - (v @ normal)[:, None] * normal, axis=1)
    h0 = robot.params.tool.standoff
    return {"standoff_error_mm": float(1e3 * np.abs(depth[on] - h0).max()),
            "tilt_deg": float(tilt[on].max()),
            "speed_error_rel": float(np.abs(spot_speed[on] / speed - 1.0).max())}


def joint_history(source: str, robot: Robot) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Times, joint angles and the planned-painting mask of a source on ``teach-plate``.

    The mask is True everywhere for the reference and the closed loop (they paint along the
    whole taught path; the pass trigger decides), and on the painting phases for the OCP
    (gun off on its ramp-up and turnarounds).
    """
    from spraybench.models.paths.scenarios import reference_trajectory

    if source not in SOURCES or source == "ideal":
        raise InputError("coat plate --source",
                         f"{source!r} has no joint history; choose reference, closed-loop or "
                         "ocp")
    traj = reference_trajectory("teach-plate", robot)
    if source == "reference":
        n = round(traj.duration / HISTORY_DT_S)
        t = np.arange(n + 1) * HISTORY_DT_S
        return t, traj.sample(t)[0], np.ones(t.size, dtype=bool)
    if source == "closed-loop":
        from spraybench.ocp.control.simulate import SimConfig, simulate

        res = simulate(robot, traj, SimConfig(rate_hz=1.0 / HISTORY_DT_S))
        return res.t, res.q, np.ones(res.t.size, dtype=bool)
    if "ocp" not in available_sources():
        raise InputError("coat plate --source ocp",
                         "the painting OCP (spraybench.ocp.paint.solve) is not available in "
                         "this installation; use --source reference or closed-loop")
    from spraybench.ocp.paint.solve import paint_joint_history

    return paint_joint_history("teach-plate", robot)


def executed_history(source: str, robot: Robot, trigger: str = "passes",
                     history: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
                     ) -> tuple[GunHistory, RectangularPlate]:
    """The gun-pose history of a source and the scenario's plate.

    ``history`` is the source's ``(t, q, planned)`` when the caller already has it
    (:func:`joint_history`), so an OCP is not solved twice.
    """
    from spraybench.models.paths.scenarios import teach_plate

    plate = teach_plate()
    t, q, planned = history if history is not None else joint_history(source, robot)
    return history_from_joints(robot, t, q, plate, trigger=trigger, planned=planned), plate


def coat_source(source: str, robot: Robot, gun: SprayGun, resolution: float = 0.002,
                max_step: float | None = None, trigger: str = "passes",
                history: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
                ) -> CoatingResult:
    """Coat the seed's plate with a source's gun motion (``history``: its known history)."""
    from spraybench.models.paint.coating import coat_plate

    hist, plate = executed_history(source, robot, trigger, history)
    return coat_plate(hist, replace(plate, resolution=resolution), gun, max_step=max_step)
