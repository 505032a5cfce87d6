"""Stability on a compliant sensor, and the lowest sensor stiffness that keeps it."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fts_analysis.analysis.checks import Check
from fts_analysis.analysis.linear import is_hurwitz
from fts_analysis.analysis.margins import first_loss
from fts_analysis.loops.compliant import CompliantLoop, with_stiffness
from fts_analysis.loops.composed import CompliantBase

LOWEST_SCALE = 1e-8  # the stiffness search goes down to this fraction of the case's
SCAN_RATIO = 1.5  # stiffness scan step: a stable pocket narrower than this may be missed


def compliant_eigenvalues(compliant: CompliantLoop) -> np.ndarray:
    return np.linalg.eigvals(compliant.linearize_at_rest()[0])


def lowest_stable_scale(compliant: CompliantLoop) -> float | None:
    """Smallest s such that the loop is stable on every sensor from s K_s up to K_s.

    The first loss of stability going down from 1 in steps of SCAN_RATIO (margins.first_loss),
    to 0.23% (1e-3 in log10). None where the loop is stable down to LOWEST_SCALE.
    """
    def stable(scale: float) -> bool:
        return is_hurwitz(compliant_eigenvalues(with_stiffness(compliant, scale)))

    return first_loss(stable, 1.0, LOWEST_SCALE, 1.0 / SCAN_RATIO, 2.3e-3)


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


@dataclass(frozen=True)
class PlantLinear:
    """A base part's linearization at rest under the continuous PD, set-point held:
    y' = a y + b_setpoint s + b_load F, F_b = c y + d_setpoint s + d_load F, with
    s = (x_d - x_0, x_d') the admittance's state (what sampled.discrete_system holds)."""

    a: np.ndarray
    b_setpoint: np.ndarray
    b_load: np.ndarray
    c: np.ndarray
    d_setpoint: np.ndarray
    d_load: np.ndarray


def compliant_plant(compliant: CompliantLoop, step: float = 1e-7) -> PlantLinear:
    """The compliant base (xi, q, xi', q') under the PD, by central differences."""
    base, loop = CompliantBase(compliant), compliant.loop
    m, rest = loop.m, base.rest()
    size = rest.size

    def outputs(x):
        y, s, f = x[:size], x[size:size + 2 * m], x[size + 2 * m:]
        q_d, dq_d = loop.setpoints(loop.x0 + s[:m], s[m:])
        rate, f_b = base.response(y, q_d, dq_d, f)
        return np.concatenate([rate, f_b])

    x0 = np.concatenate([rest, np.zeros(3 * m)])
    columns = [(outputs(x0 + step * e) - outputs(x0 - step * e)) / (2 * step)
               for e in np.eye(x0.size)]
    jac = np.column_stack(columns)
    top, bottom = jac[:size], jac[size:]
    cut = [size, size + 2 * m]
    return PlantLinear(*np.split(top, cut, axis=1), *np.split(bottom, cut, axis=1))
