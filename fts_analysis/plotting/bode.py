"""Bode plot of the achieved admittance x/F_ext next to the desired impedance's."""

from __future__ import annotations

import numpy as np

from fts_analysis.analysis.result import FrequencyResponse, decibels
from fts_analysis.case.sections import UNITS
from fts_analysis.plotting.style import columns_for, grid_figure, plain_log_labels, styled

FORCES = {1: ("F_ext",), 3: ("F_x", "F_y", "M_z"), 6: ("F_x", "F_y", "F_z", "M_x", "M_y", "M_z")}


def input_names(count: int) -> tuple[str, ...]:
    """The external wrench component that drives each task axis (F_ext, or F_x ... M_z)."""
    return FORCES.get(count, tuple(f"F_{j + 1}" for j in range(count)))


def admittance_unit(axis: str, force: str) -> str:
    """The unit of axis / force: m/N, rad/(N m), ..."""
    return f"{UNITS.get(axis, 'm')}/" + ("(N m)" if force.startswith("M_") else "N")


@styled
def bode_figure(response: FrequencyResponse, title: str = "", overlays: dict | None = None,
                label: str = "achieved"):
    """Magnitude and phase of each diagonal entry axis_i / F_i, achieved (solid) vs desired
    (dotted); six axes as a 2 x 3 grid of magnitudes above a 2 x 3 grid of phases.

    ``overlays`` maps a label to another FrequencyResponse on the same axes, drawn dashed.
    Where the loop is not stable (``achieved`` None) only the desired curve is drawn, with
    the reason in red. ``label`` names the achieved curve (which loop it is).

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.ticker import NullLocator  # matplotlib: loaded on the first figure

    count = len(response.axes)
    cols = columns_for(count)
    blocks = -(-count // cols)
    panel = (2.55, 1.7) if cols == 3 else (5.0, 2.0)
    fig, grid = grid_figure(2 * blocks, cols, panel, hgap=0.85, wgap=0.75, sharex=False)
    forces = input_names(count)
    curves = [(response.achieved, "-", label)] if response.achieved is not None else []
    curves += [(r.achieved, "--", label) for label, r in (overlays or {}).items()
               if r.achieved is not None]
    curves.append((response.desired, ":", "desired (19)"))
    for i, axis in enumerate(response.axes):
        row, col = divmod(i, cols)
        mag, phase = grid[row, col], grid[blocks + row, col]
        for data, style, label in curves:
            kwargs = {"color": "black"} if style == ":" else {}
            mag.semilogx(response.omega, decibels(data[:, i]), style, label=label,
                         **kwargs)
            phase.semilogx(response.omega, np.degrees(np.unwrap(np.angle(data[:, i]))), style,
                           **kwargs)
        unit = admittance_unit(axis, forces[i])
        mag.set_title(f"{axis} / {forces[i]}: magnitude")
        mag.set_ylabel(f"|{axis}/{forces[i]}| [dB re 1 {unit}]")
        phase.set_title(f"{axis} / {forces[i]}: phase")
        phase.set_ylabel("phase [deg]")
        phase.set_xlabel("frequency [rad/s]")
        mag.set_xlabel("frequency [rad/s]")
        for ax in (mag, phase):
            ax.xaxis.set_minor_locator(NullLocator())  # decades suffice; minor ticks cost
            plain_log_labels(ax.xaxis)
        if i == 0:
            mag.legend(loc="lower left")
    if response.achieved is None:
        fig.text(0.5, 0.01, f"no achieved curve: {response.achieved_reason}", ha="center",
                 color="red")
    if title:
        fig.suptitle(title, parse_math=False)
    return fig
