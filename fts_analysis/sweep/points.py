"""The rows of a sweep table for a chunk of grid points: vectorised from the Section III closed
forms for the 1-DOF case (analysis/one_dof_batch.py), through the closed loop's linearization
at rest for a Cartesian point, and through ``analyze`` where the point has an
[implementation], [plant], [sensor] or [environment]."""

from __future__ import annotations

import json
from functools import lru_cache

import numpy as np

from fts_analysis.analysis.cartesian import linear_verdict, loop_verdict, stiffness_at_rest
from fts_analysis.analysis.one_dof_batch import one_dof_verdicts
from fts_analysis.analysis.run import analyze
from fts_analysis.case.document import build_case, impedance_damping
from fts_analysis.case.schema import validate_document
from fts_analysis.errors import ConfigurationError, finite_numerics
from fts_analysis.loops.build import cartesian_loop
from fts_analysis.numerics.threads import single_threaded
from fts_analysis.sweep.columns import hardware_sections, sweep_columns
from fts_analysis.sweep.grid import document_at

CHUNK = {"one-dof": 32_768, "planar": 64, "urdf": 16}  # 1-DOF chunks stay in cache (measured best)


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
                                "D_d": _one_dof_impedance_damping(doc, raw, swept),
                                "K_d": raw["impedance.stiffness"],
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


def _one_dof_impedance_damping(doc: dict, raw: dict, swept: set):
    """D_d of the points: impedance.damping, or 2 zeta sqrt(M_d K_d) from
    impedance.damping_ratio (as case/document.impedance_damping; both given: its CaseError)."""
    given = {k for k in doc["impedance"]} | {k.split(".", 1)[1] for k in swept
                                             if k.startswith("impedance.")}
    if {"damping", "damping_ratio"} <= given:
        impedance_damping({"kind": "one-dof", "impedance": {
            k: float(np.ravel(raw[f"impedance.{k}"])[0]) for k in ("damping", "damping_ratio")}})
    if "damping" in given:
        return raw["impedance.damping"]
    return 2.0 * raw["impedance.damping_ratio"] * np.sqrt(raw["impedance.inertia"]
                                                          * raw["impedance.stiffness"])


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
