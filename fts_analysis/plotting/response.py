"""Step-response figures: simulated vs desired per task axis, as in the paper's Figs. 6-8."""

from __future__ import annotations

import numpy as np

from fts_analysis.case.sections import UNITS
from fts_analysis.plotting.style import columns_for, grid_figure, scaled, styled
from fts_analysis.simulation.continuous import SimulationResult

WRENCH_NAMES = {1: ("F_b",), 3: ("f_x", "f_y", "m_z"),
                6: ("f_x", "f_y", "f_z", "m_x", "m_y", "m_z")}


def rest_reading(result: SimulationResult) -> np.ndarray:
    """F_b before the load: the pre-step equilibrium the run starts from (its first sample
    where the result does not carry it; that sample is already loaded when the step is at 0)."""
    if result.rest_base_wrench is not None:
        return result.rest_base_wrench
    return result.base_wrench[0]


def _panel(ax, curves, name: str, unit: str, title: str) -> None:
    """Curves (t, values, style, label, colour) on one axis, scaled to a readable unit."""
    factor, shown = scaled(np.concatenate([c[1] for c in curves]), unit)
    for t, values, style, label, colour in curves:
        ax.plot(t, values * factor, linestyle=style, label=label, color=colour)
    ax.set_ylabel(f"{name} [{shown}]")
    ax.set_title(title)


def _wrench_panels(axes_row, result: SimulationResult, rest: np.ndarray) -> None:
    size = result.base_wrench.shape[1]
    names = WRENCH_NAMES.get(size, tuple(f"F_b[{j}]" for j in range(size)))
    groups = [[j for j in range(size) if not names[j].startswith("m_")],
              [j for j in range(size) if names[j].startswith("m_")]]
    used = 0
    rest = np.where(np.abs(rest) < 1e-9 * max(float(np.abs(rest).max()), 1.0), 0.0, rest)
    for group, unit in zip(groups, ("N", "N m")):
        if not group:
            continue
        ax = axes_row[used]
        used += 1
        ax.axhline(0.0, color="0.4", linewidth=0.8, linestyle=":",
                   label="rest: pre-step equilibrium")
        for j in group:
            ax.plot(result.t, result.base_wrench[:, j] - rest[j],
                    label=f"{names[j]} (rest {rest[j]:.4g} {unit})")
        what = "force" if unit == "N" else "moment"
        ax.set_title(f"base sensor {what}: change from rest")
        ax.set_ylabel(f"ΔF_b [{unit}]")
        ax.set_xlabel("time [s]")
        ax.legend(loc="best")
    for ax in axes_row[used:]:
        ax.set_visible(False)


@styled
def response_figure(result: SimulationResult, title: str = "", rest: np.ndarray | None = None):
    """Per axis the offset from x_0 of the pose (solid), the set-point x_d (dashed) and the
    desired impedance (19) (dotted); below, the error x - x_des per axis; last, the base sensor
    reading F_b as its change from the rest reading ``rest`` (default: the pre-step equilibrium).

    Returns
    -------
    matplotlib.figure.Figure
    """
    count = len(result.axes)
    cols = columns_for(count)
    blocks = -(-count // cols)
    panel = (2.55, 1.8) if cols == 3 else (5.5, 1.8)
    fig, grid = grid_figure(2 * blocks + 1, cols, panel, top=0.75)
    for i, axis in enumerate(result.axes):
        row, col = divmod(i, cols)
        unit = UNITS.get(axis, "m")
        offset = result.pose[:, i] - result.x0[i]
        desired = result.desired_pose[:, i] - result.x0[i]
        t = result.t
        _panel(grid[row, col],
               [(t, offset, "-", "simulated", "C0"),
                (t, result.setpoint[:, i] - result.x0[i], "--", "set-point x_d", "C1"),
                (t, desired, ":", "desired (19)", "black")],
               f"{axis} - {axis}0", unit, f"{axis}: response")
        _panel(grid[blocks + row, col], [(t, offset - desired, "-", "error", "C3")],
               f"{axis} - {axis}_des", unit, f"{axis}: error against (19)")
        if i == 0:
            grid[row, col].legend(loc="best")
    for j in range(count, blocks * cols):
        row, col = divmod(j, cols)
        grid[row, col].set_visible(False)
        grid[blocks + row, col].set_visible(False)
    _wrench_panels(grid[-1], result, rest_reading(result) if rest is None else rest)
    fig.suptitle(title or "step response (nonlinear simulation)", parse_math=False)
    if not result.success:
        fig.text(0.5, 0.01, result.message, ha="center", color="red")
    return fig


@styled
def overlay_figure(runs: dict, title: str = ""):
    """Several runs of the same task on one axis each: pose offsets (top row) and their errors
    against the desired impedance (19) (bottom row); ``runs`` maps a label to a result.

    Returns
    -------
    matplotlib.figure.Figure
    """
    first = next(iter(runs.values()))
    count = len(first.axes)
    cols = columns_for(count)
    blocks = -(-count // cols)
    fig, grid = grid_figure(2 * blocks, cols, (2.55, 1.8) if cols == 3 else (5.5, 1.8),
                            top=0.75 if title else 0.35)
    styles = ("-", "--", "-.", (0, (5, 1, 1, 1)))
    for i, axis in enumerate(first.axes):
        row, col = divmod(i, cols)
        unit = UNITS.get(axis, "m")
        desired = first.desired_pose[:, i] - first.x0[i]
        curves = [(r.t, r.pose[:, i] - r.x0[i], styles[k % 4], label, f"C{k}")
                  for k, (label, r) in enumerate(runs.items())]
        _panel(grid[row, col], curves + [(first.t, desired, ":", "desired (19)", "black")],
               f"{axis} - {axis}0", unit, f"{axis}: response")
        errors = [(r.t, r.pose[:, i] - r.desired_pose[:, i], styles[k % 4], label, f"C{k}")
                  for k, (label, r) in enumerate(runs.items())]
        _panel(grid[blocks + row, col], errors, f"{axis} - {axis}_des", unit,
               f"{axis}: error against (19)")
        grid[blocks + row, col].set_xlabel("time [s]")
        if i == 0:
            grid[row, col].legend(loc="best")
    if title:
        fig.suptitle(title, parse_math=False)
    return fig
