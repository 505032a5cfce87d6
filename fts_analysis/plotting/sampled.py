"""Figures of a sampled loop: the z-plane pole map and the discrete step response."""

from __future__ import annotations

import numpy as np

from fts_analysis.case.sections import UNITS
from fts_analysis.plotting.style import grid_figure, styled


@styled
def z_plane_figure(eigenvalues: np.ndarray, desired: np.ndarray, period: float,
                   title: str = ""):
    """Discrete eigenvalues z (x) with the unit circle, and the desired impedance's poles
    mapped to exp(s T) (o); an inset-free zoom is not needed: |z| is printed in the table.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = grid_figure(1, 1, (4.2, 4.2), left=0.95, top=0.4)
    ax = axes[0, 0]
    angle = np.linspace(0.0, 2.0 * np.pi, 361)
    ax.plot(np.cos(angle), np.sin(angle), "-", color="grey", linewidth=0.8,
            label="unit circle |z| = 1")
    ax.axhline(0.0, color="grey", linewidth=0.5)
    ax.axvline(0.0, color="grey", linewidth=0.5)
    mapped = np.exp(np.asarray(desired) * period)
    ax.plot(eigenvalues.real, eigenvalues.imag, "x", markersize=8, label="sampled loop z")
    ax.plot(mapped.real, mapped.imag, "o", fillstyle="none", markersize=8,
            label="desired (19), exp(s T)")
    ax.set_aspect("equal")
    ax.set_xlabel("Re z")
    ax.set_ylabel("Im z")
    ax.legend(loc="lower left")
    ax.set_title(title or f"z-plane, T = {period:g} s")
    return fig


@styled
def discrete_step_figure(response, axes_names: tuple, title: str = ""):
    """Per axis: the discrete model's samples (steps) against the desired impedance (19).

    ``response`` is a StepResponse (t (N,), achieved and desired (N, m) offsets [m, rad]).

    Returns
    -------
    matplotlib.figure.Figure
    """
    count = len(axes_names)
    every = max(1, response.t.size // 1500)  # a readable, small SVG: at most ~1500 steps
    t, achieved, desired = (response.t[::every], response.achieved[::every],
                            response.desired[::every])
    fig, grid = grid_figure(count, 1, (6.0, 1.6), hgap=0.5, sharex=True)
    for i, axis in enumerate(axes_names):
        ax = grid[i, 0]
        ax.step(t, achieved[:, i], where="post", label=f"{axis} sampled loop")
        ax.plot(t, desired[:, i], ":", color="black",
                label=f"{axis} desired (19)")
        ax.set_ylabel(f"{axis} - {axis}0 [{UNITS.get(axis, 'm')}]")
        if i == 0:
            ax.legend(loc="best")
    grid[-1, 0].set_xlabel("time [s]")
    fig.suptitle(title or f"step response of the discrete model ({response.label})")
    return fig
