"""Pole map of a linearized loop, with the desired impedance's poles for reference."""

from __future__ import annotations

import numpy as np


def pole_map_figure(eigenvalues: np.ndarray, desired: np.ndarray, title: str = ""):
    """Closed-loop eigenvalues (x) and desired impedance poles (o) in the complex plane.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.0, 4.0), layout="constrained")
    ax = fig.subplots()
    ax.axvline(0.0, color="grey", linewidth=0.8)
    ax.axhline(0.0, color="grey", linewidth=0.8)
    ax.plot(eigenvalues.real, eigenvalues.imag, "x", markersize=8, label="closed loop")
    ax.plot(desired.real, desired.imag, "o", fillstyle="none", markersize=8,
            label="desired impedance (19)")
    if eigenvalues.size and np.abs(eigenvalues.real).max() > 50 * np.abs(desired.real).max():
        ax.set_xscale("symlog", linthresh=max(1.0, np.abs(desired.real).max()))
    ax.set_xlabel("real part [1/s]")
    ax.set_ylabel("imaginary part [rad/s]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    ax.set_title(title or "pole map")
    return fig
