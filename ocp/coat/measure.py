"""A coat-optimal motion measured by the ordinary paths, never by the NLP's own model.

- :func:`motion_film`: a joint motion and its gun state through the robot's FK into a gun-pose
  history, coated by the ordinary coat path (:meth:`ocp.coat.part.CoatPart.coat`,
  :mod:`models.paint.coating`: the exact rate, resampled in time, the plate's ray budget);
- :func:`replay`: the motion as the reference of the computed-torque closed loop with the
  robot's full dynamics (:func:`ocp.control.simulate.simulate`, from rest), and the largest
  applied |τ| over its limit;
- :func:`film_agreement`: the ordinary film at the OCP's own sample points against the OCP's
  film there.
"""

from __future__ import annotations

import numpy as np

from spraybench.models.paint.coating import CoatingResult, coat_surface
from spraybench.models.paint.gun import SprayGun
from spraybench.models.paint.gun_history import GunHistory
from spraybench.models.parts.surface import SurfaceSamples
from spraybench.models.robot.limits import Limits
from spraybench.models.robot.model import Robot
from spraybench.models.trajectory import JointMotion
from spraybench.ocp.coat.part import CoatPart

#: Grid of the ordinary coat path for the reported film [m].
FILM_RESOLUTION_M = 0.005


def gun_history(robot: Robot, motion: JointMotion, gun_on: np.ndarray) -> GunHistory:
    """The gun-pose history of a joint motion (FK nozzle frames, trigger = gun state)."""
    return GunHistory.from_nozzle_frames(motion.t, robot.fk_nozzle(motion.q),
                                         pattern_column=None,
                                         trigger=np.asarray(gun_on, dtype=float))


def motion_film(robot: Robot, part: CoatPart, gun: SprayGun, motion: JointMotion,
                gun_on: np.ndarray, resolution: float = FILM_RESOLUTION_M) -> CoatingResult:
    """The ordinary film of a joint motion on the part."""
    return part.coat(gun_history(robot, motion, gun_on), gun, resolution)


def film_agreement(robot: Robot, gun: SprayGun, motion: JointMotion, gun_on: np.ndarray,
                   samples: SurfaceSamples, film: np.ndarray, target: float) -> float:
    """Largest |ordinary − OCP| film at the OCP's sample points, over the target [-]."""
    ordinary = coat_surface(gun_history(robot, motion, gun_on), samples, gun).thickness
    return float(np.max(np.abs(ordinary - film)) / target)


def replay(robot: Robot, motion: JointMotion, limits: Limits) -> dict[str, float]:
    """The motion through the computed-torque closed loop (full dynamics, from rest).

    Returns:
        ``max_torque_ratio`` (largest applied |τ_i|/limit_i), ``max_tracking_error_rad``,
        ``peak_torque_Nm`` per joint and ``energy_J`` (positive mechanical work).
    """
    from spraybench.ocp.control.simulate import SimConfig, simulate

    sim = simulate(robot, motion, SimConfig())
    m = sim.metrics()
    return {"max_torque_ratio": _torque_ratio(limits, sim.qd, sim.tau),
            "max_tracking_error_rad": float(m["max_position_error_rad"]),
            "peak_torque_Nm": m["peak_torque_Nm"], "energy_J": float(m["energy_J"])}


def torque_ratio(motion: JointMotion, limits: Limits) -> float:
    """Largest |τ_i|/limit_i of a motion's own (RNEA) torques [-]."""
    assert motion.tau is not None
    return _torque_ratio(limits, motion.qd, motion.tau)


def _torque_ratio(limits: Limits, qd: np.ndarray, tau: np.ndarray) -> float:
    """Limits.max_ratios' largest |τ_i|/limit_i, 0 without torque limits [-]."""
    return limits.max_ratios(qd, tau).get("max_torque_ratio", 0.0)


__all__ = ["FILM_RESOLUTION_M", "film_agreement", "gun_history", "motion_film", "replay",
           "torque_ratio"]
