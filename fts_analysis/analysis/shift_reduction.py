"""C (zI - Phi)^-1 Gamma at many z, with a sampled loop's delay line eliminated exactly.

A transport delay of d samples appends d m states to the one-period map Phi that only copy one
another: x_i+ = x_j, a row of Phi with a single 1 and no input (a "shift" state). Following
such copies back from shift state s reaches a state that is not one (its root r(s)) after
k(s) periods, so x_s = z^-k(s) x_r(s) in the frequency domain, and the response needs only
the other ("core") states:

    (z I - Phi_CC - sum_s Phi_Cs z^-k(s) e_r(s)^T) x_C = Gamma_C u,
    y = (C_C + sum_s C_s z^-k(s) e_r(s)^T) x_C,

a solve of the core's size (2 n + 2 m + filter + m) at each z instead of the full one (three
times larger and more with long delays; paper-L at 60 samples: 195 -> 15). Exact: the same
linear equations with the copies substituted. Without shift states it is the dense solve.
"""

from __future__ import annotations

import numpy as np


def shift_roots(phi: np.ndarray, gamma: np.ndarray) -> dict[int, tuple[int, int]]:
    """{shift state s: (root r(s), lag k(s))} of the states that only copy another one."""
    copies = {}
    for i in range(phi.shape[0]):
        row = phi[i]
        nonzero = np.flatnonzero(row)
        if nonzero.size == 1 and row[nonzero[0]] == 1.0 and not gamma[i].any():
            copies[i] = int(nonzero[0])
    roots = {}
    for s in copies:
        state, lag = s, 0
        while state in copies and lag <= len(copies):
            state, lag = copies[state], lag + 1
        if state not in copies:  # a cycle of copies stays in the core
            roots[s] = (state, lag)
    return roots


def discrete_response(phi: np.ndarray, gamma: np.ndarray, c: np.ndarray,
                      z: np.ndarray) -> np.ndarray:
    """C (z_k I - Phi)^-1 Gamma for every z_k: shape (len(z), outputs, inputs)."""
    roots = shift_roots(phi, gamma)
    if not roots:
        return dense_response(phi, gamma, c, z)
    core = np.array([i for i in range(phi.shape[0]) if i not in roots])
    where = {int(state): k for k, state in enumerate(core)}
    shifts = np.array(list(roots))
    lags = np.array([roots[s][1] for s in shifts])
    # the copies' columns folded onto their roots, one matrix per lag
    distinct = np.unique(lags)
    a_lag = np.zeros((distinct.size, core.size, core.size))
    c_lag = np.zeros((distinct.size, c.shape[0], core.size))
    for s, (root, lag) in roots.items():
        j = int(np.searchsorted(distinct, lag))
        a_lag[j][:, where[root]] += phi[core, s]
        c_lag[j][:, where[root]] += c[:, s]
    weights = z[:, None] ** (-distinct[None, :].astype(float))  # (len(z), lags)
    pencils = (z[:, None, None] * np.eye(core.size) - phi[np.ix_(core, core)]
               - np.einsum("zk,kij->zij", weights, a_lag))
    outputs = c[:, core] + np.einsum("zk,kij->zij", weights, c_lag)
    states = np.linalg.solve(pencils, np.broadcast_to(gamma[core], (z.size, core.size,
                                                                   gamma.shape[1])))
    return outputs @ states


def dense_response(phi: np.ndarray, gamma: np.ndarray, c: np.ndarray,
                   z: np.ndarray) -> np.ndarray:
    """The same by one solve of Phi's full size per z (the reference route)."""
    pencils = z[:, None, None] * np.eye(phi.shape[0]) - phi
    return c @ np.linalg.solve(pencils, np.broadcast_to(gamma, (z.size, *gamma.shape)))
