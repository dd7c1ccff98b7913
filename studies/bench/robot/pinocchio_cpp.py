"""Pinocchio called from C++: the harness ``pin_harness.cpp`` built against the ``pin`` wheel.

The wheel ships Pinocchio's headers and ``libpinocchio_default.so`` under ``cmeel.prefix``
(Eigen comes with the casadi wheel), but not the urdfdom headers, so the harness builds its
model in code from a description that :func:`model_description` prints from a Python
Pinocchio model of the robot's URDF (:meth:`models.robot.model.Robot.to_urdf`). The build is
cached (keyed by the source, the flags and the Pinocchio version) in the cache directory of
:mod:`models.evaluation.codegen`.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import tempfile
from importlib import resources
from pathlib import Path
from typing import Any

from spraybench.models.evaluation.codegen import CodegenError, cache_dir
from spraybench.models.robot.model import Robot

#: The compile definitions of Pinocchio's CMake config (without them the headers mismatch
#: the library's Boost.MPL limits).
DEFINES: tuple[str, ...] = (
    "-DBOOST_MPL_LIMIT_LIST_SIZE=30", "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30",
    "-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS", "-DBOOST_FUSION_INVOKE_MAX_ARITY=12",
)
#: Optimisation flags of both sides of the C/C++ comparison.
OPT_FLAGS: tuple[str, ...] = ("-O3", "-march=native")
_JOINT_TYPES = {"JointModelRX": "RX", "JointModelRY": "RY", "JointModelRZ": "RZ"}


def wheel_paths() -> tuple[Path, Path]:
    """The ``cmeel.prefix`` of the pin wheel and the Eigen headers of the casadi wheel.

    Raises:
        CodegenError: if either is missing (what is missing is named).
    """
    try:
        import casadi
        import cmeel  # type: ignore[import-not-found]
    except ImportError as err:
        raise CodegenError(f"the pin wheel is not installed ({err})") from err
    prefix = Path(cmeel.__file__).resolve().parent.parent / "cmeel.prefix"
    eigen = Path(casadi.__file__).resolve().parent / "include" / "eigen3"
    for path, what in ((prefix / "include" / "pinocchio", "Pinocchio headers"),
                       (prefix / "lib" / "libpinocchio_default.so", "libpinocchio_default.so"),
                       (eigen / "Eigen", "Eigen headers")):
        if not path.exists():
            raise CodegenError(f"the wheels lack the {what} ({path})")
    return prefix, eigen


def model_description(robot: Robot) -> str:
    """The robot as the harness reads it, from a Python Pinocchio model of its URDF.

    Raises:
        CodegenError: if a joint is not a revolute joint about a frame axis.
    """
    import pinocchio as pin

    model = pin.buildModelFromXML(robot.to_urdf())
    lines = ["gravity " + " ".join(f"{v:.17g}" for v in model.gravity.linear)]
    for j in range(1, model.njoints):
        kind = _JOINT_TYPES.get(model.joints[j].shortname())
        if kind is None:
            raise CodegenError(f"joint {model.names[j]}: the harness supports only RX, RY, RZ")
        X, inertia = model.jointPlacements[j], model.inertias[j]
        Ic = inertia.inertia
        numbers = [*X.rotation.ravel(), *X.translation, inertia.mass, *inertia.lever,
                   Ic[0, 0], Ic[0, 1], Ic[1, 1], Ic[0, 2], Ic[1, 2], Ic[2, 2]]
        lines.append(f"joint {kind} {model.parents[j]} "
                     + " ".join(f"{v:.17g}" for v in numbers))
    return "\n".join(lines) + "\n"


def build_harness() -> Path:
    """Compile ``pin_harness.cpp`` (cached) and return the executable.

    Raises:
        CodegenError: if g++ or the wheels' files are missing, or the build fails.
    """
    import pinocchio as pin

    cxx = shutil.which(os.environ.get("CXX", "g++"))
    if cxx is None:
        raise CodegenError("no C++ compiler (g++) on PATH")
    prefix, eigen = wheel_paths()
    here = resources.files("spraybench.studies.bench.robot")
    source = here.joinpath("pin_harness.cpp").read_text()
    flags = ["-std=c++17", *OPT_FLAGS, "-DNDEBUG", *DEFINES, f"-I{prefix / 'include'}",
             f"-I{eigen}"]  # NDEBUG: a release build, as Pinocchio's own
    libs = [f"-L{prefix / 'lib'}", "-lpinocchio_default", f"-Wl,-rpath,{prefix / 'lib'}"]
    key = hashlib.sha256("\n".join([source, *flags, *libs, pin.__version__]).encode())
    exe = cache_dir() / f"pin_harness_{key.hexdigest()[:16]}"
    if exe.exists():
        return exe
    exe.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=exe.parent) as tmp:
        src = Path(tmp, "pin_harness.cpp")
        src.write_text(source)
        out = Path(tmp, "pin_harness")
        proc = subprocess.run([cxx, *flags, str(src), "-o", str(out), *libs],
                              capture_output=True, text=True, check=False)
        if proc.returncode != 0:
            errors = [ln for ln in proc.stderr.splitlines() if "error" in ln][:2]
            raise CodegenError(f"building the Pinocchio C++ harness failed: {errors}")
        os.replace(out, exe)
    return exe


def run_harness(robot: Robot, states: int) -> dict[str, Any]:
    """Build (cached) and run the harness on ``states`` random states of ``robot``.

    Returns:
        The harness's JSON object: ``rnea_us``, ``mass_matrix_us``, ``forward_dynamics_us``
        (median over rounds, per state), the first state and its results.
    """
    exe = build_harness()
    with tempfile.TemporaryDirectory() as tmp:
        desc = Path(tmp, "model.txt")
        desc.write_text(model_description(robot))
        proc = subprocess.run([str(exe), str(desc), str(states)], capture_output=True,
                              text=True, check=False)
    if proc.returncode != 0:
        raise CodegenError(f"the Pinocchio C++ harness failed: {proc.stderr.strip()}")
    result: dict[str, Any] = json.loads(proc.stdout)
    return result
