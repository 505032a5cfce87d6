"""Feasibility maps of a sweep: the verdict and the stability margin, with analytic boundaries."""

from __future__ import annotations

import numpy as np

from fts_analysis.sweep.summary import STABILITY_CHECKS, as_summary  # noqa: F401

VERDICT_LABELS = ("unstable", "stable, a check fails", "all checks pass")
VERDICT_COLOURS = ("#d9534f", "#f0ad4e", "#5cb85c")


def verdict_grid(result) -> np.ndarray:
    """0 unstable (any STABILITY_CHECKS fails), 1 stable with a failing check, 2 every check
    passes; shape of the grid (a SweepResult or a SweepSummary kept with its grids)."""
    return as_summary(result, grids=True).verdict_grid()


def sweep_figure(result, boundaries: dict | None = None, title: str = ""):
    """Two panels: the verdict map and the largest real part of the eigenvalues.

    ``result``: a SweepResult, or the SweepSummary of a sweep streamed with ``grids=True``.
    ``boundaries`` maps a label ("M_d = M") to a field on the grid whose zero level is drawn.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure  # matplotlib: loaded on the first figure

    fig = Figure(figsize=(10.0, 4.2), layout="constrained")
    verdict_ax, margin_ax = fig.subplots(1, 2)
    result = as_summary(result, grids=True)
    verdict = result.verdict_grid()
    sampled = result.sampled  # a sampled-data sweep: |z| - 1 is the margin
    margin = result.margin_grid() - 1.0 if sampled else result.margin_grid()
    label = ("largest |z| - 1 of the sampled loop" if sampled else
             "largest real part of the eigenvalues [1/s]")
    if len(result.axes) == 1:
        _line_panels(result, verdict, margin, boundaries or {}, verdict_ax, margin_ax, label)
    else:
        _map_panels(result, verdict, margin, boundaries or {}, fig, verdict_ax, margin_ax, label)
    fig.suptitle(title or f"feasibility map ({result.kind}, variant {result.variant})",
                 parse_math=False)
    return fig


def _map_panels(result, verdict, margin, boundaries, fig, verdict_ax, margin_ax, label) -> None:
    # matplotlib: loaded on the first figure
    from matplotlib.colors import BoundaryNorm, ListedColormap, SymLogNorm
    from matplotlib.patches import Patch  # matplotlib: loaded on the first figure

    first, second = result.axes
    x, y = second.values, first.values  # rows of the grid run along the first axis
    cmap = ListedColormap(VERDICT_COLOURS)
    verdict_ax.pcolormesh(x, y, verdict, cmap=cmap, norm=BoundaryNorm([-0.5, 0.5, 1.5, 2.5], 3),
                          shading="nearest")
    finite = margin[np.isfinite(margin)]
    limit = float(np.abs(finite).max()) if finite.size else 1.0
    mesh = margin_ax.pcolormesh(x, y, np.ma.masked_invalid(margin), cmap="RdBu_r",
                                norm=SymLogNorm(linthresh=max(limit * 1e-3, 1e-12),
                                                vmin=-limit, vmax=limit),
                                shading="nearest")
    fig.colorbar(mesh, ax=margin_ax, label=label)
    for ax in (verdict_ax, margin_ax):
        if np.nanmin(margin) < 0 < np.nanmax(margin) and x.size > 1 and y.size > 1:
            ax.contour(x, y, np.nan_to_num(margin, nan=limit), levels=[0.0], colors="black",
                       linewidths=1.0)
        for k, (label, values) in enumerate(boundaries.items()):
            if values.min() < 0 < values.max() and x.size > 1 and y.size > 1:
                ax.contour(x, y, values, levels=[0.0], colors="navy",
                           linestyles=("--", ":")[k % 2], linewidths=1.5)
        ax.set_xlabel(second.label)
        ax.set_ylabel(first.label)
        if second.log:
            ax.set_xscale("log")
        if first.log:
            ax.set_yscale("log")
    handles = [Patch(color=c, label=t) for c, t in zip(VERDICT_COLOURS, VERDICT_LABELS)]
    handles += [_boundary_handle(k, label) for k, (label, values) in enumerate(boundaries.items())
                if values.min() < 0 < values.max()]
    verdict_ax.legend(handles=handles, loc="upper left", fontsize="small", framealpha=0.9)
    verdict_ax.set_title("verdict")
    margin_ax.set_title("stability margin (black: 0)")


def _line_panels(result, verdict, margin, boundaries, verdict_ax, margin_ax, label) -> None:
    axis = result.axes[0]
    x = axis.values
    verdict_ax.scatter(x, verdict, c=[VERDICT_COLOURS[v] for v in verdict], s=12)
    verdict_ax.set_yticks([0, 1, 2], VERDICT_LABELS)
    margin_ax.plot(x, margin, color="black", linewidth=1.2)
    margin_ax.axhline(0.0, color="grey", linewidth=0.8)
    margin_ax.set_yscale("symlog", linthresh=max(np.nanmax(np.abs(margin)) * 1e-3, 1e-12)
                         if np.isfinite(margin).any() else 1.0)
    margin_ax.set_ylabel(label)
    drawn = False
    for k, (label, values) in enumerate(boundaries.items()):
        for at in _zero_crossings(x, values):
            drawn = True
            for ax in (verdict_ax, margin_ax):
                ax.axvline(at, color="navy", linestyle=("--", ":")[k % 2], linewidth=1.5,
                           label=f"{label} (paper)" if ax is margin_ax else None)
    if drawn:
        margin_ax.legend(loc="best", fontsize="small")
    for ax in (verdict_ax, margin_ax):
        ax.set_xlabel(axis.label)
        ax.grid(True, alpha=0.3)
        if axis.log:
            ax.set_xscale("log")
    verdict_ax.set_title("verdict")
    margin_ax.set_title("stability margin")


def _zero_crossings(x: np.ndarray, values: np.ndarray) -> list[float]:
    """Linear interpolation of the sign changes of ``values`` along ``x``."""
    out = []
    for i in np.nonzero(np.sign(values[:-1]) * np.sign(values[1:]) < 0)[0]:
        out.append(float(x[i] - values[i] * (x[i + 1] - x[i]) / (values[i + 1] - values[i])))
    return out


def _boundary_handle(k: int, label: str):
    from matplotlib.lines import Line2D  # matplotlib: loaded on the first figure

    return Line2D([], [], color="navy", linestyle=("--", ":")[k % 2], label=f"{label} (paper)")
