"""Figures and the benchmark case of the film on a mesh (quick versions)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from spraybench.models.paint.gun import SprayGun
from spraybench.models.paint.gun_history import GunHistory
from spraybench.models.paint.mesh_film import FilmOptions, film_on_mesh
from spraybench.models.parts.mesh import part_from_mesh
from spraybench.models.parts.shapes import step_panel
from spraybench.models.paths.surface_raster import raster_on_mesh
from spraybench.studies.bench.film import bench_panel, sampled_history
from spraybench.studies.bench.run import GROUPS
from spraybench.studies.coating.mesh_plots import plot_mesh_thickness, plot_mesh_thickness_map

PNG = b"\x89PNG\r\n\x1a\n"


def test_thickness_figures_are_written(tmp_path: Path) -> None:
    gun = SprayGun()
    part = part_from_mesh(step_panel(0.3, 0.2, 0.04, 0.02), paint=[0.0, 0.0, 1.0],
                          max_angle_deg=10.0)
    raster = raster_on_mesh(part, direction=[1.0, 0.0, 0.0], spacing_m=0.1, margin_m=0.05,
                            standoff_m=0.2)
    film = film_on_mesh(part, gun, GunHistory(*raster.gun_poses(0.5)),
                        FilmOptions(occlusion=False))
    for fn, name in ((plot_mesh_thickness, "a.png"), (plot_mesh_thickness_map, "b.png")):
        out = fn(part, film, tmp_path / name, title="step")
        assert out.read_bytes()[:8] == PNG
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.png", "b.png"]


def test_benchmark_history_is_sampled_at_the_rate() -> None:
    part = bench_panel((6, 12), (0.8, 45.0, 0.6))
    gun = SprayGun()
    raster = raster_on_mesh(part, direction=[0.0, 1.0, 0.0], overlap=0.5,
                            pattern_width_m=gun.width, margin_m=gun.radius,
                            standoff_m=gun.standoff)
    h = sampled_history(raster, 3.0, 1000.0)
    assert h.n_samples == 3001
    assert np.allclose(np.diff(h.times), 1e-3, rtol=1e-9)
    on = h.flow_fraction() > 0
    assert 0 < on.sum() < h.n_samples  # off on the turnarounds
    # spray time = the passes' share of the path
    lengths = sum(p.length_m for p in raster.passes)
    # (1 ms sampling places each switch to within a sample: 2 ms per pass of 3 s)
    assert abs(h.spray_time() / h.duration - lengths / raster.arc_lengths()[-1]) < 2e-3
    assert "film" in GROUPS
