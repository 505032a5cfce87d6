"""Bode plot of the achieved admittance x/F_ext next to the desired impedance's."""

from __future__ import annotations

import numpy as np

from fts_analysis.analysis.result import FrequencyResponse


def bode_figure(response: FrequencyResponse, title: str = ""):
    """Magnitude and phase per axis, achieved (solid) vs desired (dotted).

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    axes_count = len(response.axes)
    fig = Figure(figsize=(6.0 * axes_count, 6.0), layout="constrained")
    grid = fig.subplots(2, axes_count, sharex=True, squeeze=False)
    for i, axis in enumerate(response.axes):
        mag, phase = grid[0, i], grid[1, i]
        for data, style, label in ((response.achieved[:, i], "-", "achieved"),
                                   (response.desired[:, i], ":", "desired (19)")):
            mag.semilogx(response.omega, 20 * np.log10(np.abs(data)), style, label=label)
            phase.semilogx(response.omega, np.degrees(np.unwrap(np.angle(data))), style,
                           label=label)
        mag.set_title(f"{axis} / F_ext")
        mag.set_ylabel("magnitude [dB]")
        phase.set_ylabel("phase [deg]")
        phase.set_xlabel("frequency [rad/s]")
        mag.grid(True, which="both", alpha=0.3)
        phase.grid(True, which="both", alpha=0.3)
        mag.legend()
    if title:
        fig.suptitle(title)
    return fig
