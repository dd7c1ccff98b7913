"""The painting OCP on curved paths: the curved panel's raster and a knot file's smooth pass.

The solution is judged with the robot's own FK against the *mesh* (rays along the gun axis,
trimesh), not against the OCP's spline: the spot stays at the standoff from the part and the
gun axis along the part's (Phong) normal within the tolerance.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import trimesh

from spraybench.models.paths.geometry.curved_raster import CurvedRaster
from spraybench.models.robot.spot import spot_kinematics
from spraybench.ocp.nlp.solvers import SolverOptions
from spraybench.ocp.paint.model import QD
from spraybench.ocp.paint.phases import PhaseOptions, painting_nodes
from spraybench.ocp.paint.scenario import PaintConfig
from spraybench.ocp.paint.solve import solve_paint
from spraybench.studies.cli import main
from spraybench.studies.jobs import load_job
from spraybench.studies.jobs.geometry import job_part, job_path
from spraybench.studies.jobs.run import robot_for
from spraybench.studies.jobs.stages import teach_stage
from spraybench.studies.jobs.study import JOBS
from spraybench.studies.motion_csv import read_motion_csv

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "models" / "data"
#: Coarse OCP intervals, no figures, the teach-in and the OCP only.
TAIL = """
[ocp]
step_s = 0.1
[outputs]
figures = false
"""
STAGES = 'run = ["teach", "ocp"]'
#: The jobs study's curved panel at the study's placement (studies/jobs/study.py).
_STUDY = {name: text for name, _, text in JOBS}["curved-panel"]
CURVED_JOB = _STUDY.replace("{data}", str(DATA)).replace(
    'run = ["teach", "closed_loop", "coat"]', STAGES) + TAIL
KNOT_JOB = f"""
[path]
kind = "knots"
knots = "{DATA / 'teach-helix.csv'}"
[stages]
{STAGES}
""" + TAIL


@pytest.fixture(scope="module")
def curved(tmp_path_factory: pytest.TempPathFactory):
    p = tmp_path_factory.mktemp("curved") / "curved.toml"
    p.write_text(CURVED_JOB)
    job = load_job(p)
    robot = robot_for(job)
    part = job_part(job)
    jp = job_path(job, part, job.gun.gun(job.process.standoff_m))
    _, ref = teach_stage(robot, job, jp)
    cfg = PaintConfig(speed=job.process.speed_m_s, phases=PhaseOptions(step_s=0.1),
                      solver_options=SolverOptions(max_iter=job.ocp.max_iter))
    res = solve_paint(job.name, robot, cfg, reference=ref, path=jp.polyline)
    return job, robot, part, jp, res


def _on_mesh(robot, part, q: np.ndarray, qd: np.ndarray):
    """Ray hits along the gun axis: (distance nozzle-to-surface [m], angle to the inward
    Phong normal [deg], which samples hit)."""
    spot, _, R = spot_kinematics(robot, q, qd, robot.params.tool.standoff, origin="nozzle")
    z = R[:, :, 2]
    nozzle = spot - robot.params.tool.standoff * z
    mesh = part.mesh
    loc, ray, tri = mesh.ray.intersects_location(nozzle, z, multiple_hits=False)
    bary = trimesh.triangles.points_to_barycentric(mesh.triangles[tri], loc)
    vn = np.einsum("ij,ijk->ik", bary,
                   np.asarray(mesh.vertex_normals)[np.asarray(mesh.faces)[tri]])
    vn /= np.linalg.norm(vn, axis=1)[:, None]
    angle = np.degrees(np.arccos(np.clip(-np.sum(vn * z[ray], axis=1), -1.0, 1.0)))
    return np.linalg.norm(loc - nozzle[ray], axis=1), angle, ray


def test_curved_panel_gets_a_curved_raster(curved) -> None:
    _, _, _, jp, res = curved
    assert isinstance(jp.polyline, CurvedRaster)
    assert res.solution.success
    kinds = [p.kind for p in res.problem.phases]
    assert kinds.count("paint") == jp.n_passes and kinds.count("turn") == jp.n_passes - 1


def test_ocp_keeps_standoff_and_gun_axis_on_the_part_at_the_nodes(curved) -> None:
    job, robot, part, _, res = curved
    x = res.solution.x
    nodes = sorted(painting_nodes(res.problem.phases) - {0})
    dist, angle, hit = _on_mesh(robot, part, x[nodes, 0:6], x[nodes, QD:QD + 6])
    # the outer passes lie past the part's edges (the raster's plan), like the run-outs
    assert hit.size >= 0.3 * len(nodes)
    # the mesh is a faceted cylinder: its chords lie up to ~0.1 mm inside the smooth surface
    assert np.abs(dist - job.process.standoff_m).max() < 2e-4
    # the OCP holds its spline of the thinned Phong normals within 1°; that spline and the
    # mesh's Phong normal differ by < 0.001° (measured 1.0007° at most)
    assert angle.max() <= res.problem.axis_tol_deg + 0.02


def test_ocp_keeps_standoff_and_gun_axis_between_the_nodes(curved) -> None:
    """Dense 1 ms FK over the painting windows: the excess of the axis over its tolerance
    between the checked points is the discretisation's (as on the line, test_paint_ocp)."""
    job, robot, part, _, res = curved
    m = res.motion
    on = m.painting()
    dist, angle, _ = _on_mesh(robot, part, m.q[on], m.qd[on])
    assert np.abs(dist - job.process.standoff_m).max() < 5e-4
    assert angle.max() <= res.problem.axis_tol_deg + 0.3
    assert res.measures["max_path_error_m"] < 5e-4
    assert res.measures["speed_error_rel"] < 0.01


def test_run_with_the_ocp_stage_on_a_knot_file_job(capsys, tmp_path: Path) -> None:
    p = tmp_path / "knots.toml"
    p.write_text(KNOT_JOB)
    rc = main(["run", str(p), "--out", str(tmp_path / "o"), "--quick", "--json"])
    out, err = capsys.readouterr()
    assert rc == 0, err
    st = json.loads(out)["stages"]
    assert st["ocp"]["status"] == "success"
    assert st["ocp"]["max_path_error_m"] < 5e-4
    assert st["ocp"]["max_orientation_error_deg"] < 1.5
    _, on = read_motion_csv(tmp_path / "o" / "trajectory.csv")
    assert on is not None and on.any() and not on.all()  # gun off on the ramp-up


def test_ocp_paint_cli_on_the_curved_panel_job(capsys, curved, tmp_path: Path) -> None:
    """The motion a user takes elsewhere (trajectory.csv) keeps the standoff and the gun axis
    on the mesh where the gun sprays."""
    job, robot, part, _, res = curved
    p = tmp_path / "curved.toml"
    p.write_text(CURVED_JOB)
    rc = main(["ocp", "paint", str(p), "--step", "0.1", "--no-compare", "--json", "--out",
               str(tmp_path / "p")])
    out, err = capsys.readouterr()
    assert rc == 0, err
    assert json.loads(out)["files"] == ["trajectory.csv"]
    motion, on = read_motion_csv(tmp_path / "p" / "trajectory.csv")
    assert on is not None and on.any() and not on.all()
    dist, angle, hit = _on_mesh(robot, part, motion.q[on], motion.qd[on])
    assert hit.size > 0
    assert np.abs(dist - job.process.standoff_m).max() < 5e-4
    assert angle.max() <= res.problem.axis_tol_deg + 0.3

