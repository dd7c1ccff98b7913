"""A raster on a free-form surface: parallel slices of a mesh part, offset by the standoff.

:func:`raster_on_mesh` builds a boustrophedon raster over the *area to paint* of a
:class:`models.parts.mesh.MeshPart`:

1. **Frame.** ``n̄`` is the area-weighted mean normal of the painted faces; the pass direction
   ``d`` (given in the part frame) is projected ⊥ ``n̄``; passes are stacked along
   ``s = n̄ × d``.
2. **Slices.** The painted faces are cut (:func:`trimesh.intersections.mesh_plane`) by planes
   ⊥ ``s``, ``spacing_m`` apart and centred on the painted area's extent along ``s``; there are
   ``ceil(extent/spacing) + 1`` of them, so the outer passes reach (or pass) the edges (the
   seed's 3 passes at 15 cm on its 30 cm plate lie on both edges and the centre). A plane
   beyond the extent is cut at the extent and the section moved along ``s`` by the
   difference. Each section is ordered along ``d`` (a pass is a graph over ``d``; a gap in the
   painted area is bridged by a straight stretch) and resampled every ``step_m`` of arc length.
3. **Normals.** At each point the *smoothed* normal: the vertex normals interpolated over the
   face (Phong), optionally averaged along the pass with a Gaussian of ``smoothing_m``. The gun
   axis is the inward normal ``−n``, the nozzle ``standoff_m`` out along ``n``, the stroke
   tangent (the hand's x axis) ``d`` projected ⊥ the axis on every pass (held, as the seed
   holds its plate frame, so the wrist does not spin at the turnarounds).
4. **Run-out and turnarounds.** Each pass runs ``margin_m`` past the part's edges along its
   end tangents (gun on over the whole pass, so the pattern covers the edges); consecutive
   passes run in opposite directions (``serpentine``) and are joined by a straight
   turnaround between the run-out ends, off the part, with the gun off.

The samples share their junction points (a pass's last point is the turnaround's first), so
the gun switches exactly at the pass ends (repeated time stamps in
:meth:`SurfaceRaster.gun_poses`).
The result converts to the types the rest of the workbench takes: a
:class:`models.paths.knots.KnotSet` for the teach-in (:meth:`SurfaceRaster.to_knots`), a
:class:`models.paint.gun_history.GunHistory`-ready pose list, and for a flat part (straight
passes, constant gun axis) the raster :class:`models.paths.geometry.polyline.PolylinePath` the
painting OCP takes (:meth:`SurfaceRaster.to_polyline`). Knots and path points are *surface*
points (the robot adds the standoff), as everywhere in :mod:`models.paths`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import trimesh
from scipy.ndimage import gaussian_filter1d

from spraybench.models.exceptions import InputError
from spraybench.models.frozen import freeze
from spraybench.models.parts.mesh import MeshPart
from spraybench.models.paths.geometry.curved_raster import CurvedRaster
from spraybench.models.paths.geometry.polyline import PolylinePath
from spraybench.models.paths.knots import KnotSet
from spraybench.models.tolerances import (
    COUNT_SLACK,
    FRAME_TOL,
    SLICE_EDGE_INSET_REL,
    SLICE_POINT_MERGE_M,
)
from spraybench.models.validate import PATH_SAMPLE_BYTES, positive, sample_budget

#: Default arc-length step of the raster samples [m].
RASTER_STEP_M = 0.005
#: Default spacing of teach-in knots along a pass [m].
KNOT_SPACING_M = 0.05


def spacing_for_overlap(overlap: float, pattern_width_m: float) -> float:
    """Pass spacing ``(1 − overlap)·W`` [m] for an overlap fraction of the pattern width ``W``.

    Args:
        overlap: fraction of the pattern width shared by neighbouring passes, in [0, 1).
        pattern_width_m: the pattern width W [m] (``SprayGun.width``).
    """
    if not (math.isfinite(overlap) and 0.0 <= overlap < 1.0):
        raise InputError("raster overlap", f"must lie in [0, 1) (a fraction of the pattern "
                                           f"width), got {overlap!r}")
    positive(pattern_width_m, "raster pattern width", unit="m")
    return (1.0 - overlap) * pattern_width_m


@dataclass(frozen=True)
class RasterPass:
    """One pass of a surface raster.

    Attributes:
        index: pass number, from 0.
        offset_m: position of its slicing plane along the stacking direction [m].
        forward: whether it runs along the pass direction (else against it).
        start: index of its first sample in the raster's arrays.
        stop: one past its last sample.
        length_m: surface arc length of the pass, run-outs included [m].
        run_out_m: the run-out at each end [m].
    """

    index: int
    offset_m: float
    forward: bool
    start: int
    stop: int
    length_m: float
    run_out_m: float


@dataclass(frozen=True, eq=False)
class SurfaceRaster:
    """Raster samples on a surface, in the base frame (see the module docstring).

    Attributes:
        name: identifier.
        points: surface points (N, 3) [m] (virtual, on the end tangents, in the run-outs).
        normals: smoothed unit outward normals (N, 3), towards the gun.
        tangents: stroke tangents (N, 3), unit, ⊥ the normals (the hand's x axis).
        gun_on: gun state (N,) bool of each sample (on along the passes, off on turnarounds).
        pass_index: pass of each sample (N,) int, ``-1`` on turnarounds.
        passes: the passes.
        standoff_m: nozzle-to-surface distance along the normal [m].
        spacing_m: pass spacing [m].
        direction: pass direction in the base frame (3,), ⊥ the mean normal.
        stacking: stacking direction ``mean normal × direction`` (3,).
        mean_normal: area-weighted mean normal of the area to paint (3,).
    """

    name: str
    points: np.ndarray
    normals: np.ndarray
    tangents: np.ndarray
    gun_on: np.ndarray
    pass_index: np.ndarray
    passes: tuple[RasterPass, ...]
    standoff_m: float
    spacing_m: float
    direction: np.ndarray
    stacking: np.ndarray
    mean_normal: np.ndarray

    def __post_init__(self) -> None:
        freeze(self, points=np.array(self.points, float), normals=np.array(self.normals, float),
               tangents=np.array(self.tangents, float), gun_on=np.array(self.gun_on, bool),
               pass_index=np.array(self.pass_index, int),
               direction=np.array(self.direction, float),
               stacking=np.array(self.stacking, float),
               mean_normal=np.array(self.mean_normal, float))

    @property
    def n_samples(self) -> int:
        """Number of samples N."""
        return len(self.points)

    @property
    def axes(self) -> np.ndarray:
        """Gun axes ``−normals`` (N, 3), pointing at the surface."""
        return -self.normals

    @property
    def nozzles(self) -> np.ndarray:
        """Nozzle positions ``points + standoff·normals`` (N, 3) [m]."""
        return self.points + self.standoff_m * self.normals

    @property
    def binormals(self) -> np.ndarray:
        """Hand y axes ``b = axis × t`` (N, 3): the pattern's cross axis of the seed's frame."""
        return np.cross(self.axes, self.tangents)

    def arc_lengths(self) -> np.ndarray:
        """Cumulative arc length of the surface points (N,) [m] (zero across a junction)."""
        d = np.linalg.norm(np.diff(self.points, axis=0), axis=1)
        return np.concatenate([[0.0], np.cumsum(d)])

    def times(self, speed_m_s: float) -> np.ndarray:
        """Sample times (N,) [s] at a constant surface-point (spot) speed."""
        positive(speed_m_s, "raster speed", unit="m/s")
        return self.arc_lengths() / speed_m_s

    def knot_indices(self, knot_spacing_m: float = KNOT_SPACING_M) -> np.ndarray:
        """Samples kept as teach-in knots: every pass end and about every ``knot_spacing_m``.

        Turnarounds keep only their ends (they are straight); junction duplicates are dropped.
        """
        positive(knot_spacing_m, "raster knot spacing", unit="m")
        keep: list[int] = []
        for p in self.passes:
            n = p.stop - p.start
            k = max(1, math.ceil(p.length_m / knot_spacing_m - COUNT_SLACK))
            idx = np.unique(np.round(np.linspace(p.start, p.stop - 1, min(n, k + 1))))
            keep.extend(int(i) for i in idx)
        out = np.array(keep)
        chord = np.linalg.norm(np.diff(self.points[out], axis=0), axis=1)
        return out[np.concatenate([[True], chord > SLICE_POINT_MERGE_M])]

    def to_knots(self, knot_spacing_m: float = KNOT_SPACING_M) -> KnotSet:
        """The raster as teach-in knots (surface points, tangents, gun axes; base frame)."""
        i = self.knot_indices(knot_spacing_m)
        return KnotSet(self.name, self.points[i], self.tangents[i], self.axes[i],
                       f"raster on {self.name} ({len(self.passes)} passes)")

    def knot_gun_on(self, knot_spacing_m: float = KNOT_SPACING_M) -> np.ndarray:
        """Gun state of the stretch *after* each knot of :meth:`to_knots` (last knot: off)."""
        i = self.knot_indices(knot_spacing_m)
        on = (self.pass_index[i[:-1]] >= 0) & (self.pass_index[i[:-1]] == self.pass_index[i[1:]])
        return np.append(on, False)

    def gun_poses(self, speed_m_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                   np.ndarray, np.ndarray]:
        """``(times, nozzles, axes, pattern_axes, trigger)`` of the ideal raster motion.

        For :class:`models.paint.gun_history.GunHistory` (which lives in the paint layer):
        ``GunHistory(*raster.gun_poses(v))``. The pattern axis is the hand's ``b`` (across the
        stroke), the trigger 1 on the passes and 0 on the turnarounds.
        """
        b = self.binormals
        b /= np.linalg.norm(b, axis=1)[:, None]
        return (self.times(speed_m_s), self.nozzles, self.axes, b,
                self.gun_on.astype(float))

    def to_polyline(self, *, straight_tol_m: float = 1e-6, axis_tol: float = 1e-6
                    ) -> PolylinePath:
        """The raster as the polyline the painting OCP takes (flat parts only).

        Even segments are the passes, odd ones the turnarounds, with a constant tool frame.

        Args:
            straight_tol_m: largest distance of a pass sample from its chord [m].
            axis_tol: largest change of the gun axis along the raster [-].

        Raises:
            InputError: a pass is not straight or the gun axis is not constant.
        """
        n0 = self.normals[0]
        if np.abs(self.normals - n0).max() > axis_tol:
            raise InputError(f"raster on {self.name}", "the gun axis changes along the raster "
                             "(a curved part): the painting OCP takes straight passes with a "
                             "constant axis; use the knots (teach-in) for this part")
        verts = []
        for p in self.passes:
            a, b = self.points[p.start], self.points[p.stop - 1]
            seg = self.points[p.start:p.stop] - a
            u = (b - a) / np.linalg.norm(b - a)
            off = np.linalg.norm(seg - np.outer(seg @ u, u), axis=1).max()
            if off > straight_tol_m:
                raise InputError(f"raster on {self.name}", f"pass {p.index} is not straight "
                                 f"({off * 1e3:.3g} mm off its chord): use the knots")
            verts += [a, b]
        return PolylinePath(self.name, np.array(verts), (-n0).tolist(),
                            self.tangents[0].tolist())

    def to_path(self) -> PolylinePath:
        """The raster as the painting OCP's path.

        The polyline of a flat part (:meth:`to_polyline`), else a
        :class:`models.paths.geometry.curved_raster.CurvedRaster` through the passes' samples
        (points, gun axes, tangents).
        """
        try:
            return self.to_polyline()
        except InputError:
            return CurvedRaster(self.name, [
                (self.points[p.start:p.stop], self.axes[p.start:p.stop],
                 self.tangents[p.start:p.stop]) for p in self.passes])


def _frame(part: MeshPart, direction: Sequence[float]) -> tuple[np.ndarray, np.ndarray,
                                                                  np.ndarray]:
    mask = part.paint_mask
    w = part.face_areas[mask]
    nbar = (part.face_normals[mask] * w[:, None]).sum(axis=0)
    if not np.linalg.norm(nbar) > 0.0:
        raise InputError(f"raster on {part.name}", "the painted faces' normals cancel (a "
                         "closed surface): paint one side (set the part's paint side)")
    nbar /= np.linalg.norm(nbar)
    d0 = np.asarray(direction, dtype=float)
    if d0.shape != (3,) or not np.all(np.isfinite(d0)) or not np.linalg.norm(d0) > 0.0:
        raise InputError("raster direction", f"must be 3 finite numbers, not all zero, got "
                                             f"{direction!r}")
    d = part.to_base(d0 / np.linalg.norm(d0))
    d = d - (d @ nbar) * nbar
    if np.linalg.norm(d) < math.sqrt(FRAME_TOL):
        raise InputError("raster direction", "is along the painted area's mean normal; give "
                                             "a direction across the part")
    d /= np.linalg.norm(d)
    return nbar, d, np.cross(nbar, d)


def _section(mesh: trimesh.Trimesh, s: np.ndarray, d: np.ndarray, offset: float
             ) -> tuple[np.ndarray, np.ndarray] | None:
    """Points and Phong normals of one slice, ordered along ``d`` (None if it misses)."""
    lines, faces = trimesh.intersections.mesh_plane(mesh, s, s * offset, return_faces=True)
    if len(lines) == 0:
        return None
    pts = np.asarray(lines).reshape(-1, 3)
    fi = np.repeat(np.asarray(faces), 2)
    bary = trimesh.triangles.points_to_barycentric(mesh.triangles[fi], pts)
    vn = np.asarray(mesh.vertex_normals)[np.asarray(mesh.faces)[fi]]
    nrm = np.einsum("ij,ijk->ik", bary, vn)
    nrm /= np.linalg.norm(nrm, axis=1)[:, None]
    tau = pts @ d
    order = np.argsort(tau, kind="stable")
    pts, nrm, tau = pts[order], nrm[order], tau[order]
    keep = np.concatenate([[True], np.diff(tau) > SLICE_POINT_MERGE_M])
    if keep.sum() < 2:
        return None
    return pts[keep], nrm[keep]


def _resample(pts: np.ndarray, nrm: np.ndarray, step: float, smoothing: float
              ) -> tuple[np.ndarray, np.ndarray]:
    sig = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
    n = max(2, math.ceil(sig[-1] / step - COUNT_SLACK) + 1)
    s = np.linspace(0.0, sig[-1], n)
    p = np.column_stack([np.interp(s, sig, pts[:, k]) for k in range(3)])
    m = np.column_stack([np.interp(s, sig, nrm[:, k]) for k in range(3)])
    if smoothing > 0.0:
        m = gaussian_filter1d(m, smoothing / (s[1] - s[0]), axis=0, mode="nearest")
    return p, m / np.linalg.norm(m, axis=1)[:, None]


def _run_out(p: np.ndarray, m: np.ndarray, margin: float, step: float
             ) -> tuple[np.ndarray, np.ndarray]:
    if margin <= 0.0:
        return p, m
    k = max(1, math.ceil(margin / step - COUNT_SLACK))
    f = np.linspace(margin, 0.0, k + 1)[:-1, None]
    e0 = (p[1] - p[0]) / np.linalg.norm(p[1] - p[0])
    e1 = (p[-1] - p[-2]) / np.linalg.norm(p[-1] - p[-2])
    head, tail = p[0] - f * e0, p[-1] + f[::-1] * e1
    return (np.concatenate([head, p, tail]),
            np.concatenate([np.repeat(m[:1], k, 0), m, np.repeat(m[-1:], k, 0)]))


def _turn(a: np.ndarray, b: np.ndarray, na: np.ndarray, nb: np.ndarray, step: float
          ) -> tuple[np.ndarray, np.ndarray]:
    n = max(2, math.ceil(float(np.linalg.norm(b - a)) / step - COUNT_SLACK) + 1)
    f = np.linspace(0.0, 1.0, n)[:, None]
    m = (1.0 - f) * na + f * nb
    return (1.0 - f) * a + f * b, m / np.linalg.norm(m, axis=1)[:, None]


def raster_on_mesh(part: MeshPart, *, direction: Sequence[float], spacing_m: float | None = None,
                   margin_m: float, standoff_m: float, overlap: float | None = None,
                   pattern_width_m: float | None = None, step_m: float = RASTER_STEP_M,
                   smoothing_m: float = 0.0, serpentine: bool = True,
                   name: str | None = None) -> SurfaceRaster:
    """Slice a mesh part's area to paint into a raster (see the module docstring).

    Args:
        part: the part (base frame).
        direction: pass direction in the *part* frame (3,); projected ⊥ the mean normal.
        spacing_m: pass spacing [m]; or ``None`` and give ``overlap`` and ``pattern_width_m``.
        margin_m: run-out of each pass past the part's edges [m], >= 0.
        standoff_m: nozzle distance from the surface along the smoothed normal [m].
        overlap: overlap fraction of the pattern width (spacing ``(1 − overlap)·W``).
        pattern_width_m: the pattern width W [m] for ``overlap``.
        step_m: arc-length step of the samples [m].
        smoothing_m: Gaussian smoothing of the normals along each pass [m] (0: Phong only).
        serpentine: alternate the pass direction (else every pass runs along ``direction``).
        name: identifier (default the part's name).

    Returns:
        The raster.

    Raises:
        InputError: bad numbers, a direction along the mean normal, or no pass meets the part.
    """
    if (spacing_m is None) == (overlap is None):
        raise InputError("raster spacing", "give exactly one of spacing_m and overlap")
    if spacing_m is None:
        if pattern_width_m is None:
            raise InputError("raster overlap", "needs the pattern width (pattern_width_m)")
        spacing_m = spacing_for_overlap(float(overlap or 0.0), pattern_width_m)
    spacing = positive(spacing_m, "raster spacing_m", unit="m")
    margin = positive(margin_m, "raster margin_m", unit="m", allow_zero=True)
    standoff = positive(standoff_m, "raster standoff_m", unit="m")
    step = positive(step_m, "raster step_m", unit="m")
    smoothing = positive(smoothing_m, "raster smoothing_m", unit="m", allow_zero=True)
    nbar, d, s = _frame(part, direction)
    sub = part.painted().mesh
    off = np.asarray(sub.vertices) @ s
    lo, hi = float(off.min()), float(off.max())
    extent = hi - lo
    n_pass = math.ceil(extent / spacing - COUNT_SLACK) + 1
    sample_budget(n_pass * (float(np.ptp(sub.vertices @ d)) + 2 * margin + spacing) / step,
                  "raster step_m", per_sample_bytes=PATH_SAMPLE_BYTES, what="raster samples",
                  hint="use a coarser step or a larger spacing")
    inset = SLICE_EDGE_INSET_REL * max(extent, spacing)
    pieces: list[tuple[np.ndarray, np.ndarray, int]] = []
    passes: list[RasterPass] = []
    start = 0
    for k in range(n_pass):
        o = 0.5 * (lo + hi) + (k - 0.5 * (n_pass - 1)) * spacing
        oc = min(max(o, lo + inset), hi - inset)
        sec = _section(sub, s, d, oc)
        if sec is None:
            continue
        p, m = _resample(sec[0] + (o - oc) * s, sec[1], step, smoothing)
        p, m = _run_out(p, m, margin, step)
        forward = (len(passes) % 2 == 0) or not serpentine
        if not forward:
            p, m = p[::-1], m[::-1]
        if pieces:
            prev_p, prev_m, _ = pieces[-1]
            tp, tm = _turn(prev_p[-1], p[0], prev_m[-1], m[0], step)
            pieces.append((tp, tm, -1))
            start += len(tp)
        i = len(passes)
        length = float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())
        passes.append(RasterPass(i, o, forward, start, start + len(p), length, margin))
        pieces.append((p, m, i))
        start += len(p)
    if not passes:
        raise InputError(f"raster on {part.name}", "no slicing plane meets the area to paint")
    pts = np.concatenate([q[0] for q in pieces])
    nrm = np.concatenate([q[1] for q in pieces])
    idx = np.concatenate([np.full(len(q[0]), q[2]) for q in pieces])
    t = d - (nrm @ d)[:, None] * nrm
    t /= np.linalg.norm(t, axis=1)[:, None]
    return SurfaceRaster(part.name if name is None else name, pts, nrm, t, idx >= 0, idx,
                         tuple(passes), standoff, spacing, d, s, nbar)


__all__ = [
    "KNOT_SPACING_M",
    "RASTER_STEP_M",
    "RasterPass",
    "SurfaceRaster",
    "raster_on_mesh",
    "spacing_for_overlap",
]
