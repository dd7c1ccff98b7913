"""The job-file study: the shipped example parts through every stage of a job file.

Three job files, run through :func:`studies.jobs.run.run_job` exactly as ``spraybench run``
runs them: the seed's plate (teach-in, closed loop, painting OCP, coat), the curved panel
(``models/data/curved-panel.stl``, a cylinder section: teach-in, closed loop, coat) and the
step panel (``models/data/step-panel.ply``, a flat panel with an 8 cm step whose wall shadows
the part behind it: teach-in, closed loop, coat; self-occlusion by ray casting). The painting OCP
runs on the curved panel too (its passes as smooth curves, docs/ocp.md "Curved paths"), but
it is not in this study: it would add 12–40 s per run plus the film of one more motion
(measured on this 2-core machine under varying load: 7–29 s to build the NLP and 4–10 s to
solve it, at 0.1 s and 0.05 s intervals).
Each film is reported with the plate's metrics (mean, CV, min/max, coverage of the area to
paint, overspray) and each motion with its torques.
"""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path
from typing import Any

from spraybench.models.robot.robot_file import data_file
from spraybench.studies.base import Figure, StudyResult, Table
from spraybench.studies.jobs.load import parse_job
from spraybench.studies.jobs.run import JobResult, run_job

NAME = "jobs_study"

#: The example jobs: name, what it shows, TOML text (``{data}``: the shipped data folder).
JOBS: tuple[tuple[str, str, str], ...] = (
    ("seed-plate", "the seed's plate through every stage, on a raster at 30 % overlap", """
[part]
mesh = "seed-plate"
[path]
overlap = 0.3
margin_m = 0.05
[process]
speed_m_s = 0.5
standoff_m = 0.2
[coat]
resolution_m = 0.01
[stages]
run = ["teach", "closed_loop", "ocp", "coat"]
"""),
    ("curved-panel", "a cylinder section (R = 0.6 m, 80°) standing in front of the robot, "
                     "passes across its curvature", """
[part]
mesh = "{data}/curved-panel.stl"
units = "m"
position = [0.0, 1.5, 0.8]
rpy_deg = [90.0, 0.0, 0.0]
[path]
direction = [1.0, 0.0, 0.0]
overlap = 0.3
[stages]
run = ["teach", "closed_loop", "coat"]
"""),
    ("step-panel", "a panel with an 8 cm step, passes along the step's edge", """
[part]
mesh = "{data}/step-panel.ply"
units = "m"
position = [0.0, 1.4, 0.8]
rpy_deg = [90.0, 0.0, 0.0]
[path]
direction = [0.0, 1.0, 0.0]
overlap = 0.3
[stages]
run = ["teach", "closed_loop", "coat"]
"""),
)


def run_examples(work: Path, *, quick: bool) -> list[tuple[str, str, JobResult]]:
    """Run every example job into ``work/<name>``."""
    data = str(data_file("paint6r.toml").parent)
    out = []
    for name, what, text in JOBS:
        job = parse_job(text.replace("{data}", data), work / f"{name}.toml")
        out.append((name, what, run_job(job, work / name, quick=quick, show_progress=False)))
    return out


def film_rows(results: list[tuple[str, str, JobResult]]) -> list[list[Any]]:
    """Per part and motion: the film's metrics."""
    rows = []
    for name, _, res in results:
        for motion, m in res.stages["coat"]["by_motion"].items():
            rows.append([name, motion, m["thickness_mean_um"], m["thickness_cv"],
                         m["thickness_min_um"], m["thickness_max_um"], m["coverage"],
                         m["overspray_fraction"]])
    return rows


def motion_rows(results: list[tuple[str, str, JobResult]]) -> list[list[Any]]:
    """Per part and motion: duration, peak torques of joints 1-3, effort, tracking error."""
    rows = []
    for name, _, res in results:
        for stage in ("teach", "closed_loop", "ocp"):
            if stage not in res.stages:
                continue
            m = res.stages[stage]
            tau = m["peak_torque_Nm"]
            rows.append([name, stage, m["duration_s"], tau[0], tau[1], tau[2],
                         m["effort_N2m2s"], m.get("max_position_error_rad", "")])
    return rows


def reach_rows(results: list[tuple[str, str, JobResult]]) -> list[list[Any]]:
    """Per part: passes, knots, the branch chosen and its singularity margins."""
    rows = []
    for name, _, res in results:
        t = res.stages["teach"]
        sm = t["singularity_margins"]
        rows.append([name, t["passes"], t["knots"], t["path_length_m"], t["branch"],
                     sm["min_abs_sin_q5"], sm["min_abs_sin_q3"], sm["max_cond_jacobian"]])
    return rows


def run(out_dir: Path, *, quick: bool = False) -> StudyResult:
    """Run the job-file study; figures go to ``out_dir/figures/``.

    Args:
        out_dir: output directory.
        quick: the jobs' quick settings (0.1 s OCP intervals; the plate's film grid is 1 cm
            in both modes, so the key numbers, the closed loop's films, are the same).

    Returns:
        The study result.
    """
    figs_dir = Path(out_dir) / "figures"
    figs_dir.mkdir(parents=True, exist_ok=True)
    figures = []
    with tempfile.TemporaryDirectory() as tmp:
        results = run_examples(Path(tmp), quick=quick)
        for name, what, res in results:
            main = res.stages["coat"]["motion"]
            for src, dst, cap in ((f"thickness_{main}.png", f"{NAME}_{name}_thickness.png",
                                   f"Film on the {name} ({what}), {main} motion."),
                                  ("scene.png", f"{NAME}_{name}_scene.png",
                                   f"Robot, {name} and path (equal axis scales).")):
                shutil.copyfile(res.out_dir / src, figs_dir / dst)
                figures.append(Figure(dst, cap))
    films = Table("films", "Film on each part, per motion", [
        "part", "motion", "mean [µm]", "CV [-]", "min [µm]", "max [µm]", "coverage [-]",
        "overspray [-]"], film_rows(results),
        note="Over the area to paint. Coverage: its fraction with any film.", digits=4)
    motions = Table("motions", "Motions: duration and torques", [
        "part", "motion", "duration [s]", "peak |τ1| [N m]", "peak |τ2| [N m]",
        "peak |τ3| [N m]", "∫τᵀτ dt [N² m² s]", "max tracking error [rad]"],
        motion_rows(results), digits=4)
    reach = Table("reach", "Reach: the branch chosen automatically and its margins", [
        "part", "passes", "knots", "path length [m]", "branch", "min |sin q5|",
        "min |sin q3|", "max cond J"], reach_rows(results), digits=4)
    key = {}
    for name, _, res in results:  # the closed loop's film: the same with and without quick
        c = res.stages["coat"]["by_motion"]["closed_loop"]
        key[f"{name}_closed_loop_cv"] = float(c["thickness_cv"])
        key[f"{name}_closed_loop_mean_um"] = float(c["thickness_mean_um"])
        key[f"{name}_closed_loop_overspray"] = float(c["overspray_fraction"])
    intro = ("Job files (docs/job-file.md) run end to end, as `spraybench run JOB.toml --out "
             "DIR` runs them: " + "; ".join(f"**{n}**: {w}" for n, w, _ in JOBS) + ". The "
             "teach-in knots are the raster's, the branch is chosen automatically after every "
             "sample was checked on every branch; the closed loop is the computed-torque law "
             "(T = 50 ms, 1 kHz) from rest; the film is the motion as executed, through the "
             "robot's FK, on the part's faces (the step panel with ray-cast self-occlusion).")
    return StudyResult(name=NAME, title="Job files: example parts through every stage",
                       intro=intro, tables=[films, motions, reach], figures=figures,
                       key_numbers=key)


__all__ = ["JOBS", "NAME", "run", "run_examples"]
