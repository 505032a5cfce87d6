"""Parameter feasibility maps: stability, every check and the effective stiffness over a grid.

A grid axis is ``section.key=start:stop:count`` (``section.key[i]`` for a component of a vector
key, or the i-th diagonal entry of a matrix key), linear or logarithmic. The 1-DOF case is
evaluated vectorised from the Section III closed forms (analysis/one_dof_batch.py); planar
points each go through the closed loop's linearization at rest. Points are cut into chunks,
run in this process or on a Dask distributed cluster.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Callable

import numpy as np

from fts_analysis.case.document import build_case, task_axes_of
from fts_analysis.errors import ConfigurationError
from fts_analysis.case.schema import validate_document
from fts_analysis.sweep.stream import stream_sweep
from fts_analysis.sweep.summary import SweepSummary, SweepTally
from fts_analysis.numerics.threads import single_threaded
from fts_analysis.sweep.grid import (  # noqa: F401  (parse_grids is the sweep's public entry too)
    GridAxis,
    document_at,
    grid_points,
    parse_grids,
    value_at,
)

CHUNK = {"one-dof": 32_768, "planar": 64, "urdf": 16}  # 1-DOF chunks stay in cache (measured best)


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

    def column(self, name: str) -> np.ndarray:
        """One column reshaped to the grid."""
        return self.table[:, self.columns.index(name)].reshape(self.shape)

    def summary(self, grids: bool = False) -> SweepSummary:
        """The table's counts, extremes and nearest failure (the tally a streamed sweep
        keeps), with the verdict and margin grids if asked."""
        from dataclasses import replace

        tally = SweepTally(self.kind, self.variant, self.axes, self.columns, self.check_names,
                           self.design, grids)
        tally.add(self.table)
        return replace(tally.summary(self.compute_seconds), design_passed=self.design_passed,
                       design_failures=self.design_failures)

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
    from dataclasses import replace

    passed, failures = design_verdict(doc) if verdict is None else verdict
    return replace(result, design_passed=passed, design_failures=failures)


def design_verdict(doc: dict) -> tuple[bool, tuple]:
    """(passed, the failing checks) of the full ``analyze`` of a case document."""
    from fts_analysis.api import analyze

    try:
        analysis = analyze(build_case(doc))
    except (ConfigurationError, np.linalg.LinAlgError) as err:
        return False, (f"analysis: {err}",)
    return analysis.passed, tuple(c.name for c in analysis.checks if not c.passed)


HARDWARE_CHECKS = {  # in the order analyze appends them
    "implementation": ("sampled_stable", "delay_margin", "sample_time_margin"),
    "plant": ("plant_stable",),
    "sensor": ("compliant_stable", "sensor_stiffness_margin"),
    "environment": ("coupled_stable", "environment_stiffness_margin"),
}


def hardware_sections(doc: dict, axes: tuple) -> tuple[str, ...]:
    """The [implementation], [plant] and [sensor] sections the sweep's points have."""
    swept = {a.section for a in axes}
    return tuple(name for name in HARDWARE_CHECKS if doc.get(name) or name in swept)


def sweep_columns(doc: dict, axes: tuple) -> tuple[tuple, tuple]:
    """(all columns, check columns) of a sweep of this case."""
    checks = check_names(doc) + tuple(c for name in hardware_sections(doc, axes)
                                      for c in HARDWARE_CHECKS[name])
    stiffness = (("effective_stiffness",) if doc["kind"] == "one-dof" else
                 tuple(f"effective_stiffness_{a}" for a in task_axes_of(doc)))
    rest = tuple(c for c in checks if c != "stable")
    sampled = ("max_abs_z",) if "implementation" in hardware_sections(doc, axes) else ()
    return (*[a.label for a in axes], "stable", "max_real_eig", *rest, *stiffness,
            *sampled), checks


def check_names(doc: dict) -> tuple[str, ...]:
    """The checks ``analyze`` reports for this kind and variant, in its order."""
    variant = doc["admittance"]["variant"]
    if doc["kind"] == "one-dof":
        from fts_analysis.analysis.one_dof_batch import check_names as one_dof_checks

        return one_dof_checks(variant)
    bound = ("stiffness_bound",) if variant == "compensated" else ()
    null = ("nullspace_stable",) if _redundant(doc) else ()
    return ("positive_gains", "inertia_condition", *bound, "jacobian_condition", "stable",
            *null, "lyapunov_equation", "passive")


def _redundant(doc: dict) -> bool:
    """More joints than task coordinates (the set-point map then has a null-space task)."""
    robot = doc["robot"]
    if doc["kind"] == "planar":
        return len(robot["link_lengths"]) > 3
    return len(robot["q0"]) > (6 if robot.get("task", "spatial") == "spatial" else 3)


@single_threaded
def evaluate_chunk(doc: dict, axes: tuple, points: np.ndarray) -> np.ndarray:
    """The sweep table rows of ``points`` (shape (k, axes)); runs in a worker, so top level."""
    if doc["kind"] == "one-dof" and not hardware_sections(doc, axes):
        return _one_dof_rows(doc, axes, points)
    columns, _ = sweep_columns(doc, axes)
    evaluate = _analysis_row if hardware_sections(doc, axes) else _cartesian_row
    return np.array([evaluate(doc, axes, columns, point) for point in points])


def _analysis_row(doc: dict, axes: tuple, columns: tuple, point) -> np.ndarray:
    """One point through ``analyze`` (for the implementation, plant and sensor checks); the
    effective stiffness is then the one at the loaded equilibrium. A Cartesian point stops
    where the row's columns are known (analysis/cartesian.loop_verdict): the [requirements]
    checks, the sampled views and the Bode data are in no column."""
    try:
        case = build_case(validate_document(document_at(doc, axes, point)))
        if case.kind == "one-dof":
            from fts_analysis.api import analyze

            result = analyze(case, environment_margin=False)
            parts = (result.checks, result.stable, result.eigenvalues,
                     result.effective_stiffness, result.extra)
        else:
            parts = _cartesian_verdict(case)
    except (ConfigurationError, np.linalg.LinAlgError):
        return _row(columns, axes, point)
    checks, stable, eigenvalues, effective, extra = parts
    stiffness = None if effective is None else np.diag(np.atleast_2d(effective))
    sampled = (extra or {}).get("sampled", {})
    return _row(columns, axes, point, checks, stable, eigenvalues, stiffness,
                sampled.get("max_abs_eigenvalue", np.nan))


def _cartesian_verdict(case) -> tuple:
    """(checks, stable, eigenvalues, effective stiffness, extra) of a Cartesian case, as
    analyze gives them (its numerical breakdowns as ConfigurationError too). Points that
    differ only in [implementation] share the continuous loop's linear verdict."""
    import json

    from fts_analysis.analysis.cartesian import loop_verdict
    from fts_analysis.api import finite_numerics

    def run():
        continuous = {k: v for k, v in case.document.items() if k != "implementation"}
        try:
            key = json.dumps(continuous, sort_keys=True)
        except (TypeError, ValueError):  # not JSON (no sharing then)
            key = None
        linear = None if key is None else _linear_verdict(key)
        return loop_verdict(case, environment_margin=False, linear=linear)

    head = finite_numerics(run)
    return head.checks, head.verdict.stable, head.verdict.eigenvalues, head.effective, head.extra


@lru_cache(maxsize=2)
def _linear_verdict(document: str):
    """cartesian.linear_verdict of the case ``document`` (JSON) describes, its arrays
    read-only (it is shared by every point of the same continuous loop)."""
    import json

    from fts_analysis.analysis.cartesian import cartesian_loop, linear_verdict

    case = build_case(json.loads(document))
    verdict = linear_verdict(cartesian_loop(case), case.variant)
    for array in (verdict.a, verdict.b, verdict.eigenvalues):
        if array is not None:
            array.setflags(write=False)
    return verdict


def _row(columns: tuple, axes: tuple, point, checks=(), stable=False, eigenvalues=None,
         stiffness=None, max_abs_z=np.nan) -> np.ndarray:
    """One table row: the grid values, ``stable``, ``max_real_eig``, a 0/1 per check (0 where
    a check was not reached), the effective stiffness and, for sampled sweeps, ``max_abs_z``.
    With only ``point`` given: a row where nothing passes and the numbers are NaN."""
    sampled = columns[-1] == "max_abs_z"
    stiffness_columns = [j for j, c in enumerate(columns) if c.startswith("effective_stiffness")]
    first = len(axes)
    row = np.full(len(columns), np.nan)
    row[:first] = point
    row[first] = stable
    if eigenvalues is not None and eigenvalues.size:
        row[first + 1] = eigenvalues.real.max()
    passed = {c.name: c.passed for c in checks}
    for j in range(first + 2, stiffness_columns[0]):
        row[j] = passed.get(columns[j], False)
    if stiffness is not None:
        row[stiffness_columns] = stiffness
    if sampled:
        row[-1] = max_abs_z
    return row


def _one_dof_rows(doc: dict, axes: tuple, points: np.ndarray) -> np.ndarray:
    from fts_analysis.analysis.one_dof_batch import one_dof_verdicts

    raw = {f"{s}.{k}": np.float64(v) for s, sec in doc.items() if isinstance(sec, dict)
           for k, v in sec.items() if isinstance(v, (int, float)) and not isinstance(v, bool)}
    block = _grid_block(points)
    for axis, values in zip(axes, block):
        raw[f"{axis.section}.{axis.key}"] = values
    mass, p = raw["robot.mass"], raw["position_controller.p"]
    swept = {f"{a.section}.{a.key}" for a in axes}
    given_d = "position_controller.d" in raw and (
        "d" in doc["position_controller"] or "position_controller.d" in swept)
    d = raw["position_controller.d"] if given_d else (
        2.0 * raw["position_controller.damping_ratio"] * np.sqrt(p * mass))
    verdict = one_dof_verdicts({"M": mass, "M_d": raw["impedance.inertia"],
                                "D_d": raw["impedance.damping"], "K_d": raw["impedance.stiffness"],
                                "P": p, "D": d}, doc["admittance"]["variant"])
    columns, _ = sweep_columns(doc, axes)
    table = np.empty((points.shape[0], len(columns)), order="F")  # columns written, then read
    table[:, :len(axes)] = points
    results = [verdict.stable, verdict.max_real_eig,
               *(verdict.checks[name] for name in columns[len(axes) + 2:-1]),
               verdict.effective_stiffness]
    for j, values in enumerate(results, start=len(axes)):
        # an axis outside the verdict (load.*, requirements.*) leaves it a smaller shape
        table[:, j] = np.broadcast_to(values, np.broadcast_shapes(
            verdict.stable.shape, *(v.shape for v in block))).ravel()
    return table


def _grid_block(points: np.ndarray) -> tuple:
    """The values of each axis at ``points`` (k, axes), as arrays that broadcast to the
    points: where the points fill whole rows of a two-axis grid (C order, or lie in one row),
    a column of the first axis's values and a row of the second's (results then have shape
    (rows, k / rows), raveled in the points' order); else each axis's column."""
    k, count = points.shape
    if count == 2 and k:
        bits = points.view(np.int64)
        width = int(np.argmax(bits[:, 0] != bits[0, 0])) or k  # the first row's length
        block = bits.reshape(k // width, width, 2) if k % width == 0 else None
        if (block is not None and np.all(block[:, :, 0] == block[:, :1, 0])
                and np.all(block[:, :, 1] == block[:1, :, 1])):
            values = points.reshape(block.shape)
            return values[:, :1, 0], values[:1, :, 1]
    return tuple(points[:, i] for i in range(count))


def _cartesian_row(doc: dict, axes: tuple, columns: tuple, point) -> np.ndarray:
    from fts_analysis.analysis.cartesian import cartesian_loop, linear_verdict, stiffness_at_rest

    try:
        case = build_case(document_at(doc, axes, point))
        loop = cartesian_loop(case)
        verdict = linear_verdict(loop, case.variant, refine=False)
    except (ConfigurationError, np.linalg.LinAlgError):
        return _row(columns, axes, point)  # e.g. a singular configuration: nothing passes
    stiffness = (None if verdict.a is None else
                 np.diag(stiffness_at_rest(loop, verdict.a, verdict.b)))
    return _row(columns, axes, point, verdict.checks, verdict.stable, verdict.eigenvalues,
                stiffness)


def run_sweep(doc: dict, axes: tuple, executor: str = "local", scheduler: str | None = None,
              progress: Callable[[int, int], None] | None = None, jobs: int = 0) -> SweepResult:
    """Evaluate every grid point of a validated case document and keep the whole table.

    ``executor`` is "local" (this machine, ``jobs`` processes; 0 picks every core for planar
    grids of more than four chunks) or "dask" (a distributed cluster at ``scheduler``).
    ``progress(done, total)`` is called after every chunk. ``compute_seconds`` excludes the
    one-time derivation of the 1-DOF closed forms. The table is filled chunk by chunk
    (8 bytes per cell, once); sweep_stream.stream_sweep runs the same sweep without it.
    """
    columns, checks = sweep_columns(doc, axes)
    shape = tuple(a.values.size for a in axes)
    table = np.empty((math.prod(shape), len(columns)))
    filled = [0]

    def fill(rows: np.ndarray) -> None:
        table[filled[0]:filled[0] + rows.shape[0]] = rows
        filled[0] += rows.shape[0]

    summary = stream_sweep(doc, axes, [fill], executor, scheduler, progress, jobs)
    return SweepResult(doc["kind"], doc["admittance"]["variant"], axes, columns, table, shape,
                       checks, summary.compute_seconds, summary.design)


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
