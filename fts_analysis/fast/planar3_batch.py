"""The 3-link loop's sampled outputs (pose, x_d, F_b) for all samples of a run at once.

After an integration the simulation needs F_b (5) at each of its (typically 3,001) samples:
the set-point map, the plant's terms and the PD's double-diagonalization damping at every
sampled state. Here they run as NumPy operations over the samples, in CartesianLoop's own
steps (inverse kinematics, J^-1 x_d', D = 2 zeta L (L^-1 P L^-T)^1/2 L^T, (4), (5)), with the
generated closed forms of generated/planar3_terms.py evaluated on arrays (the same code, NumPy's
cos and sin, which equal math's here). ``batched_outputs`` returns None wherever a sample would need
the general route's error handling (out of reach, singular, not finite): the caller then takes the
per-sample route, which raises what the loop raises.
"""

from __future__ import annotations

import types
from math import acos, atan2

import numpy as np

from fts_analysis.generated import planar3_terms as generated
from fts_analysis.models.planar_arm import SINGULAR_SINE

_ARRAY_GLOBALS = {**vars(generated), "cos": np.cos, "sin": np.sin}
_terms = types.FunctionType(generated.planar3_terms.__code__, _ARRAY_GLOBALS)
_kinematics = types.FunctionType(generated.planar3_kinematics.__code__, _ARRAY_GLOBALS)


def _columns(values, count: int) -> np.ndarray:
    """The generated tuple (constants and arrays) as an array (len(values), count)."""
    return np.array([np.broadcast_to(np.asarray(v, dtype=float), (count,)) for v in values])


def _matrices(rows: np.ndarray) -> np.ndarray:
    """(9, N) row-major entries -> (N, 3, 3)."""
    return rows.T.reshape(-1, 3, 3)


def _setpoints(fused, x_d: np.ndarray, dx_d: np.ndarray):
    """(q_d (N, 3), q_d' (N, 3)) or None where a sample is out of reach or singular."""
    l1, l2, l3 = fused.lengths
    px, py, phi = x_d.T
    wx, wy = px - l3 * np.cos(phi), py - l3 * np.sin(phi)
    cos_q2 = (wx * wx + wy * wy - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    if not np.all(np.abs(cos_q2) <= 1.0):
        return None
    # math's acos and atan2, not NumPy's (which differ in the last bit for ~8% of
    # arguments): F_b's slope in q_d is about P, so a bit of q_d is ~1e-12 of F_b
    q2 = np.array([acos(c) for c in cos_q2.tolist()])
    q2 = -q2 if fused.negative else q2
    if np.any(np.abs(np.sin(q2)) < SINGULAR_SINE):
        return None
    first = np.array([atan2(b, a) for b, a in zip(wy.tolist(), wx.tolist())])
    q1 = first - np.array([atan2(b, a) for b, a in zip((l2 * np.sin(q2)).tolist(),
                                                       (l1 + l2 * np.cos(q2)).tolist())])
    q_d = np.column_stack([q1, q2, phi - q1 - q2])
    jac = _matrices(_columns(_kinematics(*q_d.T, l1, l2, l3), len(q_d))[3:])
    return q_d, np.linalg.solve(jac, dx_d[:, :, None])[:, :, 0]


def _damping(fused, mass: np.ndarray) -> np.ndarray:
    """D (N, 3, 3) of (25): given, or the double diagonalization against each M."""
    if fused.d is not None:
        return np.broadcast_to(np.array(fused.d).reshape(3, 3), mass.shape)
    p = np.array(fused.p).reshape(3, 3)
    chol = np.linalg.cholesky(mass)
    chol_inv = np.linalg.inv(chol)
    values, vectors = np.linalg.eigh(chol_inv @ p @ np.swapaxes(chol_inv, 1, 2))
    root = (vectors * np.sqrt(np.maximum(values, 0.0))[:, None, :]) @ np.swapaxes(vectors, 1, 2)
    return fused.two_zeta * chol @ root @ np.swapaxes(chol, 1, 2)


def _external(fused, q: np.ndarray, x, jac: np.ndarray, forces: np.ndarray):
    """(tau_ext,b (N, 3), tau_ext,m (N, 3)) of (2) at the tip or the contact point."""
    f0, f1, f2 = forces.T
    if fused.contact is None:
        tau_b = np.column_stack([f0, f1, -x[1] * f0 + x[0] * f1 + f2])
        return tau_b, np.einsum("nki,nk->ni", jac, forces)
    link, distance = fused.contact
    l1, l2, _ = fused.lengths
    theta = np.cumsum(q, axis=1)
    joints = [np.zeros((len(q), 2))]
    for k, length in enumerate((l1, l2)):
        joints.append(joints[-1] + length * np.column_stack([np.cos(theta[:, k]),
                                                             np.sin(theta[:, k])]))
    point = joints[link] + distance * np.column_stack([np.cos(theta[:, link]),
                                                       np.sin(theta[:, link])])
    tau_m = np.zeros_like(q)
    for i in range(link + 1):
        lever = point - joints[i]
        tau_m[:, i] = -lever[:, 1] * f0 + lever[:, 0] * f1 + f2
    tau_b = np.column_stack([f0, f1, point[:, 0] * f1 - point[:, 1] * f0 + f2])
    return tau_b, tau_m


def batched_outputs(fused, states: np.ndarray, forces: np.ndarray):
    """(pose, x_d, F_b), each (N, 3), of states (N, 12) under forces (N, 3); None where the
    per-sample route must decide (see the module docstring)."""
    if not (np.all(np.isfinite(states)) and np.all(np.isfinite(forces))):
        return None
    q, dq, x_d, dx_d = states[:, 0:3], states[:, 3:6], states[:, 6:9], states[:, 9:12]
    try:
        setpoints = _setpoints(fused, x_d, dx_d)
        if setpoints is None:
            return None
        q_d, dq_d = setpoints
        v = _columns(_terms(*q.T, *dq.T, *fused.params), len(q))
        jac, mass, coupling = _matrices(v[3:12]), _matrices(v[15:24]), _matrices(v[24:33])
        bias, base_bias, gravity, base_gravity = v[33:36].T, v[36:39].T, v[39:42].T, v[42:45].T
        p = np.array(fused.p).reshape(3, 3)
        tau = ((q_d - q) @ p.T + np.einsum("nij,nj->ni", _damping(fused, mass), dq_d - dq)
               + gravity)
        tau_b, tau_m = _external(fused, q, v[0:2], jac, forces)
        ddq = np.linalg.solve(mass, (tau + tau_m - bias - gravity)[:, :, None])[:, :, 0]
    except np.linalg.LinAlgError:
        return None
    wrench = tau_b - np.einsum("nij,nj->ni", coupling, ddq) - base_bias - base_gravity
    if not np.all(np.isfinite(wrench)):
        return None
    return v[0:3].T.copy(), x_d.copy(), wrench
