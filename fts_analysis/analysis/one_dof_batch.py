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

from fts_analysis.analysis.judging import STEP_SAMPLES
from fts_analysis.analysis.linear import STABILITY_TOLERANCE
from fts_analysis.generated.section3_forms import FUNCTIONS, PROOFS
from fts_analysis.numerics.quartic import quartic_roots, rightmost_root, routh_hurwitz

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


STRIDES = (50, 40, 20, 10, 5, 2, 1)  # fine samples of check's step response per coarse one
SPARSE = 160  # the stride of the first pass, which only finds errors above the limit
SPARSE_FIRST = 3  # its samples computed for every point; the others where none exceeds it
EARLY = 1000  # fine samples of the first window, resolving every pair; the rest resolves those
NEGLIGIBLE = 1e-10  # a pair whose bound |c| + |q| t e^(-slowest decay t) stays below it then
RESOLVED = 1.0  # coarse spacing times the fastest (non-negligible) root's modulus, at most
PEAK_SHARE = 0.75  # coarse peaks this close to the highest are refined
BLOCK = 1 << 18  # samples x points of one block (its (A, B) of 3 pairs: 12 MB)
NEWTON_STEPS = 3  # on the error's slope, from the parabola through a coarse peak


@dataclass(frozen=True)
class RequirementValues:
    """The default requirements' numbers at N points (NaN where the loop is not stable or not
    defined): the slowest decay ratio and the response error, as ``check`` computes them."""

    decay_ratio: np.ndarray
    response_error: np.ndarray
    horizon: np.ndarray


def desired_decay(m_d, d_d, k_d) -> np.ndarray:
    """Slowest decay rate [1/s] of M_d s^2 + D_d s + K_d (its roots, in closed form)."""
    sigma = d_d / (2.0 * m_d)
    square = sigma * sigma - k_d / m_d
    with np.errstate(invalid="ignore", divide="ignore"):
        slow = k_d / m_d / (sigma + np.sqrt(np.maximum(square, 0.0)))  # the slower real root
    return np.where(square > 0, slow, sigma)


def requirement_values(values: dict, variant: str, max_real_eig, stable, duration,
                       limit=None) -> RequirementValues:
    """``decay_rate``'s ratio and ``response_fidelity``'s error at N points (as
    analysis/requirements.py: decay_check, and fidelity_of over max(duration, 10 / the desired
    decay) with STEP_SAMPLES + 1 samples). ``values`` as in one_dof_verdicts, ``max_real_eig``
    and ``stable`` its results; every array broadcasts to the points' shape. With ``limit``
    (max_response_error) the error decides the check rather than being exact: a point whose
    error exceeds the limit already on every SPARSE-th sample (or on response_errors' coarse
    samples) gets that smaller value (enough to fail), and one whose coarse samples stay
    below PEAK_SHARE of the limit gets their largest (enough to pass; response_errors)."""
    m, m_d, d_d, k_d, p, d, max_real_eig, stable, duration, bar = np.broadcast_arrays(
        *(np.asarray(values[k], dtype=float) for k in PARAMETERS), max_real_eig, stable,
        duration, np.inf if limit is None else limit)
    with np.errstate(invalid="ignore", divide="ignore"):
        desired = desired_decay(m_d, d_d, k_d)
        ratio = np.where(np.isnan(max_real_eig), np.nan, -max_real_eig / desired)
        horizon = np.maximum(duration, 10.0 / desired)
    error = np.full(m.shape, np.nan)
    where = np.flatnonzero(stable)
    if where.size:
        modes = ErrorModes(*(np.ravel(x)[where] for x in (m, m_d, d_d, k_d, p, d)), variant)
        horizon_of = np.ravel(horizon)[where]
        exact = np.arange(where.size)
        bar_of = None if limit is None else np.ravel(bar)[where]
        if limit is not None:  # check's own samples: at least this error, so it fails
            sparse = _sparse_errors(modes, horizon_of, bar_of)
            above = sparse > bar_of
            error.reshape(-1)[where[above]] = sparse[above]
            exact = np.flatnonzero(~above)
            bar_of = bar_of[exact]
        error.reshape(-1)[where[exact]] = response_errors(modes.subset(exact),
                                                          horizon_of[exact], bar_of)
    return RequirementValues(ratio, error, horizon)


def _sparse_errors(modes: "ErrorModes", horizon: np.ndarray, limit: np.ndarray) -> np.ndarray:
    """max |g| on every SPARSE-th of check's samples (a lower bound of its error); a point
    already above ``limit`` on the first SPARSE_FIRST of them stops there (most failing
    points of a map do: their error's first peak is early)."""
    every = np.arange(horizon.size)
    best = _by_blocks(modes, horizon, every, 0, SPARSE, SPARSE_FIRST, refine=False)
    rest = np.flatnonzero(~(best > limit))
    if rest.size:
        best[rest] = np.maximum(best[rest], _by_blocks(
            modes, horizon, rest, SPARSE_FIRST * SPARSE, SPARSE,
            STEP_SAMPLES // SPARSE + 1 - SPARSE_FIRST, refine=False))
    return best


def response_errors(modes: "ErrorModes", horizon: np.ndarray,
                    limit: np.ndarray | None = None) -> np.ndarray:
    """max_k |g(t_k)| on t_k = k horizon / STEP_SAMPLES (check's samples), per point: g on
    a coarse subset of them, every stride-th (on the first EARLY samples the largest of
    STRIDES whose spacing resolves every pair, RESOLVED; after them the one that resolves
    the pairs not yet NEGLIGIBLE), then every coarse peak within PEAK_SHARE of the highest
    refined (the parabola through its samples, NEWTON_STEPS on g's slope, the two samples
    either side of the continuous peak).

    With ``limit`` (per point), only whether the error exceeds it is exact: a point whose
    coarse samples already exceed it gets their largest (the late samples are not
    computed), so does one whose late samples stay below the limit by _late_envelope, and
    only the coarse peaks within PEAK_SHARE of the limit are refined (a peak below them
    stays below the limit on the resolution that PEAK_SHARE assumes of a coarse peak: the
    one that leaves the lower peaks unrefined without a limit)."""
    fine = horizon / STEP_SAMPLES
    rates = modes.rates
    slowest = modes.sigma - np.sqrt(np.maximum(-modes.square, 0.0))
    bound = (np.abs(modes.c) + np.abs(modes.q) * horizon[:, None]) * np.exp(
        -slowest * EARLY * fine[:, None])
    late = np.where(bound > NEGLIGIBLE, rates, 0.0).max(axis=1)
    below = None if limit is None else _late_envelope(modes, horizon) < limit * (1.0 - 1e-9)
    best = np.zeros(horizon.shape)
    for first, stop, fastest in ((0, EARLY, rates.max(axis=1)), (EARLY, STEP_SAMPLES, late)):
        fits = RESOLVED / np.maximum(fastest * fine, 1e-300)
        stride = np.full(horizon.shape, STRIDES[-1])
        for option in STRIDES[-2::-1]:
            stride = np.where(fits >= option, option, stride)
        if limit is not None:  # decided: above the limit already, or the late samples below it
            stride = np.where((best > limit) | (below & (first == EARLY)), 0, stride)
        for option in STRIDES:
            chosen = np.flatnonzero(stride == option)
            if chosen.size:
                best[chosen] = np.maximum(best[chosen], _by_blocks(
                    modes, horizon, chosen, first, option, (stop - first) // option + 1,
                    limit=None if limit is None else limit[chosen]))
    return best


def _late_envelope(modes: "ErrorModes", horizon: np.ndarray) -> np.ndarray:
    """An upper bound of |g| on check's samples after the first EARLY (t >= t_E = EARLY
    horizon / STEP_SAMPLES), per point: |offset| plus each pair's envelope at t_E, which
    bounds it from there on, e^(-sigma t_E) sqrt(c^2 + q^2 / w^2) for an oscillating pair
    (|c cos w t + (q / w) sin w t| <= that amplitude), (|c| + |q| horizon) e^(-(sigma - u) t_E)
    otherwise (|A| <= e^(-(sigma - u) t), |B| <= t e^(-(sigma - u) t), w = i u); inf where
    some pair does not decay."""
    start = EARLY * horizon[:, None] / STEP_SAMPLES
    oscillating = modes.square > 0
    omega = np.sqrt(np.abs(modes.square))
    slowest = modes.sigma - np.where(oscillating, 0.0, omega)
    with np.errstate(divide="ignore", invalid="ignore"):
        amplitude = np.where(oscillating, np.hypot(modes.c, modes.q / omega),
                             np.abs(modes.c) + np.abs(modes.q) * horizon[:, None])
        envelope = np.abs(modes.offset) + (amplitude * np.exp(-slowest * start)).sum(axis=1)
    return np.where(np.all(slowest > 0, axis=1), envelope, np.inf)


def _by_blocks(modes, horizon, chosen, first: int, stride: int, count: int,
               refine: bool = True, limit: np.ndarray | None = None) -> np.ndarray:
    """_coarse_then_fine over the points ``chosen``, in blocks of BLOCK entries; ``limit``
    of each chosen point (or None)."""
    best = np.empty(chosen.size)
    size = max(1, BLOCK // count)
    for start in range(0, chosen.size, size):
        which = chosen[start:start + size]
        best[start:start + size] = _coarse_then_fine(
            modes.subset(which), horizon[which], first, stride, count, refine,
            None if limit is None else limit[start:start + size])
    return best


def _coarse_then_fine(modes: "ErrorModes", horizon, first: int, stride: int, count: int,
                      refine: bool, limit: np.ndarray | None = None) -> np.ndarray:
    """max |g| on check's samples first, first + stride, ... (``count`` of them), then with
    ``refine`` near every coarse peak within PEAK_SHARE of the highest, or with ``limit``
    near every one within PEAK_SHARE of the limit where none exceeds it (response_errors)."""
    fine = horizon / STEP_SAMPLES
    spacing = stride * fine
    gap = np.abs(modes.coarse(first * fine, spacing, count))
    best = gap.max(axis=1)
    if not refine:
        return best
    share = PEAK_SHARE * best if limit is None else np.where(best > limit, np.inf,
                                                             PEAK_SHARE * limit)
    padded = np.pad(gap, ((0, 0), (1, 1)), constant_values=-1.0)
    peak = (gap >= padded[:, :-2]) & (gap >= padded[:, 2:]) & (gap >= share[:, None])
    rows, j = np.nonzero(peak)
    sub = modes.subset(rows)
    left, middle, right = padded[rows, j], padded[rows, j + 1], padded[rows, j + 2]
    curve = left - 2.0 * middle + right
    shift = np.where((left >= 0) & (right >= 0) & (curve < 0),
                     0.5 * (left - right) / np.where(curve < 0, curve, -1.0), 0.0)
    start, step = first * fine[rows], spacing[rows]
    t = start + (j + shift) * step
    low = start + np.maximum(j - 1, 0) * step
    high = start + np.minimum(j + 1, count - 1) * step
    for _ in range(NEWTON_STEPS):
        slope, bend = sub.derivatives(t)
        t = np.clip(t - np.where(bend != 0, slope / np.where(bend != 0, bend, 1.0), 0.0),
                    low, high)
    k = np.floor(t / fine[rows])
    for near in (k, k + 1):
        near = np.clip(near, 0, STEP_SAMPLES)
        np.maximum.at(best, rows, np.abs(sub.at(near * fine[rows])))
    return best


def _cos_sin(sigma, square, t):
    """(A, B) = (e^(-sigma t) cos w t, e^(-sigma t) sin(w t) / w), w^2 = ``square`` of either
    sign, in real arithmetic for any damping: w^2 >= 0 through cos and sinc; w^2 < 0 (w = i u)
    through cosh u t and sinh(u t) / (u t) where u t < 1 (near a double root), else through
    the two exponentials e^((-sigma +- u) t); elementwise (broadcast), each entry through its
    own formulas only."""
    sigma, square, t = np.broadcast_arrays(sigma, square, t)
    under = square >= 0
    if under.all():
        return _oscillating(sigma, square, t)
    if not under.any():
        return _overdamped(sigma, square, t)
    a, b = np.empty(sigma.shape), np.empty(sigma.shape)
    a[under], b[under] = _oscillating(sigma[under], square[under], t[under])
    over = ~under
    a[over], b[over] = _overdamped(sigma[over], square[over], t[over])
    return a, b


def _oscillating(sigma, square, t):
    """_cos_sin where w^2 >= 0."""
    x = np.sqrt(square) * t
    decay = np.exp(-sigma * t)
    return decay * np.cos(x), decay * t * np.sinc(x / np.pi)


def _overdamped(sigma, square, t):
    """_cos_sin where w^2 < 0 (or NaN)."""
    omega = np.sqrt(np.abs(square))
    x = omega * t
    decay = np.exp(-sigma * t)
    small = np.minimum(x, 1.0)
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        sinhc = np.where(small > 0, np.sinh(small) / small, 1.0)
        slow, fast = np.exp((omega - sigma) * t), np.exp(-(omega + sigma) * t)
        near = x < 1.0
        return (np.where(near, decay * np.cosh(small), (slow + fast) / 2.0),
                np.where(near, decay * t * sinhc, (slow - fast) / (2.0 * omega)))


class ErrorModes:
    """g(t) = (x(t) - x_des(t)) / x_des(inf) of the 1-DOF loop's and the desired impedance's
    unit step responses, as ``offset`` plus three damped pairs c A(t) + q B(t), A and B as
    _cos_sin gives them for (sigma, w^2): the loop's x/F_ext = N(s) / Delta(s) (the Section III
    closed forms) as K_d N(0) / Delta(0) plus, for each real quadratic factor of Delta (roots
    l_a, l_b = -sigma +- i w), c = r_a + r_b and q = i w (r_a - r_b) with the residues
    r = K_d N(l) / (l Delta'(l)); the desired impedance's 1 - A - sigma B. Real arithmetic
    throughout; the loop's pairs follow from the residues, so an exactly repeated root of
    Delta gives NaN (the impedance's own double root, critical damping, does not)."""

    def __init__(self, m, m_d, d_d, k_d, p, d, variant: str, parts=None) -> None:
        if parts is not None:
            self.offset, self.sigma, self.square, self.c, self.q = parts
            return
        functions = _functions(variant)
        args = (m, m_d, d_d, k_d, p, d)
        a = [c * np.ones_like(m) for c in functions["characteristic"](*args)]
        n = [c * np.ones_like(m) for c in functions["numerator"](*args)]
        roots = quartic_roots(*a)  # pairs (0, 1) and (2, 3): each a real quadratic's roots
        value = (n[0][:, None] * roots + n[1][:, None]) * roots + n[2][:, None]
        slope = ((4.0 * a[0][:, None] * roots + 3.0 * a[1][:, None]) * roots
                 + 2.0 * a[2][:, None]) * roots + a[3][:, None]
        residues = k_d[:, None] * value / (roots * slope)
        sigma_d = d_d / (2.0 * m_d)
        half = (roots[:, ::2] - roots[:, 1::2]) / 2.0  # i w of each pair
        self.offset = k_d * n[2] / a[4] - 1.0  # g(inf): K_d x(inf) / F - 1
        self.sigma = np.column_stack([-(roots[:, ::2] + roots[:, 1::2]).real / 2.0, sigma_d])
        self.square = np.column_stack([-(half * half).real, k_d / m_d - sigma_d**2])
        self.c = np.column_stack([(residues[:, ::2] + residues[:, 1::2]).real,
                                  np.ones_like(m)])
        self.q = np.column_stack([(half * (residues[:, ::2] - residues[:, 1::2])).real,
                                  sigma_d])

    @property
    def rates(self) -> np.ndarray:
        """|l| of every pair's roots, (points, 3)."""
        return np.sqrt(np.abs(self.square + self.sigma**2))

    def subset(self, which) -> "ErrorModes":
        return ErrorModes(*[None] * 6, "", parts=(
            self.offset[which], self.sigma[which], self.square[which], self.c[which],
            self.q[which]))

    def at(self, t) -> np.ndarray:
        """g at one time per point, t (points,)."""
        cosine, sine = _cos_sin(self.sigma, self.square, t[:, None])
        return self.offset + (self.c * cosine + self.q * sine).sum(axis=1)

    def derivatives(self, t):
        """(g', g''): A' = -sigma A - w^2 B, B' = A - sigma B."""
        a, b = _cos_sin(self.sigma, self.square, t[:, None])
        sigma, square = self.sigma, self.square
        da, db = -sigma * a - square * b, a - sigma * b
        dda, ddb = -sigma * da - square * db, da - sigma * db
        return ((self.c * da + self.q * db).sum(axis=1),
                (self.c * dda + self.q * ddb).sum(axis=1))

    def coarse(self, start, spacing, count: int) -> np.ndarray:
        """g at t_j = start + j spacing, j = 0..count - 1, shape (points, count): each pair's
        v_j = c A(t_j) + q B(t_j) by the recurrence v_(j+1) = 2 A(h) v_j - e^(-2 sigma h)
        v_(j-1) (the trace and determinant of the addition theorems' step A(t + h) = A(t) A(h)
        - w^2 B(t) B(h), B(t + h) = B(t) A(h) + A(t) B(h), which gives v_1), pair by pair
        in rows of the points."""
        step_a, step_b = _cos_sin(self.sigma, self.square, spacing[:, None])
        a, b = (_cos_sin(self.sigma, self.square, start[:, None]) if start.any() else
                (np.ones(step_a.shape), np.zeros(step_a.shape)))  # at t = 0: 1 and 0
        values = np.empty((count,) + a.T.shape)  # (samples, pairs, points)
        values[0] = (self.c * a + self.q * b).T
        if count > 1:
            values[1] = (self.c * (a * step_a - self.square * step_b * b)
                         + self.q * (b * step_a + a * step_b)).T
        trace = np.ascontiguousarray(2.0 * step_a.T)
        determinant = np.exp(-2.0 * self.sigma.T * spacing)
        scratch = np.empty(values.shape[1:])
        for j in range(2, count):
            np.multiply(trace, values[j - 1], out=values[j])
            np.multiply(determinant, values[j - 2], out=scratch)
            values[j] -= scratch
        return (values.sum(axis=1) + self.offset).T
