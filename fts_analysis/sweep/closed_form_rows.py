"""The rows of a 1-DOF sweep table from the Section III closed forms, vectorised over a chunk of
grid points (analysis/one_dof_batch.py): the checks, the requirements ``check`` judges, the
effective stiffness and the verdict.

This route loads none of the analysis (no ``analyze``, loops or SciPy): a 1-DOF map's process
and its worker processes start with what the closed forms need (sweep/points.py sends the
other sweeps' points through ``analyze``).
"""

from __future__ import annotations

import numpy as np

from fts_analysis.analysis.judging import DEFAULTS
from fts_analysis.analysis.one_dof_batch import one_dof_verdicts, requirement_values
from fts_analysis.case.document import impedance_damping
from fts_analysis.numerics.threads import single_threaded
from fts_analysis.sweep.columns import VERDICT_CODES, sweep_columns


@single_threaded
def closed_form_rows(doc: dict, axes: tuple, points: np.ndarray) -> np.ndarray:
    """The sweep table rows of ``points`` (shape (k, axes)) of a 1-DOF sweep that
    columns.judged_points leaves to the closed forms: every column of sweep_columns, as
    ``check`` decides it at each point (analysis/one_dof_batch.py); runs in a worker, so top
    level."""
    raw = {f"{s}.{k}": np.float64(v) for s, sec in doc.items() if isinstance(sec, dict)
           for k, v in sec.items() if isinstance(v, (int, float)) and not isinstance(v, bool)}
    block = grid_block(points)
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


def grid_block(points: np.ndarray) -> tuple:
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
