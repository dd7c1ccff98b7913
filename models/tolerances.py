"""Named tolerances: every numerical threshold the library applies, in one place.

A tolerance that decides whether input is accepted, whether a pose is singular, or whether a
result is feasible is a modelling decision: it is named here, with its unit and why it has
its value, and imported where it is used. Test tolerances live in ``tests/tolerances.py``.
"""

from __future__ import annotations

#: |‖v‖ − 1| accepted for a unit vector computed in double precision (a path's frame, a
#: plate's normal) [-]: round-off, not a user's rounding.
UNIT_VECTOR_TOL = 1e-9

# ---- limit checks and round-off slacks (the OCP problems)
#: Slack of the limit checks of a given state (a boundary state of an OCP), relative to the
#: limit (or to the joint range) [-]: a state exactly on a limit is inside, round-off above it
#: too.
LIMIT_SLACK = 1e-12
#: Relative round-off slack of a comparison between two computed times (a horizon's end
#: against a reference's duration) [-]: equal up to round-off counts as equal.
ROUNDOFF_REL = 1e-12
#: Slack of a time comparison against round-off, absolute [s] (the same check near t = 0).
TIME_ROUNDOFF_S = 1e-12
#: Slack before rounding a ratio to a whole count (intervals of a phase, samples of a grid)
#: [-]: a ratio that is an integer up to round-off is not rounded past it.
COUNT_SLACK = 1e-9


# ---- the API's input checks and the unit-mistake warnings (issue 12, items 8 and 11)

#: Largest entry of ``|RᵀR − I|`` and of ``|T[3] − [0 0 0 1]|`` accepted for a pose [-]: a
#: rotation typed with 7 significant digits passes, a scaled or sheared one does not (the
#: CLI's ``ik --pose`` has always used this value).
POSE_ROTATION_TOL = 1e-6
#: A joint value at most this far beyond a joint limit counts as within it [rad]: round-off.
JOINT_LIMIT_TOL = 1e-9
#: An angle field in degrees within this of the radian value of ±45°, ±90°, ±135° or ±180°
#: (e.g. ``alpha_deg = 1.5708``) warns that radians were given [deg]: 4 decimals, as people
#: type π/2.
RADIANS_AS_DEGREES_TOL = 1e-3
#: A length field over this warns that millimetres were given [m]: no painting robot is
#: 10 m long, and 10 m in mm is 1 cm.
MAX_PLAUSIBLE_LENGTH_M = 10.0
#: A mass field over this warns that grams were given [kg]: no link of a painting robot
#: weighs 10 t.
MAX_PLAUSIBLE_MASS_KG = 1e4
