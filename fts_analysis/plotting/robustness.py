"""The unloaded drift against the size of the model error: the robust_drift curve of
analysis/robust.py, one panel per task axis."""

from __future__ import annotations

import numpy as np

from fts_analysis.case.sections import UNITS
from fts_analysis.plotting.style import columns_for, grid_figure, scaled, styled


@styled
def drift_figure(curve: dict, axes: tuple, limit: float | None = None):
    """Per axis, the drift at the fractions of the worst point's deviations (markers: the
    nonlinear equilibria), the first-order line through the first fraction past the nominal
    (dashed) and +- ``requirements.max_drift`` (dotted) where the case sets it.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fractions = np.asarray(curve["fractions"], dtype=float)
    known = [i for i, d in enumerate(curve["drift"]) if d is not None]
    drifts = np.array([curve["drift"][i] for i in known], dtype=float)
    cols = columns_for(len(axes))
    rows = -(-len(axes) // cols)
    fig, panels = grid_figure(rows, cols, (2.9, 2.1), top=0.75, bottom=0.95, wgap=0.9)
    slope_at = next((j for j, i in enumerate(known) if fractions[i] > 0), None)
    for k, axis in enumerate(axes):
        ax = panels.flat[k]
        unit = UNITS.get(axis, "m")
        factor, shown = scaled(drifts[:, k], unit)
        ax.plot(fractions[known], factor * drifts[:, k], "o-", label="nonlinear equilibrium")
        if slope_at is not None:
            slope = drifts[slope_at, k] / fractions[known[slope_at]]
            ax.plot([0.0, 1.0], [0.0, factor * slope], "--", color="grey",
                    label="first order")
        peak = float(np.abs(factor * drifts[:, k]).max())
        if limit is not None and factor * limit <= 1.5 * peak:
            for sign in (1.0, -1.0):
                ax.axhline(sign * factor * limit, linestyle=":", color="tab:red",
                           label="max_drift")
        elif limit is not None:  # far outside the drift: said, not drawn (it would flatten it)
            own, own_unit = scaled(np.array([limit]), unit)
            ax.text(0.02, 0.95, f"max_drift ±{own * limit:.4g} {own_unit}: off the scale",
                    transform=ax.transAxes, va="top", fontsize=8)
        ax.set_title(f"{axis} [{shown}]", parse_math=False)
        ax.set_xlabel("share of the worst deviation")
    for ax in list(panels.flat)[len(axes):]:
        ax.set_visible(False)
    handles = {}
    for ax in panels.flat:
        for handle, label in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(label, handle)
    fig.legend(list(handles.values()), list(handles), loc="lower center", ncol=len(handles),
               frameon=False)
    fig.suptitle("unloaded drift against the model error's size", y=0.98)
    return fig
