"""The outputs of a sweep: the per-run table, the summary of quantiles, the figures.

- ``runs.parquet``: one row per run, in run order: the inputs (run, sample, noise seed and
  the varied parameters), ``status`` (``ok`` or ``failed``), ``reason``, and the numbers of
  ``spraybench simulate --json`` (without the timings).
- ``summary.csv``: per metric, over the runs that finished: count, mean, min, the 5/25/50/
  75/95 % quantiles and max.
- ``figures/error_vs_mass_scale.png`` (when the mass scale varies) and
  ``figures/robustness_map.png`` (when both the horizon T and the rate vary): the median
  largest error over T and the rate, with the sampled loop's stability bound h/T = 1/2
  (:mod:`ocp.control.discretize`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from spraybench.studies.io import atomic_write_bytes, save_figure, write_csv
from spraybench.studies.sweep.store import table_bytes

RUNS_FILE = "runs.parquet"
SUMMARY_FILE = "summary.csv"
#: The summarised metrics (scalar columns of a row).
METRICS = ("max_position_error_rad", "final_position_error_rad", "max_speed_error_rad_s",
           "peak_torque_max_Nm", "energy_J", "model_updates")
QUANTILES = (0.05, 0.25, 0.5, 0.75, 0.95)
#: The sampled loop's stability bound on h/T (DISCR3, ``docs/control-law.md``).
STABILITY_H_OVER_T = 0.5


def float_column(table: Any, name: str) -> np.ndarray:
    """A numeric column over every run, a missing value as NaN."""
    return np.array([np.nan if v is None else v for v in table.column(name).to_pylist()],
                    dtype=float)


def ok_mask(table: Any) -> np.ndarray:
    """The finished runs (``status`` ``ok``)."""
    return np.array([s == "ok" for s in table.column("status").to_pylist()], dtype=bool)


def ok_column(table: Any, name: str) -> np.ndarray:
    """A numeric column over the finished runs (``peak_torque_max_Nm``: the largest joint).

    Empty if the table has no such column (no run finished: no metric columns).
    """
    if name == "peak_torque_max_Nm" and "peak_torque_Nm" in table.column_names:
        vals = np.asarray([max(v) if v else np.nan
                           for v in table.column("peak_torque_Nm").to_pylist()], dtype=float)
    elif name != "peak_torque_max_Nm" and name in table.column_names:
        vals = float_column(table, name)
    else:
        return np.array([])
    return vals[ok_mask(table)]


def summary_rows(table: Any) -> list[list[Any]]:
    """The rows of ``summary.csv``."""
    rows: list[list[Any]] = []
    for name in METRICS:
        x = ok_column(table, name)
        if x.size == 0:
            rows.append([name, 0, *([float("nan")] * (3 + len(QUANTILES)))])
            continue
        rows.append([name, int(x.size), float(x.mean()), float(x.min()),
                     *(float(np.quantile(x, q)) for q in QUANTILES), float(x.max())])
    return rows


def summary_header() -> list[str]:
    """The header of ``summary.csv``."""
    return ["metric", "count", "mean", "min", *(f"q{round(100 * q):02d}" for q in QUANTILES),
            "max"]


def _varies(table: Any, name: str) -> bool:
    return name in table.column_names and len(set(table.column(name).to_pylist()) - {None}) > 1


def _figure_mass(table: Any, path: Path) -> None:
    import matplotlib.pyplot as plt

    x = ok_column(table, "mass_scale")
    y = ok_column(table, "max_position_error_rad")
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.scatter(x - 1.0, y, s=4, alpha=0.5)
    ax.set_yscale("log")
    ax.set_xlabel("mass-scale error F − 1 [-]")
    ax.set_ylabel("max |e| [rad]")
    ax.set_title("largest position error against the plant's mass error")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)


def robustness_grid(table: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Horizons T (nT,), rates (nR,), the median max error (nR, nT) and the failed share."""
    T, R = float_column(table, "horizon_s"), float_column(table, "rate_hz")
    err = float_column(table, "max_position_error_rad")
    ok = ok_mask(table)
    Ts, Rs = np.unique(T), np.unique(R)
    med = np.full((len(Rs), len(Ts)), np.nan)
    bad = np.zeros((len(Rs), len(Ts)))
    for i, r in enumerate(Rs):
        for j, t in enumerate(Ts):
            cell = (T == t) & (R == r)
            bad[i, j] = 1.0 - ok[cell].mean()
            if ok[cell].any():
                med[i, j] = np.median(err[cell & ok])
    return Ts, Rs, med, bad


def _figure_map(table: Any, path: Path) -> None:
    import matplotlib.pyplot as plt

    Ts, Rs, med, bad = robustness_grid(table)
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    shown = np.where(bad > 0, np.nan, med)
    mesh = ax.pcolormesh(Ts, Rs, np.log10(shown), shading="nearest", cmap="viridis")
    fig.colorbar(mesh, ax=ax, label="log10 median max |e| [rad]")
    ii, jj = np.nonzero(bad > 0)
    ax.scatter(Ts[jj], Rs[ii], marker="x", color="r", label="runs failed (diverged)")
    tt = np.linspace(Ts.min(), Ts.max(), 200)
    ax.plot(tt, 1.0 / (STABILITY_H_OVER_T * tt), "k--", label="h/T = 1/2 (DISCR3 bound)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    from matplotlib.ticker import NullFormatter

    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_ylim(Rs.min() / 1.2, Rs.max() * 1.2)
    ax.set_xlabel("horizon T [s]")
    ax.set_ylabel("controller rate [Hz]")
    ax.set_title("robustness map: median largest error over T and the rate")
    ax.legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)


def write_outputs(table: Any, out: Path, *, figures: bool = True) -> list[str]:
    """Write the table, the summary and the figures; return the files, relative to ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_bytes(out / RUNS_FILE, table_bytes(table))
    write_csv(out / SUMMARY_FILE, summary_header(), summary_rows(table))
    files = [RUNS_FILE, SUMMARY_FILE]
    if not figures:
        return files
    ok_any = "ok" in table.column("status").to_pylist()
    if ok_any and _varies(table, "mass_scale"):
        (out / "figures").mkdir(exist_ok=True)
        _figure_mass(table, out / "figures" / "error_vs_mass_scale.png")
        files.append("figures/error_vs_mass_scale.png")
    if ok_any and _varies(table, "horizon_s") and _varies(table, "rate_hz"):
        (out / "figures").mkdir(exist_ok=True)
        _figure_map(table, out / "figures" / "robustness_map.png")
        files.append("figures/robustness_map.png")
    return files
