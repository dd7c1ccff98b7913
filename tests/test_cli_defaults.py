"""The CLI's defaults and choices are the library's: each option against its dataclass field.

The table names, per option, the dataclass (or function) that owns the value; the expected
value is read here with :func:`dataclasses.fields` or :mod:`inspect`, independently of the
CLI's own look-up, so that a default typed by hand into the CLI and later changed in the
library makes a row fail.
"""

from __future__ import annotations

import argparse
import dataclasses
import inspect
import math
from typing import Any

import numpy as np
import pytest

from spraybench.models.paint.gun import SprayGun
from spraybench.models.paint.raster import RasterSpec
from spraybench.models.paths.path_trajectory import DEFAULT_DT
from spraybench.models.paths.scenarios import SCENARIO_SPEED
from spraybench.models.robot.model import IK_METHODS, Robot
from spraybench.ocp.control.law_numeric import MinEnergyOCP
from spraybench.ocp.control.simulate import POLICIES, SimConfig
from spraybench.ocp.nlp.problem import FORMS, HOLDS
from spraybench.ocp.nlp.solvers import SolverOptions
from spraybench.ocp.nlp.transcription import TranscriptionOptions
from spraybench.ocp.paint.phases import PhaseOptions
from spraybench.ocp.paint.problem import ROLL_MODES
from spraybench.ocp.paint.scenario import PaintConfig
from spraybench.ocp.robot.mpc import MPCConfig
from spraybench.ocp.robot.transfer import TransferConfig
from spraybench.studies.cli import build_parser
from spraybench.studies.cli.coat import coat_cmd
from spraybench.studies.cli.motion import simulate_cmd
from spraybench.studies.coating.overlap import overlap_summary
from spraybench.studies.coating.plate import seed_plate

ML_PER_MIN = 1e-6 / 60.0  # m^3/s


def dataclass_default(cls: type, name: str) -> Any:
    """The default of a dataclass field, its factory called."""
    (f,) = [f for f in dataclasses.fields(cls) if f.name == name]
    if f.default is not dataclasses.MISSING:
        return f.default
    assert f.default_factory is not dataclasses.MISSING, f"{cls.__name__}.{name} has no default"
    return f.default_factory()


def argument_default(func: Any, name: str) -> Any:
    """The default of a function's keyword argument."""
    return inspect.signature(func).parameters[name].default


def option(command: str, dest: str) -> argparse.Action:
    """The argparse action of ``dest`` in the (sub)command ``command`` (words, space-separated)."""
    parser: argparse.ArgumentParser = build_parser()
    for word in command.split():
        (sub,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
        parser = sub.choices[word]
    (action,) = [a for a in parser._actions if a.dest == dest]
    return action


DEFAULTS = [
    ("ocp transfer", "N", lambda: dataclass_default(TransferConfig, "intervals")),
    ("ocp transfer", "horizon", lambda: dataclass_default(TransferConfig, "horizon_s")),
    ("ocp transfer", "objective", lambda: dataclass_default(TransferConfig, "objective")),
    ("ocp transfer", "dynamics", lambda: dataclass_default(TransferConfig, "dynamics")),
    ("ocp transfer", "hold", lambda: dataclass_default(TransferConfig, "hold")),
    ("ocp transfer", "torque_limits", lambda: dataclass_default(TransferConfig, "torque_limits")),
    ("ocp transfer", "rate_limits", lambda: dataclass_default(TransferConfig, "rate_limits")),
    ("ocp transfer", "transcription", lambda: dataclass_default(TranscriptionOptions, "method")),
    ("ocp transfer", "max_iter", lambda: dataclass_default(SolverOptions, "max_iter")),
    ("ocp paint", "speed", lambda: dataclass_default(PaintConfig, "speed")),
    ("ocp paint", "roll", lambda: dataclass_default(PaintConfig, "roll")),
    ("ocp paint", "axis_tol", lambda: dataclass_default(PaintConfig, "axis_tol_deg")),
    ("ocp paint", "step", lambda: dataclass_default(PhaseOptions, "step_s")),
    ("ocp paint", "torque_limits", lambda: dataclass_default(PaintConfig, "torque_limits")),
    ("ocp paint", "max_iter", lambda: dataclass_default(SolverOptions, "max_iter")),
    ("ocp mpc", "horizon", lambda: dataclass_default(MPCConfig, "horizon_s")),
    ("ocp mpc", "N", lambda: dataclass_default(MPCConfig, "intervals")),
    ("ocp mpc", "duration", lambda: dataclass_default(MPCConfig, "duration_s")),
    ("ocp mpc", "solver", lambda: dataclass_default(MPCConfig, "solver")),
    ("ocp mpc", "torque_limits", lambda: dataclass_default(MPCConfig, "torque_limits")),
    ("simulate", "horizon", lambda: dataclass_default(SimConfig, "horizon_s")),
    ("simulate", "horizon_mode", lambda: dataclass_default(SimConfig, "horizon_mode")),
    ("simulate", "policy", lambda: dataclass_default(SimConfig, "policy")),
    ("simulate", "rate", lambda: dataclass_default(SimConfig, "rate_hz")),
    ("simulate", "integrator", lambda: dataclass_default(SimConfig, "integrator")),
    ("simulate", "torque_limits", lambda: dataclass_default(SimConfig, "torque_limits")),
    ("simulate", "noise_q", lambda: dataclass_default(SimConfig, "noise_q_rad")),
    ("simulate", "noise_qd", lambda: dataclass_default(SimConfig, "noise_qd_rad_s")),
    ("law", "e0", lambda: dataclass_default(MinEnergyOCP, "e0")),
    ("law", "edot0", lambda: dataclass_default(MinEnergyOCP, "edot0")),
    ("law", "rho", lambda: dataclass_default(MinEnergyOCP, "rho")),
    ("coat plate", "beta", lambda: dataclass_default(SprayGun, "beta")),
    ("coat plate", "standoff", lambda: dataclass_default(SprayGun, "standoff")),
    ("coat plate", "half_angle_deg",
     lambda: math.degrees(dataclass_default(SprayGun, "half_angle"))),
    ("coat plate", "resolution_mm", lambda: 1000.0 * argument_default(seed_plate, "resolution")),
    ("coat overlap", "beta", lambda: dataclass_default(SprayGun, "beta")),
    ("coat overlap", "samples", lambda: argument_default(overlap_summary, "samples")),
    ("path", "speed", lambda: SCENARIO_SPEED),
    ("path", "dt", lambda: DEFAULT_DT),
    ("ik", "ik_method", lambda: argument_default(Robot, "ik_method")),
    ("path", "ik_method", lambda: argument_default(Robot, "ik_method")),
    ("teach", "ik_method", lambda: argument_default(Robot, "ik_method")),
]


@pytest.mark.parametrize(("command", "dest", "expected"), DEFAULTS,
                         ids=[f"{c}--{d}" for c, d, _ in DEFAULTS])
def test_option_default_is_the_dataclass_default(command: str, dest: str, expected: Any) -> None:
    default, want = option(command, dest).default, expected()
    if want is None or isinstance(want, str):
        assert default == want
    else:
        np.testing.assert_array_equal(np.asarray(default), np.asarray(want))


@pytest.mark.parametrize("command", ["ik", "path", "teach"])
def test_ik_method_choices_are_the_robots(command: str) -> None:
    assert tuple(option(command, "ik_method").choices) == IK_METHODS


def test_flow_default_is_the_gun_flow() -> None:
    flow = option("coat plate", "flow_ml_min").default * ML_PER_MIN
    assert flow == pytest.approx(dataclass_default(SprayGun, "flow_rate"), rel=1e-12)


def test_ramp_up_default_is_the_free_ramp() -> None:
    assert dataclass_default(PhaseOptions, "ramp_up_s") is None
    action = option("ocp paint", "ramp_up")
    assert action.default is None and "default free" in str(action.help)  # None: not given


#: Options that may have no effect in some combination: a ``None`` sentinel (so that an
#: option given with its default value is seen), resolved by the command to the library's
#: default.
RESOLVED = [
    (["simulate", "line"], simulate_cmd._check_combination, "period",
     lambda: dataclass_default(SimConfig, "period_s")),
    (["simulate", "line"], simulate_cmd._check_combination, "substeps",
     lambda: dataclass_default(SimConfig, "n_sub")),
    (["simulate", "line"], simulate_cmd._check_combination, "seed",
     lambda: dataclass_default(SimConfig, "seed")),
    (["coat", "plate"], coat_cmd._check_combination, "passes",
     lambda: dataclass_default(RasterSpec, "n_passes")),
    (["coat", "plate"], coat_cmd._check_combination, "overlap",
     lambda: dataclass_default(RasterSpec, "overlap")),
    (["coat", "plate"], coat_cmd._check_combination, "speed",
     lambda: dataclass_default(RasterSpec, "speed")),
]


@pytest.mark.parametrize(("argv", "resolve", "dest", "expected"), RESOLVED,
                         ids=[f"{' '.join(a)}--{d}" for a, _, d, _ in RESOLVED])
def test_sentinel_option_resolves_to_the_library_default(argv: list[str], resolve: Any,
                                                         dest: str, expected: Any) -> None:
    args = build_parser().parse_args(argv)
    assert getattr(args, dest) is None
    resolve(args)
    assert getattr(args, dest) == expected()


CHOICES = [
    ("ocp paint", "roll", ROLL_MODES),
    ("ocp transfer", "dynamics", FORMS),
    ("simulate", "policy", POLICIES),
]


@pytest.mark.parametrize(("command", "dest", "expected"), CHOICES,
                         ids=[f"{c}--{d}" for c, d, _ in CHOICES])
def test_option_choices_are_the_library_constants(command: str, dest: str,
                                                  expected: tuple[str, ...]) -> None:
    assert tuple(option(command, dest).choices or ()) == expected


def test_hold_choices_are_the_library_holds() -> None:
    assert set(option("ocp transfer", "hold").choices or ()) == set(HOLDS)


def test_help_shows_the_default() -> None:
    """``--help`` prints the library's value, not a copy typed into the help text."""
    mpc = option("ocp mpc", "horizon")
    assert f"(default {dataclass_default(MPCConfig, 'horizon_s'):g})" in (mpc.help or "")
    max_iter = option("ocp paint", "max_iter")
    assert f"(default {dataclass_default(SolverOptions, 'max_iter')})" in (max_iter.help or "")


def test_default_look_ups_refuse_what_has_no_default() -> None:
    from spraybench.studies.defaults import field_default, keyword_default

    with pytest.raises(LookupError, match="horizon"):
        field_default(MinEnergyOCP, "horizon")  # a required field
    with pytest.raises(LookupError, match="no_such"):
        field_default(SimConfig, "no_such")
    with pytest.raises(LookupError, match="horizon"):
        keyword_default(overlap_summary, "horizon")
    assert field_default(TransferConfig, "rate_limits") is not field_default(
        TransferConfig, "rate_limits"), "a default_factory is called each time"
