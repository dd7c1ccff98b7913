"""Robustness of the minimum-energy law with computed torque: Monte Carlo and the (T, h) map.

Two sweeps on the Dask engine (:mod:`studies.sweep.run`):

- **Monte Carlo**: 10,000 runs of the helix at the seed's T = 0.05 s and 1 kHz, each with a
  plant whose link masses and inertias are F × nominal, F ~ U[0.8, 1.2] (the controller keeps
  the nominal model), and joint-sensor noise of standard deviation σ ~ U[0, 1e-4] rad. The
  quantiles of the errors, and the share of runs whose nozzle stays within the painting
  tolerance (:data:`models.tolerances.PAINT_POSITION_TOL_MM`).
- **The (T, rate) map**: the nominal plant on a grid of horizons T and controller rates,
  against the sampled loop's stability bound h/T < 1/2 (DISCR3, :mod:`ocp.control.discretize`):
  a cell's error has decayed when its largest error in the run's last 10 % is below
  :data:`models.tolerances.DECAYED_ERROR_RATIO` × its largest error.

``quick`` runs 400 Monte Carlo samples instead of 10,000. The key numbers are quick-invariant:
they come from the map (the same in both modes) and from the first 400 samples (the same
runs in both modes: a run's draws depend on the seed and its index only).
"""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from spraybench.models.tolerances import DECAYED_ERROR_RATIO, PAINT_POSITION_TOL_MM
from spraybench.studies import progress as progress_mod
from spraybench.studies.base import Figure, StudyResult, Table
from spraybench.studies.io import atomic_write_bytes
from spraybench.studies.sweep.engine import Connection, cluster
from spraybench.studies.sweep.outputs import (
    QUANTILES,
    STABILITY_H_OVER_T,
    float_column,
    ok_column,
    robustness_grid,
)
from spraybench.studies.sweep.run import SweepOutcome, run_sweep
from spraybench.studies.sweep.spec import SweepSpec, parse_spec

MC_SAMPLES, MC_QUICK = 10_000, 400
#: The Monte Carlo samples behind the key numbers (computed in quick and full mode).
KEYED_SAMPLES = 400
MC_SEED, MAP_SEED = 2026, 1
HORIZONS_S = [0.003, 0.005, 0.007, 0.011, 0.017, 0.03, 0.05]
RATES_HZ = [100.0, 200.0, 500.0, 1000.0]
#: The map's run length [s]: a whole number of periods of every rate, within the helix's
#: 2.731 s (past its end the reference holds its last sample while the robot still moves).
MAP_DURATION_S = 2.7
#: The Monte Carlo's metrics: column, label.
MC_METRICS = (("max_position_error_rad", "max |e| [rad]"),
              ("final_position_error_rad", "final |e| [rad]"),
              ("max_speed_error_rad_s", "max |ė| [rad/s]"),
              ("max_nozzle_error_mm", "max nozzle error [mm]"),
              ("final_nozzle_error_mm", "final nozzle error [mm]"),
              ("peak_torque_max_Nm", "peak |τ| [N m]"),
              ("energy_J", "energy [J]"))


def mc_spec(samples: int) -> SweepSpec:
    """The Monte Carlo sweep."""
    return parse_spec({"base": "helix", "samples": samples, "seed": MC_SEED,
                       "params": {"mass_scale": {"uniform": [0.8, 1.2]},
                                  "noise_std_rad": {"uniform": [0.0, 1e-4]}}},
                      source="robustness Monte Carlo")


def map_spec() -> SweepSpec:
    """The (T, rate) sweep of the nominal plant."""
    return parse_spec({"base": "helix", "samples": 1, "seed": MAP_SEED,
                       "params": {"horizon_s": {"grid": HORIZONS_S},
                                  "rate_hz": {"grid": RATES_HZ},
                                  "duration_s": {"values": [MAP_DURATION_S]}}},
                      source="robustness map")


def _sweep(spec: SweepSpec, out_dir: Path, conn: Connection) -> SweepOutcome:
    """Run a sweep in a temporary folder; copy its figures into the report as robustness_*."""
    with tempfile.TemporaryDirectory(prefix="spraybench-robustness-") as tmp:
        res = run_sweep(spec, Path(tmp), progress=not progress_mod.QUIET, connection=conn)
        for f in res.files:
            if f.startswith("figures/"):
                atomic_write_bytes(out_dir / "figures" / f"robustness_{Path(f).name}",
                                   (Path(tmp) / f).read_bytes())
        return res


def _quantile_table(table: Any, n: int) -> tuple[Table, dict[str, float]]:
    rows, keys = [], {}
    first = table.filter(np.asarray(table.column("sample").to_pylist()) < KEYED_SAMPLES)
    for col, label in MC_METRICS:
        x = ok_column(table, col)
        rows.append([label, *(float(np.quantile(x, q)) for q in QUANTILES), float(x.max())])
        y = ok_column(first, col)
        keys[f"mc{KEYED_SAMPLES}_{col}_q50"] = float(np.quantile(y, 0.5))
        keys[f"mc{KEYED_SAMPLES}_{col}_q95"] = float(np.quantile(y, 0.95))
    tol = PAINT_POSITION_TOL_MM
    within = float(np.mean(ok_column(table, "final_nozzle_error_mm") <= tol))
    within_max = float(np.mean(ok_column(table, "max_nozzle_error_mm") <= tol))
    keys[f"mc{KEYED_SAMPLES}_share_final_nozzle_within_tol"] = float(
        np.mean(ok_column(first, "final_nozzle_error_mm") <= tol))
    note = (f"{n} runs of the helix from rest at T = 0.05 s, 1 kHz; plant mass scale F ~ "
            "U[0.8, 1.2] on every link mass and inertia (the controller keeps the nominal "
            "model), joint-sensor noise σ ~ U[0, 1e-4] rad, one seeded draw per run. "
            f"Within the painting tolerance ({tol:g} mm, the seed's ±0.125 in): "
            f"{100 * within:.2f} % of the runs in their last 10 % (final nozzle error), "
            f"{100 * within_max:.2f} % over the whole run (the start from rest included).")
    table_out = Table(name="monte_carlo", title="Monte Carlo: mass mismatch and sensor noise",
                      columns=["metric", *(f"q{round(100 * q):02d}" for q in QUANTILES),
                               "max"], rows=rows, note=note, digits=4)
    return table_out, keys


def _map_table(table: Any) -> tuple[Table, dict[str, float]]:
    Ts, Rs, _, _ = robustness_grid(table)
    status = table.column("status").to_pylist()
    T, R = float_column(table, "horizon_s"), float_column(table, "rate_hz")
    e_max = float_column(table, "max_position_error_rad")
    e_fin = float_column(table, "final_position_error_rad")
    rows: list[list[Any]] = []
    decayed: list[float] = []
    grew: list[float] = []
    for k in np.lexsort((T, R)):
        sigma = 1.0 / (R[k] * T[k])
        ok = status[k] == "ok" and e_fin[k] < DECAYED_ERROR_RATIO * e_max[k]
        (decayed if ok else grew).append(sigma)
        rows.append([R[k], T[k], sigma, "yes" if sigma < STABILITY_H_OVER_T else "no",
                     status[k], e_max[k], e_fin[k], "yes" if ok else "no"])
    keys = {"map_largest_decaying_h_over_T": max(decayed),
            "map_smallest_growing_h_over_T": min(grew),
            "map_cells_agreeing_with_bound": float(sum(
                (r[2] < STABILITY_H_OVER_T) == (r[7] == "yes") for r in rows)),
            "map_cells": float(len(rows))}
    note = (f"The nominal plant on {len(Ts)} horizons × {len(Rs)} rates (helix from rest). "
            "Decayed: ok and the final error below "
            f"{DECAYED_ERROR_RATIO:g} × the largest. {int(keys['map_cells_agreeing_with_bound'])}"
            f" of {len(rows)} cells agree with the DISCR3 bound h/T < {STABILITY_H_OVER_T:g}: "
            f"the largest h/T that decays is {keys['map_largest_decaying_h_over_T']:.3g}, the "
            f"smallest that does not {keys['map_smallest_growing_h_over_T']:.3g}.")
    return Table(name="map", title="Horizon T and rate against the stability bound",
                 columns=["rate [Hz]", "T [s]", "h/T", "h/T < 1/2", "status", "max |e| [rad]",
                          "final |e| [rad]", "decayed"], rows=rows, note=note, digits=4), keys


def run(out_dir: Path, *, quick: bool = False) -> StudyResult:
    """Run both sweeps and build the study.

    Args:
        out_dir: the report folder (figures go under ``figures/``).
        quick: 400 Monte Carlo samples instead of 10,000 (the key numbers do not change).
    """
    (out_dir / "figures").mkdir(parents=True, exist_ok=True)
    n = MC_QUICK if quick else MC_SAMPLES
    with cluster() as conn:
        mc = _sweep(mc_spec(n), out_dir, conn)
        grid = _sweep(map_spec(), out_dir, conn)
    mc_table, keys = _quantile_table(mc.table, n)
    map_table, map_keys = _map_table(grid.table)
    intro = ("The minimum-energy law with computed torque under model mismatch and sensor "
             "noise, and over the horizon T and the sample rate, each run a closed-loop "
             "simulation of the full nonlinear robot (the `spraybench sweep` engine: batches "
             f"of runs in one compiled call, on Dask). {mc.failed} Monte Carlo runs failed; "
             f"{grid.failed} map runs diverged.")
    figures = [Figure("robustness_error_vs_mass_scale.png",
                      "Largest joint error of every Monte Carlo run against the plant's mass "
                      "error F − 1 (no seed figure)."),
               Figure("robustness_robustness_map.png",
                      "Largest joint error over T and the rate, failed (diverged) cells "
                      "crossed, with the DISCR3 bound h/T = 1/2 (no seed figure).")]
    return StudyResult(name="robustness", title="Robustness: mass mismatch, sensor noise, "
                       "horizon and rate", intro=intro, tables=[mc_table, map_table],
                       figures=figures, key_numbers={**keys, **map_keys})
