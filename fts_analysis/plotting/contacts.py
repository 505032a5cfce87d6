"""The contact map: the arm at q0 with its base, each body point by its verdict and margin."""

from __future__ import annotations

import numpy as np

from fts_analysis.analysis.contacts import cap_text
from fts_analysis.plotting.style import grid_figure, styled

COLOURS = {"passive": "#1a9850", "soft-only": "#fdae61", "not-passive": "#d73027"}
MARKERS = {"passive": "o", "soft-only": "s", "not-passive": "X"}  # the verdict without colour
LABELS = {"passive": "passive, coupled-stable against stiff springs",
          "soft-only": "stable only for soft environments (finite margin)",
          "not-passive": "not passive"}
SIZES = (30.0, 150.0)  # [pt^2] marker area: the softest margin largest, "none" smallest


def marker_sizes(points, cap: float) -> np.ndarray:
    """Marker area per point: larger the softer the spring that destabilizes it (log scale from
    1 N/m to the cap); the smallest where no spring up to the cap does."""
    low, high = SIZES
    sizes = []
    for p in points:
        if p.margin is None:
            sizes.append(low)
            continue
        share = np.clip(np.log10(max(p.margin, 1.0)) / np.log10(cap), 0.0, 1.0)
        sizes.append(high - (high - low) * share)
    return np.array(sizes)


def numbered(plane: np.ndarray, worst: int, spacing: float = 0.06) -> list[int]:
    """The points (k, 2) of one view that carry their number: each at least ``spacing`` of the
    view's span from every numbered one and from the worst (named on its own), so no two
    labels overlap; the first of a cluster keeps its number."""
    span = max(float(np.ptp(plane[:, 0])), float(np.ptp(plane[:, 1])), 1e-9)
    kept, taken = [], [plane[worst]]
    for k, where in enumerate(plane):
        if k != worst and all(np.hypot(*(where - t)) >= spacing * span for t in taken):
            kept.append(k)
            taken.append(where)
    return kept


@styled
def contact_map_figure(result, title: str = ""):
    """The arm's joints and tip at q0 (grey line, the base a black triangle) and the map's
    points numbered 1.. in the order `contacts` lists them, by verdict (colour and marker)
    and margin (marker size: the softer the destabilizing spring, the larger).

    Planar cases: the x-y plane; spatial ones: the x-z and x-y projections, each titled. The
    worst point is ringed and named. Returns a matplotlib Figure.
    """
    arm = np.asarray(result.arm)
    views = [(0, 1)] if arm.shape[1] == 2 else [(0, 2), (0, 1)]
    fig, axes = grid_figure(1, len(views), (4.6, 3.8), left=0.85, top=0.55,
                            bottom=1.45 if len(views) == 1 else 1.2, wgap=0.9)
    points = result.points
    positions = np.array([p.position for p in points])
    sizes = marker_sizes(points, result.cap)
    names = "xyz"
    for ax, (i, j) in zip(axes[0], views):
        ax.plot(arm[:, i], arm[:, j], "-o", color="grey", linewidth=3, markersize=4, zorder=1,
                label="arm at q0")
        ax.plot([0.0], [0.0], "^", color="black", markersize=10, zorder=2,
                label="base (force/torque sensor)")
        for verdict, colour in COLOURS.items():
            chosen = [k for k, p in enumerate(points) if p.verdict == verdict]
            if chosen:
                ax.scatter(positions[chosen, i], positions[chosen, j], s=sizes[chosen],
                           color=colour, marker=MARKERS[verdict], edgecolor="black",
                           linewidth=0.5, zorder=3, label=LABELS[verdict])
        for k in numbered(positions[:, [i, j]], result.worst):
            ax.annotate(str(k + 1), (positions[k, i], positions[k, j]), xytext=(4, 4),
                        textcoords="offset points", fontsize=7.5, color="0.25", zorder=5)
        worst = positions[result.worst]
        ax.scatter([worst[i]], [worst[j]], s=260, facecolor="none", edgecolor="black",
                   linewidth=1.4, zorder=4, label="worst point")
        ax.annotate(f"worst: #{result.worst + 1}", (worst[i], worst[j]), xytext=(6, -18),
                    textcoords="offset points", fontsize=8, fontweight="bold", zorder=6,
                    bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.85, "pad": 1})
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel(f"{names[i]} [m]")
        ax.set_ylabel(f"{names[j]} [m]")
        ax.set_title(f"{names[i]}-{names[j]} plane, base axes", parse_math=False)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(views) + 1, fontsize=7.5,
               frameon=False, bbox_to_anchor=(0.5, 0.06), markerscale=0.8)
    fig.text(0.5, 0.015, "marker size: the softer the spring that destabilizes the point, the "
             f"larger (smallest: none up to {cap_text(result.cap)} N/m)", ha="center",
             va="bottom", fontsize=7.5, color="0.3")
    fig.suptitle(title or f"contact map: worst at {result.worst_point.label}", parse_math=False)
    return fig
