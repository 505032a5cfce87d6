"""The closed loop of the 3-link planar arm fused into scalar code: the simulation's hot path.

CartesianLoop (loops/cartesian.py) writes the loop once for every robot model in NumPy, on
3-vectors and 3x3 matrices, where each operation costs a microsecond of dispatch. For the
3-link arm the same equations are written here on Python floats: the set-point map (the
closed-form inverse kinematics of PlanarArm), the plant (4) under the PD (25) with its
double-diagonalization damping, the measured F_b (5) and the admittance (24) or (28) with the
first-order q^ of (27), around the generated terms of generated/planar3_terms.py. Same equations,
same order of evaluation where it matters; tests/fast/test_planar3.py holds them to the
general loop to 1e-12 on random states and loads.

Covered: PlanarArm with 3 links as the controller's model and the plant (no [plant]), rigid
base, the load at the tip or at a contact point, (24), or (28) with the first-order solution
of (27). Everything else runs the general loop (``fused_loop`` returns None; fast/__init__.py).
"""

from __future__ import annotations

from math import acos, atan2, cos, sin, sqrt

import numpy as np

from fts_analysis.errors import ConfigurationError
from fts_analysis.fast.planar3_batch import batched_outputs
from fts_analysis.generated.planar3_terms import (
    planar3_admittance_terms,
    planar3_kinematics,
    planar3_plant_terms,
    planar3_terms,
)
from fts_analysis.models.planar_arm import SINGULAR_SINE
from fts_analysis.numerics.small import sqrtm_spd as _sqrtm_spd
from fts_analysis.numerics.small import symmetric_eigenvalues3


def fused_loop(loop) -> FusedPlanar3 | None:
    """The fused evaluation of ``loop``, or None where it does not cover the loop."""
    model = loop.model
    p = np.asarray(loop.p, dtype=float)
    if (model.n_joints != 3 or loop.plant_model is not None or loop.setpoint_map is not None
            or p.shape != (3, 3) or not np.array_equal(p, p.T)
            or loop.variant not in ("basic", "compensated")
            or (loop.variant == "compensated" and loop.solver != "first-order")):
        return None
    if loop.contact is not None:
        try:
            model.contact_point(loop.contact)
        except ConfigurationError:  # the general loop raises it where the load is applied
            return None
    return FusedPlanar3(loop)


def _flat(matrix) -> tuple:
    return tuple(float(v) for v in np.asarray(matrix, dtype=float).reshape(9))


def _inverse(a0, a1, a2, b0, b1, b2, c0, c1, c2):
    """The inverse of a 3x3 matrix (rows a, b, c) as a flat row-major tuple (small.inv)."""
    d0, d1, d2 = b1 * c2 - b2 * c1, b2 * c0 - b0 * c2, b0 * c1 - b1 * c0
    det = a0 * d0 + a1 * d1 + a2 * d2
    if det == 0.0:
        raise np.linalg.LinAlgError("Singular matrix")
    r = 1.0 / det
    return (d0 * r, (a2 * c1 - a1 * c2) * r, (a1 * b2 - a2 * b1) * r,
            d1 * r, (a0 * c2 - a2 * c0) * r, (a2 * b0 - a0 * b2) * r,
            d2 * r, (a1 * c0 - a0 * c1) * r, (a0 * b1 - a1 * b0) * r)


def _congruence(r: tuple, inverse: tuple) -> tuple:
    """Upper triangle of R X R for symmetric R (flat 3x3) and X (upper triangle, 6)."""
    x0, x1, x2, x4, x5, x8 = inverse
    r0, r1, r2, r3, r4, r5, r6, r7, r8 = r
    t0 = r0 * x0 + r1 * x1 + r2 * x2
    t1 = r0 * x1 + r1 * x4 + r2 * x5
    t2 = r0 * x2 + r1 * x5 + r2 * x8
    t3 = r3 * x0 + r4 * x1 + r5 * x2
    t4 = r3 * x1 + r4 * x4 + r5 * x5
    t5 = r3 * x2 + r4 * x5 + r5 * x8
    t6 = r6 * x0 + r7 * x1 + r8 * x2
    t7 = r6 * x1 + r7 * x4 + r8 * x5
    t8 = r6 * x2 + r7 * x5 + r8 * x8
    return (t0 * r0 + t1 * r3 + t2 * r6, t0 * r1 + t1 * r4 + t2 * r7, t0 * r2 + t1 * r5 + t2 * r8,
            t3 * r1 + t4 * r4 + t5 * r7, t3 * r2 + t4 * r5 + t5 * r8, t6 * r2 + t7 * r5 + t8 * r8)


def _symmetric_inverse(m0, m1, m2, m4, m5, m8):
    """The inverse of a symmetric 3x3 matrix from its upper triangle, as 6 entries."""
    d0, d1, d2 = m4 * m8 - m5 * m5, m2 * m5 - m1 * m8, m1 * m5 - m2 * m4
    det = m0 * d0 + m1 * d1 + m2 * d2
    if det == 0.0:
        raise np.linalg.LinAlgError("Singular matrix")
    r = 1.0 / det
    return d0 * r, d1 * r, d2 * r, (m0 * m8 - m2 * m2) * r, (m1 * m2 - m0 * m5) * r, (
        m0 * m4 - m1 * m1) * r


def damping_factors(s0, s1, s2, s4, s5, s8) -> tuple[float, float, float]:
    """(a, b, c) of the double-diagonalization damping D = 2 zeta (a M + b P - c P M^-1 P)
    (cartesian.double_diagonalization_damping), from the upper triangle of a symmetric
    matrix with the eigenvalues of M^-1 P (such as P^1/2 M^-1 P^1/2).

    With M = L L^T and S = L^-1 P L^-T, D = 2 zeta L S^1/2 L^T and, by Cayley-Hamilton
    (small.sqrtm_spd), S^1/2 = (sigma1 sigma3 I + (sigma1^2 - sigma2) S - S^2) / (sigma1 sigma2
    - sigma3), sigma_k the elementary symmetric functions of the square roots of the
    eigenvalues; L S L^T = P and L S^2 L^T = P M^-1 P give the form above.
    """
    largest, middle, smallest = symmetric_eigenvalues3(s0, s1, s2, s4, s5, s8)
    r1, r2, r3 = sqrt(max(largest, 0.0)), sqrt(max(middle, 0.0)), sqrt(max(smallest, 0.0))
    sigma1, sigma2, sigma3 = r1 + r2 + r3, r1 * r2 + r1 * r3 + r2 * r3, r1 * r2 * r3
    c = 1.0 / (sigma1 * sigma2 - sigma3)
    return sigma1 * sigma3 * c, (sigma1 * sigma1 - sigma2) * c, c


class FusedPlanar3:
    """CartesianLoop's evaluations of a covered 3-link loop (see the module docstring).

    The methods have CartesianLoop's signatures and results: ``rhs``, ``setpoints``,
    ``plant``, ``admittance``, ``measured_wrench``, ``joint_torque``, the batched
    ``sample_outputs``, and the sampled plant's ``plant_at`` (the terms at one state shared by
    its F_b reading, its pose and the first stage after it) and ``held_accelerations`` (q''
    alone, from the lean planar3_plant_terms).
    """

    def __init__(self, loop) -> None:
        model, imp = loop.model, loop.impedance
        self.model, self.elbow, self.negative = model, loop.elbow, loop.elbow == "up"
        self.params = tuple(float(v) for v in model.parameters)  # l (3), m (3), I (3), g
        self.lengths = self.params[:3]
        self.p = _flat(loop.p)
        self.d = None if loop.d is None else _flat(loop.d)
        self.two_zeta = 2.0 * float(loop.damping_ratio)
        # P^1/2 M^-1 P^1/2 has the eigenvalues of M^-1 P that the damping design needs
        self.root = _flat(_sqrtm_spd(np.asarray(loop.p, dtype=float)))
        self.root_diagonal = not np.any(np.asarray(loop.p)[~np.eye(3, dtype=bool)])
        r0, r4, r8 = self.root[0], self.root[4], self.root[8]
        self.root_outer = (r0 * r0, r0 * r4, r0 * r8, r4 * r4, r4 * r8, r8 * r8)
        self.inertia, self.damping = _flat(imp.inertia), _flat(imp.damping)
        self.stiffness = _flat(imp.stiffness)
        self.x0 = tuple(float(v) for v in loop.x0)
        self.compensated = loop.variant == "compensated"
        self.contact = None if loop.contact is None else model.contact_point(loop.contact)

    # --- the loop's pieces on floats ------------------------------------------------------
    def _inverse_kinematics(self, px: float, py: float, phi: float) -> tuple:
        """PlanarArm.inverse_kinematics (no guess, the loop's elbow) on floats; its errors."""
        l1, l2, l3 = self.lengths
        wx, wy = px - l3 * cos(phi), py - l3 * sin(phi)
        cos_q2 = (wx * wx + wy * wy - l1 * l1 - l2 * l2) / (2 * l1 * l2)
        if abs(cos_q2) > 1.0:
            return self._general_inverse_kinematics(px, py, phi)  # raises its error
        q2 = -acos(cos_q2) if self.negative else acos(cos_q2)
        q1 = atan2(wy, wx) - atan2(l2 * sin(q2), l1 + l2 * cos(q2))
        if abs(sin(q2)) < SINGULAR_SINE:
            return self._general_inverse_kinematics(px, py, phi)
        return q1, q2, phi - q1 - q2

    def _general_inverse_kinematics(self, px, py, phi) -> tuple:
        return tuple(self.model.inverse_kinematics(np.array([px, py, phi]),
                                                   elbow=self.elbow).tolist())

    def _kinematics(self, q_d) -> tuple:
        """(x, y, J, J^-1) at q_d: the tip's position and the Jacobian, flat."""
        x, y, _, *jac = planar3_kinematics(*q_d, *self.lengths)
        return x, y, jac, _inverse(*jac)

    def _setpoints(self, px, py, phi, vx, vy, vphi):
        """(q_d, q_d', kinematics at q_d): q_d = f^-1(x_d), q_d' = J^-1(q_d) x_d'."""
        q_d = self._inverse_kinematics(px, py, phi)
        x, y, _, *jac = planar3_kinematics(*q_d, *self.lengths)
        inverse = i0, i1, i2, i3, i4, i5, i6, i7, i8 = _inverse(*jac)
        return q_d, (i0 * vx + i1 * vy + i2 * vphi, i3 * vx + i4 * vy + i5 * vphi,
                     i6 * vx + i7 * vy + i8 * vphi), (x, y, jac, inverse)

    def _external(self, q, f0, f1, f2):
        """(tau_ext,b, tau_ext,m) of (2) at the contact (the plant writes the tip's inline)."""
        if not (f0 or f1 or f2):
            return (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
        link, distance = self.contact
        l1, l2, _ = self.lengths
        t1, t2 = q[0], q[0] + q[1]
        t3 = t2 + q[2]
        joints = ((0.0, 0.0), (l1 * cos(t1), l1 * sin(t1)))
        joints += ((joints[1][0] + l2 * cos(t2), joints[1][1] + l2 * sin(t2)),)
        angle = (t1, t2, t3)[link]
        px = joints[link][0] + distance * cos(angle)
        py = joints[link][1] + distance * sin(angle)
        tau_m = tuple(-(py - jy) * f0 + (px - jx) * f1 + f2 if i <= link else 0.0
                      for i, (jx, jy) in enumerate(joints))
        return (f0, f1, px * f1 - py * f0 + f2), tau_m

    def _damping_factors(self, inverse) -> tuple | None:
        """(a, b, c) of the damping design (damping_factors) from M^-1's upper triangle (6);
        None where D is given."""
        if self.d is not None:
            return None
        i0, i1, i2, i4, i5, i8 = inverse
        if self.root_diagonal:
            o0, o1, o2, o4, o5, o8 = self.root_outer
            return damping_factors(o0 * i0, o1 * i1, o2 * i2, o4 * i4, o5 * i5, o8 * i8)
        return damping_factors(*_congruence(self.root, inverse))

    def _joint_terms(self, q, dq) -> tuple:
        """What ``_plant`` reads at (q, q') whatever the set-point and the load: (every
        generated term (planar3_terms), M and M^-1 (upper triangles, 6 each), the damping
        factors of M)."""
        t = planar3_terms(*q, *dq, *self.params)
        mass = t[15], t[16], t[17], t[19], t[20], t[23]
        inverse = _symmetric_inverse(*mass)
        return t, mass, inverse, self._damping_factors(inverse)

    def _damping_times(self, mass, inverse, factors, v0, v1, v2) -> tuple:
        """D (q_d' - q') of (25): given, or 2 zeta (a M + b P - c P M^-1 P) with (a, b, c)
        the ``factors`` of M (damping_factors)."""
        if self.d is not None:
            d0, d1, d2, d3, d4, d5, d6, d7, d8 = self.d
            return (d0 * v0 + d1 * v1 + d2 * v2, d3 * v0 + d4 * v1 + d5 * v2,
                    d6 * v0 + d7 * v1 + d8 * v2)
        m0, m1, m2, m4, m5, m8 = mass
        i0, i1, i2, i4, i5, i8 = inverse
        a, b, c = factors
        p0, p1, p2, p3, p4, p5, p6, p7, p8 = self.p
        if self.root_diagonal:  # P diagonal
            u0, u1, u2 = p0 * v0, p4 * v1, p8 * v2
        else:
            u0 = p0 * v0 + p1 * v1 + p2 * v2
            u1 = p3 * v0 + p4 * v1 + p5 * v2
            u2 = p6 * v0 + p7 * v1 + p8 * v2
        w0 = c * (i0 * u0 + i1 * u1 + i2 * u2)
        w1 = c * (i1 * u0 + i4 * u1 + i5 * u2)
        w2 = c * (i2 * u0 + i5 * u1 + i8 * u2)
        if self.root_diagonal:
            w0, w1, w2 = p0 * w0, p4 * w1, p8 * w2
        else:
            w0, w1, w2 = (p0 * w0 + p1 * w1 + p2 * w2, p3 * w0 + p4 * w1 + p5 * w2,
                          p6 * w0 + p7 * w1 + p8 * w2)
        k = self.two_zeta
        return (k * (a * (m0 * v0 + m1 * v1 + m2 * v2) + b * u0 - w0),
                k * (a * (m1 * v0 + m4 * v1 + m5 * v2) + b * u1 - w1),
                k * (a * (m2 * v0 + m5 * v1 + m8 * v2) + b * u2 - w2))

    def _plant(self, q, dq, q_d, dq_d, f, joint=None):
        """(q'' of (4) under (25), F_b of (5)) as tuples; ``joint``: _joint_terms(q, dq)
        where the caller has it."""
        if joint is None:  # (inline: the continuous run's hot path)
            (x, y, _, j0, j1, j2, j3, j4, j5, j6, j7, j8, _, _, _, m0, m1, m2, _, m4, m5, _, _,
             m8, c0, c1, c2, c3, c4, c5, c6, c7, c8, h0, h1, h2, b0, b1, b2, g0, g1, g2, n0, n1,
             n2) = planar3_terms(*q, *dq, *self.params)
            mass = m0, m1, m2, m4, m5, m8
            inverse = _symmetric_inverse(m0, m1, m2, m4, m5, m8)
            factors = self._damping_factors(inverse)
        else:
            terms, mass, inverse, factors = joint
            (x, y, _, j0, j1, j2, j3, j4, j5, j6, j7, j8, _, _, _, _, _, _, _, _, _, _, _, _, c0,
             c1, c2, c3, c4, c5, c6, c7, c8, h0, h1, h2, b0, b1, b2, g0, g1, g2, n0, n1,
             n2) = terms
        f0, f1, f2 = f
        if self.contact is None and (f0 or f1 or f2):  # at the tip: (J_b^T F, J^T F)
            tb0, tb1, tb2 = f0, f1, -y * f0 + x * f1 + f2
            tau_m = (j0 * f0 + j3 * f1 + j6 * f2, j1 * f0 + j4 * f1 + j7 * f2,
                     j2 * f0 + j5 * f1 + j8 * f2)
        else:
            (tb0, tb1, tb2), tau_m = self._external(q, f0, f1, f2)
        a0, a1, a2 = self._accelerations(q, dq, q_d, dq_d, tau_m, mass, inverse, factors,
                                         h0, h1, h2, g0, g1, g2)
        return (a0, a1, a2), (tb0 - (c0 * a0 + c1 * a1 + c2 * a2) - b0 - n0,
                              tb1 - (c3 * a0 + c4 * a1 + c5 * a2) - b1 - n1,
                              tb2 - (c6 * a0 + c7 * a1 + c8 * a2) - b2 - n2)

    def _load_torques(self, q, jac, f) -> tuple:
        """tau_ext,m of (2) (3,): J^T F at the tip, or at the contact point."""
        f0, f1, f2 = f
        if self.contact is None:
            j0, j1, j2, j3, j4, j5, j6, j7, j8 = jac
            return (j0 * f0 + j3 * f1 + j6 * f2, j1 * f0 + j4 * f1 + j7 * f2,
                    j2 * f0 + j5 * f1 + j8 * f2)
        return self._external(q, f0, f1, f2)[1]

    def _accelerations(self, q, dq, q_d, dq_d, tau_m, mass, inverse, factors, h0, h1, h2, g0,
                       g1, g2) -> tuple:
        """q'' of (4) under (25) (3,) with the load's joint torques ``tau_m``, M and M^-1
        (upper triangles), the damping factors, C q' and g at (q, q')."""
        i0, i1, i2, i4, i5, i8 = inverse
        p0, p1, p2, p3, p4, p5, p6, p7, p8 = self.p
        e0, e1, e2 = q_d[0] - q[0], q_d[1] - q[1], q_d[2] - q[2]
        dv0, dv1, dv2 = self._damping_times(mass, inverse, factors, dq_d[0] - dq[0],
                                            dq_d[1] - dq[1], dq_d[2] - dq[2])
        tm0, tm1, tm2 = tau_m
        if self.root_diagonal:  # P diagonal
            u0, u1, u2 = p0 * e0 + dv0, p4 * e1 + dv1, p8 * e2 + dv2
        else:
            u0 = (p0 * e0 + p1 * e1 + p2 * e2) + dv0
            u1 = (p3 * e0 + p4 * e1 + p5 * e2) + dv1
            u2 = (p6 * e0 + p7 * e1 + p8 * e2) + dv2
        u0, u1, u2 = u0 + g0 + tm0 - h0 - g0, u1 + g1 + tm1 - h1 - g1, u2 + g2 + tm2 - h2 - g2
        return (i0 * u0 + i1 * u1 + i2 * u2, i1 * u0 + i4 * u1 + i5 * u2,
                i2 * u0 + i5 * u1 + i8 * u2)

    def _admittance(self, x_d, dx_d, q_d, dq_d, f_b, kin):
        """x_d'' of (24) or (28) (first-order (27)), every term at (q_d, q_d'), as a tuple;
        ``kin`` = (x, y, J, J^-1) at q_d."""
        (r0, r1, r2, c0, c1, c2, c3, c4, c5, c6, c7, c8, b0, b1, b2, n0, n1,
         n2) = planar3_admittance_terms(*q_d, *dq_d, *self.params)
        px, py, jac, (i0, i1, i2, i3, i4, i5, i6, i7, i8) = kin
        # Lambda_c = M_c J^-1; mu_1 x_d' = C_1 q_d' - Lambda_c J' q_d'
        k0 = c0 * i0 + c1 * i3 + c2 * i6
        k1 = c0 * i1 + c1 * i4 + c2 * i7
        k2 = c0 * i2 + c1 * i5 + c2 * i8
        k3 = c3 * i0 + c4 * i3 + c5 * i6
        k4 = c3 * i1 + c4 * i4 + c5 * i7
        k5 = c3 * i2 + c4 * i5 + c5 * i8
        k6 = c6 * i0 + c7 * i3 + c8 * i6
        k7 = c6 * i1 + c7 * i4 + c8 * i7
        k8 = c6 * i2 + c7 * i5 + c8 * i8
        w0 = f_b[0] + n0 + (b0 - (k0 * r0 + k1 * r1 + k2 * r2))
        w1 = f_b[1] + n1 + (b1 - (k3 * r0 + k4 * r1 + k5 * r2))
        w2 = f_b[2] + n2 + (b2 - (k6 * r0 + k7 * r1 + k8 * r2))
        # J_b^-T = [[1, 0, 0], [0, 1, 0], [y, -x, 1]] at the tip (x, y) of q_d
        a0, a1, a2, a3, a4, a5, a6, a7, a8 = self.inertia
        s0, s1, s2 = self._stiffness_term(x_d, jac)
        d0, d1, d2, d3, d4, d5, d6, d7, d8 = self.damping
        v0, v1, v2 = dx_d
        e0 = w0 - (d0 * v0 + d1 * v1 + d2 * v2) - s0
        e1 = w1 - (d3 * v0 + d4 * v1 + d5 * v2) - s1
        e2 = (py * w0 - px * w1 + w2) - (d6 * v0 + d7 * v1 + d8 * v2) - s2
        i0, i1, i2, i3, i4, i5, i6, i7, i8 = _inverse(
            a0 - k0, a1 - k1, a2 - k2, a3 - k3, a4 - k4, a5 - k5, a6 - (py * k0 - px * k3 + k6),
            a7 - (py * k1 - px * k4 + k7), a8 - (py * k2 - px * k5 + k8))
        return (i0 * e0 + i1 * e1 + i2 * e2, i3 * e0 + i4 * e1 + i5 * e2,
                i6 * e0 + i7 * e1 + i8 * e2)

    def _stiffness_term(self, x_d, jac) -> tuple:
        """K_d (x_d - x_0) for (24); K_d (x_d - x_0 + J (P - J^T K_d J)^-1 J^T K_d (x_d - x_0))
        for (28) with the first-order q^ of (27)."""
        k0, k1, k2, k3, k4, k5, k6, k7, k8 = self.stiffness
        e0, e1, e2 = x_d[0] - self.x0[0], x_d[1] - self.x0[1], x_d[2] - self.x0[2]
        if self.compensated:
            j0, j1, j2, j3, j4, j5, j6, j7, j8 = jac
            # G = J^T K_d (3x3)
            g0 = j0 * k0 + j3 * k3 + j6 * k6
            g1 = j0 * k1 + j3 * k4 + j6 * k7
            g2 = j0 * k2 + j3 * k5 + j6 * k8
            g3 = j1 * k0 + j4 * k3 + j7 * k6
            g4 = j1 * k1 + j4 * k4 + j7 * k7
            g5 = j1 * k2 + j4 * k5 + j7 * k8
            g6 = j2 * k0 + j5 * k3 + j8 * k6
            g7 = j2 * k1 + j5 * k4 + j8 * k7
            g8 = j2 * k2 + j5 * k5 + j8 * k8
            p0, p1, p2, p3, p4, p5, p6, p7, p8 = self.p
            i0, i1, i2, i3, i4, i5, i6, i7, i8 = _inverse(
                p0 - (g0 * j0 + g1 * j3 + g2 * j6), p1 - (g0 * j1 + g1 * j4 + g2 * j7),
                p2 - (g0 * j2 + g1 * j5 + g2 * j8), p3 - (g3 * j0 + g4 * j3 + g5 * j6),
                p4 - (g3 * j1 + g4 * j4 + g5 * j7), p5 - (g3 * j2 + g4 * j5 + g5 * j8),
                p6 - (g6 * j0 + g7 * j3 + g8 * j6), p7 - (g6 * j1 + g7 * j4 + g8 * j7),
                p8 - (g6 * j2 + g7 * j5 + g8 * j8))
            u0 = g0 * e0 + g1 * e1 + g2 * e2
            u1 = g3 * e0 + g4 * e1 + g5 * e2
            u2 = g6 * e0 + g7 * e1 + g8 * e2
            o0 = i0 * u0 + i1 * u1 + i2 * u2
            o1 = i3 * u0 + i4 * u1 + i5 * u2
            o2 = i6 * u0 + i7 * u1 + i8 * u2
            e0, e1, e2 = (e0 + (j0 * o0 + j1 * o1 + j2 * o2), e1 + (j3 * o0 + j4 * o1 + j5 * o2),
                          e2 + (j6 * o0 + j7 * o1 + j8 * o2))
        return (k0 * e0 + k1 * e1 + k2 * e2, k3 * e0 + k4 * e1 + k5 * e2,
                k6 * e0 + k7 * e1 + k8 * e2)

    # --- CartesianLoop's interface --------------------------------------------------------
    def setpoints(self, x_d: np.ndarray, dx_d: np.ndarray):
        """(q_d (3,), q_d' (3,)) as CartesianLoop.setpoints."""
        q_d, dq_d, _ = self._setpoints(*_floats(x_d), *_floats(dx_d))
        return np.array(q_d), np.array(dq_d)

    def plant(self, q, dq, q_d, dq_d, f_ext):
        """(q'' (3,), F_b (3,)) as CartesianLoop.plant."""
        ddq, f_b = self._plant(_floats(q), _floats(dq), _floats(q_d), _floats(dq_d),
                               _floats(f_ext))
        return np.array(ddq), np.array(f_b)

    def plant_at(self, q, dq):
        """(``plant`` at a fixed (q, q') as a function of (q_d, q_d', f_ext), the tip's pose
        (3,)), the terms at (q, q') computed once (CartesianLoop.plant_at)."""
        q, dq = _floats(q), _floats(dq)
        joint = self._joint_terms(q, dq)

        def plant(q_d, dq_d, f_ext):
            ddq, f_b = self._plant(q, dq, _floats(q_d), _floats(dq_d), _floats(f_ext), joint)
            return np.array(ddq), np.array(f_b)
        return plant, np.array(joint[0][:3])

    def held_accelerations(self, q_d, dq_d, f_ext):
        """q'' (3,) of ``plant`` as a function of y = (q, q') (6,), with q_d, q_d' and f_ext
        held (CartesianLoop.held_accelerations): the plant's terms alone, no F_b."""
        q_d, dq_d, f = _floats(q_d), _floats(dq_d), _floats(f_ext)
        loaded, params = any(f), self.params
        factors_of, load_torques, accelerations = (self._damping_factors, self._load_torques,
                                                   self._accelerations)

        def rate(y: np.ndarray) -> np.ndarray:
            q1, q2, q3, w1, w2, w3 = y.tolist()
            q, dq = (q1, q2, q3), (w1, w2, w3)
            v = planar3_plant_terms(q1, q2, q3, w1, w2, w3, *params)
            mass = v[9:15]
            inverse = _symmetric_inverse(*mass)
            tau_m = load_torques(q, v[:9], f) if loaded else (0.0, 0.0, 0.0)
            return np.array(accelerations(q, dq, q_d, dq_d, tau_m, mass, inverse,
                                          factors_of(inverse), *v[15:21]))
        return rate

    def joint_torque(self, q, dq, q_d, dq_d) -> np.ndarray:
        """The PD (25) with gravity compensation (3,), as CartesianLoop.joint_torque."""
        q, dq, q_d, dq_d = _floats(q), _floats(dq), _floats(q_d), _floats(dq_d)
        v = planar3_plant_terms(*q, *dq, *self.params)
        mass, (g0, g1, g2) = v[9:15], v[18:21]
        inverse = _symmetric_inverse(*mass)
        dv0, dv1, dv2 = self._damping_times(mass, inverse, self._damping_factors(inverse),
                                            dq_d[0] - dq[0],
                                            dq_d[1] - dq[1], dq_d[2] - dq[2])
        p0, p1, p2, p3, p4, p5, p6, p7, p8 = self.p
        e0, e1, e2 = q_d[0] - q[0], q_d[1] - q[1], q_d[2] - q[2]
        return np.array(((p0 * e0 + p1 * e1 + p2 * e2) + dv0 + g0,
                         (p3 * e0 + p4 * e1 + p5 * e2) + dv1 + g1,
                         (p6 * e0 + p7 * e1 + p8 * e2) + dv2 + g2))

    def admittance(self, x_d, dx_d, q_d, dq_d, f_b) -> np.ndarray:
        """x_d'' (3,) as CartesianLoop.admittance."""
        q_d = _floats(q_d)
        return np.array(self._admittance(_floats(x_d), _floats(dx_d), q_d, _floats(dq_d),
                                         _floats(f_b), self._kinematics(q_d)))

    def rhs(self, t: float, z: np.ndarray, f_ext: np.ndarray) -> np.ndarray:
        """z' (12,) as CartesianLoop.rhs."""
        q1, q2, q3, w1, w2, w3, px, py, phi, vx, vy, vphi = z.tolist()
        q_d, dq_d, kin = self._setpoints(px, py, phi, vx, vy, vphi)
        f = f_ext.tolist() if isinstance(f_ext, np.ndarray) else _floats(f_ext)
        ddq, f_b = self._plant((q1, q2, q3), (w1, w2, w3), q_d, dq_d, f)
        ddx = self._admittance((px, py, phi), (vx, vy, vphi), q_d, dq_d, f_b, kin)
        return np.array((w1, w2, w3, *ddq, vx, vy, vphi, *ddx))

    def measured_wrench(self, z: np.ndarray, f_ext: np.ndarray) -> np.ndarray:
        """F_b (3,) as CartesianLoop.measured_wrench."""
        return np.array(self._measured(z.tolist(), _floats(f_ext)))

    def _measured(self, z: list, f: tuple) -> tuple:
        q_d, dq_d, _ = self._setpoints(*z[6:12])
        return self._plant(z[0:3], z[3:6], q_d, dq_d, f)[1]

    def sample_outputs(self, states: np.ndarray, forces: np.ndarray):
        """(pose, x_d, F_b), each (N, 3), of the sampled states (N, 12) under forces (N, 3):
        batched over the samples (fast/planar3_batch.py), else sample by sample."""
        batched = batched_outputs(self, states, forces)
        if batched is not None:
            return batched
        rows, loads = states.tolist(), forces.tolist()
        lengths = self.lengths
        poses = np.array([planar3_kinematics(*z[0:3], *lengths)[:3] for z in rows])
        wrenches = np.array([self._measured(z, f) for z, f in zip(rows, loads)])
        return poses.reshape(-1, 3), states[:, 6:9].copy(), wrenches.reshape(-1, 3)


def _floats(v) -> tuple:
    return tuple(v.tolist()) if isinstance(v, np.ndarray) else tuple(float(x) for x in v)
