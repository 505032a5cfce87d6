"""The layout of the plain text: lines fitted to a terminal's width, durations."""

from __future__ import annotations

import textwrap

WIDTH = 100  # columns: every line of the text fits a 100-column terminal


def fit(lines: list[str], width: int = WIDTH) -> str:
    """The lines joined, each longer than ``width`` wrapped at spaces with its continuation
    indented 4 past the line's own indent."""
    out = []
    for line in lines:
        if len(line) <= width:
            out.append(line)
            continue
        indent = " " * (len(line) - len(line.lstrip()))
        out += textwrap.wrap(line, width, initial_indent="", subsequent_indent=indent + "    ",
                             break_long_words=False, break_on_hyphens=False,
                             drop_whitespace=True) or [line]
    return "\n".join(out)


def duration(seconds: float) -> str:
    """A time in s or ms as fits: 0.349 s -> '349 ms', 24.5 s -> '24.5 s'."""
    if abs(seconds) < 1.0:
        return f"{seconds * 1e3:.3g} ms"
    return f"{seconds:.3g} s"
