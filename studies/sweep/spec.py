"""The sweep file (SPEC.toml) and its seeded samples.

A sweep file names a base, the number of samples, a seed and the parameters::

    base = "helix"                       # a built-in scenario, or a job file
    samples = 200
    seed = 1
    [params]
    mass_scale = { uniform = [0.8, 1.2] }    # one seeded draw per sample
    noise_std_rad = { values = [0.0, 1e-4] } # one of the values per sample, uniformly
    horizon_s = { grid = [0.02, 0.05] }      # crossed with the samples

Optional top-level keys: ``robot`` (a robot file, default the seed robot), ``batch`` (runs per
task, default chosen by :func:`studies.sweep.tasks.batch_size`).

Reproducibility: the draws of sample ``s`` come from ``numpy.random.default_rng([seed, s,
crc32(parameter name)])``, and its noise seed from the same with the name ``"noise_seed"``,
so they depend on the seed and the sample index only, never on the cluster, the batch or
the order in which workers run. Every grid cell sees the same samples (common random
numbers).
"""

from __future__ import annotations

import itertools
import math
import tomllib
import zlib
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.fileio import decode_text

#: The parameters a sweep may vary: name -> (SimConfig field or run option, unit).
PARAMS: dict[str, str] = {
    "mass_scale": "the plant's link masses and inertias, × nominal [-]",
    "noise_std_rad": "joint-sensor (position) noise, standard deviation [rad]",
    "horizon_s": "time-to-go T of the law [s]",
    "rate_hz": "controller rate [Hz]",
    "duration_s": "run length [s] (default: the base's duration)",
}
#: Parameters that change the compiled loop or the number of steps: ``values`` or ``grid``.
DISCRETE = ("rate_hz", "duration_s")
KINDS = ("uniform", "values", "grid")
TOP_KEYS = ("base", "samples", "seed", "robot", "batch", "params")
#: A sample count beyond which a sweep is surely a typo.
MAX_SAMPLES = 10_000_000


@dataclass(frozen=True)
class Distribution:
    """How one parameter varies.

    Attributes:
        kind: ``"uniform"`` (a draw in [low, high]), ``"values"`` (one of the values, each
            equally likely) or ``"grid"`` (every value, crossed with the samples).
        values: ``(low, high)`` for ``uniform``, else the listed values.
    """

    kind: str
    values: tuple[float, ...]

    def draw(self, rng: np.random.Generator) -> float:
        """One seeded draw (``uniform`` or ``values``)."""
        if self.kind == "uniform":
            return float(rng.uniform(self.values[0], self.values[1]))
        return float(self.values[int(rng.integers(len(self.values)))])


@dataclass(frozen=True)
class SweepSpec:
    """A parsed sweep file.

    Attributes:
        base: a built-in scenario name (or a job file's path).
        samples: runs per grid cell.
        seed: the seed of every draw.
        params: the varied parameters, by name (:data:`PARAMS`).
        robot: a robot file, or ``None`` for the seed robot.
        batch: runs per task, or ``None`` (chosen from the run length).
        source: where the spec came from (for messages).
    """

    base: str
    samples: int
    seed: int
    params: dict[str, Distribution]
    robot: str | None = None
    batch: int | None = None
    source: str = "SPEC"


@dataclass(frozen=True)
class RunParams:
    """One run of a sweep: its index, its sample, its grid cell and its parameters.

    Attributes:
        run: run index (0 … runs − 1; grid cell major, sample minor).
        sample: sample index (0 … samples − 1).
        values: parameter values by name (only those the spec gives).
        noise_seed: the seed of the run's sensor noise.
    """

    run: int
    sample: int
    values: tuple[tuple[str, float], ...]
    noise_seed: int

    def get(self, name: str, default: float | None = None) -> float | None:
        """A parameter's value, or ``default`` if the spec does not vary it."""
        return dict(self.values).get(name, default)


def _number_list(raw: object, where: str) -> tuple[float, ...]:
    if not isinstance(raw, list) or not raw:
        raise InputError(where, "must be a non-empty list of numbers, e.g. [0.8, 1.2]")
    out = []
    for x in raw:
        if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
            raise InputError(where, f"must hold finite numbers, got {x!r}")
        out.append(float(x))
    return tuple(out)


def _distribution(name: str, raw: object, where: str) -> Distribution:
    if name not in PARAMS:
        raise InputError(where, f"unknown parameter {name!r}; choose from {', '.join(PARAMS)}")
    if not isinstance(raw, dict) or len(raw) != 1 or next(iter(raw)) not in KINDS:
        raise InputError(where, "must be one of { uniform = [a, b] }, { values = [...] }, "
                         "{ grid = [...] }")
    kind, vals = next(iter(raw.items()))
    values = _number_list(vals, f"{where}.{kind}")
    if kind == "uniform":
        if len(values) != 2 or not values[0] <= values[1]:
            raise InputError(f"{where}.uniform", f"must be [low, high] with low <= high, got "
                             f"{list(values)}")
        if name in DISCRETE:
            raise InputError(f"{where}.uniform", f"{name} changes the compiled loop; give "
                             "{ values = [...] } or { grid = [...] }")
    zero_ok = name == "noise_std_rad"
    for v in values:
        if v < 0.0 or (v == 0.0 and not zero_ok):
            raise InputError(f"{where}.{kind}", f"must be {'>= 0' if zero_ok else '> 0'}, got "
                             f"{v:g}")
    return Distribution(kind, values)


def _integer(data: dict[str, Any], key: str, where: str, low: int, high: int) -> int:
    v = data[key]
    if isinstance(v, bool) or not isinstance(v, int) or not low <= v <= high:
        raise InputError(f"{where}: {key}", f"must be an integer in [{low}, {high}], got {v!r}")
    return v


def parse_spec(data: dict[str, Any], source: str = "SPEC") -> SweepSpec:
    """Check a sweep file's table and build the :class:`SweepSpec`.

    Raises:
        InputError: a missing or unknown key, a bad distribution, a bad count.
    """
    for key in data:
        if key not in TOP_KEYS:
            raise InputError(f"{source}: {key}", f"unknown key; the keys are {', '.join(TOP_KEYS)}")
    for key in ("base", "samples", "seed"):
        if key not in data:
            raise InputError(source, f"missing key {key!r} (see docs/sweep.md)")
    base = data["base"]
    if not isinstance(base, str) or not base:
        raise InputError(f"{source}: base", "must be a scenario name or a job file's path")
    params_raw = data.get("params", {})
    if not isinstance(params_raw, dict):
        raise InputError(f"{source}: params", "must be a table [params]")
    params = {name: _distribution(name, raw, f"{source}: params.{name}")
              for name, raw in params_raw.items()}
    robot = data.get("robot")
    if robot is not None and not isinstance(robot, str):
        raise InputError(f"{source}: robot", "must be the path of a robot file")
    batch = _integer(data, "batch", source, 1, 100_000) if "batch" in data else None
    return SweepSpec(base=base, samples=_integer(data, "samples", source, 1, MAX_SAMPLES),
                     seed=_integer(data, "seed", source, 0, 2 ** 63 - 1), params=params,
                     robot=robot, batch=batch, source=source)


def load_spec(path: str | Path) -> SweepSpec:
    """Read a sweep file (TOML).

    Raises:
        InputError: the file is missing, is not TOML, or fails :func:`parse_spec`.
    """
    p = Path(path)
    try:
        data = tomllib.loads(decode_text(p.read_bytes()))
    except OSError as e:
        raise InputError(str(p), f"cannot read the sweep file: {e.strerror or e}") from e
    except tomllib.TOMLDecodeError as e:
        raise InputError(str(p), f"not valid TOML: {e}") from e
    from spraybench.studies.jobs.inputs import is_file_input

    spec = parse_spec(data, source=str(p))
    if spec.robot is not None and not Path(spec.robot).is_absolute():
        spec = replace(spec, robot=str((p.parent / spec.robot).resolve()))
    if is_file_input(spec.base) and not Path(spec.base).is_absolute():
        # a job, knot or trajectory file, relative to the sweep file
        spec = replace(spec, base=str((p.parent / spec.base).resolve()))
    return spec


def _rng(seed: int, sample: int, name: str) -> np.random.Generator:
    return np.random.default_rng([seed, sample, zlib.crc32(name.encode())])


def expand(spec: SweepSpec) -> list[RunParams]:
    """Every run of the sweep: the grid cells crossed with the seeded samples."""
    grid = [(n, d.values) for n, d in spec.params.items() if d.kind == "grid"]
    drawn = [(n, d) for n, d in spec.params.items() if d.kind != "grid"]
    samples = []
    for s in range(spec.samples):
        vals = {n: d.draw(_rng(spec.seed, s, n)) for n, d in drawn}
        noise_seed = int(_rng(spec.seed, s, "noise_seed").integers(0, 2 ** 31 - 1))
        samples.append((vals, noise_seed))
    runs: list[RunParams] = []
    cells = itertools.product(*(v for _, v in grid)) if grid else [()]
    for cell in cells:
        fixed = dict(zip((n for n, _ in grid), cell, strict=True))
        for s, (vals, noise_seed) in enumerate(samples):
            merged = {**vals, **fixed}
            ordered = tuple((n, merged[n]) for n in spec.params)
            runs.append(RunParams(len(runs), s, ordered, noise_seed))
    return runs
