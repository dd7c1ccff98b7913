"""Options that have no effect in the given combination are errors (one line, exit 2).

An option given with its default value is caught too: such options default to a sentinel.
"""

from __future__ import annotations

import pytest

from spraybench.models.exceptions import EXIT_INPUT
from spraybench.studies.cli import main

#: argv, the option without effect, the option that makes it so.
IGNORED = [
    (["simulate", "line", "--period", "0.05"], "--period", "--policy"),
    (["simulate", "line", "--policy", "strata", "--period", "0.1"], "--period", "--policy"),
    (["simulate", "line", "--strata-boundaries", "0.5,1.0"], "--strata-boundaries", "--policy"),
    (["simulate", "line", "--integrator", "cvodes", "--substeps", "1"], "--substeps",
     "--integrator"),
    (["simulate", "line", "--seed", "0"], "--seed", "--noise-q"),
    (["coat", "plate", "--source", "reference", "--speed", "0.5"], "--speed", "--source"),
    (["coat", "plate", "--source", "closed-loop", "--passes", "3"], "--passes", "--source"),
    (["coat", "plate", "--source", "ocp", "--overlap", "0.3"], "--overlap", "--source"),
    (["coat", "plate", "--trigger", "always"], "--trigger", "--source"),
    (["coat", "plate", "--robot", "x.toml"], "--robot", "--source"),
    (["coat", "overlap", "--flow-ml-min", "120"], "--flow-ml-min", "coat plate"),
    (["ik", "--pose", *["0"] * 16, "--point", "1", "0", "0"], "--point", "--pose"),
    (["ik", "--pose", *["0"] * 16, "--standoff", "0.2"], "--standoff", "--pose"),
    (["ik", "--point", "1", "0", "0", "--tangent", "0", "1", "0", "--normal", "0", "0", "-1",
      "--deg", "--json"], "--deg", "--json"),
    (["law", "--horizon", "1", "--quick", "--N-list", "5", "10"], "--quick", "--N-list"),
    (["tune", "--bound", "steady"], "--bound", "--error-budget"),
    (["ocp", "paint", "line", "--on-path", "--ramp-up", "free"], "--ramp-up", "--on-path"),
]


@pytest.mark.parametrize(("argv", "option", "other"), IGNORED,
                         ids=[" ".join(a[:2]) + " " + o for a, o, _ in IGNORED])
def test_an_option_without_effect_is_an_error(capsys, argv: list[str], option: str,
                                              other: str) -> None:
    assert main(argv) == EXIT_INPUT
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    assert err.startswith("spraybench: error: ") and f"{option}: has no effect" in err
    assert other in err and ("drop" in err or "use" in err), err  # says what to do


def test_the_options_still_work_where_they_have_an_effect(capsys) -> None:
    assert main(["tune", "--error-budget", "0.01", "--disturbance", "1", "--bound", "peak",
                 "--horizons", "0.1", "--json"]) == 0
    assert main(["law", "--horizon", "1", "--quick", "--json"]) == 0
    capsys.readouterr()
