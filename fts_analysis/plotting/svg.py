"""Figures as inline SVG text: deterministic (fixed ids, no date) and without external links."""

from __future__ import annotations

import io

SVG_METADATA = {"Date": None, "Creator": None, "Format": None, "Type": None}


def figure_svg(figure) -> str:
    """The ``<svg>`` element of a matplotlib Figure, ready to inline in HTML5."""
    import matplotlib  # matplotlib (0.3-0.5 s): loaded on the first figure

    buffer = io.StringIO()
    with matplotlib.rc_context({"svg.hashsalt": "fts-analyze", "svg.fonttype": "none"}):
        figure.savefig(buffer, format="svg", metadata=SVG_METADATA)
    text = buffer.getvalue()
    return text[text.index("<svg"):]
