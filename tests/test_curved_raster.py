"""Rasters with curved passes (models.paths.geometry.curved_raster): the flat raster as the
special case, a circular pass against its closed form, the CasADi twin against NumPy and
finite differences, and a user's knots as one smooth pass."""

from __future__ import annotations

from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from spraybench.models.exceptions import InputError
from spraybench.models.parts.plate import seed_plate
from spraybench.models.paths.geometry.curved_raster import CurvedRaster, _poly, piece_frame
from spraybench.models.paths.geometry.plate_raster import raster_path
from spraybench.models.paths.knots import read_knots

ROOT = Path(__file__).resolve().parent.parent
R, ARC = 0.6, np.radians(80.0)


def _circle(n: int = 81, radius: float = R, reverse: bool = False):
    th = np.linspace(-ARC / 2, ARC / 2, n)
    if reverse:
        th = th[::-1]
    radial = np.column_stack([np.sin(th), np.cos(th), np.zeros(n)])
    sign = -1.0 if reverse else 1.0
    tan = sign * np.column_stack([np.cos(th), -np.sin(th), np.zeros(n)])
    return radius * radial, -radial, tan


def _two_arcs() -> CurvedRaster:
    return CurvedRaster("arcs", [_circle(), _circle(radius=R - 0.1, reverse=True)])


def test_straight_passes_reproduce_the_polyline() -> None:
    poly = raster_path(seed_plate())
    v, sv = poly.vertices, poly.vertex_arc_lengths
    passes = []
    for k in range(0, len(v) - 1, 2):
        s = np.linspace(sv[k], sv[k + 1], 31)
        fr = poly.frame(s)
        passes.append((fr.p, fr.n, fr.t))
    cr = CurvedRaster("plate", passes)
    np.testing.assert_allclose(cr.vertex_arc_lengths, sv, atol=1e-12)
    s = np.linspace(0.0, poly.length, 997)
    a, b = cr.frame(s), poly.frame(s)
    for x, y in zip(a, b, strict=True):
        np.testing.assert_allclose(x, y, atol=1e-12)
    on_pass = np.searchsorted(sv, s, "right") % 2 == 1  # inside an even segment
    np.testing.assert_allclose(cr.direction(s[on_pass]), poly.direction(s[on_pass]),
                               atol=1e-12)


def test_a_circular_pass_matches_its_closed_form() -> None:
    cr = _two_arcs()
    assert cr.vertex_arc_lengths[1] == pytest.approx(R * ARC, rel=1e-7)
    assert cr.speed_error < 1e-6
    s = np.linspace(0.0, cr.vertex_arc_lengths[1], 500)
    fr = cr.frame(s)
    np.testing.assert_allclose(np.linalg.norm(fr.p, axis=1), R, atol=1e-7)
    np.testing.assert_allclose(fr.n, -fr.p / R, atol=1e-5)
    th = s / R - ARC / 2  # arc length is the angle times the radius
    np.testing.assert_allclose(fr.p[:, 0], R * np.sin(th), atol=1e-6)
    # the turnaround is the straight chord between the passes' ends
    sv = cr.vertex_arc_lengths
    assert sv[2] - sv[1] == pytest.approx(0.1, rel=1e-9)
    mid = cr.frame(np.array([0.5 * (sv[1] + sv[2])])).p[0]
    np.testing.assert_allclose(mid, 0.5 * (cr.vertices[1] + cr.vertices[2]), atol=1e-12)


def test_casadi_twin_matches_numpy_and_finite_differences() -> None:
    cr = _two_arcs()
    fn = cr.casadi_frame().function
    s = np.linspace(0.01, cr.length - 0.01, 37)
    fr = cr.frame(s)
    for i, si in enumerate(s):
        p, t, n, _ = (np.asarray(v).ravel() for v in fn(si))
        np.testing.assert_allclose(p, fr.p[i], atol=1e-12)
        np.testing.assert_allclose(n, fr.n[i], atol=1e-12)
        np.testing.assert_allclose(t, fr.t[i], atol=1e-12)
    # the piece rows the OCP carries: derivatives by AD against central differences
    u = ca.SX.sym("u")
    g = ca.SX.sym("g", 37)
    p, _, n = piece_frame(u, g)
    d = ca.Function("d", [u, g], [ca.jacobian(p, u), ca.jacobian(ca.jacobian(p, u), u),
                                  ca.jacobian(n, u)])
    h = 1e-5
    for si in s[s < cr.vertex_arc_lengths[1]]:
        row = cr.piece_data(np.array([si]), 0)[0]
        dp, ddp, dn = (np.asarray(v).ravel() for v in d(si, row))
        fp = (cr.frame(np.array([si + h])).p - cr.frame(np.array([si - h])).p)[0] / (2 * h)
        fn_ = (cr.frame(np.array([si + h])).n - cr.frame(np.array([si - h])).n)[0] / (2 * h)
        np.testing.assert_allclose(dp, fp, atol=1e-8)
        np.testing.assert_allclose(dn, fn_, atol=1e-7)
        np.testing.assert_allclose(np.linalg.norm(ddp), 1.0 / R, rtol=1e-3)  # curvature


def test_passes_are_c2_across_their_spline_pieces() -> None:
    """At a break inside a pass the left piece's end and the right piece's start agree in the
    point, its first and its second derivative (what the OCP's entry acceleration needs)."""
    cr = _two_arcs()
    br, cp = cr._breaks, cr._cp
    j = np.flatnonzero((cr._seg[1:] == 0) & (cr._seg[:-1] == 0)) + 1  # right pieces
    assert j.size > 10
    h = br[j] - br[j - 1]
    for order in (0, 1, 2):
        left = _poly(cp[j - 1], h, order)
        right = _poly(cp[j], np.zeros(j.size), order)
        np.testing.assert_allclose(left, right, atol=1e-9)


def test_knots_make_one_smooth_pass_through_every_knot() -> None:
    knots = read_knots(ROOT / "models/data/teach-helix.csv")
    cr = CurvedRaster.from_knots(knots)
    assert len(cr.vertex_arc_lengths) == 2  # one pass
    # the spline interpolates: its breaks are the knots (measured to 2e-16 m)
    np.testing.assert_allclose(cr.frame(cr._breaks).p, knots.points, rtol=0, atol=1e-9)
    k = cr.frame(np.array([0.0, cr.length]))
    np.testing.assert_allclose(k.p, knots.points[[0, -1]], atol=1e-12)
    np.testing.assert_allclose(k.n, knots.normals[[0, -1]], atol=1e-9)


def test_knots_with_a_corner_are_refused_naming_the_knot() -> None:
    with pytest.raises(InputError, match=r"turns by 90° at knot \d+ \(a corner"):
        CurvedRaster.from_knots(read_knots(ROOT / "models/data/teach-plate.csv"))
    pts, axes, tans = _circle()
    with pytest.raises(InputError, match="no turnaround"):
        CurvedRaster("x", [(pts, axes, tans), (pts[::-1], axes[::-1], -tans[::-1])])
