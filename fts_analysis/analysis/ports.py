"""The contact port: the wrench at the contact paired with the twist of the contact point.

The paper's passivity argument pairs F_ext with x' at the tip. A base sensor feels a contact
anywhere on the arm, and there the power pair is the wrench at the point with the point's own
twist: planar (f_x, f_y, m_z) with (p_x', p_y', the link's angular rate); spatial, force and
moment in base axes with the point's linear and angular velocity. With tau_ext,m = J_c^T F the
twist is J_c q', so the port's output rows are J_c = (d tau_ext,m / dF)^T on q' (and J_c on q
for the point's displacement). At the tip J_c = J and the port is the paper's.

The perceived static stiffness is the inverse of the port's DC compliance C = J_c dq/dF. On a
link nearer the base than the last one, J_c has rank below m (the point moves with the joints
before it only): C is singular and the stiffness infinite in some directions, so the
compliance's eigenvalues are reported too. A negative eigenvalue of sym(C) means a direction
in which the point gives way against the force: a one-directional spring there destabilizes
the loop statically at k = -1 / (n^T C n).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fts_analysis.analysis.checks import Check
from fts_analysis.analysis.linear import PASSIVITY_TOLERANCE, positive_real_test
from fts_analysis.loops.environment import contact_jacobian, port_rows

RANK_TOLERANCE = 1e-9  # singular values of C below this fraction of the largest count as zero


def contact_label(contact) -> str:
    """Where the load acts, in words: 'the tip', 'link 2, 0.25 m from its joint', ..."""
    if contact is None:
        return "the tip"
    if hasattr(contact, "link"):
        return f"link {contact.link}, {contact.distance:g} m from its joint"
    point = ", ".join(f"{v:g}" for v in contact.point)
    return f"frame {contact.frame} at ({point}) m"


def port_passivity_check(a, b, c_v, eigenvalues, contact, refine: bool = True) -> Check:
    """``passive``: the contact port F -> point twist is positive real (numerical test)."""
    test = positive_real_test(a, b, c_v, np.zeros((c_v.shape[0], b.shape[1])), eigenvalues,
                              refine)
    where = contact_label(contact)
    port = "F_ext -> x'" if contact is None else f"wrench -> twist at {where}"
    if not test.stable:
        detail = "not passive: the loop is not asymptotically stable"
    else:
        detail = (f"min eig of Re G(jw), {port}: {test.min_hermitian_eig:.3g} at "
                  f"w = {test.at_omega:.4g} rad/s (tolerance {test.tolerance:.2g}, "
                  f"{PASSIVITY_TOLERANCE:g} of the peak dissipation)")
    peak = test.tolerance / PASSIVITY_TOLERANCE
    return Check("passive", test.passive, detail,
                 {"min_hermitian_eig": test.min_hermitian_eig, "at_omega": test.at_omega,
                  "relative": test.min_hermitian_eig / peak if peak > 0 else None,
                  "port": "tip" if contact is None else where})


@dataclass(frozen=True)
class PerceivedStiffness:
    """The static stiffness felt at the contact point, and the desired impedance's there.

    compliance (m, m): C = J_c dq/dF at DC; rank: its numerical rank. stiffness: C^-1 where
    C has full rank, else None. ``*_sym_eigs``: eigenvalues of the symmetric part,
    ``*_skew_norm``: the 2-norm of the skew part. ``desired_compliance``: the impedance (19)
    felt at the point, J_c J^-1 K_d^-1 J^-T J_c^T (what a tip-sensor loop with exact joint
    torques would give there; K_d itself at the tip).
    """

    compliance: np.ndarray
    rank: int
    stiffness: np.ndarray | None
    desired_compliance: np.ndarray

    def to_json_dict(self) -> dict:
        def sym_eigs(x):
            return np.linalg.eigvalsh((x + x.T) / 2).tolist()

        def skew(x):
            return float(np.linalg.norm((x - x.T) / 2, 2))

        out = {"rank": self.rank, "compliance": self.compliance.tolist(),
               "compliance_sym_eigs": sym_eigs(self.compliance),
               "compliance_skew_norm": skew(self.compliance),
               "desired_compliance": self.desired_compliance.tolist(),
               "desired_compliance_sym_eigs": sym_eigs(self.desired_compliance),
               "stiffness": None, "stiffness_sym_eigs": None, "stiffness_skew_norm": None}
        if self.stiffness is not None:
            out.update(stiffness=self.stiffness.tolist(),
                       stiffness_sym_eigs=sym_eigs(self.stiffness),
                       stiffness_skew_norm=skew(self.stiffness))
        return out

    def summary(self) -> str:
        d = self.to_json_dict()

        def listed(values):
            return "[" + ", ".join(f"{v:.4g}" for v in values) + "]"

        if self.stiffness is not None:
            return (f"stiffness sym eigenvalues {listed(d['stiffness_sym_eigs'])}, skew part "
                    f"{d['stiffness_skew_norm']:.3g}")
        return (f"compliance rank {self.rank} of {self.compliance.shape[0]} (rigid in the other "
                f"directions): sym eigenvalues {listed(d['compliance_sym_eigs'])} m/N, skew "
                f"part {d['compliance_skew_norm']:.3g}")


def perceived_stiffness(loop, a: np.ndarray, b: np.ndarray) -> PerceivedStiffness:
    """The port's static stiffness from the linearization (A, B) at rest (see the class)."""
    c_p = port_rows(loop)[0]
    compliance = c_p @ -np.linalg.solve(a, b)
    singular = np.linalg.svd(compliance, compute_uv=False)
    rank = int(np.sum(singular > RANK_TOLERANCE * max(singular[0], 1e-300)))
    stiffness = np.linalg.inv(compliance) if rank == compliance.shape[0] else None
    return PerceivedStiffness(compliance, rank, stiffness, desired_point_compliance(loop))


def desired_point_compliance(loop) -> np.ndarray:
    """J_c J^-1 K_d^-1 J^-T J_c^T at q0, shape (m, m); J^# for a redundant arm."""
    jac = loop.model.kinematics(loop.q0).jacobian
    jc = contact_jacobian(loop)
    mapped = jc @ loop.setpoint_inverse(jac)
    return mapped @ np.linalg.solve(loop.impedance.stiffness, mapped.T)
