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
from typing import Callable

import numpy as np

from fts_analysis.case import build_case, task_axes_of
from fts_analysis.errors import CaseError, ConfigurationError
from fts_analysis.schema import validate_document
from fts_analysis.threads import single_threaded
from fts_analysis.grid import (  # noqa: F401  (parse_grids is the sweep's public entry too)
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

    def to_json_dict(self) -> dict:
        """The JSON object of ``sweep --json`` (sweep_output.write_json streams the same text)."""
        rows = self.table.tolist()
        for i, j in np.argwhere(~np.isfinite(self.table)).tolist():
            rows[i][j] = None
        return {**self.summary_json_dict(), "rows": rows}

    def summary_json_dict(self) -> dict:
        """Every key of to_json_dict but the last, ``rows``."""
        stable = self.table[:, self.columns.index("stable")]
        passed = np.all(self.table[:, [self.columns.index(c) for c in self.check_names]] > 0,
                        axis=1)
        margin = self.table[:, self.columns.index("max_real_eig")]
        return {
            "kind": self.kind, "variant": self.variant,
            "axes": [{"key": a.label, "start": float(a.values[0]), "stop": float(a.values[-1]),
                      "count": int(a.values.size), "log": a.log} for a in self.axes],
            "points": int(self.table.shape[0]),
            "stable_points": int(stable.sum()), "passing_points": int(passed.sum()),
            "max_real_eig_range": [_finite_or_none(np.nanmin(margin)) if margin.size else None,
                                   _finite_or_none(np.nanmax(margin)) if margin.size else None],
            "compute_seconds": self.compute_seconds,
            "points_per_second": self.table.shape[0] / max(self.compute_seconds, 1e-12),
            "design": self.design_margin(),
            "columns": list(self.columns),
        }

    def design_margin(self) -> dict:
        """The case's own point and the failing grid point nearest to it.

        ``distance`` is Euclidean in grid coordinates scaled to [0, 1] per axis (log10 for
        --log axes): 0.1 means a failure within a tenth of the swept range. None: nothing fails.
        ``passed`` is the design's own verdict (every check of ``analyze``, the requirements
        included); a design that fails is its own nearest failure, at distance 0.
        """
        columns = [self.columns.index(c) for c in self.check_names]
        failing = ~np.all(self.table[:, columns] > 0, axis=1)
        point = {a.label: _finite_or_none(v) for a, v in zip(self.axes, self.design)}
        own = {"passed": self.design_passed, "failed_checks": list(self.design_failures)}
        if self.design_passed is False:
            return {"point": point, "nearest_failure": dict(point), "distance": 0.0, **own}
        if not failing.any() or None in point.values():
            return {"point": point, "nearest_failure": None, "distance": None, **own}
        scaled = np.column_stack([_unit_scale(a, self.table[failing, i])
                                  for i, a in enumerate(self.axes)])
        origin = np.array([_unit_scale(a, np.array([v]))[0] for a, v in zip(self.axes,
                                                                           self.design)])
        distances = np.linalg.norm(scaled - origin, axis=1)
        nearest = int(np.argmin(distances))
        row = self.table[failing][nearest]
        return {"point": point,
                "nearest_failure": {a.label: float(row[i]) for i, a in enumerate(self.axes)},
                "distance": float(distances[nearest]), **own}


def with_design_verdict(result: SweepResult, doc: dict) -> SweepResult:
    """The sweep with the case's own verdict: the full ``analyze`` of its document."""
    from dataclasses import replace

    from fts_analysis.api import analyze

    try:
        analysis = analyze(build_case(doc))
    except (ConfigurationError, np.linalg.LinAlgError) as err:
        return replace(result, design_passed=False, design_failures=(f"analysis: {err}",))
    return replace(result, design_passed=analysis.passed,
                   design_failures=tuple(c.name for c in analysis.checks if not c.passed))


def _unit_scale(axis: GridAxis, values: np.ndarray) -> np.ndarray:
    """Grid coordinates of ``values`` on ``axis``, 0 at start and 1 at stop."""
    start, stop = float(axis.values[0]), float(axis.values[-1])
    if axis.log:
        values, start, stop = np.log10(values), math.log10(start), math.log10(stop)
    span = stop - start
    return (values - start) / span if span else np.zeros_like(values)


def _finite_or_none(value: float):
    return float(value) if math.isfinite(value) else None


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
    """One point through the full ``analyze`` (for the implementation, plant and sensor
    checks); the effective stiffness is then the one at the loaded equilibrium."""
    from fts_analysis.api import analyze

    try:
        result = analyze(build_case(validate_document(document_at(doc, axes, point))),
                         environment_margin=False)
    except (ConfigurationError, np.linalg.LinAlgError):
        return _row(columns, axes, point)
    stiffness = (None if result.effective_stiffness is None else
                 np.diag(np.atleast_2d(result.effective_stiffness)))
    sampled = (result.extra or {}).get("sampled", {})
    return _row(columns, axes, point, result.checks, result.stable, result.eigenvalues,
                stiffness, sampled.get("max_abs_eigenvalue", np.nan))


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

    size = points.shape[0]
    raw = {f"{s}.{k}": np.full(size, float(v)) for s, sec in doc.items() if isinstance(sec, dict)
           for k, v in sec.items() if isinstance(v, (int, float)) and not isinstance(v, bool)}
    for i, axis in enumerate(axes):
        raw[f"{axis.section}.{axis.key}"] = points[:, i]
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
    table = np.empty((size, len(columns)))
    table[:, :len(axes)] = points
    table[:, len(axes)] = verdict.stable
    table[:, len(axes) + 1] = verdict.max_real_eig
    for j, name in enumerate(columns[len(axes) + 2:-1], start=len(axes) + 2):
        table[:, j] = verdict.checks[name]
    table[:, -1] = verdict.effective_stiffness
    return table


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
    """Evaluate every grid point of a validated case document.

    ``executor`` is "local" (this machine, ``jobs`` processes; 0 picks every core for planar
    grids of more than four chunks) or "dask" (a distributed cluster at ``scheduler``). ``progress(done, total)`` is called after every chunk.
    ``compute_seconds`` excludes the one-time derivation of the 1-DOF closed forms.
    """
    import time

    points = grid_points(axes)
    step = 8 if hardware_sections(doc, axes) else CHUNK[doc["kind"]]
    chunks = [points[i:i + step] for i in range(0, points.shape[0], step)]
    if doc["kind"] == "one-dof":
        from fts_analysis.analysis.one_dof_batch import prepare

        prepare(doc["admittance"]["variant"])  # one-time symbolic derivation, not timed
    start = time.perf_counter()
    if executor == "dask":
        parts = _run_on_dask(doc, axes, chunks, scheduler, progress, points.shape[0])
    else:
        parts = _run_here(doc, axes, chunks, jobs, progress, points.shape[0])
    seconds = time.perf_counter() - start
    columns, checks = sweep_columns(doc, axes)
    table = np.concatenate(parts) if parts else np.zeros((0, len(columns)))
    return SweepResult(doc["kind"], doc["admittance"]["variant"], axes, columns, table,
                       tuple(a.values.size for a in axes), checks, seconds,
                       tuple(value_at(doc, a) for a in axes))


def _run_here(doc, axes, chunks, jobs, progress, total) -> list:
    import os

    if jobs == 0:  # automatic: every core for planar grids, worth a pool past a few chunks
        jobs = (os.cpu_count() or 1) if doc["kind"] != "one-dof" and len(chunks) > 4 else 1
    if jobs <= 1 or len(chunks) <= 1:
        parts, done = [], 0
        for chunk in chunks:
            parts.append(evaluate_chunk(doc, axes, chunk))
            done += chunk.shape[0]
            if progress:
                progress(done, total)
        return parts
    from concurrent.futures import ProcessPoolExecutor

    parts, done = [], 0
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        for chunk, part in zip(chunks, pool.map(evaluate_chunk, [doc] * len(chunks),
                                                [axes] * len(chunks), chunks)):
            parts.append(part)
            done += chunk.shape[0]
            if progress:
                progress(done, total)
    return parts


def _run_on_dask(doc, axes, chunks, scheduler, progress, total) -> list:
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise CaseError("--executor dask needs the optional extra: pip install "
                        "'fts-analyze[dask]'") from None
    if not scheduler:
        raise CaseError("--executor dask needs --scheduler ADDRESS (e.g. tcp://host:8786)")
    try:
        client = Client(scheduler, timeout="10s")
    except (OSError, TimeoutError) as err:
        raise CaseError(f"--scheduler '{scheduler}': cannot connect ({err})") from None
    with client:
        futures = client.map(evaluate_chunk, [doc] * len(chunks), [axes] * len(chunks), chunks,
                             pure=False)
        order = {f.key: i for i, f in enumerate(futures)}
        parts, done = [None] * len(chunks), 0
        for future in as_completed(futures):
            i = order[future.key]
            parts[i] = future.result()
            done += chunks[i].shape[0]
            if progress:
                progress(done, total)
    return parts


def analytic_boundaries(result: SweepResult, doc: dict) -> dict:
    """Fields whose zero level is a boundary of the paper, on the grid: M_d - M, P - K_d.

    Returned only for the 1-DOF kind (the paper's closed forms) and, for P - K_d, the
    compensated variant; each array has the grid's shape.
    """
    if result.kind != "one-dof":
        return {}
    points = grid_points(result.axes)
    value = {f"{s}.{k}": float(v) for s, sec in doc.items() if isinstance(sec, dict)
             for k, v in sec.items() if isinstance(v, (int, float)) and not isinstance(v, bool)}

    def field(key: str) -> np.ndarray:
        for i, axis in enumerate(result.axes):
            if f"{axis.section}.{axis.key}" == key:
                return points[:, i]
        return np.full(points.shape[0], value[key])

    fields = {"M_d = M": field("impedance.inertia") - field("robot.mass")}
    if result.variant == "compensated":
        fields["K_d = P"] = field("position_controller.p") - field("impedance.stiffness")
    return {name: f.reshape(result.shape) for name, f in fields.items()}
