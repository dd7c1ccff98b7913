"""Robot-model subcommands: ``summary``, ``fk``, ``ik`` and ``urdf``."""

from __future__ import annotations

import argparse
import inspect
import sys
import warnings

import numpy as np

from spraybench.models.exceptions import InputError, LimitWarning
from spraybench.models.robot.ik import ALL_BRANCHES
from spraybench.models.robot.ik.numeric import DEFAULT_STARTS, branch_labels
from spraybench.models.robot.model import IK_METHODS, Robot, load_robot
from spraybench.models.validate import pose_matrix
from spraybench.studies.cli.common import add_common, no_effect, print_json

#: ``--ik-method`` default: :class:`models.robot.model.Robot`'s.
DEFAULT_IK_METHOD: str = inspect.signature(Robot).parameters["ik_method"].default
IK_METHOD_HELP = ("IK: closed-form (the seed's structure only), numeric (a multi-start "
                  f"Levenberg-Marquardt search from {DEFAULT_STARTS} fixed starts, any arm; "
                  "docs/ik.md) or auto: closed-form where the structure allows it "
                  "(default: %(default)s)")


def add_ik_method(p: argparse.ArgumentParser) -> None:
    """Add ``--ik-method`` (``auto``, ``closed-form`` or ``numeric``)."""
    p.add_argument("--ik-method", choices=IK_METHODS, default=DEFAULT_IK_METHOD,
                   help=IK_METHOD_HELP)


def robot_for(args: argparse.Namespace) -> Robot:
    """The ``--robot`` file's robot, with ``--ik-method`` where the command has it."""
    return load_robot(args.robot, ik_method=getattr(args, "ik_method", DEFAULT_IK_METHOD))


def _robot(args: argparse.Namespace) -> Robot:
    return robot_for(args)


def _angles(values: list[float], deg: bool, where: str) -> np.ndarray:
    if len(values) != 6:
        raise InputError(where, f"expects 6 joint angles q1 ... q6, got {len(values)} (radians, "
                                "or degrees with --deg)")
    q = np.array(values, dtype=float)
    if not np.all(np.isfinite(q)):
        raise InputError(where, "joint values must be finite numbers")
    return np.radians(q) if deg else q


def _fmt_matrix(T: np.ndarray) -> str:
    return "\n".join("  " + " ".join(f"{x:+.6f}" for x in row) for row in T)


def cmd_summary(args: argparse.Namespace) -> int:
    """Print the robot summary (the main job until the studies exist)."""
    robot = _robot(args)
    s = robot.summary()
    if args.json:
        print_json(s)
        return 0
    print(f"robot {s['name']}  ({s['source']})")
    reach = "arm reach a2+a3+a4" if "links" in s else "chain length at q = 0"
    print(f"  gravity {s['gravity_m_s2']} m/s^2, total mass {s['total_mass_kg']:g} kg, "
          f"{reach} = {s['reach_m']:g} m")
    t = s["tool"]
    print(f"  tool: length {t['length_m']:g} m, standoff {t['standoff_m']:g} m, "
          f"thrust {t['thrust_N']:g} N")
    if "links" in s:
        print("  link      a [m]     d [m]  alpha [deg]  mass [kg]  com [m]")
        for i, lk in enumerate(s["links"], start=1):
            print(f"  {i:4d} {lk['a_m']:9.4f} {lk['d_m']:9.4f} {lk['alpha_deg']:12.1f} "
                  f"{lk['mass_kg']:10.3f}  {lk['com_m']}")
    else:
        print(f"  urdf: {s['urdf']}")
        print("  joint              axis                 mass [kg]  com [m]")
        for jt in s["joints"]:
            axis = " ".join(f"{a:+.3f}" for a in jt["axis"])
            print(f"  {jt['name']:18s} {axis:20s} {jt['mass_kg']:10.3f}  {jt['com_m']}")
    for i, d in enumerate(s.get("drives", []), start=1):
        print(f"  drive {i}: armature {d['armature_kg_m2']:g} kg m^2, viscous "
              f"{d['viscous_N_m_s_rad']:g} N m s/rad, Coulomb {d['coulomb_N_m']:g} N m")
    print(f"  closed-form IK: {'yes' if s['ik_supported'] else 'no: ' + str(s['ik_note'])}"
          + ("" if s["ik_supported"] else "; IK by the numerical search (docs/ik.md)"))
    return 0


def cmd_fk(args: argparse.Namespace) -> int:
    """Forward kinematics of one joint vector."""
    robot = _robot(args)
    q = _angles(args.q, args.deg, "fk")
    T6, Tn = robot.fk(q), robot.fk_nozzle(q)
    if args.json:
        print_json({"q_rad": q, "T_frame6": T6, "T_nozzle": Tn,
                    "position_m": T6[:3, 3], "nozzle_m": Tn[:3, 3]})
        return 0
    print("frame 6, T = [t b n P]:")
    print(_fmt_matrix(T6))
    print("nozzle position [m]: " + " ".join(f"{x:+.6f}" for x in Tn[:3, 3]))
    return 0


def _check_ik_combination(args: argparse.Namespace) -> None:
    """``--pose`` with a paint-point option, or ``--deg`` with ``--json``, is an error."""
    if args.pose is not None:
        for dest in ("point", "tangent", "normal", "standoff"):
            if getattr(args, dest) is not None:
                raise no_effect(f"ik --{dest}", "with --pose (the pose fixes frame 6)",
                                f"give either --pose or the paint point, not both: drop --{dest} "
                                "or --pose")
    if args.deg and args.json:
        raise no_effect("ik --deg", "with --json (it has solutions_rad and solutions_deg)",
                        "drop --deg")


def _pose_from_args(robot: Robot, args: argparse.Namespace) -> np.ndarray:
    if args.pose is not None:
        if len(args.pose) != 16:
            raise InputError("ik --pose", f"needs 16 numbers (row-major 4x4), got {len(args.pose)}")
        return pose_matrix(np.array(args.pose, dtype=float).reshape(4, 4), "ik --pose")
    if args.point is None or args.tangent is None or args.normal is None:
        raise InputError("ik", "give either --pose, or all of --point, --tangent and --normal")
    t, n = np.array(args.tangent, float), np.array(args.normal, float)
    if abs(np.linalg.norm(t) - 1) > 1e-6 or abs(np.linalg.norm(n) - 1) > 1e-6:
        raise InputError("ik --tangent/--normal", "must be unit vectors")
    if abs(t @ n) > 1e-6:
        raise InputError("ik --tangent/--normal", f"must be orthogonal (t·n = {t @ n:.3g})")
    from spraybench.models.robot.ik import wrist_pose_from_paint_point

    return wrist_pose_from_paint_point(robot.params, np.array(args.point, float), t, n,
                                       args.standoff)


def _branch_labels(robot: Robot, T: np.ndarray, sols: np.ndarray) -> list[str]:
    if not robot.closed_form:  # the numerical solutions' own signs (one search, not eight)
        return [ALL_BRANCHES[k].label for k in branch_labels(sols, T)]
    if not len(sols):
        return []
    per_branch = [(br, robot.ik_branch(T, br)["q"][0]) for br in ALL_BRANCHES]  # once each
    branches = []
    for q in sols:
        res = [br for br, qb in per_branch if np.allclose(np.cos(qb - q), 1.0, atol=1e-9)]
        branches.append(res[0].label if res else "?")
    return branches


def cmd_ik(args: argparse.Namespace) -> int:
    """All IK solutions of a pose (closed-form or numerical), or the one reached from --near."""
    _check_ik_combination(args)
    robot = _robot(args)
    T = _pose_from_args(robot, args)
    if args.near is not None:
        sols = robot.ik(T, near=_angles(args.near, False, "ik --near"),
                        respect_limits=not args.ignore_limits, where="the requested pose")[None]
    else:
        sols = robot.ik(T, respect_limits=not args.ignore_limits, where="the requested pose")
    branches = _branch_labels(robot, T, sols)
    with warnings.catch_warnings():  # --ignore-limits lists solutions outside them
        warnings.simplefilter("ignore", LimitWarning)
        errs = [float(np.abs(robot.fk(q) - T).max()) for q in sols]
    if args.json:
        print_json({"T_frame6": T, "solutions_rad": sols,
                    "solutions_deg": np.degrees(sols), "branches": branches,
                    "fk_residual": errs,
                    "ik_method": "closed-form" if robot.closed_form else "numeric"})
        return 0
    unit = "deg" if args.deg else "rad"
    print(f"{len(sols)} solution(s) [{unit}]  (branch: shoulder/elbow sign/wrist sign)")
    for q, br, e in zip(sols, branches, errs, strict=True):
        vals = np.degrees(q) if args.deg else q
        print("  " + " ".join(f"{x:+10.5f}" for x in vals) + f"   {br}  |FK-T| {e:.1e}")
    return 0


def cmd_urdf(args: argparse.Namespace) -> int:
    """Print or write the URDF."""
    robot = _robot(args)
    text = robot.to_urdf()
    if args.out:
        from spraybench.studies.io import atomic_write_text

        atomic_write_text(args.out, text)
        if args.json:
            print_json({"path": args.out, "links": [f"link{i}" for i in range(7)] + ["tool"]})
        return 0
    if args.json:
        print_json({"urdf": text})
    else:
        sys.stdout.write(text)
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Register the robot-model subcommands."""
    p = sub.add_parser("summary", help="print the robot model summary",
                       description="Print the robot's parameters and capabilities.")
    add_common(p)
    p.set_defaults(func=cmd_summary)

    p = sub.add_parser("fk", help="forward kinematics of a joint vector",
                       description="Frame-6 pose T = [t b n P] and nozzle position of six "
                                   "joint angles (radians unless --deg).")
    p.add_argument("q", nargs="*", type=float, metavar="Q",
                   help="six joint angles q1 ... q6 (radians, or degrees with --deg)")
    p.add_argument("--deg", action="store_true", help="angles are in degrees")
    add_common(p)
    p.set_defaults(func=cmd_fk)

    p = sub.add_parser(
        "ik", help="all inverse-kinematics solutions (closed-form or numerical)",
        description="All IK solutions of a frame-6 pose (closed form: up to 8; numerical: "
                    "every one the multi-start search finds, see --ik-method), given either "
                    "as --pose (16 numbers, row-major) or in paint-point form: a surface point, "
                    "the stroke tangent and the gun axis (pointing at the surface).")
    p.add_argument("--pose", nargs="+", type=float, metavar="X", default=None,
                   help="frame-6 pose, 16 numbers row-major [m]")
    p.add_argument("--point", nargs=3, type=float, metavar=("X", "Y", "Z"),
                   help="surface point in the base frame [m]")
    p.add_argument("--tangent", nargs=3, type=float, metavar=("TX", "TY", "TZ"),
                   help="stroke tangent (unit)")
    p.add_argument("--normal", nargs=3, type=float, metavar=("NX", "NY", "NZ"),
                   help="gun axis, pointing at the surface (unit)")
    p.add_argument("--standoff", type=float, default=None,
                   help="nozzle-to-surface distance [m] (default: the robot file's)")
    p.add_argument("--deg", action="store_true", help="print the angles in degrees")
    p.add_argument("--ignore-limits", action="store_true",
                   help="also list solutions outside the joint limits")
    p.add_argument("--near", nargs=6, type=float, metavar="Q", default=None,
                   help="only the solution the Levenberg-Marquardt iterations reach from these "
                        "six joint angles [rad]")
    add_ik_method(p)
    add_common(p)
    p.set_defaults(func=cmd_ik)

    p = sub.add_parser("urdf", help="export the robot as URDF",
                       description="URDF with links link0 (base), link1..link6 (link6 = frame "
                                   "6) and tool (the nozzle), the robot file's limits and "
                                   "friction, and simple geometry (a cylinder per link, a "
                                   "cone for the gun); it loads back as a URDF robot with "
                                   "base_link link0 and tip_link link6.")
    p.add_argument("--out", metavar="FILE", help="write to FILE instead of stdout")
    add_common(p)
    p.set_defaults(func=cmd_urdf)

