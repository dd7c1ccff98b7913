"""Read a job file: TOML against the fields of :mod:`studies.jobs.spec`, one-line errors.

Every bad field raises one :class:`models.exceptions.InputError` whose text names the file, the
field (``[section] key``) and the reason, e.g.
``job.toml: [path] overlap: must lie in [0, 1), got 1.2``. Unknown keys and sections are errors
too, with the nearest valid name (``did you mean 'speed_m_s'?``). File names in the job (the
mesh, the knots, a robot file) are relative to the job file's folder.
"""

from __future__ import annotations

import difflib
import math
import tomllib
from dataclasses import fields, replace
from pathlib import Path
from typing import Any

from spraybench.models.exceptions import InputError
from spraybench.models.fileio import decode_text
from spraybench.models.robot.robot_file import data_file
from spraybench.studies.jobs.spec import (
    SECTIONS,
    SEED_PLATE,
    STAGES,
    TOP_LEVEL,
    Job,
)

#: Fields that must be > 0 (``[section] key``); ``>= 0`` for those in :data:`NON_NEGATIVE`.
POSITIVE = {"process": ("speed_m_s", "standoff_m", "dt_s"),
            "path": ("spacing_m", "knot_spacing_m"),
            "gun": ("beta", "flow_ml_min"),
            "controller": ("horizon_s", "rate_hz", "period_s"),
            "ocp": ("step_s", "max_iter"),
            "coat": ("resolution_m",)}
NON_NEGATIVE = {"path": ("margin_m",)}


def _suggest(name: str, valid: list[str]) -> str:
    near = difflib.get_close_matches(name, valid, n=1, cutoff=0.5)
    hint = f"did you mean {near[0]!r}? " if near else ""
    return f"{hint}valid: {', '.join(valid)}"


def _number(where: str, v: Any, integer: bool = False) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or (
            integer and not isinstance(v, int)):
        raise InputError(where, f"must be {'an integer' if integer else 'a number'}, got {v!r}")
    if not math.isfinite(v):
        raise InputError(where, f"must be finite, got {v!r}")
    return v


def _value(where: str, kind: str, v: Any) -> Any:
    """Check one value against its kind (:func:`studies.jobs.spec.doc`) and convert it."""
    if kind in ("str", "file"):
        if not isinstance(v, str) or not v.strip():
            raise InputError(where, f"must be a non-empty string, got {v!r}")
        return v
    if kind.startswith("choice:"):
        choices = kind.split(":", 1)[1].split("|")
        if v not in choices:
            raise InputError(where, f"must be one of {', '.join(repr(c) for c in choices)}, "
                                    f"got {v!r}")
        return v
    if kind == "float":
        return float(_number(where, v))
    if kind == "int":
        return int(_number(where, v, integer=True))
    if kind == "bool":
        if not isinstance(v, bool):
            raise InputError(where, f"must be true or false, got {v!r}")
        return v
    if kind == "vec3":
        if not isinstance(v, list) or len(v) != 3:
            raise InputError(where, f"must be a list of 3 numbers, got {v!r}")
        return tuple(float(_number(where, x)) for x in v)
    if kind == "stages":
        if not isinstance(v, list) or not v or not all(isinstance(s, str) for s in v):
            raise InputError(where, f"must be a non-empty list of stage names, got {v!r}")
        for s in v:
            if s not in STAGES:
                raise InputError(where, f"unknown stage {s!r}; " + _suggest(s, list(STAGES)))
        if len(set(v)) != len(v):
            raise InputError(where, "names a stage twice")
        return tuple(s for s in STAGES if s in v)
    raise AssertionError(kind)  # pragma: no cover - the kinds of spec.py


def _section(file: str, name: str, table: Any) -> Any:
    cls = SECTIONS[name]
    if not isinstance(table, dict):
        raise InputError(f"{file}: [{name}]", f"must be a table ([{name}] with keys), got "
                                              f"{table!r}")
    valid = [f.name for f in fields(cls)]
    values: dict[str, Any] = {}
    for key, v in table.items():
        where = f"{file}: [{name}] {key}"
        if key not in valid:
            raise InputError(where, "unknown key; " + _suggest(key, valid))
        kind = next(f.metadata["kind"] for f in fields(cls) if f.name == key)
        values[key] = _value(where, kind, v)
        if key in POSITIVE.get(name, ()) and not values[key] > 0:
            raise InputError(where, f"must be > 0, got {v!r}")
        if key in NON_NEGATIVE.get(name, ()) and values[key] < 0:
            raise InputError(where, f"must be >= 0, got {v!r}")
    return cls(**values)


def _relative(base: Path, text: str, where: str, what: str) -> str:
    p = Path(text).expanduser()
    p = p if p.is_absolute() else base / p
    if not p.is_file():
        raise InputError(where, f"{what} {str(p)!r} does not exist (paths are relative to the "
                                "job file)")
    return str(p)


def _robot(base: Path, text: str, where: str) -> str:
    builtin = data_file(f"{text}.toml")
    if "/" not in text and not text.endswith(".toml") and builtin.is_file():
        return text
    if not text.endswith(".toml") and not (base / text).is_file():
        raise InputError(where, f"unknown robot {text!r}: give a built-in name (paint6r, "
                                "heavy_wrist) or a robot TOML file")
    return _relative(base, text, where, "robot file")


def _cross_checks(file: str, base: Path, job: dict[str, Any]) -> None:
    """Checks across fields, in place: files resolved, required fields present."""
    part, path, gun = job["part"], job["path"], job["gun"]
    if part.mesh != SEED_PLATE:
        mesh = _relative(base, part.mesh, f"{file}: [part] mesh", "mesh file")
        for key in ("units", "position"):
            if getattr(part, key) is None:
                raise InputError(f"{file}: [part] {key}", "is required with a mesh file "
                                 + ("(\"m\" or \"mm\": never guessed)" if key == "units"
                                    else "(the part frame origin in the base frame [m])"))
        job["part"] = replace(part, mesh=mesh)
    elif part.units not in (None, "m"):
        raise InputError(f"{file}: [part] units", "the seed plate is in m; drop units or "
                                                  "set it to \"m\"")
    if path.kind == "knots":
        if path.knots is None:
            raise InputError(f"{file}: [path] knots", "is required with kind = \"knots\" (a "
                                                      "knot CSV file)")
        job["path"] = replace(path, knots=_relative(base, path.knots, f"{file}: [path] knots",
                                                    "knot file"))
    elif path.knots is not None:
        raise InputError(f"{file}: [path] knots", "has no effect with kind = \"raster\"; set "
                                                  "kind = \"knots\" or drop knots")
    if path.overlap is not None and path.spacing_m is not None:
        raise InputError(f"{file}: [path] spacing_m", "give overlap or spacing_m, not both")
    if path.overlap is not None and not 0.0 <= path.overlap < 1.0:
        raise InputError(f"{file}: [path] overlap", f"must lie in [0, 1), got {path.overlap}")
    if math.hypot(*path.direction) == 0.0:
        raise InputError(f"{file}: [path] direction", "must not be the zero vector")
    if not 0.0 < gun.half_angle_deg < 90.0:
        raise InputError(f"{file}: [gun] half_angle_deg", f"must lie in (0, 90) deg, got "
                                                          f"{gun.half_angle_deg}")


def parse_job(text: str, source: str | Path = "<job>") -> Job:
    """Parse the TOML text of a job (file names relative to ``source``'s folder).

    Raises:
        InputError: one line naming the file, the field and the reason.
    """
    src = Path(source)
    file = str(src)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise InputError(file, f"is not valid TOML ({e})") from None
    valid = [*TOP_LEVEL, *SECTIONS]
    for key in data:
        if key not in valid:
            kind = "section" if isinstance(data[key], dict) else "key"
            raise InputError(f"{file}: {key}", f"unknown {kind}; " + _suggest(key, valid))
    top = {k: _value(f"{file}: {k}", TOP_LEVEL[k]["kind"], data[k]) for k in TOP_LEVEL
           if k in data}
    job: dict[str, Any] = {sec: _section(file, sec, data.get(sec, {})) for sec in SECTIONS}
    if "mesh" not in data.get("part", {}) and "part" in data:
        raise InputError(f"{file}: [part] mesh", "is required: a mesh file or \"seed-plate\"")
    base = src.parent
    _cross_checks(file, base, job)
    robot = _robot(base, top.get("robot", "paint6r"), f"{file}: robot")
    return Job(name=top.get("name", src.stem), source=src if src.name != "<job>" else None,
               robot=robot, **job)


def load_job(path: str | Path) -> Job:
    """Read and check a job file.

    Args:
        path: the TOML file; file names inside are relative to its folder.

    Returns:
        The :class:`Job`, with its files resolved.

    Raises:
        InputError: the file is missing or not TOML, or a field is bad (one line naming the
            file, the field and the reason; unknown keys with the nearest valid one).
    """
    p = Path(path)
    try:
        raw = p.read_bytes()
    except OSError as e:
        raise InputError(str(p), f"cannot read the job file ({e.strerror})") from None
    try:
        text = decode_text(raw)
    except UnicodeDecodeError as e:
        raise InputError(str(p), f"is not UTF-8 text ({e.reason})") from None
    return parse_job(text, p)


__all__ = ["load_job", "parse_job"]
