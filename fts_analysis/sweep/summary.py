"""What a sweep keeps once its rows are written: counts, extremes, the nearest failure, grids.

A sweep's table is streamed chunk by chunk to its outputs (sweep/stream.py); ``SweepTally``
reads every chunk as it passes and keeps only what the JSON head, the text summary, the
report and the plot need. ``SweepSummary`` is the frozen result. The same tally serves a
held table (``SweepResult.summary``), so the two routes give the same numbers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

# "unstable" means any of these fails: rigid and continuous, sampled, on the plant, on the sensor
STABILITY_CHECKS = ("stable", "sampled_stable", "plant_stable", "compliant_stable")


def finite_or_none(value: float):
    return float(value) if math.isfinite(value) else None


def unit_scale(axis, values: np.ndarray) -> np.ndarray:
    """Grid coordinates of ``values`` on ``axis``, 0 at start and 1 at stop."""
    start, stop = float(axis.values[0]), float(axis.values[-1])
    if axis.log:
        values, start, stop = np.log10(values), math.log10(start), math.log10(stop)
    span = stop - start
    return (values - start) / span if span else np.zeros_like(values)


def verdict_codes(columns: tuple, check_names: tuple, rows: np.ndarray) -> np.ndarray:
    """Per row: 0 unstable (any STABILITY_CHECKS fails), 1 stable with a failing check,
    2 every check passes; uint8, shape (rows,)."""
    passed = np.all(rows[:, [columns.index(c) for c in check_names]] > 0, axis=1)
    stability = [columns.index(c) for c in STABILITY_CHECKS if c in columns]
    stable = np.all(rows[:, stability] > 0, axis=1)
    return np.where(passed, 2, np.where(stable, 1, 0)).astype(np.uint8)


def margin_column(columns: tuple) -> str:
    """The plotted stability margin: |z| for a sampled sweep, else the largest real part."""
    return "max_abs_z" if "max_abs_z" in columns else "max_real_eig"


@dataclass(frozen=True)
class SweepSummary:
    """A sweep without its rows. ``check_counts``: (check, points where it passes) in the
    checks' order; ``margin_range``: nan-ignoring min and max of ``max_real_eig`` (NaN when no
    point has one); ``nearest``: (distance, grid values) of the failing point nearest to the
    design, first in grid order on ties; ``verdict`` and ``margin`` (``grids=True`` only):
    verdict_codes and the margin column, each of the grid's ``shape``."""

    kind: str
    variant: str
    axes: tuple
    columns: tuple
    shape: tuple
    check_names: tuple
    points: int
    stable_points: int
    passing_points: int
    check_counts: tuple
    margin_range: tuple
    any_finite_margin: bool
    nearest: tuple | None
    compute_seconds: float
    design: tuple = ()
    design_passed: bool | None = None
    design_failures: tuple = ()
    verdict: np.ndarray | None = None
    margin: np.ndarray | None = None
    # what the verdict column leaves out (requirements, body contacts), for the reader
    verdict_scope: str = ""

    @property
    def sampled(self) -> bool:
        """A sampled-data sweep: the margin is the largest |z| of the sampled loop."""
        return "max_abs_z" in self.columns

    def verdict_grid(self) -> np.ndarray:
        return self._grid(self.verdict)

    def margin_grid(self) -> np.ndarray:
        """The ``margin_column`` values on the grid (|z| itself, not |z| - 1)."""
        return self._grid(self.margin)

    def _grid(self, values: np.ndarray | None) -> np.ndarray:
        if values is None:
            raise ValueError("this sweep kept no grids; stream it with grids=True")
        return values.reshape(self.shape)

    def summary_json_dict(self) -> dict:
        """Every key of ``sweep --json`` but the last, ``rows``, in their order."""
        low, high = self.margin_range
        return {
            "kind": self.kind, "variant": self.variant,
            "axes": [{"key": a.label, "start": float(a.values[0]), "stop": float(a.values[-1]),
                      "count": int(a.values.size), "log": a.log} for a in self.axes],
            "points": self.points,
            "stable_points": self.stable_points, "passing_points": self.passing_points,
            "max_real_eig_range": [finite_or_none(low) if self.points else None,
                                   finite_or_none(high) if self.points else None],
            "compute_seconds": self.compute_seconds,
            "points_per_second": self.points / max(self.compute_seconds, 1e-12),
            "design": self.design_margin(),
            "verdict_scope": self.verdict_scope,
            "columns": list(self.columns),
        }

    def design_margin(self) -> dict:
        """The case's own point and the failing grid point nearest to it.

        ``distance`` is Euclidean in grid coordinates scaled to [0, 1] per axis (log10 for
        --log axes): 0.1 means a failure within a tenth of the swept range. None: nothing fails.
        ``passed`` is the design's own verdict (every check of ``analyze``, the requirements
        included); a design that fails is its own nearest failure, at distance 0.
        """
        point = {a.label: finite_or_none(v) for a, v in zip(self.axes, self.design)}
        own = {"passed": self.design_passed, "failed_checks": list(self.design_failures)}
        if self.design_passed is False:
            return {"point": point, "nearest_failure": dict(point), "distance": 0.0, **own}
        if self.nearest is None or None in point.values():
            return {"point": point, "nearest_failure": None, "distance": None, **own}
        distance, values = self.nearest
        return {"point": point,
                "nearest_failure": {a.label: float(v) for a, v in zip(self.axes, values)},
                "distance": float(distance), **own}


class SweepTally:
    """Reads a sweep's chunks in grid order (``add``) and keeps what SweepSummary holds."""

    def __init__(self, kind: str, variant: str, axes: tuple, columns: tuple,
                 check_names: tuple, design: tuple, grids: bool = False) -> None:
        self.kind, self.variant, self.axes, self.columns = kind, variant, axes, columns
        self.check_names, self.design = check_names, design
        self.shape = tuple(a.values.size for a in axes)
        size = math.prod(self.shape)
        self.verdict = np.empty(size, np.uint8) if grids else None
        self.margin = np.empty(size) if grids else None
        self.points = self.stable = self.passing = 0
        self.counts = dict.fromkeys(check_names, 0)
        self.low = self.high = math.nan
        self.any_finite = False
        self.nearest: tuple | None = None
        self._checks = [columns.index(c) for c in check_names]
        self._stable = columns.index("stable")
        self._eig = columns.index("max_real_eig")
        self._margin = columns.index(margin_column(columns))
        self._origin = (None if any(not math.isfinite(v) for v in design) else
                        np.array([unit_scale(a, np.array([v]))[0] for a, v in zip(axes, design)]))

    def add(self, rows: np.ndarray) -> None:
        """One chunk of table rows, shape (k, columns), the next k points of the grid."""
        first, size = self.points, rows.shape[0]
        self.points += size
        passed = rows[:, self._checks] > 0
        for name, column in zip(self.check_names, passed.T):
            self.counts[name] += int(column.sum())
        self.stable += int(rows[:, self._stable].sum())
        passing = np.all(passed, axis=1)
        self.passing += int(passing.sum())
        self._extremes(rows[:, self._eig])
        if self._origin is not None and not passing.all():
            self._nearest(rows[~passing])
        if self.verdict is not None:
            self.verdict[first:first + size] = verdict_codes(self.columns, self.check_names,
                                                             rows)
            self.margin[first:first + size] = rows[:, self._margin]

    def _extremes(self, margin: np.ndarray) -> None:
        known = margin[~np.isnan(margin)]
        if not known.size:
            return
        low, high = float(known.min()), float(known.max())
        self.low = low if math.isnan(self.low) else min(self.low, low)
        self.high = high if math.isnan(self.high) else max(self.high, high)
        self.any_finite = self.any_finite or bool(np.isfinite(known).any())

    def _nearest(self, failing: np.ndarray) -> None:
        scaled = np.column_stack([unit_scale(a, failing[:, i]) for i, a in enumerate(self.axes)])
        distances = np.linalg.norm(scaled - self._origin, axis=1)
        best = int(np.argmin(distances))
        if self.nearest is None or distances[best] < self.nearest[0]:  # ties: the first
            self.nearest = (float(distances[best]),
                            tuple(failing[best, :len(self.axes)].tolist()))

    def summary(self, compute_seconds: float) -> SweepSummary:
        return SweepSummary(
            self.kind, self.variant, self.axes, self.columns, self.shape, self.check_names,
            self.points, self.stable, self.passing, tuple(self.counts.items()),
            (self.low, self.high), self.any_finite, self.nearest, compute_seconds, self.design,
            verdict=self.verdict, margin=self.margin)


def as_summary(result, grids: bool = False) -> SweepSummary:
    """A SweepSummary as it is, a held SweepResult summarized (with its grids if asked)."""
    return result if isinstance(result, SweepSummary) else result.summary(grids=grids)


def with_verdict(result, verdict: tuple):
    """The sweep (a SweepResult or SweepSummary) with the case's own verdict: ``verdict`` =
    (passed, the failing checks), as sweep.evaluate.design_verdict returns it."""
    passed, failures = verdict
    return replace(result, design_passed=passed, design_failures=failures)
