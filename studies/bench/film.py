"""Benchmark rows of the film on a mesh (the ``film`` group of :mod:`studies.bench.run`).

The issue's scale goal: the film of a **60 s painting motion sampled at 1 kHz on a 200k-face
mesh in at most 60 s and 4 GB** on the 2-core machine, with a progress bar.

The case: a cylinder-section panel (radius 0.8 m, 90°, 2.4 m along its axis; 200 × 500
cells, two triangles a cell = 200 000 faces) painted by the raster of
:func:`models.paths.surface_raster.raster_on_mesh` (passes along the axis, 50 % overlap,
run-out R), its speed chosen so that the motion lasts 60 s, sampled at 1 kHz (60 001 poses)
as a robot controller would report it. Rows:

* the film with cone culling and ray-cast occlusion (the default) and without occlusion,
  each run once in a fresh process (so its peak resident memory is its own), wall time with
  the process's CPU time in the note (on a shared machine the wall time includes waiting);
  the ratio is to the culled film without occlusion;
* every face for every pose, without culling, extrapolated from a slice of the poses (the
  cost the culling saves).

``--quick`` runs a 20k-face panel (45°, 0.6 m long) for 12 s instead.
"""

from __future__ import annotations

import multiprocessing
import resource
import sys
import time
from typing import Any

import numpy as np

from spraybench.models.paint.gun import SprayGun
from spraybench.models.paint.gun_history import GunHistory
from spraybench.models.paint.mesh_film import FilmOptions, film_on_mesh
from spraybench.models.paint.rate import rate_matrix
from spraybench.models.parts.mesh import MeshPart, part_from_mesh
from spraybench.models.parts.shapes import curved_panel
from spraybench.models.paths.surface_raster import SurfaceRaster, raster_on_mesh
from spraybench.studies.bench.timing import BenchRow

#: The panel: radius [m], arc [deg], length along the axis [m], cells around and along.
PANEL = (0.8, 90.0, 2.4)
QUICK_PANEL = (0.8, 45.0, 0.6)
FULL_CELLS = (200, 500)
QUICK_CELLS = (60, 170)
#: Duration [s] and sample rate [Hz] of the motion.
FULL_DURATION_S, QUICK_DURATION_S = 60.0, 12.0
RATE_HZ = 1000.0
#: The goals.
GOAL_WALL_S = 60.0
GOAL_MEMORY_GB = 4.0
#: Poses timed for the extrapolated every-face-every-pose row.
BRUTE_POSES = 20


def bench_panel(cells: tuple[int, int], panel: tuple[float, float, float] = PANEL
                ) -> MeshPart:
    """The benchmark's cylinder-section panel with ``2·cells[0]·cells[1]`` faces."""
    radius, arc, width = panel
    return part_from_mesh(curved_panel(radius, arc, width, cells[0], cells[1]), paint="all",
                          name="bench-panel")


def sampled_history(raster: SurfaceRaster, duration_s: float, rate_hz: float) -> GunHistory:
    """The raster's ideal motion stretched to ``duration_s`` and sampled at ``rate_hz``.

    Positions are interpolated linearly, axes and pattern axes linearly and renormalised;
    the trigger is on inside each pass's time window.
    """
    speed = float(raster.arc_lengths()[-1]) / duration_s
    t, P, A, E, _ = raster.gun_poses(speed)
    T = np.linspace(0.0, float(t[-1]), round(duration_s * rate_hz) + 1)

    def lerp(X: np.ndarray) -> np.ndarray:
        return np.column_stack([np.interp(T, t, X[:, k]) for k in range(3)])

    axes = lerp(A)
    axes /= np.linalg.norm(axes, axis=1)[:, None]
    e1 = lerp(E)
    e1 -= np.einsum("ij,ij->i", e1, axes)[:, None] * axes
    e1 /= np.linalg.norm(e1, axis=1)[:, None]
    trig = np.zeros(len(T))
    for p in raster.passes:
        trig[(T >= t[p.start]) & (T <= t[p.stop - 1])] = 1.0
    return GunHistory(times=T, nozzle_positions=lerp(P), axes=axes, pattern_axes=e1,
                      trigger=trig)


def bench_case(quick: bool) -> tuple[MeshPart, SprayGun, GunHistory]:
    """The part, the gun and the 1 kHz history of the benchmark."""
    gun = SprayGun()
    part = bench_panel(QUICK_CELLS, QUICK_PANEL) if quick else bench_panel(FULL_CELLS)
    raster = raster_on_mesh(part, direction=[0.0, 1.0, 0.0], overlap=0.5,
                            pattern_width_m=gun.width, margin_m=gun.radius,
                            standoff_m=gun.standoff)
    duration = QUICK_DURATION_S if quick else FULL_DURATION_S
    return part, gun, sampled_history(raster, duration, RATE_HZ)


def _measure(quick: bool, occlusion: bool) -> dict[str, Any]:
    """One film in this process: wall time, peak RSS and the film's numbers."""
    from spraybench.studies.progress import progress_callback

    part, gun, hist = bench_case(quick)
    t0, c0 = time.perf_counter(), time.process_time()
    film = film_on_mesh(part, gun, hist, FilmOptions(occlusion=occlusion),
                        progress=progress_callback("film"))
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    rss_bytes = rss if sys.platform == "darwin" else rss * 1024
    return {"wall_s": wall, "cpu_s": cpu, "peak_gb": rss_bytes / 1e9, "faces": part.n_faces,
            "poses": hist.n_samples, "rays": film.rays, "engine": film.engine,
            "metrics": film.metrics()}


def _fresh(quick: bool, occlusion: bool) -> dict[str, Any]:
    ctx = multiprocessing.get_context("spawn")
    with ctx.Pool(1) as pool:
        return dict(pool.apply(_measure, (quick, occlusion)))


def brute_force_s(part: MeshPart, gun: SprayGun, history: GunHistory) -> float:
    """Every face for every pose: time of :data:`BRUTE_POSES` poses, scaled to all [s]."""
    c = np.asarray(part.mesh.triangles_center)
    n = part.face_normals
    k = slice(0, BRUTE_POSES)
    t0 = time.perf_counter()
    for i in range(BRUTE_POSES):  # one pose at a time: a (faces × 1) block
        rate_matrix(gun, c, n, history.nozzle_positions[k][i:i + 1], history.axes[k][i:i + 1])
    return (time.perf_counter() - t0) / BRUTE_POSES * history.n_samples


def bench_film(quick: bool = False) -> list[BenchRow]:
    """The film-on-a-mesh rows (module docstring)."""
    culled = _fresh(quick, occlusion=False)
    occluded = _fresh(quick, occlusion=True)
    part, gun, hist = bench_case(quick)
    brute = brute_force_s(part, gun, hist)
    size = (f"{culled['faces'] / 1000:.0f}k faces, {hist.duration:.0f} s at "
            f"{RATE_HZ / 1000:.0f} kHz ({culled['poses']} poses)")
    ref = culled["wall_s"]
    goal = f"goal ≤ {GOAL_WALL_S:.0f} s and ≤ {GOAL_MEMORY_GB:.0f} GB"
    m = occluded["metrics"]
    return [
        BenchRow("film", f"film on a mesh, {size}", "cone culling, no occlusion", ref, "s",
                 None, f"CPU {culled['cpu_s']:.1f} s; peak RSS {culled['peak_gb']:.2f} GB"),
        BenchRow("film", f"film on a mesh, {size}",
                 f"cone culling + occlusion ({occluded['engine']})", occluded["wall_s"], "s",
                 occluded["wall_s"] / ref,
                 f"{goal}; CPU {occluded['cpu_s']:.1f} s; {occluded['rays'] / 1e6:.1f} M "
                 f"rays; mean "
                 f"{m['thickness_mean_um']:.1f} µm, CV {m['thickness_cv']:.3f}"),
        BenchRow("film", f"film on a mesh, {size}", "peak resident memory (with occlusion)",
                 occluded["peak_gb"], "GB", None, goal),
        BenchRow("film", f"film on a mesh, {size}",
                 f"every face for every pose (extrapolated from {BRUTE_POSES} poses)", brute,
                 "s", brute / ref, "what the cone culling saves"),
    ]
