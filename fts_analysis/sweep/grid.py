"""Grid axes of a sweep: ``section.key=start:stop:count`` over any numeric case key.

A component of a vector key is ``section.key[i]``; on a matrix key, ``[i]`` is its i-th
diagonal entry. Axes are linear or logarithmic; the grid's corners are validated as cases, so
every point inside is one (each key is monotone along its axis).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from fts_analysis.case.limits import MAX_SWEEP_POINTS, check_sweep, check_sweep_time, human_bytes
from fts_analysis.case.limits import count as show_count
from fts_analysis.case.overrides import (
    document_at,
    numeric_keys,
    parse_key,
    validated,
    value_of,
)
from fts_analysis.errors import CaseError, ResourceError, clip
from fts_analysis.sweep.columns import sweep_columns

MAX_POINTS = MAX_SWEEP_POINTS


@dataclass(frozen=True)
class GridAxis:
    """One swept key: ``label`` as the user wrote it (the CSV column), and its values."""

    label: str
    section: str
    key: str
    index: int | None
    values: np.ndarray
    log: bool
    whole: bool = False  # an integer key (implementation.delay): values are whole numbers


def parse_grid(text: str, doc: dict, log_keys: tuple[str, ...] = ()) -> GridAxis:
    """One ``--grid`` option against a validated case document; CaseError on a bad grid."""
    where = f"--grid '{text}'"
    if "=" not in text:
        raise CaseError(f"{where}: expected section.key=start:stop:count")
    label, spec = (part.strip() for part in text.split("=", 1))
    section, key, index = _grid_key(where, label, doc)
    log = label in log_keys
    values = _grid_values(where, spec, log)
    whole = numeric_keys(doc["kind"])[f"{section}.{key}"] == "integer"
    if whole and not np.all(values == np.round(values)):
        raise CaseError(f"{where}: '{section}.{key}' takes whole numbers; choose start, stop "
                        "and count so that every grid value is one")
    return GridAxis(label, section, key, index, values, log, whole)


def _grid_key(where: str, label: str, doc: dict) -> tuple[str, str, int | None]:
    """(section, key, index) of a grid label such as ``impedance.stiffness[0]``."""
    return parse_key(where, label, doc)


def _grid_values(where: str, spec: str, log: bool) -> np.ndarray:
    """The values of ``start:stop:count``, geometric with ``log``."""
    parts = spec.split(":")
    if len(parts) != 3:
        raise CaseError(f"{where}: expected start:stop:count after '='")
    try:
        start, stop = float(parts[0]), float(parts[1])
    except ValueError:
        raise CaseError(f"{where}: start and stop must be numbers, got '{parts[0]}' and "
                        f"'{parts[1]}'") from None
    if not (math.isfinite(start) and math.isfinite(stop)):
        raise CaseError(f"{where}: start and stop must be finite")
    count = _grid_count(where, parts[2])
    if not log:
        return np.linspace(start, stop, count)
    if start <= 0 or stop <= 0:
        raise CaseError(f"{where}: --log needs start and stop > 0, got {start:g} and {stop:g}")
    if start > stop:
        raise CaseError(f"{where}: --log needs start <= stop, got {start:g} > {stop:g}")
    return np.geomspace(start, stop, count)


def _grid_count(where: str, text: str) -> int:
    """The count of an axis, checked before anything is allocated (1e12 is refused here)."""
    text = text.strip()
    try:
        count = int(text) if len(text) <= 20 else None
    except ValueError:
        try:  # 1e6 is a whole number too
            value = float(text)
            count = int(value) if math.isfinite(value) and value == int(value) else None
        except ValueError:
            count = None
    if count is None:
        raise CaseError(f"{where}: count must be a whole number >= 1, got '{clip(text, 40)}'",
                        key="--grid")
    if count < 1:
        raise CaseError(f"{where}: count = {count}; expected a whole number >= 1", key="--grid")
    if count > MAX_POINTS:
        raise ResourceError(f"{where}: count = {show_count(count)} points would need about "
                            f"{human_bytes(count * 8)} for the axis alone; the limit is "
                            f"{show_count(MAX_POINTS)} points in one sweep", key="--grid")
    return count


def parse_grids(texts: list[str], doc: dict, log_keys: list[str] | tuple = (),
                plot: str | None = None, table: bool = True) -> tuple:
    """Every ``--grid`` of a sweep, checked together: 1 or 2 axes, distinct keys, --log keys,
    the points and memory within the limits: ``table``, the whole table is kept
    (sweep.run_sweep; False for a streamed sweep), ``plot``: "png" or "svg" where one is
    drawn."""
    if not texts:
        raise CaseError("--grid: give one or two grid axes, e.g. impedance.inertia=0.5:5:40")
    if len(texts) > 2:
        raise CaseError(f"--grid: {len(texts)} axes given; a sweep has one or two")
    axes = tuple(parse_grid(text, doc, tuple(log_keys)) for text in texts)
    labels = [a.label for a in axes]
    if len(set(labels)) != len(labels):
        raise CaseError(f"--grid: key '{labels[0]}' is given twice")
    for key in log_keys:
        if key not in labels:
            raise CaseError(f"--log '{key}': not a grid key (grid keys: {', '.join(labels)})")
    check_points(math.prod(a.values.size for a in axes), doc, axes, plot, table)
    for corner in itertools.product(*[(a.values.min(), a.values.max()) for a in axes]):
        _validate_point(doc, axes, corner)
    return axes


def check_points(points: int, doc: dict, axes: tuple, plot: str | None = None,
                 table: bool = True) -> None:
    """The sweep's points and memory within the limits (fts_analysis/limits.py)."""
    check_sweep(points, len(sweep_columns(doc, axes)[0]), table, plot)
    sampled = "implementation" in doc or any(a.section == "implementation" for a in axes)
    check_sweep_time(points, doc.get("kind", ""), sampled)


def _validate_point(doc: dict, axes: tuple, point) -> None:
    """A grid corner must be a valid case; every key is monotone along its axis."""
    at = ", ".join(f"{a.label} = {v:g}" for a, v in zip(axes, point))
    validated(document_at(doc, axes, point), f"--grid: at {at}")


def grid_points(axes: tuple) -> np.ndarray:
    """Every point of the grid, shape (points, axes), C order."""
    mesh = np.meshgrid(*[a.values for a in axes], indexing="ij")
    return np.stack([m.ravel() for m in mesh], axis=-1)


def value_at(doc: dict, axis: GridAxis) -> float:
    """The case's own value of a grid key (a matrix key's diagonal entry); NaN if unset."""
    return value_of(doc, axis.section, axis.key, axis.index)
