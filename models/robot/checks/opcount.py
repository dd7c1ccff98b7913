"""Operation counts of SX functions: multiplications, additions, trigonometric calls.

The seed (ch. 4, after Lee 1982) says the closed-form Lagrange–Euler equations need "over
2000 floating point multiplications and additions"; this module counts what our generated
functions actually do, with the robot's numeric parameters folded in.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

_MUL = {ca.OP_MUL, ca.OP_SQ, ca.OP_TWICE}
_ADD = {ca.OP_ADD, ca.OP_SUB, ca.OP_NEG}
_DIV = {ca.OP_DIV, ca.OP_INV}
_TRIG = {ca.OP_SIN, ca.OP_COS, ca.OP_TAN, ca.OP_ASIN, ca.OP_ACOS, ca.OP_ATAN, ca.OP_ATAN2}
_MOVE = {ca.OP_ASSIGN, ca.OP_CONST, ca.OP_INPUT, ca.OP_OUTPUT, ca.OP_PARAMETER}


@dataclass(frozen=True)
class OpCount:
    """Floating-point operations of one evaluation.

    Attributes:
        mul: multiplications (including squares and doublings).
        add: additions, subtractions and negations.
        div: divisions and reciprocals.
        trig: trigonometric calls.
        other: every other arithmetic operation (sqrt, pow, comparisons…).
    """

    mul: int
    add: int
    div: int
    trig: int
    other: int

    @property
    def total(self) -> int:
        """All arithmetic operations."""
        return self.mul + self.add + self.div + self.trig + self.other


def count_ops(f: ca.Function) -> OpCount:
    """Count the arithmetic operations of an SX function (one evaluation).

    Raises:
        TypeError: if ``f`` is not an SX function (MX functions have no flat instruction list).
    """
    if not f.is_a("SXFunction"):
        raise TypeError(f"count_ops needs an SX function, got {f.class_name()}")
    counts = {"mul": 0, "add": 0, "div": 0, "trig": 0, "other": 0}
    for k in range(f.n_instructions()):
        op = f.instruction_id(k)
        if op in _MOVE:
            continue
        if op in _MUL:
            counts["mul"] += 1
        elif op in _ADD:
            counts["add"] += 1
        elif op in _DIV:
            counts["div"] += 1
        elif op in _TRIG:
            counts["trig"] += 1
        else:
            counts["other"] += 1
    return OpCount(**counts)
