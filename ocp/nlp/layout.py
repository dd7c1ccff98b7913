"""Named layouts of state vectors: which columns of x are q, q̇, u… instead of ``x[6:12]``.

A stage model's state, a reference signal or an accumulator is a flat vector of named
entries. A :class:`StateLayout` names them once, in order, with their sizes; code then writes
``x[L["qd"]]`` for a block and ``x[L.index("u")]`` for a scalar entry. The layouts of the
problems live here:

- :data:`SIGNAL`: the reference r = (q_d, q̇_d, q̈_d) the robot forms sample (18,);
- :func:`robot_state_layout`: the robot forms' state, (e, ė[, u]) in the inverse form and
  (q, q̇[, τ]) in the forward form (the bracket with a first-order hold);
- :data:`JERK_STATE` and :func:`paint_state_layout`: the painting OCP's state, q, q̇, q̈, the
  path parameter u and one duration per free phase.

Position and rate are always the first two blocks, the held control (if any) the third: the
robot forms' generic names are :data:`POSITION`, :data:`RATE` and :data:`HELD`.
"""

from __future__ import annotations

from dataclasses import dataclass

from spraybench.models.exceptions import InputError
from spraybench.models.robot.robot_file import N_JOINTS

#: Entries of a joint block: one per joint of the robot.
JOINT_BLOCK = N_JOINTS


@dataclass(frozen=True)
class StateLayout:
    """The named entries of a flat vector, in order.

    Attributes:
        entries: ``(name, size)`` per entry, in order.
    """

    entries: tuple[tuple[str, int], ...]

    def __post_init__(self) -> None:
        names = [n for n, _ in self.entries]
        if len(set(names)) != len(names):
            raise InputError("StateLayout", f"entry names must be unique, got {names}")
        if any(size < 0 for _, size in self.entries):
            raise InputError("StateLayout", "entry sizes must be >= 0")

    @classmethod
    def joints(cls, *names: str) -> StateLayout:
        """Joint blocks of :data:`JOINT_BLOCK` entries each, in order."""
        return cls(tuple((n, JOINT_BLOCK) for n in names))

    def then(self, name: str, size: int = 1) -> StateLayout:
        """This layout followed by one more entry."""
        return StateLayout((*self.entries, (name, size)))

    @property
    def names(self) -> tuple[str, ...]:
        """The entry names in order."""
        return tuple(n for n, _ in self.entries)

    @property
    def size(self) -> int:
        """Length of the vector."""
        return sum(size for _, size in self.entries)

    def start(self, name: str) -> int:
        """First index of entry ``name``.

        Raises:
            InputError: unknown name.
        """
        i = 0
        for n, size in self.entries:
            if n == name:
                return i
            i += size
        raise InputError("StateLayout", f"no entry {name!r}; entries are {self.names}")

    def __getitem__(self, name: str) -> slice:
        """The slice of entry ``name``."""
        i = self.start(name)
        return slice(i, i + dict(self.entries)[name])

    def index(self, name: str) -> int:
        """The index of the scalar entry ``name``.

        Raises:
            InputError: unknown name or an entry of size other than 1.
        """
        if dict(self.entries).get(name) != 1:
            raise InputError("StateLayout", f"{name!r} is not a scalar entry of {self.names}")
        return self.start(name)

    def span(self, first: str, last: str) -> slice:
        """The slice from the start of ``first`` to the end of ``last``."""
        return slice(self.start(first), self[last].stop)


#: The reference signal r = (q_d, q̇_d, q̈_d) of the robot forms.
SIGNAL = StateLayout.joints("q", "qd", "qdd")
#: Generic names of the robot forms' state blocks (see :func:`robot_state_layout`).
POSITION, RATE, HELD = "position", "rate", "held"


def robot_state_layout(dynamics: str, hold: str) -> StateLayout:
    """The state of a robot form (:func:`ocp.robot.forms.build_stage_model`).

    The blocks are named :data:`POSITION`, :data:`RATE` and (first-order hold) :data:`HELD`:
    e, ė, u in the inverse form, q, q̇, τ in the forward form.

    Raises:
        InputError: unknown dynamics form or hold.
    """
    if dynamics not in ("inverse", "forward") or hold not in ("zoh", "foh"):
        raise InputError("robot_state_layout", f"unknown form {dynamics!r}/{hold!r}")
    return StateLayout.joints(POSITION, RATE, *((HELD,) if hold == "foh" else ()))


#: The jerk-controlled joint state q, q̇, q̈ of the painting OCP.
JERK_STATE = StateLayout.joints("q", "qd", "qdd")


def paint_state_layout(free: int) -> StateLayout:
    """The painting OCP's state: :data:`JERK_STATE`, the path parameter ``u``, ``free`` durations.

    Args:
        free: the number of phases with a free duration (entry ``"durations"``).
    """
    return JERK_STATE.then("u").then("durations", free)


__all__ = ["HELD", "JERK_STATE", "JOINT_BLOCK", "POSITION", "RATE", "SIGNAL", "StateLayout",
           "paint_state_layout", "robot_state_layout"]
