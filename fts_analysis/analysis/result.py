"""Analysis results: frozen dataclasses of plain NumPy arrays, serialisable to JSON as they are."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fts_analysis.analysis.checks import Check


def complex_pairs(values: np.ndarray) -> list[list[float]]:
    """Complex numbers as JSON-friendly ``[re, im]`` pairs."""
    return [[float(z.real), float(z.imag)] for z in np.asarray(values).ravel()]


def decibels(g: np.ndarray) -> np.ndarray:
    """20 log10 |g|, NaN where g is exactly 0 (a point that does not move: no magnitude to
    draw, and JSON has no -inf), without a divide-by-zero warning."""
    size = np.abs(np.asarray(g))
    with np.errstate(divide="ignore"):
        return np.where(size > 0, 20 * np.log10(np.where(size > 0, size, 1.0)), np.nan)


def db_list(g: np.ndarray) -> list:
    """decibels(g).T as nested lists, None where NaN (JSON null)."""
    values = decibels(g).T
    if not np.isnan(values).any():
        return values.tolist()
    return [[None if v != v else v for v in row] for row in values.tolist()]


@dataclass(frozen=True)
class FrequencyResponse:
    """Achieved and desired admittance x/F_ext per Cartesian axis.

    ``omega`` has shape (N,) [rad/s]; ``achieved`` and ``desired`` shape (N, axes), complex [m/N].
    ``achieved`` is None where the loop is not stable (``achieved_reason`` says why): an
    unstable loop has no frequency response to compare.
    """

    omega: np.ndarray
    achieved: np.ndarray | None
    desired: np.ndarray
    axes: tuple[str, ...]
    achieved_reason: str | None = None

    def to_json_dict(self) -> dict:
        def bode(g: np.ndarray) -> dict:
            return {
                "magnitude_db": db_list(g),
                "phase_deg": np.degrees(np.unwrap(np.angle(g), axis=0)).T.tolist(),
            }

        achieved = None if self.achieved is None else bode(self.achieved)
        return {"axes": list(self.axes), "omega": self.omega.tolist(),
                "achieved": achieved, "desired": bode(self.desired),
                "achieved_reason": self.achieved_reason}


@dataclass(frozen=True)
class AnalysisResult:
    """Everything ``analyze`` reports for one case.

    ``eigenvalues`` is complex, shape (n_states,); ``equilibrium`` maps names to offsets from
    x_0 (floats for 1-DOF, lists for Cartesian cases); ``effective_stiffness`` is the stiffness
    the loop achieves (None where the loop is undefined), ``desired_stiffness`` K_d.
    """

    kind: str
    name: str
    variant: str
    stable: bool
    eigenvalues: np.ndarray
    equilibrium: dict
    effective_stiffness: float | list | None
    desired_stiffness: float | list
    checks: tuple[Check, ...]
    frequency_response: FrequencyResponse | None
    extra: dict | None = None  # kind-specific plain data, merged into the JSON
    # why the equilibrium, effective stiffness and achieved response mean nothing (None: they do)
    not_meaningful: str | None = None
    # the sampled loop (with [implementation]): discrete eigenvalues z, its frequency response
    # up to Nyquist, and the linear step response of the loop as it runs (StepResponse)
    sampled_eigenvalues: np.ndarray | None = None
    sampled_frequency_response: FrequencyResponse | None = None
    step_response: object | None = None
    # what a reviewer must see although the checks pass (analysis/verdict.py DesignWarning)
    warnings: tuple = ()

    @property
    def passed(self) -> bool:
        """Stable and every check passed."""
        return self.stable and all(c.passed for c in self.checks)

    @property
    def verdict(self) -> str:
        """``pass``, ``warn`` (passed, with warnings) or ``fail``: what ``check`` gates on."""
        if not self.passed:
            return "fail"
        return "warn" if self.warnings else "pass"

    def to_json_dict(self) -> dict:
        fr = self.frequency_response
        return {
            "kind": self.kind,
            "name": self.name,
            "variant": self.variant,
            "stable": bool(self.stable),
            "passed": bool(self.passed),
            "verdict": self.verdict,
            "warnings": [w.to_json_dict() for w in self.warnings],
            "eigenvalues": complex_pairs(self.eigenvalues),
            "equilibrium": self.equilibrium,
            "effective_stiffness": self.effective_stiffness,
            "desired_stiffness": self.desired_stiffness,
            "checks": [c.to_json_dict() for c in self.checks],
            "frequency_response": fr.to_json_dict() if fr is not None else None,
            "not_meaningful": self.not_meaningful,
            **(self.extra or {}),
        }
