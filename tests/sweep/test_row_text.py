"""RowText's lookups (grid axes, columns that are functions of one axis, 0/1 runs) give the
bytes of the reference routes, np.savetxt and json.dumps, on random grids and tables."""

from __future__ import annotations

import io
import json

import numpy as np
import pytest

from fts_analysis.sweep.grid import GridAxis, grid_points
from fts_analysis.sweep.row_text import RowText

SPECIAL = np.array([-0.0, 0.0, np.nan, np.inf, -np.inf, 1.0, 5e-324, 1e-7, 1e16, -2.5e300])


def savetxt_rows(table: np.ndarray) -> str:
    out = io.BytesIO()
    np.savetxt(out, table, delimiter=",", fmt="%.17g")
    return out.getvalue().decode("latin-1")


def dumps_rows(table: np.ndarray) -> str:
    rows = table.tolist()
    for i, j in np.argwhere(~np.isfinite(table)).tolist():
        rows[i][j] = None
    return json.dumps(rows)[1:-1]


def random_axes(rng, count: int) -> tuple:
    """Linear and log axes, one holding -0.0, sizes that make chunks cut rows of the grid."""
    axes = []
    for i in range(count):
        size = int(rng.integers(1, 50))
        if rng.uniform() < 0.4:
            values = np.geomspace(10.0 ** rng.uniform(-8, 0), 10.0 ** rng.uniform(0, 8), size)
        else:
            values = np.linspace(rng.uniform(-5, 0), rng.uniform(0, 5), size)
            values[rng.integers(size)] = -0.0
        axes.append(GridAxis(f"a.b{i}", "a", f"b{i}", None, values, bool(values[0] > 0)))
    return tuple(axes)


def random_table(rng, axes: tuple, undefined: float = 0.05) -> np.ndarray:
    """Grid values, then: 0/1 runs (one with -0.0), a free float column with specials, one
    column per axis that depends on that axis alone (with specials), and undefined rows."""
    points = grid_points(axes)
    n = points.shape[0]
    flags = (rng.uniform(size=(n, 5)) < 0.5).astype(float)
    flags[rng.integers(n, size=3), 4] = -0.0
    free = rng.normal(size=n) * 10.0 ** rng.integers(-30, 30, n)
    free[rng.integers(n, size=n // 10)] = rng.choice(SPECIAL, n // 10)
    keyed = []
    for i, axis in enumerate(axes):
        per_value = rng.normal(size=axis.values.size) * 1e3
        per_value[rng.integers(axis.values.size, size=3)] = rng.choice(SPECIAL, 3)
        index = np.unravel_index(np.arange(n), tuple(a.values.size for a in axes))[i]
        keyed.append(per_value[index])
    table = np.column_stack([points, flags[:, :2], free, flags[:, 2:], *keyed])
    rows = rng.uniform(size=n) < undefined  # the loop is not defined there: NaN, checks 0
    table[rows, len(axes):] = np.nan
    table[rows, len(axes):len(axes) + 2] = 0.0
    return table


@pytest.mark.parametrize("seed", range(8))
def test_random_grids_give_the_reference_bytes(seed):
    rng = np.random.default_rng(seed)
    axes = random_axes(rng, 1 + seed % 2)
    table = random_table(rng, axes)
    for order in ("C", "F"):
        rows = np.asarray(table, order=order)
        for chunk, stop in ((1, 60), (7, None), (64, None), (1000, None), (None, None)):
            for style, reference in (("csv", savetxt_rows), ("json", dumps_rows)):
                text, part = RowText(style, axes), rows[:stop]
                joined = "".join(text(part[a:a + (chunk or part.shape[0])], a)
                                 for a in range(0, part.shape[0], chunk or part.shape[0]))
                assert joined == reference(part), (style, chunk, order)


def test_the_lookups_are_taken_and_foreign_rows_are_formatted_directly():
    rng = np.random.default_rng(9)
    axes = random_axes(rng, 2)
    axes = (axes[0], GridAxis("a.c", "a", "c", None, np.linspace(-1.0, 1.0, 40), False))
    table = random_table(rng, axes, undefined=0.0)
    text = RowText("json", axes)
    groups = text._groups(table, text._keys(0, table.shape[0]))
    kinds = [g[0] for g in groups]
    # two axes, a 0/1 run, the free column, a run with -0.0 (not 0/1: formatted), two keyed
    assert kinds[:3] == ["keys", "keys", "keys"] and kinds[-2:] == ["keys", "keys"]
    assert kinds.count("rows") >= 1
    shuffled = table[rng.permutation(table.shape[0])]  # not the grid's rows: no axis lookup
    assert text(shuffled, 0) == dumps_rows(shuffled)
    assert RowText("csv", axes)(shuffled[:5], 3) == savetxt_rows(shuffled[:5])
