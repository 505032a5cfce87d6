"""Named design checks. The CLI's exit code, the JSON and the report verdict all read one list."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.linalg import solve_continuous_lyapunov

from fts_analysis.analysis.linear import PASSIVITY_TOLERANCE, positive_real_test


@dataclass(frozen=True)
class Check:
    """One pass/fail condition with the numbers behind it.

    ``values`` holds plain floats (or lists of floats) keyed by what they are, e.g. ``margin``.
    ``not_applicable`` (the reason) marks a check that cannot be evaluated for this case (no
    moving loaded point, ...): it never passes (``passed`` is False), and its JSON says why.
    """

    name: str
    passed: bool
    detail: str
    values: dict = field(default_factory=dict)
    not_applicable: str | None = None

    def __post_init__(self) -> None:
        if self.not_applicable is not None and self.passed:
            raise ValueError(f"check {self.name!r}: a not-applicable check cannot pass")

    def to_json_dict(self) -> dict:
        out = {"name": self.name, "passed": bool(self.passed), "detail": self.detail,
               "values": self.values}
        if self.not_applicable is not None:
            out["not_applicable"] = self.not_applicable
        return out


def not_applicable(name: str, reason: str, values: dict | None = None) -> Check:
    """A check that cannot be evaluated here: it fails, and says "not applicable: REASON"."""
    return Check(name, False, f"not applicable: {reason}", dict(values or {}), reason)


def capped_margin(cap: float) -> dict:
    """The values of a margin whose search reached its cap without finding a bound: the
    margin is at least ``cap``, and nothing beyond it was searched."""
    return {"at_least": True, "cap": cap}


def all_passed(checks: list[Check] | tuple[Check, ...]) -> bool:
    """True when every check passed."""
    return all(c.passed for c in checks)


def failed(checks: list[Check] | tuple[Check, ...]) -> list[Check]:
    """The checks that did not pass, in order."""
    return [c for c in checks if not c.passed]


def min_symmetric_eig(matrix: np.ndarray) -> float:
    """Smallest eigenvalue of the symmetric part of ``matrix``."""
    return float(np.linalg.eigvalsh((matrix + matrix.T) / 2)[0])


def stability_check(eigenvalues: np.ndarray, stable: bool) -> Check:
    """``stable``: every eigenvalue of the (linearized) loop in the open left half-plane."""
    worst = float(eigenvalues.real.max())
    word = "asymptotically stable" if stable else "not asymptotically stable"
    return Check("stable", stable, f"{word}: largest real part {worst:.6g} 1/s",
                 {"max_real_eig": worst})


def lyapunov_equation(a: np.ndarray, stable: bool) -> Check:
    """``lyapunov_equation``: A^T X + X A = -I has a positive definite solution X."""
    smallest = min_symmetric_eig(solve_continuous_lyapunov(a.T, -np.eye(a.shape[0])))
    return Check("lyapunov_equation", smallest > 0 and stable,
                 f"A^T X + X A = -I: smallest eigenvalue of X {smallest:.6g}",
                 {"min_eig": smallest})


def passivity_check(a: np.ndarray, b: np.ndarray, c_v: np.ndarray,
                    eigenvalues: np.ndarray, refine: bool = True) -> Check:
    """``passive``: the map F_ext -> x' = C_v z of (A, B) is positive real (numerical test).

    Without ``refine`` the verdict is the same; the reported worst frequency is coarser.
    """
    test = positive_real_test(a, b, c_v, np.zeros((c_v.shape[0], b.shape[1])), eigenvalues,
                              refine)
    if not test.stable:
        detail = "not passive: the loop is not asymptotically stable"
    else:
        detail = (f"min eig of Re G(jw), F_ext -> x': {test.min_hermitian_eig:.3g} at "
                  f"w = {test.at_omega:.4g} rad/s (tolerance {test.tolerance:.2g}, "
                  f"{PASSIVITY_TOLERANCE:g} of the peak dissipation)")
    return Check("passive", test.passive, detail,
                 {"min_hermitian_eig": test.min_hermitian_eig, "at_omega": test.at_omega})
