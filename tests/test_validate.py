"""The one module of validators: each check's accepted values and its one-line messages."""

from __future__ import annotations

import math

import numpy as np
import pytest

from spraybench.models.exceptions import InputError
from spraybench.models.validate import cone_half_angle, joint_vector, open_interval, positive

FAILURES = [
    (lambda: positive(0.0, "w"), "w: must be a finite number > 0, got 0.0"),
    (lambda: positive(-1, "w", unit="m", allow_zero=True),
     r"w: must be a finite number >= 0 \[m\], got -1"),
    (lambda: positive(math.nan, "w", hint="fix it"), "got nan; fix it"),
    (lambda: positive(True, "w"), "got True"),
    (lambda: joint_vector([1.0] * 5, "v"), r"v: must have 6 entries \(one per joint\), got 5"),
    (lambda: joint_vector("abc", "v"), "v: must be 6 numbers"),
    (lambda: joint_vector([1.0, math.inf] * 3, "v"), "every entry must be finite"),
    (lambda: joint_vector([1.0, 0.0] * 3, "v", positive=True),
     r"every entry must be > 0 \(inf for 'no limit'\)"),
    (lambda: open_interval(90.0, "a", 0.0, 90.0, unit="deg"),
     r"a: must be in \(0, 90\) deg, got 90.0"),
    (lambda: open_interval("1", "a", 0.0, 90.0), r"must be in \(0, 90\), got '1'"),
    (lambda: cone_half_angle(math.pi / 2, "h", hint="try 30°"),
     "h: must lie strictly between 0° and 90°, got 90°; try 30°"),
    (lambda: cone_half_angle(None, "h"), "got None"),
]


@pytest.mark.parametrize(("call", "match"), FAILURES)
def test_bad_values_get_one_line(call, match) -> None:
    with pytest.raises(InputError, match=match):
        call()


def test_good_values_come_back_as_floats() -> None:
    assert positive(2, "w") == 2.0 and positive(0, "w", allow_zero=True) == 0.0
    np.testing.assert_array_equal(joint_vector(3, "v"), np.full(6, 3.0))
    np.testing.assert_array_equal(joint_vector([math.inf] * 6, "v", positive=True),
                                  np.full(6, math.inf))
    assert open_interval(45, "a", 0.0, 90.0) == 45.0
    assert cone_half_angle(0.5, "h") == 0.5
