"""The stiff integrator's Newton matrix along the load's path (simulation.py's Jacobian policy).

LSODA's BDF steps solve their implicit equations with a chord Newton iteration on the matrix
the ``jac`` callback returns; a matrix closer to the true Jacobian along the run converges in
fewer iterations and lets the step grow sooner. Under a step of the load F the loop moves from
rest z_0 toward its loaded equilibrium, which the rest linearization (A_0, B_0) predicts as
z_1 = z_0 - A_0^-1 B_0 F. With A_1 the Jacobian at z_1 (forward differences), the matrix at a
state y is the linear interpolation along that path:

    A(y) = A_0 + s (A_1 - A_0),   s = (y - z_0) . (z_1 - z_0) / |z_1 - z_0|^2, clipped to
    [S_MIN, S_MAX].

Measured (LSODA, rtol 1e-7, atol 1e-10, the 3 s step of each preset; right-hand sides with the
rest matrix -> with this one): arm6 1,283 -> 883, paper-L 809 -> 574, paper-H 1,341 -> 747,
ur5 732 -> 638; the matrix costs N + 1 right-hand sides once. The results are the same to the
integration tolerance (the matrix changes only how the implicit equations are iterated).
Forward differences instead of central ones (2 N) changed no count beyond its round-off
spread: mean over 40 loads F (1 + k 1e-14) arm6 879 -> 860 (23 of it the saved evaluations),
ur5 616 -> 580, paper-L 672 -> 657 (benchmarks/bench_urdf_loop.py --ensemble).
"""

from __future__ import annotations

import numpy as np

from fts_analysis.errors import FtsError
from fts_analysis.loops.cartesian import CartesianLoop

FD_STEP = 1e-6  # difference step [state units], as CartesianLoop.linearize
S_MIN, S_MAX = -1.0, 3.0  # how far along (and beyond) the predicted path A(y) extrapolates


def forward_differences(rhs, z: np.ndarray, f_ext: np.ndarray, step: float) -> np.ndarray:
    """d rhs/dz (N, N) of rhs(t, z, F) at (z, f_ext) by forward differences (N + 1 calls): a
    Newton matrix needs no more than their O(step) accuracy."""
    base = rhs(0.0, z, f_ext)
    columns = []
    for k in range(z.size):
        moved = z.copy()
        moved[k] += step
        columns.append((rhs(0.0, moved, f_ext) - base) / step)
    return np.column_stack(columns)


class LoadPathJacobian:
    """jac(t, y) = A_0 + s(y) (A_1 - A_0) along the predicted path rest -> loaded equilibrium.

    Parameters
    ----------
    rhs : callable rhs(t, z, f_ext) of the loop
    rest : ndarray (N,) the rest state z_0
    a_rest, b_rest : ndarray (N, N), (N, m) the linearization at rest
    force : ndarray (m,) the load
    """

    def __init__(self, rhs, rest: np.ndarray, a_rest: np.ndarray, b_rest: np.ndarray,
                 force: np.ndarray) -> None:
        self.rest, self.a_rest = rest, a_rest
        self.path = -np.linalg.solve(a_rest, b_rest @ force)  # z_1 - z_0
        self.scale = float(self.path @ self.path)
        loaded = rest + self.path
        self.delta = forward_differences(rhs, loaded, force, FD_STEP) - a_rest

    def __call__(self, t: float, y: np.ndarray, *args) -> np.ndarray:
        s = float((y - self.rest) @ self.path) / self.scale
        return self.a_rest + min(S_MAX, max(S_MIN, s)) * self.delta


def load_path_jacobian(loop, a_rest: np.ndarray, b_rest: np.ndarray | None,
                       force: np.ndarray):
    """The integrator's ``jac(t, y, *args)`` under ``force``: LoadPathJacobian for the rigid
    continuous loop of an arm (CartesianLoop, n > 1, where it was measured) under a load;
    else (the linear 1-DOF loop, composed loops), or where the
    prediction cannot be made, the constant rest matrix. Returns (jac, right-hand sides spent)."""
    constant = lambda t, y, *args: a_rest  # noqa: E731
    if (not isinstance(loop, CartesianLoop) or loop.n == 1 or b_rest is None
            or not np.any(force)):  # the 1-DOF loop is linear: its rest matrix is exact
        return constant, 0
    spent = a_rest.shape[0] + 1
    try:
        jacobian = LoadPathJacobian(loop.rhs, loop.rest_state(), a_rest, b_rest, force)
    except (FtsError, np.linalg.LinAlgError, FloatingPointError):
        return constant, spent
    if not (jacobian.scale > 0.0 and np.all(np.isfinite(jacobian.delta))):
        return constant, spent
    return jacobian, spent
