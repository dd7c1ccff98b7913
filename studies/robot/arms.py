"""Study: the shipped URDF arms (UR5, PUMA 560) beside the seed robot, in joint space.

On each robot the same joint-space work: the transfer from rest onto a moving joint reference
(the law in closed loop against the transfer OCP on ∫τᵀτ, :mod:`ocp.robot.transfer`) and the
closed loop of computed torque with the minimum-energy law tracking that reference
(:mod:`ocp.control.simulate`). No IK is needed: the reference is a joint quintic. The PUMA 560
carries its drives (armature, viscous and Coulomb friction); its closed loop runs twice, with
the drives in the controller's model and without them (unmodelled friction).
"""

from __future__ import annotations

import warnings
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from spraybench.models.exceptions import LimitWarning
from spraybench.models.robot.model import Robot, load_robot
from spraybench.models.robot.robot_file import data_file
from spraybench.models.robot.variants import without_drives
from spraybench.ocp.control.simulate import SimConfig, SimResult, Simulator
from spraybench.ocp.robot.transfer import (
    TransferConfig,
    TransferResult,
    default_reference,
    solve_transfer,
)
from spraybench.studies.base import Figure, StudyResult, Table
from spraybench.studies.io import save_figure
from spraybench.studies.plots import label_axes

ARMS = ("paint6r", "ur5", "puma560")
#: After this time the start-up transient of the closed loop is over [s] (the scenarios'
#: value; studies.robot may not import studies.control, tests/test_architecture.py).
TRANSIENT_S = 0.5


def _transfer(robot: Robot) -> TransferResult:
    """The ∫τᵀτ transfer; the same in quick mode (the key numbers come from it)."""
    cfg = TransferConfig(objective="tau", intervals=20)
    return solve_transfer(robot, default_reference(), cfg, starts=("law",))


def _closed_loop(model: Robot, plant: Robot) -> SimResult:
    """The closed loop; the same in quick mode (the key numbers come from it)."""
    cfg = SimConfig(rate_hz=1000.0, codegen=False)  # the default horizon T = 0.05 s
    return Simulator(model, cfg, plant).run(default_reference(), duration_s=2.0)


def _tail_error(res: SimResult) -> float:
    late = res.t >= TRANSIENT_S
    return float(np.abs(res.position_error[late]).max())


def _figures(transfers: dict[str, TransferResult], loops: dict[str, SimResult],
             out_dir: Path) -> list[Figure]:
    fig, axes = plt.subplots(1, len(transfers), figsize=(11, 3.4), sharex=True)
    for ax, (name, tr) in zip(axes, transfers.items(), strict=True):
        for traj, label, style in ((tr.law, "law", "--"), (tr.ocp, "OCP ∫τᵀτ", "-")):
            n = traj.nodes
            tau = np.asarray(n.tau)
            order = np.argsort(n.t)
            ax.plot(n.t[order], np.linalg.norm(tau[order], axis=1), style, label=label)
        label_axes(ax, xlabel="t [s]", ylabel="|τ| [N m]", title=name)
        ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, out_dir / "figures" / "arms_transfer.png")
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(7, 4))
    for name, res in loops.items():
        ax.semilogy(res.t, np.linalg.norm(res.position_error, axis=1) + 1e-16, label=name)
    label_axes(ax, xlabel="t [s]", ylabel="|q_d − q| [rad]",
               title="computed torque with the minimum-energy law, T = 0.05 s")
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, out_dir / "figures" / "arms_closed_loop.png")
    plt.close(fig)
    return [Figure("arms_transfer.png", "the transfer from rest onto the joint reference: "
                   "torque norm of the law and of the transfer OCP on ∫τᵀτ, per robot"),
            Figure("arms_closed_loop.png", "closed-loop tracking error of the same reference "
                   "on each robot; the PUMA 560 with and without its drives in the "
                   "controller's model")]


def run(out_dir: Path, *, quick: bool = False) -> StudyResult:
    """The law, the closed loop and the transfer OCP on the seed, the UR5 and the PUMA 560."""
    robots = {n: load_robot(data_file(f"{n}.toml")) for n in ARMS}
    transfers: dict[str, TransferResult] = {}
    loops: dict[str, SimResult] = {}
    rows, key = [], {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LimitWarning)
        for name, robot in robots.items():
            tr = transfers[name] = _transfer(robot)
            cl = loops[name] = _closed_loop(robot, robot)
            s, m, tail = tr.summary(), cl.metrics(), _tail_error(cl)
            rows.append([name, sum(jt.mass for jt in robot.params.joints),
                         "yes" if robot.params.drive_list else "no", s["energy_law"],
                         s["energy_ocp"], s["energy_ratio_ocp_over_law"],
                         max(s["peak_torque_law_Nm"]), max(s["peak_torque_ocp_Nm"]),
                         tail, max(m["peak_torque_Nm"])])
            key[f"arms_ocp_over_law_{name}"] = float(s["energy_ratio_ocp_over_law"])
            key[f"arms_tracking_error_rad_{name}"] = tail
        puma = robots["puma560"]
        rigid = Robot(without_drives(puma.params))
        cl = loops["puma560, drives unmodelled"] = _closed_loop(rigid, puma)
        m, tail = cl.metrics(), _tail_error(cl)
        rows.append(["puma560, drives unmodelled", sum(jt.mass for jt in puma.params.joints),
                     "plant only", "", "", "", "", "", tail, max(m["peak_torque_Nm"])])
        key["arms_tracking_error_rad_puma560_unmodelled"] = tail
    table = Table(
        "arms", "The same joint-space work on three robots",
        ["robot", "mass [kg]", "drives", "law ∫τᵀτ [N²m²s]", "OCP ∫τᵀτ [N²m²s]",
         "OCP / law", "law peak |τ| [N m]", "OCP peak |τ| [N m]",
         f"closed loop max |e| after {TRANSIENT_S:g} s [rad]", "closed loop peak |τ| [N m]"],
        rows,
        note="Transfer: from rest onto the 2 s joint quintic of ocp/robot/transfer.py "
             "(default_reference) in T = 0.3 s, ∫τᵀτ, multiple shooting, started from the law. "
             "Closed loop: computed torque with the law (receding horizon 0.05 s, sample and "
             "hold) from rest on the same reference. The UR5 and PUMA 560 are URDF robots "
             "(models/data/README.md); the PUMA's drives (armature, viscous, smooth Coulomb) "
             "are in its plant and, unless unmodelled, in the controller's model. Its wrist "
             "armature (0.17–0.19 kg m²) is 100 to 5000 times the wrist links' own inertia about "
             "those axes: a controller model without the drives under-drives the wrist by "
             "that factor, and the Coulomb friction then holds it, hence the large error.")
    return StudyResult(
        name="arms", title="Shipped URDF arms beside the seed robot",
        intro=("The robot file's URDF form (docs/urdf-robots.md) gives any six-joint serial "
               "arm the same symbolic dynamics. Here a UR5 and a PUMA 560, built from "
               "published parameters, run the seed robot's joint-space work: the transfer "
               "OCP against the law, and the closed loop."),
        tables=[table], figures=_figures(transfers, loops, out_dir), key_numbers=key)
