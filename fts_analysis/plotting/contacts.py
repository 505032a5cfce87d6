"""The contact map: the arm at q0, each body point coloured by its verdict."""

from __future__ import annotations

import numpy as np

from fts_analysis.plotting.style import grid_figure, styled

COLOURS = {"passive": "#1a9850", "soft-only": "#fdae61", "not-passive": "#d73027"}
LABELS = {"passive": "passive, coupled-stable against stiff springs",
          "soft-only": "stable only for soft environments (finite margin)",
          "not-passive": "not passive"}


@styled
def contact_map_figure(result, title: str = ""):
    """The arm's joints and tip at q0 (grey line) and the map's points by verdict.

    Planar cases: the x-y plane; spatial ones: the x-z and x-y projections. The worst point
    is ringed. Returns a matplotlib Figure.
    """
    arm = np.asarray(result.arm)
    views = [(0, 1)] if arm.shape[1] == 2 else [(0, 2), (0, 1)]
    fig, axes = grid_figure(1, len(views), (4.6, 3.8), left=0.85, top=0.55)
    points = result.points
    positions = np.array([p.position for p in points])
    names = "xyz"
    for ax, (i, j) in zip(axes[0], views):
        ax.plot(arm[:, i], arm[:, j], "-o", color="grey", linewidth=3, markersize=4, zorder=1)
        for verdict, colour in COLOURS.items():
            chosen = [k for k, p in enumerate(points) if p.verdict == verdict]
            if chosen:
                ax.scatter(positions[chosen, i], positions[chosen, j], s=46, color=colour,
                           edgecolor="black", linewidth=0.5, zorder=3, label=LABELS[verdict])
        worst = positions[result.worst]
        ax.scatter([worst[i]], [worst[j]], s=190, facecolor="none", edgecolor="black",
                   linewidth=1.4, zorder=4, label="worst point")
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel(f"{names[i]} [m]")
        ax.set_ylabel(f"{names[j]} [m]")
    axes[0, 0].legend(loc="best", fontsize=8)
    fig.suptitle(title or f"contact map: worst at {result.worst_point.label}", parse_math=False)
    return fig
