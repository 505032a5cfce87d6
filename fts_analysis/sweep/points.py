"""The rows of a sweep table for a chunk of grid points: vectorised from the Section III closed
forms for the 1-DOF case (analysis/one_dof_batch.py), through the closed loop's linearization
at rest for a Cartesian point, and through ``analyze`` where the point has an
[implementation], [plant], [sensor] or [environment]."""

from __future__ import annotations

import numpy as np

from fts_analysis.analysis.cartesian import stiffness_at_rest, stiffness_bound
from fts_analysis.analysis.one_dof_batch import one_dof_verdicts, requirement_values
from fts_analysis.analysis.requirements import DEFAULTS
from fts_analysis.analysis.run import analyze
from fts_analysis.case.document import build_case, impedance_damping
from fts_analysis.case.schema import validate_document
from fts_analysis.errors import ConfigurationError
from fts_analysis.loops.build import cartesian_loop
from fts_analysis.numerics.threads import single_threaded
from fts_analysis.sweep.columns import (
    VERDICT_CODES,
    hardware_sections,
    judged_points,
    sweep_columns,
)
from fts_analysis.sweep.grid import document_at

CHUNK = {"one-dof": 32_768, "planar": 64, "urdf": 16}  # 1-DOF chunks stay in cache (measured best)


@single_threaded
def evaluate_chunk(doc: dict, axes: tuple, points: np.ndarray,
                   contacts: bool = False) -> np.ndarray:
    """The sweep table rows of ``points`` (shape (k, axes)); runs in a worker, so top level.
    ``contacts``: run the body-contact scan at every point (sweep --contacts)."""
    if not judged_points(doc, axes):
        return _one_dof_rows(doc, axes, points)
    columns, _ = sweep_columns(doc, axes)
    return np.array([_judged_row(doc, axes, columns, point, contacts) for point in points])


def _judged_row(doc: dict, axes: tuple, columns: tuple, point, contacts: bool) -> np.ndarray:
    """One point through ``analyze`` (without the views only people read), so its checks,
    requirements and verdict are those of ``check`` at the point. The effective stiffness is
    the one at the loaded equilibrium where the point has hardware sections, else the
    inverse DC gain at rest (a Cartesian point; as the maps have always given it)."""
    try:
        case = build_case(validate_document(document_at(doc, axes, point)))
        result = analyze(case, environment_margin=False, contacts=contacts, views=False)
        stiffness = result.effective_stiffness
        if case.kind != "one-dof" and not hardware_sections(doc, axes):
            stiffness = _stiffness_at_rest(case)
    except (ConfigurationError, np.linalg.LinAlgError):
        return _row(columns, axes, point)  # e.g. a singular configuration: nothing passes
    stiffness = None if stiffness is None else np.diag(np.atleast_2d(stiffness))
    sampled = (result.extra or {}).get("sampled", {})
    return _row(columns, axes, point, result.checks, result.stable, result.eigenvalues,
                stiffness, sampled.get("max_abs_eigenvalue", np.nan),
                VERDICT_CODES[result.verdict])


def _stiffness_at_rest(case) -> np.ndarray | None:
    """(dx/dF)^-1 of the loop's linearization at rest (None where the loop is not built:
    the compensated variant with J^T K_d J < P violated)."""
    loop = cartesian_loop(case)
    if case.variant == "compensated" and not stiffness_bound(loop).passed:
        return None
    return stiffness_at_rest(loop, *loop.linearize_at_rest())


def _row(columns: tuple, axes: tuple, point, checks=(), stable=False, eigenvalues=None,
         stiffness=None, max_abs_z=np.nan, verdict=0.0) -> np.ndarray:
    """One table row: the grid values, ``stable``, ``max_real_eig``, a 0/1 per check (0 where
    a check was not reached), the effective stiffness, for sampled sweeps ``max_abs_z``, and
    the verdict code. With only ``point`` given: a row where nothing passes and the numbers
    are NaN (the verdict: fail)."""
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
    if "max_abs_z" in columns:
        row[columns.index("max_abs_z")] = max_abs_z
    row[columns.index("verdict")] = verdict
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
    values = {"M": mass, "M_d": raw["impedance.inertia"],
              "D_d": _one_dof_impedance_damping(doc, raw, swept),
              "K_d": raw["impedance.stiffness"], "P": p, "D": d}
    verdict = one_dof_verdicts(values, doc["admittance"]["variant"])
    columns, _ = sweep_columns(doc, axes)
    table = np.empty((points.shape[0], len(columns)), order="F")  # columns written, then read
    table[:, :len(axes)] = points
    names = columns[len(axes) + 2:columns.index("effective_stiffness")]
    checks = {**verdict.checks, **_one_dof_requirements(doc, raw, values, verdict, names)}
    passed = verdict.stable
    for name in names:
        passed = passed & checks[name]
    # continuous: check warns (sampling) wherever every check passes
    code = np.where(passed, VERDICT_CODES["warn"], VERDICT_CODES["fail"])
    results = [verdict.stable, verdict.max_real_eig, *(checks[name] for name in names),
               verdict.effective_stiffness, code]
    for j, values in enumerate(results, start=len(axes)):
        # an axis outside the verdict (load.*, requirements.*) leaves it a smaller shape
        table[:, j] = np.broadcast_to(values, np.broadcast_shapes(
            verdict.stable.shape, *(v.shape for v in block))).ravel()
    return table


def _one_dof_requirements(doc: dict, raw: dict, values: dict, verdict, names: tuple) -> dict:
    """The requirement checks among ``names`` at the points, as analysis/requirements.py
    decides them (one_dof_batch.requirement_values): False where the loop is not defined."""
    limit = {k: raw.get(f"requirements.{k}", v) for k, v in DEFAULTS.items()}
    required = requirement_values(values, doc["admittance"]["variant"], verdict.max_real_eig,
                                  verdict.stable, raw["load.duration"],
                                  limit["max_response_error"])
    checks = {}
    with np.errstate(invalid="ignore"):
        checks["response_fidelity"] = required.response_error <= limit["max_response_error"]
        checks["decay_rate"] = required.decay_ratio >= limit["min_decay_ratio"]
        if "stiffness_error" in names:  # no effective stiffness where the loop is not stable
            error = np.abs(verdict.effective_stiffness - values["K_d"]) / np.abs(values["K_d"])
            checks["stiffness_error"] = verdict.stable & (
                error <= raw["requirements.max_stiffness_error"])
    if "drift" in names:  # no [plant]: no drift, within any limit (drift_check)
        checks["drift"] = np.ones_like(verdict.stable)
    return checks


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
