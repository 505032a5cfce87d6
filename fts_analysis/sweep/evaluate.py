"""Parameter feasibility maps: stability, every check and the effective stiffness over a grid.

A grid axis is ``section.key=start:stop:count`` (``section.key[i]`` for a component of a vector
key, or the i-th diagonal entry of a matrix key), linear or logarithmic. The 1-DOF case is
evaluated vectorised from the Section III closed forms (analysis/one_dof_batch.py); planar
points each go through the closed loop's linearization at rest. Points are cut into chunks,
run in this process or on a Dask distributed cluster.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace
from typing import Callable, Iterable

import numpy as np

from fts_analysis.analysis.run import analyze
from fts_analysis.case.document import build_case
from fts_analysis.errors import ConfigurationError
from fts_analysis.sweep.columns import sweep_columns
from fts_analysis.sweep.grid import (  # noqa: F401  (parse_grids is the sweep's public entry too)
    GridAxis,
    document_at,
    grid_points,
    parse_grids,
    value_at,
)
from fts_analysis.sweep.points import evaluate_chunk
from fts_analysis.sweep.stream import stream_rows
from fts_analysis.sweep.summary import SweepSummary, SweepTally, with_verdict


@dataclass(frozen=True)
class SweepResult:
    """The sweep table: ``columns`` names, ``table`` of shape (points, columns), grid ``shape``.

    Rows run over the grid in C order (the last axis fastest). Boolean columns hold 0/1.
    """

    kind: str
    variant: str
    axes: tuple
    columns: tuple
    table: np.ndarray
    shape: tuple
    check_names: tuple
    compute_seconds: float
    design: tuple = ()
    # the case's own verdict from the full analysis (design_verdict): passed, failing checks
    design_passed: bool | None = None
    design_failures: tuple = ()
    verdict_scope: str = ""  # what the verdict column leaves out (sweep/stream.verdict_scope)

    def column(self, name: str) -> np.ndarray:
        """One column reshaped to the grid."""
        return self.table[:, self.columns.index(name)].reshape(self.shape)

    def summary(self, grids: bool = False) -> SweepSummary:
        """The table's counts, extremes and nearest failure (the tally a streamed sweep
        keeps), with the verdict and margin grids if asked."""
        tally = SweepTally(self.kind, self.variant, self.axes, self.columns, self.check_names,
                           self.design, grids)
        tally.add(self.table)
        return replace(tally.summary(self.compute_seconds), design_passed=self.design_passed,
                       design_failures=self.design_failures, verdict_scope=self.verdict_scope)

    def to_json_dict(self) -> dict:
        """The JSON object of ``sweep --json`` (the CLI streams the same text)."""
        rows = self.table.tolist()
        for i, j in np.argwhere(~np.isfinite(self.table)).tolist():
            rows[i][j] = None
        return {**self.summary_json_dict(), "rows": rows}

    def summary_json_dict(self) -> dict:
        """Every key of to_json_dict but the last, ``rows``."""
        return self.summary().summary_json_dict()

    def design_margin(self) -> dict:
        """The case's own point and the failing grid point nearest to it (SweepSummary)."""
        return self.summary().design_margin()


def with_design_verdict(result: SweepResult, doc: dict, verdict: tuple | None = None):
    """The sweep (a SweepResult or SweepSummary) with the case's own verdict: ``verdict``
    as design_verdict returned it, or that of the full ``analyze`` of its document now."""
    return with_verdict(result, design_verdict(doc) if verdict is None else verdict)


def stream_sweep(doc: dict, axes: tuple, sinks: Iterable[Callable[[np.ndarray], None]] = (),
                 executor: str = "local", scheduler: str | None = None,
                 progress: Callable[[int, int], None] | None = None, jobs: int = 0,
                 grids: bool = False, overlap: bool = False,
                 contacts: bool = False) -> SweepSummary:
    """Any sweep streamed chunk by chunk (sweep/stream.stream_rows, its options), each chunk
    through points.evaluate_chunk (``contacts``: the body-contact scan at every judged point)."""
    return stream_rows(doc, axes, sinks, executor, scheduler, progress, jobs, grids, overlap,
                       contacts, functools.partial(evaluate_chunk, contacts=contacts))


def design_verdict(doc: dict) -> tuple[bool, tuple]:
    """(passed, the failing checks) of the full ``analyze`` of a case document."""

    try:
        analysis = analyze(build_case(doc))
    except (ConfigurationError, np.linalg.LinAlgError) as err:
        return False, (f"analysis: {err}",)
    return analysis.passed, tuple(c.name for c in analysis.checks if not c.passed)


def run_sweep(doc: dict, axes: tuple, executor: str = "local", scheduler: str | None = None,
              progress: Callable[[int, int], None] | None = None, jobs: int = 0,
              contacts: bool = False) -> SweepResult:
    """Evaluate every grid point of a validated case document and keep the whole table.

    ``executor`` is "local" (this machine, ``jobs`` processes; 0 picks every core for planar
    grids of more than four chunks) or "dask" (a distributed cluster at ``scheduler``).
    ``progress(done, total)`` is called after every chunk. ``compute_seconds`` excludes the
    one-time derivation of the 1-DOF closed forms. The table is filled chunk by chunk
    (8 bytes per cell, once); stream_sweep runs the same sweep without it.
    """
    columns, checks = sweep_columns(doc, axes)
    shape = tuple(a.values.size for a in axes)
    table = np.empty((math.prod(shape), len(columns)))
    filled = [0]

    def fill(rows: np.ndarray) -> None:
        table[filled[0]:filled[0] + rows.shape[0]] = rows
        filled[0] += rows.shape[0]

    summary = stream_sweep(doc, axes, [fill], executor, scheduler, progress, jobs,
                           contacts=contacts)
    return SweepResult(doc["kind"], doc["admittance"]["variant"], axes, columns, table, shape,
                       checks, summary.compute_seconds, summary.design,
                       verdict_scope=summary.verdict_scope)


def analytic_boundaries(result: SweepResult, doc: dict) -> dict:
    """Fields whose zero level is a boundary of the paper, on the grid: M_d - M, P - K_d.

    Returned only for the 1-DOF kind (the paper's closed forms) and, for P - K_d, the
    compensated variant; each array has the grid's shape.
    """
    if result.kind != "one-dof":
        return {}
    value = {f"{s}.{k}": float(v) for s, sec in doc.items() if isinstance(sec, dict)
             for k, v in sec.items() if isinstance(v, (int, float)) and not isinstance(v, bool)}

    def field(key: str) -> np.ndarray:
        for i, axis in enumerate(result.axes):  # the axis's values along its grid dimension
            if f"{axis.section}.{axis.key}" == key:
                return axis.values.reshape([-1 if j == i else 1
                                            for j in range(len(result.axes))])
        return np.full((1,) * len(result.axes), value[key])

    fields = {"M_d = M": field("impedance.inertia") - field("robot.mass")}
    if result.variant == "compensated":
        fields["K_d = P"] = field("position_controller.p") - field("impedance.stiffness")
    return {name: np.broadcast_to(f, result.shape).copy() for name, f in fields.items()}
