"""Feasibility maps of a sweep: the verdict and the stability margin, with analytic boundaries."""

from __future__ import annotations

import numpy as np

from fts_analysis.case.schema import unit_of
from fts_analysis.sweep.summary import STABILITY_CHECKS, as_summary  # noqa: F401

VERDICT_LABELS = ("unstable", "stable, a check fails", "all checks pass")
VERDICT_COLOURS = ("#d9534f", "#f0ad4e", "#5cb85c")


def axis_label(kind: str, label: str) -> str:
    """'impedance.inertia [kg]', 'impedance.stiffness[2] [N m/rad]': the swept key with its
    unit (of the component's axis where the key mixes translation and rotation)."""
    key, _, index = label.partition("[")
    try:
        unit = unit_of(kind, key) if "." in key else ""
    except KeyError:
        unit = ""
    choices = unit.split(" | ")
    if len(choices) == 2 and index[:-1].isdigit():  # planar (x, y, phi), spatial (3 + 3)
        component = int(index[:-1])
        unit = choices[component >= (2 if kind == "planar" else 3)]
    return f"{label} [{unit}]" if unit and unit != "-" else label


def design_point(result) -> tuple | None:
    """The case's own values on the swept axes (None where it has none on an axis)."""
    design = tuple(getattr(result, "design", ()) or ())
    if len(design) != len(result.axes) or any(
            v is None or not np.isfinite(v) for v in design):
        return None
    return tuple(float(v) for v in design)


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
    design = design_point(result)
    x, y = second.values, first.values  # rows of the grid run along the first axis
    cmap = ListedColormap(VERDICT_COLOURS)
    verdicts = verdict_ax.pcolormesh(x, y, verdict, cmap=cmap,
                                     norm=BoundaryNorm([-0.5, 0.5, 1.5, 2.5], 3),
                                     shading="nearest")
    bar = fig.colorbar(verdicts, ax=verdict_ax, ticks=[0, 1, 2], pad=0.02)
    bar.ax.set_yticklabels(["unstable", "a check\nfails", "pass"])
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
        ax.set_xlabel(axis_label(result.kind, second.label))
        ax.set_ylabel(axis_label(result.kind, first.label))
        if second.log:
            ax.set_xscale("log")
        if first.log:
            ax.set_yscale("log")
        if design is not None:
            ax.plot([design[1]], [design[0]], "*", color="white", markeredgecolor="black",
                    markersize=14, zorder=5, label="the case's own design")
    handles = [Patch(color=c, label=t) for c, t in zip(VERDICT_COLOURS, VERDICT_LABELS)]
    if design is not None:
        handles += [verdict_ax.get_lines()[-1]]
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
    design = design_point(result)
    if design is not None:
        for ax in (verdict_ax, margin_ax):
            ax.axvline(design[0], color="black", linewidth=1.2, linestyle="-.",
                       label="the case's own design" if ax is margin_ax else None)
        drawn = True
    if drawn:
        margin_ax.legend(loc="best", fontsize="small")
    for ax in (verdict_ax, margin_ax):
        ax.set_xlabel(axis_label(result.kind, axis.label))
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
