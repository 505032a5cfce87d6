"""Every 1-DOF check for arrays of parameter points at once, from the Section III closed forms.

The symbolic layer derives, from the same loop (7)-(9), (13)/(18) that ``analyze`` linearizes,
the characteristic quartic, the even polynomial whose sign is the sign of Re G(jw) for
F_ext -> x', the static compliance and the 2x2 forms of the Lyapunov and storage functions;
here they are evaluated on NumPy arrays. The verdicts match ``analyze_one_dof`` point by point
(tests/sweep/test_evaluate.py), without a Python loop over the points.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from fts_analysis.analysis.linear import STABILITY_TOLERANCE
from fts_analysis.generated.section3_forms import FUNCTIONS, PROOFS
from fts_analysis.numerics.quartic import rightmost_root, routh_hurwitz

PARAMETERS = ("M", "M_d", "D_d", "K_d", "P", "D")


@dataclass(frozen=True)
class BatchVerdict:
    """Per-point results, every array of shape (N,).

    ``checks`` maps each check name of ``analyze`` to a bool array; a check ``analyze`` does not
    reach at a point (the loop is not defined there) is False.
    """

    stable: np.ndarray
    max_real_eig: np.ndarray
    checks: dict
    effective_stiffness: np.ndarray


def check_names(variant: str) -> tuple[str, ...]:
    """The checks of a 1-DOF analysis, in the order ``analyze`` lists them."""
    bound = ("stiffness_bound",) if variant == "compensated" else ()
    return ("positive_gains", "inertia_condition", *bound, "stable", "lyapunov_derivative",
            "lyapunov_positive_definite", "storage_derivative", "storage_bounded_below",
            "passive")


def prepare(variant: str) -> None:
    """Load the closed forms now (generated from sympy once, at development time)."""
    _functions(variant)


@lru_cache(maxsize=None)
def _functions(variant: str) -> dict:
    functions = dict(FUNCTIONS[variant])
    functions["holds"] = {name: PROOFS[(variant, name)][0] for name in ("lyapunov", "storage")}
    return functions


def _min_eig_2x2(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Smallest eigenvalue of [[a, b], [b, c]], elementwise."""
    return (a + c) / 2.0 - np.hypot((a - c) / 2.0, b)


def _nonnegative_on_half_line(c2, c1, c0) -> np.ndarray:
    """c2 u^2 + c1 u + c0 >= 0 for every u >= 0 (up to a relative round-off allowance)."""
    scale = np.abs(c2) + np.abs(c1) + np.abs(c0)
    slack = 1e-12 * scale
    vertex_ok = (c1 >= -slack) | (c1 * c1 <= 4.0 * c2 * c0 + slack * scale)
    return (c0 >= -slack) & (c2 >= -slack) & vertex_ok


def one_dof_verdicts(values: dict, variant: str) -> BatchVerdict:
    """Stability, every check and the effective stiffness at N points.

    Parameters
    ----------
    values : dict of arrays keyed by PARAMETERS (M, M_d, D_d, K_d, P, D), of shape (N,) or
        any shapes that broadcast together (a constant as a scalar, two axes as a column and
        a row: terms of one axis are then computed once per value); every result has the
        broadcast shape.
    variant : "basic" (13) or "compensated" (18).
    """
    m, m_d, d_d, k_d, p, d = args = tuple(np.asarray(values[k], dtype=float)
                                          for k in PARAMETERS)
    shape = np.broadcast_shapes(*(x.shape for x in args))
    functions = _functions(variant)
    defined = np.broadcast_to(m_d != m, shape)
    if variant == "compensated":
        defined = defined & (k_d != p)
    # the closed forms read the values as given: every result below that depends on them is
    # masked by ``defined`` (NaN or False where the loop is not defined)
    with np.errstate(divide="ignore", invalid="ignore"):
        coefficients = functions["characteristic"](*args)
        everywhere = bool(defined.all())  # then the quartics keep their broadcast shapes
        rightmost = np.broadcast_to(rightmost_root(*(  # at least 1-D: () when all scalars
            c if everywhere else np.where(defined, c, 1.0) for c in coefficients)).reshape(
            shape), shape)
        # is_hurwitz on the rightmost root, with Routh-Hurwitz guarding against a wrong pick
        stable = (defined & routh_hurwitz(*coefficients)
                  & (rightmost.real < -STABILITY_TOLERANCE * np.maximum(1.0, np.abs(rightmost))))
        max_real = np.where(defined, rightmost.real, np.nan)
        passive = stable & _nonnegative_on_half_line(*functions["dissipation"](*args))
        compliance = functions["compliance"](*args)
    checks = {"positive_gains": (p > 0) & (d > 0), "inertia_condition": m_d > m}
    if variant == "compensated":
        checks["stiffness_bound"] = k_d < p
    checks["stable"] = stable
    for name, what in (("lyapunov", "positive_definite"), ("storage", "bounded_below")):
        with np.errstate(divide="ignore", invalid="ignore"):
            smallest = np.minimum(_min_eig_2x2(*functions[f"{name}_mass_form"](*args)),
                                  _min_eig_2x2(*functions[f"{name}_stiffness_form"](*args)))
        checks[f"{name}_derivative"] = defined & functions["holds"][name]
        checks[f"{name}_{what}"] = defined & (smallest > 0)
    checks["passive"] = passive
    checks = {name: np.broadcast_to(value, shape) for name, value in checks.items()}
    return BatchVerdict(stable, max_real, checks, np.where(defined, 1.0 / compliance, np.nan))
