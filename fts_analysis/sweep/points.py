"""The rows of a sweep table for a chunk of grid points: vectorised from the Section III closed
forms for the 1-DOF case (sweep/closed_form_rows.py), through the closed loop's linearization
at rest for a Cartesian point, and through ``analyze`` where the point has an
[implementation], [plant], [sensor] or [environment]."""

from __future__ import annotations

import numpy as np

from fts_analysis.analysis.cartesian import stiffness_at_rest, stiffness_bound
from fts_analysis.analysis.run import analyze
from fts_analysis.case.document import build_case
from fts_analysis.case.overrides import document_at
from fts_analysis.case.schema import validate_document
from fts_analysis.errors import ConfigurationError
from fts_analysis.loops.build import cartesian_loop
from fts_analysis.numerics.threads import single_threaded
from fts_analysis.sweep.closed_form_rows import closed_form_rows
from fts_analysis.sweep.columns import (
    VERDICT_CODES,
    hardware_sections,
    judged_points,
    sweep_columns,
)


@single_threaded
def evaluate_chunk(doc: dict, axes: tuple, points: np.ndarray,
                   contacts: bool = False) -> np.ndarray:
    """The sweep table rows of ``points`` (shape (k, axes)); runs in a worker, so top level.
    ``contacts``: run the body-contact scan at every point (sweep --contacts)."""
    if not judged_points(doc, axes):
        return closed_form_rows(doc, axes, points)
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
