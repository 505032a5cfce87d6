"""Pole map of a linearized loop, with the desired impedance's poles for reference."""

from __future__ import annotations

import numpy as np

from fts_analysis.plotting.style import grid_figure, plain_log_labels, styled


@styled
def pole_map_figure(eigenvalues: np.ndarray, desired: np.ndarray, title: str = "",
                    label: str = "closed loop"):
    """Closed-loop eigenvalues (x, named ``label``) and desired impedance poles (o) in the
    complex plane; where the poles span more than 50 times the desired ones, both axes are
    symmetric-log (linear within the desired poles' range), so no pole is squeezed aside.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = grid_figure(1, 1, (5.5, 3.2), left=0.95, top=0.4)
    ax = axes[0, 0]
    ax.axvline(0.0, color="grey", linewidth=0.8)
    ax.axhline(0.0, color="grey", linewidth=0.8)
    ax.plot(eigenvalues.real, eigenvalues.imag, "x", markersize=8, label=label)
    ax.plot(desired.real, desired.imag, "o", fillstyle="none", markersize=8,
            label="desired impedance (19)")
    if eigenvalues.size and np.abs(eigenvalues.real).max() > 50 * np.abs(desired.real).max():
        ax.set_xscale("symlog", linthresh=max(1.0, np.abs(desired.real).max()))
        plain_log_labels(ax.xaxis)
        ax.set_xlabel("real part [1/s] (symmetric-log)")
    else:
        ax.set_xlabel("real part [1/s]")
    if eigenvalues.size and np.abs(eigenvalues.imag).max() > 50 * max(
            np.abs(desired.imag).max(), 1e-12):
        ax.set_yscale("symlog", linthresh=max(1.0, np.abs(desired.imag).max()))
        plain_log_labels(ax.yaxis)
        ax.set_ylabel("imaginary part [rad/s] (symmetric-log)")
    else:
        ax.set_ylabel("imaginary part [rad/s]")
    ax.legend(loc="best")
    ax.set_title(title or "pole map", parse_math=False)
    return fig
