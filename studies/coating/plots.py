"""Figures of the coating studies: thickness heat maps and profiles (matplotlib, Agg)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.paint.coating import CoatingResult
from spraybench.studies.io import save_figure


def pyplot() -> Any:
    """``matplotlib.pyplot`` on the headless Agg backend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_thickness_map(result: CoatingResult, path: str | Path, *, title: str = "",
                       vmax_um: float | None = None) -> Path:
    """Save a heat map of the film thickness [µm] with the part outline and interior.

    Args:
        result: a coating of a grid surface (a plate or a parametric surface).
        path: PNG file to write.
        title: figure title (the metrics are appended).
        vmax_um: upper end of the colour scale [µm] (default: the largest thickness).

    Returns:
        The path written.
    """
    surf = result.surface
    if surf.grid_shape is None or surf.coords is None:
        raise InputError("thickness map", "needs a grid surface (plate or parametric)")
    grid = result.grid() * 1e6
    u = surf.coords[:, 0].reshape(surf.grid_shape)[0]
    v = surf.coords[:, 1].reshape(surf.grid_shape)[:, 0]
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.0, 4.6))
    top = float(grid.max()) if vmax_um is None else vmax_um
    im = ax.imshow(grid, origin="lower", extent=(u[0] - (u[1] - u[0]) / 2,
                                                 u[-1] + (u[1] - u[0]) / 2,
                                                 v[0] - (v[1] - v[0]) / 2,
                                                 v[-1] + (v[1] - v[0]) / 2),
                   cmap="viridis", vmin=0.0, vmax=max(top, 1e-12), aspect="equal",
                   interpolation="nearest")
    if surf.part_extent is not None:
        u0, u1, v0, v1 = surf.part_extent
        ax.plot([u0, u1, u1, u0, u0], [v0, v0, v1, v1, v0], color="w", lw=1.2)
    inner = surf.interior.reshape(surf.grid_shape)
    if inner.any():
        ax.contour(u, v, inner.astype(float), levels=[0.5], colors="w", linewidths=0.8,
                   linestyles="--")
    fig.colorbar(im, ax=ax, label="dry film thickness [µm]")
    m = result.metrics
    stats = (f"part: mean {m.part.mean * 1e6:.1f} µm, CV {m.part.cv:.3f}; "
             f"interior CV {m.interior.cv:.3f}; overspray {m.overspray_fraction:.1%}")
    ax.set_title(f"{title}\n{stats}" if title else stats, fontsize=9)
    ax.set_xlabel("u along the passes [m]")
    ax.set_ylabel("v across the passes [m]")
    fig.tight_layout()
    out = save_figure(fig, path)
    plt.close(fig)
    return out


def plot_curves(path: str | Path, curves: Sequence[tuple[str, np.ndarray, np.ndarray]], *,
                xlabel: str, ylabel: str, title: str = "",
                vlines: Sequence[tuple[float, str]] = ()) -> Path:
    """Save a line plot of labelled curves.

    Args:
        path: PNG file to write.
        curves: ``(label, x, y)`` triples.
        xlabel: x-axis label (with units).
        ylabel: y-axis label (with units).
        title: figure title.
        vlines: ``(x, label)`` vertical reference lines.

    Returns:
        The path written.
    """
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.0, 4.2))
    for label, x, y in curves:
        ax.plot(x, y, label=label, lw=1.4)
    for x_ref, label in vlines:
        ax.axvline(x_ref, color="0.4", ls=":", lw=1.0)
        ax.annotate(label, (x_ref, 1.0), xycoords=("data", "axes fraction"), fontsize=8,
                    ha="right", va="top", rotation=90, color="0.3")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title, fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    out = save_figure(fig, path)
    plt.close(fig)
    return out
