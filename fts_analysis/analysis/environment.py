"""The loop coupled to its environment, and the environment stiffness margin.

The margin is the softest one-directional spring k n n^T at the load's point that
destabilizes the loop: for every direction n (the plane's for planar cases, the sphere's for
spatial ones, +1 for the 1-DOF loop) the first loss of stability in k from MARGIN_START up to
MARGIN_CAP (analysis/margins.first_loss), then the smallest over the directions, refined
around the worst. An isotropic spring is not enough: it pins the point and can hide the loss.
The spring is pure (no damping, no mass); the loop is the free one, continuous and, with
[implementation], sampled (the spring acts continuously on the plant between samples).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Callable

import numpy as np

from fts_analysis.analysis.checks import Check, capped_margin
from fts_analysis.analysis.linear import hurwitz_rows, is_hurwitz
from fts_analysis.analysis.margins import first_loss
from fts_analysis.analysis.ports import contact_label
from fts_analysis.analysis.result import complex_pairs
from fts_analysis.analysis.sampled import UNIT_CIRCLE_TOLERANCE, discrete_system, pd_pieces
from fts_analysis.analysis.spring_locus import locus_tests
from fts_analysis.analysis.spring_scan import SampledSpringLine
from fts_analysis.errors import CaseError
from fts_analysis.loops.environment import (
    Environment,
    contact_jacobian,
    couple_blocks,
    feedback_rows,
    port_rows,
    spring_along,
    translation_rows,
)

MARGIN_START = 1e-2  # [N/m] the scan's first spring
MARGIN_CAP = 1e8  # [N/m] the scan's last: "no loss up to the cap" above it
SCAN_RATIO = 1.5  # a stable pocket narrower than 50% in k may be passed over
PLANAR_DIRECTIONS = 18  # over the half circle (n and -n are one spring), then refined
SPHERE_DIRECTIONS = 40  # over the half sphere


@dataclass(frozen=True)
class CoupledLinear:
    """A way to ask "is the loop stable with this environment?" of one loop.

    ``stable_with(environment)`` and ``eigenvalues_with(environment)``: continuous (complex
    eigenvalues) or sampled (eigenvalues of the one-period map).
    """

    eigenvalues_with: Callable[[Environment], np.ndarray]
    sampled: bool
    axes: tuple  # the loop's task axes: the wrench the springs act in
    # continuous only: direction -> (A_0, Delta) with A(k) = A_0 + k Delta for the spring
    # k n n^T (the coupled matrix is linear in a massless spring's k), or None
    spring_line: Callable[[np.ndarray], tuple | None] | None = None
    # direction -> a batched test (springs k (j,) -> stable (j,) bools) that answers as
    # stable_with does, or None; None here: every spring is tested on its own
    spring_tests: Callable[[np.ndarray], Callable | None] | None = None

    @property
    def m(self) -> int:
        return len(self.axes)

    def stable_with(self, environment: Environment) -> bool:
        lam = self.eigenvalues_with(environment)
        if self.sampled:
            return bool(np.abs(lam).max() < 1.0 - UNIT_CIRCLE_TOLERANCE)
        return is_hurwitz(lam)

    def reference(self) -> "CoupledLinear":
        """The same coupling testing every spring on its own, re-assembled (the reference
        of the batched and the A_0 + k Delta routes)."""
        return replace(self, spring_line=None, spring_tests=None)


def rigid_coupling(loop, implementation=None) -> CoupledLinear:
    """The rigid loop's coupled linearization at rest, continuous or sampled."""
    blocks = loop.rest_blocks()
    c_p, c_v = port_rows(loop)
    jc = contact_jacobian(loop)
    n = loop.n

    def coupled(environment: Environment):
        rows = feedback_rows(environment, blocks, c_p, c_v, jc)
        return couple_blocks(blocks, rows), rows

    if implementation is None:
        def matrix(environment):
            return loop.state_matrices(coupled(environment)[0])[0]

        def eigenvalues(environment):
            return np.linalg.eigvals(matrix(environment))

        free = matrix(_spring(np.zeros(len(translation_rows(loop.axes))), 0.0, loop.axes))

        def spring_line(direction):
            return _spring_line(matrix, free, direction, loop.axes)

        return CoupledLinear(eigenvalues, False, loop.axes, spring_line,
                             _line_tests(spring_line))

    sampled_pd = implementation.pd_sample_time is not None
    pieces = pd_pieces(loop) if sampled_pd else None

    def one_period(environment):
        if sampled_pd and environment.mass:
            raise CaseError("environment.mass with implementation.pd_sample_time: the "
                            "mass couples to the held torque; not composed yet")
        new_blocks, rows = coupled(environment)
        return discrete_system(loop, implementation, new_blocks, rows[:, :2 * n], pieces)[0]

    def eigenvalues(environment):
        return np.linalg.eigvals(one_period(environment))

    result = CoupledLinear(eigenvalues, True, loop.axes)
    if sampled_pd:
        return result
    return replace(result, spring_tests=_sampled_tests(loop, implementation, result, one_period,
                                                       lambda e: coupled(e)[1]))


def _line_tests(spring_line):
    """The continuous batched test: decided from the spring's rank-one structure
    (analysis/spring_locus.py), else the eigenvalues of A_0 + k Delta for every k at once
    (the same matrices as the one-by-one test, so the same answers)."""
    def tests(direction):
        line = spring_line(direction)
        if line is None:
            return None
        free, delta = line
        return locus_tests(free, delta, MARGIN_CAP) or (
            lambda ks: hurwitz_rows(np.linalg.eigvals(free + ks[:, None, None] * delta)))
    return tests


def _sampled_tests(loop, implementation, coupled: CoupledLinear, one_period, rows_of):
    """The sampled batched test (analysis/spring_scan.py) around the reference one_period."""
    axes = loop.axes
    line = SampledSpringLine(loop, implementation, lambda d: rows_of(_spring(d, 1.0, axes)),
                             lambda d, k: one_period(_spring(d, k, axes)),
                             lambda d, k: coupled.stable_with(_spring(d, k, axes)))
    return line.tests


LINE_CHECK = 1e4  # [N/m]: the spring at which A(k) = A_0 + k Delta is checked
LINE_TOLERANCE = 1e-10  # relative to the largest entry of A(LINE_CHECK)


def _spring_line(matrix, free: np.ndarray, direction: np.ndarray, axes: tuple):
    """(A_0, Delta) of A(k) = A_0 + k Delta for the spring k n n^T: Delta = A(1) - A(0),
    checked against A(LINE_CHECK) itself; None where the check fails (not linear)."""
    delta = matrix(_spring(direction, 1.0, axes)) - free
    check = matrix(_spring(direction, LINE_CHECK, axes))
    if np.abs(free + LINE_CHECK * delta - check).max() > LINE_TOLERANCE * np.abs(check).max():
        return None
    return free, delta


def directions(axes: tuple, count: int | None = None) -> np.ndarray:
    """Unit spring directions (k, t) on the translations of the task ``axes``: one for 1-DOF,
    the half circle (planar), the half sphere (spatial, position)."""
    t = len(translation_rows(axes))
    if t == 1:
        return np.ones((1, 1))
    if t == 2:
        count = count or PLANAR_DIRECTIONS
        angles = np.pi * np.arange(count) / count
        return np.column_stack([np.cos(angles), np.sin(angles)])
    count = count or SPHERE_DIRECTIONS
    i = np.arange(count) + 0.5  # a Fibonacci lattice on the upper half sphere
    z = 1.0 - i / count
    phi = np.pi * (1.0 + 5.0**0.5) * i
    r = np.sqrt(1.0 - z * z)
    return np.column_stack([r * np.cos(phi), r * np.sin(phi), z])


def spring_margin(coupled: CoupledLinear, direction: np.ndarray,
                  ratio: float = SCAN_RATIO) -> float | None:
    """The largest k such that every spring k' n n^T up to it keeps the loop stable; None
    where every spring up to MARGIN_CAP does. 0.0 where even MARGIN_START destabilizes."""
    many = coupled.spring_tests(direction) if coupled.spring_tests is not None else None
    line = None
    if many is None and coupled.spring_line is not None:
        line = coupled.spring_line(direction)
    if many is not None:  # the scan's steps in batches; bisection one spring at a time
        def stable(k: float) -> bool:
            return bool(many(np.array([k]))[0])
    elif line is not None:  # the same test on A_0 + k Delta: no re-assembly per spring
        free, delta = line

        def stable(k: float) -> bool:
            return is_hurwitz(np.linalg.eigvals(free + k * delta))
    else:
        def stable(k: float) -> bool:
            return coupled.stable_with(_spring(direction, k, coupled.axes))

    return first_loss(stable, MARGIN_START, MARGIN_CAP, ratio, 1e-3, many, unstable_start=0.0)


def _spring(direction, k: float, axes: tuple) -> Environment:
    """The environment of a massless spring k n n^T alone, on the task ``axes``."""
    m = len(axes)
    return Environment(spring_along(direction, k, axes), np.zeros((m, m)), 0.0, axes=axes)


@dataclass(frozen=True)
class Margin:
    """The softest destabilizing spring: ``stiffness`` [N/m] (None: none up to ``cap``) and
    its ``direction`` (t,) in base axes; per scanned direction ``scan`` (k, t+1)."""

    stiffness: float | None
    direction: list | None
    cap: float
    scan: np.ndarray

    def to_json_dict(self) -> dict:
        return {"stiffness": self.stiffness, "direction": self.direction, "cap": self.cap,
                "directions_scanned": int(self.scan.shape[0])}


def environment_margin(coupled: CoupledLinear, count: int | None = None,
                       ratio: float = SCAN_RATIO, only: np.ndarray | None = None) -> Margin:
    """The environment stiffness margin over the directions (or along ``only``)."""
    dirs = directions(coupled.axes, count) if only is None else np.atleast_2d(only)
    rows = [[*d, _or_inf(spring_margin(coupled, d, ratio))] for d in dirs]
    if only is None and dirs.shape[1] == 2:  # refine the worst angle on a finer fan
        worst = dirs[int(np.argmin([r[-1] for r in rows]))]
        angle, step = np.arctan2(worst[1], worst[0]), np.pi / dirs.shape[0]
        for a in angle + step * np.linspace(-0.75, 0.75, 6):
            d = np.array([np.cos(a), np.sin(a)])
            rows.append([*d, _or_inf(spring_margin(coupled, d, ratio))])
    scan = np.array(rows)
    i = int(np.argmin(scan[:, -1]))
    if not np.isfinite(scan[i, -1]):
        return Margin(None, None, MARGIN_CAP, scan)
    return Margin(float(scan[i, -1]), scan[i, :-1].tolist(), MARGIN_CAP, scan)


def _or_inf(value: float | None) -> float:
    return np.inf if value is None else value


def coupled_eigenvalues(loop, environment: Environment, implementation=None) -> np.ndarray:
    """Eigenvalues of the loop coupled to ``environment`` (sampled: of the one-period map)."""
    return rigid_coupling(loop, implementation).eigenvalues_with(environment)


def environment_report(loop, case, environment: Environment | None) -> tuple[tuple, dict]:
    """``coupled_stable`` and ``environment_stiffness_margin`` with their numbers.

    The margin is always computed for the load's point; the checks appear with an
    [environment] (coupled stability; its stiffness below the margin) or with
    ``requirements.min_environment_stiffness`` (the margin at least that).
    """
    implementation = case.implementation
    minimum = (case.document.get("requirements") or {}).get("min_environment_stiffness")
    margins = {"continuous": environment_margin(rigid_coupling(loop))}
    if implementation is not None:
        margins["sampled"] = environment_margin(rigid_coupling(loop, implementation))
    binding = margins.get("sampled", margins["continuous"])
    values = {"point": contact_label(loop.contact), "cap": MARGIN_CAP,
              "margin": {k: v.to_json_dict() for k, v in margins.items()}}
    checks = []
    if environment is not None:
        checks.append(_coupled_check(loop, environment, implementation, values))
    if environment is not None or minimum is not None:
        checks.append(_margin_check(binding, environment, minimum, values["point"]))
    return tuple(checks), values


def _coupled_check(loop, environment, implementation, values: dict):
    lam = coupled_eigenvalues(loop, environment)
    stable = is_hurwitz(lam)
    values["coupled_eigenvalues"] = complex_pairs(lam)
    detail = f"with the {environment.kind}: largest real part {lam.real.max():.6g} 1/s"
    if implementation is not None:
        z = coupled_eigenvalues(loop, environment, implementation)
        radius = float(np.abs(z).max())
        values["sampled_coupled_eigenvalues"] = complex_pairs(z)
        values["sampled_max_abs_eigenvalue"] = radius
        stable = stable and radius < 1.0 - UNIT_CIRCLE_TOLERANCE
        detail += f"; sampled, largest |z| = {radius:.6g}"
    values["coupled_stable"] = bool(stable)
    return Check("coupled_stable", bool(stable), detail,
                 {"max_real_eig": float(lam.real.max()),
                  "max_abs_z": values.get("sampled_max_abs_eigenvalue")})


def _margin_check(margin: Margin, environment, minimum, point: str):
    given = None
    if environment is not None:
        rows = environment.translations
        k = environment.stiffness[np.ix_(rows, rows)]
        given = float(np.linalg.eigvalsh((k + k.T) / 2).max())
    found = ("no spring up to the cap " f"{margin.cap:g} N/m destabilizes"
             if margin.stiffness is None
             else f"softest destabilizing spring {margin.stiffness:.4g} N/m along "
                  f"{[round(v, 4) for v in margin.direction]}")
    # a capped search certifies every spring up to the cap, and nothing beyond it
    certified = margin.cap if margin.stiffness is None else margin.stiffness
    ok, against, beyond = True, [], []
    if given is not None:
        ok = given < certified or (margin.stiffness is None and given == margin.cap)
        against.append(f"the environment's stiffest direction {given:.4g} N/m")
        beyond += ["the environment's stiffness"] if margin.stiffness is None and not ok else []
    if minimum is not None:
        ok = ok and certified >= minimum
        against.append(f"the required minimum {minimum:g} N/m")
        beyond += ["the requirement"] if margin.stiffness is None and certified < minimum else []
    detail = f"at {point}: {found}; against " + " and ".join(against)
    if beyond:
        detail += (f"; {' and '.join(beyond)} lies beyond the scan's cap {margin.cap:g} N/m "
                   "(the margin is at least the cap), so it cannot be certified")
    values = {"margin": margin.stiffness, "direction": margin.direction,
              "environment_stiffness": given, "required": minimum, "cap": margin.cap}
    if margin.stiffness is None:
        values.update(capped_margin(margin.cap))
    return Check("environment_stiffness_margin", bool(ok), detail, values)
