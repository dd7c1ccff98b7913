"""Film thickness on a sampled surface: the time integral of the gun's deposition rate.

``T(x) = ∫ trigger(t)·q(x; p(t), a(t), e1(t)) dt`` with the rate ``q`` of
:func:`models.paint.rate.rate_matrix` and the trapezoid weights of
:meth:`models.paint.gun_history.GunHistory.time_weights`. The history must be sampled finely
enough for the trapezoid rule (:meth:`GunHistory.resampled` does that; see
:func:`default_max_step`).

Cost and memory. Each time sample paints only the points inside its cone, so the samples
are binned on a coarse voxel grid once, and every chunk of consecutive poses evaluates only
the bins whose bounding sphere meets one of the chunk's cones. The work is then about
(points under one footprint) × (poses), evaluated as (points × poses-in-chunk) BLAS blocks
of bounded size; no (points × poses × 3) array is formed.

The ray budget for plates (:func:`plane_capture_fractions`) is an *independent* account of
where the paint goes: it follows the emitted rays of the pattern quadrature to the plate's
plane, which checks the surface quadrature and measures the paint that misses the sampled
region altogether.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator

import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.paint.gun import SprayGun
from spraybench.models.paint.gun_history import GunHistory
from spraybench.models.paint.rate import rate_matrix
from spraybench.models.paint.rays import pattern_fraction
from spraybench.models.parts.plate import RectangularPlate
from spraybench.models.parts.surface import SurfaceSamples
from spraybench.models.tolerances import CONE_CULL_SLACK_RAD
from spraybench.models.validate import GUN_SAMPLE_BYTES, sample_budget

#: Largest number of (point, pose) pairs evaluated in one block. Small blocks stay in the
#: CPU cache (about 3x faster than large ones); ~10 such float64 arrays are alive at once.
BLOCK_ELEMENTS = 100_000
#: Poses per chunk for the cone-versus-bin culling.
CHUNK_POSES = 32

#: ``visible(sample_indices, nozzle) -> mask``: which samples the nozzle sees (occlusion).
Visibility = Callable[[np.ndarray, np.ndarray], np.ndarray]
#: ``progress(done, total)``: called after every chunk of poses.
Progress = Callable[[int, int], None]


def default_max_step(gun: SprayGun) -> float:
    """Default footprint motion per time sample: 1/100 of the pattern radius [m].

    The film converges with the time step like the trapezoid rule on a beta-shaped pulse,
    at a rate set by the smoothness of the pattern rim. At R/100 the pointwise error is
    about 2e-4 of the peak film for β = 1.5, 1e-5 for β = 2, and 4e-3 for the uniform disc
    β = 1, whose rim is a jump (measured against R/800; see ``tests/test_deposition.py``).
    """
    return min(gun.radius, gun.radius2) / 100.0


def emitted_volume(history: GunHistory, gun: SprayGun) -> float:
    """Paint volume the gun emits over the history [m³]: flow rate × ∫ trigger dt."""
    return gun.flow_rate * history.spray_time()


class _Bins:
    """Voxel bins of the surface samples, for cone culling."""

    def __init__(self, points: np.ndarray, size: float) -> None:
        lo = points.min(axis=0)
        key3 = np.floor((points - lo) / size).astype(np.int64)
        dims = key3.max(axis=0) + 1
        key = (key3[:, 0] * dims[1] + key3[:, 1]) * dims[2] + key3[:, 2]
        self.order = np.argsort(key, kind="stable")
        uniq, start, count = np.unique(key[self.order], return_index=True, return_counts=True)
        self.start = start
        self.count = count
        ks = np.stack([uniq // (dims[1] * dims[2]), (uniq // dims[2]) % dims[1],
                       uniq % dims[2]], axis=1)
        self.centres = lo + (ks + 0.5) * size
        self.radius = 0.5 * math.sqrt(3.0) * size

    def candidates(self, nozzles: np.ndarray, axes: np.ndarray, half_angle: float
                   ) -> np.ndarray:
        """Indices of the samples in bins that may meet one of the cones."""
        C = self.centres
        v_dot_a = C @ axes.T - np.einsum("ij,ij->i", nozzles, axes)[None, :]
        d2 = (np.einsum("ij,ij->i", C, C)[:, None] - 2.0 * (C @ nozzles.T)
              + np.einsum("ij,ij->i", nozzles, nozzles)[None, :])
        d = np.sqrt(np.maximum(d2, 0.0))
        near = d <= self.radius
        d_safe = np.where(near, 1.0, d)
        ang = np.arccos(np.clip(v_dot_a / d_safe, -1.0, 1.0))
        slack = np.arcsin(np.clip(self.radius / d_safe, 0.0, 1.0))
        hit = near | (ang <= half_angle + slack + CONE_CULL_SLACK_RAD)
        bins = np.flatnonzero(hit.any(axis=1))
        if len(bins) == 0:
            return np.zeros(0, dtype=np.int64)
        counts = self.count[bins]
        offs = np.repeat(self.start[bins] - np.concatenate(([0], np.cumsum(counts)[:-1])),
                         counts)
        return np.asarray(self.order[offs + np.arange(int(counts.sum()))])


def bounding_cone(nozzles: np.ndarray, axes: np.ndarray, half_angle: float
                  ) -> tuple[np.ndarray, np.ndarray, float] | None:
    """One cone that holds the cones of several poses: ``(apex, axis, half-angle)``.

    With the mean axis ``ā``, the largest angle ``δ`` of an axis from it, the nozzles'
    centre ``c̄`` and their largest distance ``r`` from it, the cone of half-angle ``θ + δ``
    about ``ā`` with its apex ``r/sin(θ + δ)`` behind ``c̄`` contains every nozzle and, being
    convex, every ray within ``θ`` of an axis from it. ``None`` when ``θ + δ`` reaches 90°.
    """
    mean = axes.sum(axis=0)
    norm = float(np.linalg.norm(mean))
    if norm == 0.0:
        return None
    mean /= norm
    delta = float(np.arccos(np.clip(axes @ mean, -1.0, 1.0)).max())
    wide = half_angle + delta
    if wide >= 0.5 * math.pi - CONE_CULL_SLACK_RAD:
        return None
    centre = nozzles.mean(axis=0)
    reach = float(np.linalg.norm(nozzles - centre, axis=1).max())
    return centre - mean * (reach / math.sin(wide)), mean, wide


def _chunks(n: int, size: int) -> Iterator[slice]:
    for k in range(0, n, size):
        yield slice(k, min(n, k + size))


def film_thickness(history: GunHistory, surface: SurfaceSamples, gun: SprayGun, *,
                   visible: Visibility | None = None, chunk_poses: int = CHUNK_POSES,
                   chunk_cone: bool = False, progress: Progress | None = None) -> np.ndarray:
    """Dry-film thickness at every surface sample after the whole history [m].

    Args:
        history: gun poses over time, sampled finely enough (see :func:`default_max_step`).
        surface: the sampled surface (part and margin).
        gun: the gun.
        visible: occlusion test; for every chunk of poses the samples the cones reach are
            tested once, from the chunk's middle nozzle, and the hidden ones get no paint
            from the chunk. ``None``: no occlusion (every sample in the cone is lit).
        chunk_poses: poses per chunk (the culling and the occlusion test are per chunk).
        chunk_cone: cull each chunk's bins against one cone that holds the chunk's cones
            (:func:`bounding_cone`; bins × 1 tests instead of bins × poses, a few more
            candidates) instead of against every pose's cone.
        progress: called with ``(poses done, poses)`` after every chunk.

    Returns:
        Thickness (N,) [m].

    Raises:
        InputError: an elliptical gun and a history without pattern axes.
    """
    if gun.is_elliptical and history.pattern_axes is None:
        raise InputError("gun history pattern_axes",
                         "the gun's pattern is elliptical: give the pattern's major axis for "
                         "every sample (e.g. GunHistory.from_nozzle_frames(pattern_column=1))")
    sample_budget(history.n_samples, "gun history", per_sample_bytes=GUN_SAMPLE_BYTES,
                  what="gun-history samples",
                  hint="coarsen the time step (max_step) or shorten the history")
    w_all = history.time_weights()
    keep = np.flatnonzero(w_all > 0.0)
    P_all = history.nozzle_positions[keep]
    A_all = history.axes[keep]
    E_all = None if history.pattern_axes is None else history.pattern_axes[keep]
    w_all = w_all[keep]
    X, Nrm = surface.points, surface.normals
    thickness = np.zeros(surface.n_samples)
    bin_size = max(4.0 * surface.spacing, min(gun.radius, gun.radius2) / 6.0)
    bins = _Bins(X, bin_size)
    for sl in _chunks(len(w_all), max(1, int(chunk_poses))):
        P, A, w = P_all[sl], A_all[sl], w_all[sl]
        E = None if E_all is None else E_all[sl]
        cone = bounding_cone(P, A, gun.max_half_angle) if chunk_cone else None
        if cone is None:
            idx = bins.candidates(P, A, gun.max_half_angle)
        else:
            idx = bins.candidates(cone[0][None, :], cone[1][None, :], cone[2])
        per_block = max(1, BLOCK_ELEMENTS // len(P))
        for blk in _chunks(len(idx), per_block):
            ii = idx[blk]
            rates = rate_matrix(gun, X[ii], Nrm[ii], P, A, E)
            if visible is not None:
                lit = np.flatnonzero(rates.any(axis=1))
                if len(lit):
                    seen = np.asarray(visible(ii[lit], P[len(P) // 2]), dtype=bool)
                    rates[lit[~seen]] = 0.0
            thickness[ii] += rates @ w
        if progress is not None:
            progress(sl.stop, len(w_all))
    return thickness


def plane_capture_fractions(history: GunHistory, plate: RectangularPlate, gun: SprayGun, *,
                            nodes: int = 24) -> tuple[np.ndarray, np.ndarray]:
    """Fraction of each pose's emitted paint whose rays land on the part / the sampled region.

    The part's rectangle and the rectangle of part plus margin, together with "the ray
    points at the plate's front", are half-planes in the gun's pattern coordinates
    (:func:`models.paint.rays.pattern_fraction`), so this is a 1-D quadrature with an exact
    inner integral, independent of the surface grid. A nozzle behind the plate paints
    nothing on it.

    Args:
        history: gun poses (M samples).
        plate: the plate.
        gun: the gun.
        nodes: Gauss–Legendre nodes per smooth piece of the outer integral.

    Returns:
        ``(on_part, on_sampled)``, each (M,) in [0, 1].
    """
    if gun.is_elliptical and history.pattern_axes is None:
        raise InputError("gun history pattern_axes", "the gun's pattern is elliptical: give "
                         "the pattern's major axis for every sample")
    A = history.axes
    if history.pattern_axes is not None:
        E1 = history.pattern_axes
    else:  # circular pattern: any e1 ⊥ a will do
        helper = np.where(np.abs(A[:, [0]]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
        E1 = np.cross(A, helper)
        E1 /= np.linalg.norm(E1, axis=1)[:, None]
    E2 = np.cross(A, E1)
    t1, t2 = math.tan(gun.half_angle), math.tan(gun.half_angle2)

    def coeffs(vec: np.ndarray) -> np.ndarray:
        """Components of the ray direction along ``vec`` as (M, 3) linear coefficients."""
        return np.stack([A @ vec, t1 * (E1 @ vec), t2 * (E2 @ vec)], axis=1)

    n = plate.normal
    Dn = coeffs(n)
    Du = coeffs(np.asarray(plate.edge_u, float))
    Dv = coeffs(np.asarray(plate.edge_v, float))
    rel = history.nozzle_positions - np.asarray(plate.origin, float)
    h = rel @ n
    pu = rel @ np.asarray(plate.edge_u, float)
    pv = rel @ np.asarray(plate.edge_v, float)

    def rectangle(u0: float, u1: float, v0: float, v1: float) -> np.ndarray:
        # With λ = h/(−d·n) > 0 the hit point is U = pu + h·(d·u)/(−d·n), so U >= u0
        # becomes (pu − u0)(−d·n) + h(d·u) >= 0, linear in the pattern coordinates.
        H = h[:, None]
        rows = [-Dn,
                -(pu - u0)[:, None] * Dn + H * Du,
                -(u1 - pu)[:, None] * Dn - H * Du,
                -(pv - v0)[:, None] * Dn + H * Dv,
                -(v1 - pv)[:, None] * Dn - H * Dv]
        frac = pattern_fraction(gun, np.stack(rows, axis=1), nodes=nodes)
        return np.where(h > 0.0, frac, 0.0)

    part = rectangle(0.0, plate.size_u, 0.0, plate.size_v)
    sampled = rectangle(*plate.sampled_extent)
    return part, sampled
