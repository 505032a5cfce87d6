"""The null-space modes of a redundant arm's loop (n > m), picked out of the eigenvalues.

The linearized loop has 2 n + 2 m eigenvalues; 2 (n - m) of them belong to self-motion: joint
motion that leaves the end effector in place, held by the PD (25) against the posture task of
the set-point map (loops/setpoint.py). A mode's null-space share is the part of its joint
kinetic energy v_q^H M v_q that lies in the null space, split M-orthogonally by the dynamically
consistent projector I - J_M^# J (J_M^# = M^-1 J^T (J M^-1 J^T)^-1) at q0; the 2 (n - m)
eigenvalues with the largest share are the null-space modes, and ``nullspace_stable`` asks them
to lie in the open left half-plane.
"""

from __future__ import annotations

import numpy as np

from fts_analysis.analysis.checks import Check


def nullspace_shares(loop, a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(eigenvalues (N,), null-space share of each mode's joint kinetic energy (N,), in [0, 1])."""
    n = loop.n
    kin, dyn = loop.model.terms(loop.q0, np.zeros(n))
    mass, jac = dyn.mass, kin.jacobian
    mass_inv_jt = np.linalg.solve(mass, jac.T)
    projector = np.eye(n) - mass_inv_jt @ np.linalg.solve(jac @ mass_inv_jt, jac)
    eigenvalues, vectors = np.linalg.eig(a)
    joint = vectors[:n]
    null = projector @ joint
    total = np.einsum("ik,ij,jk->k", joint.conj(), mass, joint).real
    share = np.einsum("ik,ij,jk->k", null.conj(), mass, null).real / np.maximum(total, 1e-300)
    return eigenvalues, np.clip(share, 0.0, 1.0)


def nullspace_modes(loop, a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The 2 (n - m) eigenvalues with the largest null-space share, and their shares."""
    eigenvalues, share = nullspace_shares(loop, a)
    picked = np.argsort(-share, kind="stable")[:2 * (loop.n - loop.m)]
    return eigenvalues[picked], share[picked]


def nullspace_check(loop, a: np.ndarray) -> Check:
    """``nullspace_stable``: the self-motion modes of a redundant arm decay."""
    modes, share = nullspace_modes(loop, a)
    worst = float(modes.real.max())
    ok = worst < 0.0
    listed = ", ".join(f"{z.real:.4g}{z.imag:+.4g}j ({s:.2f})" for z, s in zip(modes, share))
    return Check("nullspace_stable", ok,
                 f"{2 * (loop.n - loop.m)} null-space modes (null-space share of their joint "
                 f"kinetic energy): {listed}; largest real part {worst:.6g} 1/s",
                 {"max_real_eig": worst, "modes": [[float(z.real), float(z.imag)] for z in modes],
                  "shares": share.tolist()})
