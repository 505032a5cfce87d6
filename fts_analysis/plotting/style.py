"""One look for every report figure: fixed layouts (no constrained-layout solve), legible fonts.

Figures stay at most FIGURE_WIDTH inches wide, so that a report page 1152 px wide shows them at
their own size: 9 pt tick labels are then 12 px on screen (the report's test asks for >= 9 px).
"""

from __future__ import annotations

import functools
import math

import numpy as np

from fts_analysis.formulas import SUPERSCRIPTS

FIGURE_WIDTH = 10.0  # [in]
STYLE = {"font.size": 10.0, "axes.titlesize": 10.0, "axes.labelsize": 10.0,
         "xtick.labelsize": 9.0, "ytick.labelsize": 9.0, "legend.fontsize": 8.5,
         "figure.titlesize": 11.0, "svg.hashsalt": "fts-analyze", "svg.fonttype": "none",
         "axes.grid": True, "grid.alpha": 0.3, "axes.formatter.useoffset": False,
         "axes.formatter.limits": (-3, 4),
         "axes.titley": 1.0,  # a fixed title position: the automatic one costs a layout pass
         "xtick.minor.visible": False, "ytick.minor.visible": False}
PREFIXES = ((1.0, ""), (1e-3, "m"), (1e-6, "µ"), (1e-9, "n"))


def styled(function):
    """Run a figure function with the report style (it applies when artists are created)."""
    @functools.wraps(function)
    def wrapper(*args, **kwargs):
        import matplotlib  # matplotlib (0.3-0.5 s): loaded on the first figure

        with matplotlib.rc_context(STYLE):
            return function(*args, **kwargs)
    return wrapper


def grid_figure(rows: int, cols: int, panel: tuple[float, float], left: float = 0.85,
                right: float = 0.2, top: float = 0.55, bottom: float = 0.55,
                wgap: float = 0.8, hgap: float = 0.55, sharex: bool = True):
    """A Figure with a rows x cols grid of panels of ``panel`` (width, height) inches, laid out
    with fixed margins [in] (the constrained layout costs about half of a save)."""
    from matplotlib.figure import Figure  # matplotlib: loaded on the first figure

    width = left + right + cols * panel[0] + (cols - 1) * wgap
    height = top + bottom + rows * panel[1] + (rows - 1) * hgap
    fig = Figure(figsize=(width, height))
    axes = fig.subplots(rows, cols, sharex=sharex, squeeze=False)
    fig.subplots_adjust(left=left / width, right=1 - right / width, bottom=bottom / height,
                        top=1 - top / height, wspace=wgap / panel[0], hspace=hgap / panel[1])
    return fig, axes


def columns_for(count: int) -> int:
    """Panels per row: 3 for 3 or 6 axes (2 x 3), at most 3."""
    return min(count, 3)


def scaled(values: np.ndarray, unit: str) -> tuple[float, str]:
    """A factor and prefixed unit that bring ``values`` to a readable size (m -> mm, µm)."""
    peak = float(np.nanmax(np.abs(values))) if np.size(values) else 0.0
    if not np.isfinite(peak) or peak == 0.0 or unit not in ("m", "rad", "N", "N m"):
        return 1.0, unit
    for factor, prefix in PREFIXES:
        if peak >= 0.5 * factor or factor == PREFIXES[-1][0]:
            return 1.0 / factor, prefix + unit
    return 1.0, unit


def power_of_ten(value: float, pos=None) -> str:
    """A log-axis tick label as plain text: 10⁻¹, −10², 0, 2×10³.

    Matplotlib's default writes these as mathtext, which every save parses again (7-10 ms
    per label, about half a second of the paper report); the text says the same.
    """
    if value == 0:
        return "0"
    sign = "−" if value < 0 else ""
    power = math.log10(abs(value))
    exponent = round(power)
    if abs(power - exponent) < 1e-9:
        return f"{sign}10{str(exponent).translate(SUPERSCRIPTS)}"
    exponent = math.floor(power)
    mantissa = abs(value) / 10.0 ** exponent
    return f"{sign}{mantissa:.3g}×10{str(exponent).translate(SUPERSCRIPTS)}"


def plain_log_labels(axis) -> None:
    """Label a log or symlog ``axis`` (ax.xaxis, ax.yaxis) with ``power_of_ten``."""
    from matplotlib.ticker import FuncFormatter  # matplotlib: loaded on the first figure

    axis.set_major_formatter(FuncFormatter(power_of_ten))
