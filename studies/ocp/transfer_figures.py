"""Figures of the OCP study: the torque-limited transfer, the coincidence, the ∫τᵀτ optimum."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure as MplFigure

from spraybench.ocp.robot.transfer import TRANSFER_RATE_LIMIT, TransferResult
from spraybench.studies.base import Figure
from spraybench.studies.io import save_figure
from spraybench.studies.plots import label_axes


def _figure_limited(lim: TransferResult, path: Path) -> None:
    fig = MplFigure(figsize=(10.0, 4.0))
    ax1, ax2 = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    limits = lim.problem.torque_limits
    for data, style, name in ((lim.law, "--", "law"), (lim.ocp, "-", "OCP")):
        order = np.argsort(data.t)
        for j, color in ((0, "C0"), (1, "C1")):
            ax1.plot(data.t[order], data.tau[order, j], style, color=color,
                     label=f"{name} τ{j + 1}")
    if limits is not None:
        for j, color in ((0, "C0"), (1, "C1")):
            ax1.axhline(limits[j], color=color, lw=0.6, ls=":")
            ax1.axhline(-limits[j], color=color, lw=0.6, ls=":")
    label_axes(ax1, xlabel="t [s]", ylabel="torque [N m]",
               title="Torque-limited transfer, joints 1–2 (limits dotted)", legend_size=7)
    qr = lim.problem.reference_samples
    for data, style in ((lim.law, "--"), (lim.ocp, "-")):
        order = np.argsort(data.t)
        e = qr(data.t[order])[0] - data.q[order]
        for j in range(3):
            ax2.plot(data.t[order], e[:, j], style, color=f"C{j}",
                     label=f"{'law' if style == '--' else 'OCP'} e{j + 1}")
    label_axes(ax2, xlabel="t [s]", ylabel="e = q_d − q [rad]",
               title="Tracking error during the transfer", legend_size=7, ncol=2)
    fig.tight_layout()
    save_figure(fig, path)


def _figure_coincidence(Ns: tuple[int, ...], series: dict[str, list[float]], path: Path) -> None:
    fig = MplFigure(figsize=(6.0, 4.0))
    ax = fig.add_subplot()
    floor = 1e-16
    ax.loglog(Ns, np.maximum(series["zoh_q"], floor), "o-", label="ZOH: max |q_OCP − q_law|")
    ax.loglog(Ns, np.maximum(series["zoh_gap"], floor), "s-", label="ZOH: energy OCP/law − 1")
    ax.loglog(Ns, np.maximum(np.abs(series["foh_q"]), floor), "o--",
              label="FOH: max |q_OCP − q_law|")
    ref = series["zoh_gap"][0] * (np.asarray(Ns, dtype=float) / Ns[0]) ** -2.0
    ax.loglog(Ns, ref, "k:", lw=0.8, label="slope −2")
    label_axes(ax, xlabel="N", title="∫uᵀu without limits: OCP → law", legend_size=8,
               which="both")
    fig.tight_layout()
    save_figure(fig, path)


def _figure_tau(tau: TransferResult, path: Path) -> None:
    fig = MplFigure(figsize=(10.0, 4.0))
    ax1, ax2 = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    for data, style, name in ((tau.law, "--", "law"), (tau.ocp, "-", "∫τᵀτ optimum")):
        order = np.argsort(data.t)
        for j in range(3):
            ax1.plot(data.t[order], data.tau[order, j], style, color=f"C{j}",
                     label=f"{name} τ{j + 1}")
        for j in range(3, 6):
            ax2.plot(data.t[order], data.qd[order, j], style, color=f"C{j}",
                     label=f"{name} q̇{j + 1}")
    label_axes(ax1, xlabel="t [s]", ylabel="torque [N m]",
               title="Joints 1–3: torques of the ∫τᵀτ optimum and the law", legend_size=7,
               ncol=2)
    ax2.axhline(TRANSFER_RATE_LIMIT, color="k", lw=0.6, ls=":")
    ax2.axhline(-TRANSFER_RATE_LIMIT, color="k", lw=0.6, ls=":")
    label_axes(ax2, xlabel="t [s]", ylabel="rate [rad/s]", title="Wrist rates (limit dotted)",
               legend_size=7, ncol=2)
    fig.tight_layout()
    save_figure(fig, path)


def transfer_figures(lim: TransferResult, Ns: tuple[int, ...], series: dict[str, list[float]],
                     tau: TransferResult, fig_dir: Path) -> list[Figure]:
    """Write the study's three figures into ``fig_dir``.

    Args:
        lim: the torque-limited transfer.
        Ns: the interval counts of the coincidence table.
        series: the coincidence series (:func:`studies.ocp.transfer_tables.coincidence_table`).
        tau: the ∫τᵀτ transfer.
        fig_dir: the figure directory.

    Returns:
        The figures, in report order.
    """
    _figure_limited(lim, fig_dir / "ocp_torque_limited.png")
    _figure_coincidence(Ns, series, fig_dir / "ocp_coincidence.png")
    _figure_tau(tau, fig_dir / "ocp_tau.png")
    return [
        Figure("ocp_torque_limited.png", "Torque-limited transfer: the OCP rides the limits "
               "of joints 1–2 where the law exceeds them, and catches up differently."),
        Figure("ocp_coincidence.png", "∫uᵀu without limits: the FOH transcription is the "
               "law to solver precision; the ZOH one converges to it at second order."),
        Figure("ocp_tau.png", "∫τᵀτ optimum against the law: torques of joints 1–3 and the "
               "wrist rates (limit dotted)."),
    ]


__all__ = ["transfer_figures"]
