"""Stability on a compliant sensor, and the lowest sensor stiffness that keeps it."""

from __future__ import annotations

import math

import numpy as np

from fts_analysis.analysis.checks import Check
from fts_analysis.analysis.linear import is_hurwitz
from fts_analysis.loops.compliant import CompliantLoop, with_stiffness

LOWEST_SCALE = 1e-8  # the stiffness search goes down to this fraction of the case's


def compliant_eigenvalues(compliant: CompliantLoop) -> np.ndarray:
    return np.linalg.eigvals(compliant.linearize_at_rest()[0])


def lowest_stable_scale(compliant: CompliantLoop) -> float | None:
    """Smallest s with the loop stable on s K_s, by bisection in log s (one crossing assumed).

    None where the loop is stable down to LOWEST_SCALE.
    """
    def stable(scale: float) -> bool:
        return is_hurwitz(compliant_eigenvalues(with_stiffness(compliant, scale)))

    if stable(LOWEST_SCALE):
        return None
    low, high = math.log10(LOWEST_SCALE), 0.0
    while high - low > 1e-3:
        middle = (low + high) / 2
        low, high = (low, middle) if stable(10.0**middle) else (middle, high)
    return 10.0**high


def sensor_checks(compliant: CompliantLoop) -> tuple[tuple, dict]:
    """``compliant_stable`` and ``sensor_stiffness_margin`` with their numbers."""
    eigenvalues = compliant_eigenvalues(compliant)
    stable = is_hurwitz(eigenvalues)
    worst = float(eigenvalues.real.max())
    stiffness = np.diag(compliant.stiffness)
    checks = [Check("compliant_stable", stable,
                    f"on the compliant sensor (stiffness {stiffness.tolist()}): largest real "
                    f"part {worst:.6g} 1/s", {"max_real_eig": worst})]
    values = {"stiffness": stiffness.tolist(), "max_real_eig": worst, "stable": stable,
              "lowest_stiffness": None, "eigenvalues": [[z.real, z.imag] for z in eigenvalues]}
    if not stable:
        checks.append(Check("sensor_stiffness_margin", False, "the loop is not stable on this "
                            "sensor: no stiffness margin"))
        return tuple(checks), values
    scale = lowest_stable_scale(compliant)
    if scale is None:
        checks.append(Check("sensor_stiffness_margin", True, f"stable down to {LOWEST_SCALE:g} "
                            "of this stiffness", {"scale": None}))
        return tuple(checks), values
    lowest = (stiffness * scale).tolist()
    values["lowest_stiffness"] = lowest
    checks.append(Check("sensor_stiffness_margin", scale < 1.0,
                        f"lowest stable sensor stiffness {[float(f'{v:.4g}') for v in lowest]} "
                        f"({scale:.3g} of this sensor's; margin factor {1 / scale:.3g})",
                        {"scale": scale, "lowest": lowest}))
    return tuple(checks), values
