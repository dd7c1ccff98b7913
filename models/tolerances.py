"""Named tolerances: every numerical threshold the library applies, in one place.

A tolerance that decides whether input is accepted, whether a pose is singular, or whether a
result is feasible is a modelling decision: it is named here, with its unit and why it has
its value, and imported where it is used. Test tolerances live in ``tests/tolerances.py``.
"""

from __future__ import annotations

#: |‖v‖ − 1| accepted for a unit vector computed in double precision (a path's frame, a
#: plate's normal) [-]: round-off, not a user's rounding.
UNIT_VECTOR_TOL = 1e-9

# ---------------------------------------------------------------- added by the limits change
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
