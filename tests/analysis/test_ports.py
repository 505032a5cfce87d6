"""The contact port (analysis/ports.py) against a finite-difference linearization of the
nonlinear loop with the wrench applied at the point, and the point's twist from its own
kinematics."""

from __future__ import annotations

import numpy as np
import pytest

from fts_analysis import api
from fts_analysis.analysis.linear import frequency_response
from fts_analysis.analysis.ports import perceived_stiffness
from fts_analysis.case.document import load_case
from fts_analysis.loops.environment import port_rows


def planar_point(q: np.ndarray, lengths, link: int, distance: float) -> np.ndarray:
    """(p_x, p_y, the link's angle) of a point ``distance`` along link ``link`` (1-based)."""
    angles = np.cumsum(q)
    p = sum(length * np.array([np.cos(a), np.sin(a)])
            for length, a in zip(lengths[:link - 1], angles[:link - 1]))
    p = p + distance * np.array([np.cos(angles[link - 1]), np.sin(angles[link - 1])])
    return np.array([p[0], p[1], angles[link - 1]])


def point_jacobian_fd(q, lengths, link, distance, step=1e-7) -> np.ndarray:
    columns = [(planar_point(q + step * e, lengths, link, distance)
                - planar_point(q - step * e, lengths, link, distance)) / (2 * step)
               for e in np.eye(q.size)]
    return np.column_stack(columns)


@pytest.mark.parametrize("link, distance", [(1, 0.25), (2, 0.25), (3, 0.5)])
def test_port_transfer_function_matches_finite_differences(link, distance):
    case = load_case("paper-L", [f"load.contact_link={link}", f"load.contact_distance={distance}"])
    loop = api.closed_loop(case)
    a, b = loop.linearize_at_rest()
    c_v = port_rows(loop)[1]
    # independent route: central differences of the nonlinear rhs with the wrench at the point,
    # the output from the point's own planar kinematics
    a_fd, b_fd = loop.linearize(loop.rest_state(), np.zeros(3))
    n = loop.n
    c_fd = np.zeros_like(c_v)
    c_fd[:, n:2 * n] = point_jacobian_fd(loop.q0, case.robot.link_lengths, link, distance)
    omega = np.logspace(-2, 3, 40)
    g = frequency_response(a, b, c_v, np.zeros((3, 3)), omega)
    g_fd = frequency_response(a_fd, b_fd, c_fd, np.zeros((3, 3)), omega)
    scale = np.abs(g_fd).max(axis=(1, 2))[:, None, None]
    assert np.abs(g - g_fd).max(axis=None) < 1e-5 * scale.max()
    assert np.all(np.abs(g - g_fd) < 1e-5 * scale + 1e-12)


def test_tip_port_is_the_papers():
    loop = api.closed_loop(load_case("paper-L"))
    c_v = port_rows(loop)[1]
    jac = loop.model.kinematics(loop.q0).jacobian
    assert np.allclose(c_v[:, loop.n:2 * loop.n], jac, atol=1e-14)


def test_body_contacts_of_paper_l_are_not_passive_and_the_tip_is():
    """The issue's finding: with the right port, link 1 and mid link 2 are not passive."""
    def passive(overrides):
        result = api.analyze(load_case("paper-L", overrides))
        return next(c for c in result.checks if c.name == "passive")

    tip = passive([])
    assert tip.passed
    for link, distance in ((1, 0.25), (2, 0.25)):
        check = passive([f"load.contact_link={link}", f"load.contact_distance={distance}"])
        assert not check.passed
        assert check.values["relative"] < -0.5  # a sizeable fraction of the peak


def test_perceived_compliance_on_link_1_is_rank_one_with_a_negative_eigenvalue():
    """A point on link 1 moves with q1 only: C = J_c dq/dF has rank 1, and sym(C) has
    eigenvalues (u.v +- |u||v|)/2 for C = u v^T; the static displacement from the
    nonlinear equilibrium under a small wrench agrees with C."""
    case = load_case("paper-L", ["load.contact_link=1", "load.contact_distance=0.25"])
    loop = api.closed_loop(case)
    a, b = loop.linearize_at_rest()
    port = perceived_stiffness(loop, a, b)
    assert port.rank == 1 and port.stiffness is None
    u, s, vt = np.linalg.svd(port.compliance)
    uu, vv = u[:, 0] * s[0], vt[0]
    expected = sorted([(uu @ vv - np.linalg.norm(uu) * np.linalg.norm(vv)) / 2, 0.0,
                       (uu @ vv + np.linalg.norm(uu) * np.linalg.norm(vv)) / 2])
    got = np.linalg.eigvalsh((port.compliance + port.compliance.T) / 2)
    assert np.allclose(got, expected, atol=1e-9 * s[0])
    assert got[0] < -0.05  # m/N: the point gives way against a force in some direction
    # the nonlinear equilibrium: displacement of the point per unit wrench
    eps = 1e-3
    lengths = case.robot.link_lengths
    for k in range(3):
        f = np.zeros(3)
        f[k] = eps
        q_eq = loop.split(loop.equilibrium(f))[0]
        moved = (planar_point(q_eq, lengths, 1, 0.25) - planar_point(loop.q0, lengths, 1, 0.25))
        assert np.allclose(moved / eps, port.compliance[:, k], rtol=1e-3, atol=1e-7)
