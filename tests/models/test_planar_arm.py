"""PlanarArm against two independent routes: a sympy floating-base Lagrangian, and Newton-Euler."""

import numpy as np
import pytest
import sympy as sp

from fts_analysis.case.sections import Contact
from fts_analysis.errors import ConfigurationError
from fts_analysis.models import PlanarArm

LENGTHS = (0.5, 0.4, 0.3)
MASSES = (1.0, 1.7, 0.6)
INERTIAS = (0.02, 0.05, 0.01)
G = 9.81


def floating_base_lagrangian(lengths, masses, inertias, g):
    """Callables for M_bar, bias h_bar, g_bar and the generalized force of a point wrench,
    from T and U of the arm on a free planar base (x_b, y_b, phi_b), evaluated at base rest."""
    n = len(lengths)
    base = sp.symbols("x_b y_b phi_b")
    q = sp.symbols(f"q1:{n + 1}")
    coords = (*base, *q)
    vels = sp.symbols(f"v1:{n + 4}")
    t = sp.Symbol("t")
    paths = {c: sp.Function(f"f{i}")(t) for i, c in enumerate(coords)}

    def world(p):  # base-frame point -> world
        c, s = sp.cos(base[2]), sp.sin(base[2])
        return sp.Matrix([base[0] + c * p[0] - s * p[1], base[1] + s * p[0] + c * p[1]])

    angles, joint, centres = [], sp.Matrix([0, 0]), []
    for k in range(n):
        angles.append(sum(q[: k + 1]))
        u = sp.Matrix([sp.cos(angles[k]), sp.sin(angles[k])])
        centres.append(world(joint + lengths[k] / 2 * u))
        joint = joint + lengths[k] * u
    to_path = dict(paths)
    from_path = {sp.diff(paths[c], t): v for c, v in zip(coords, vels)}
    kinetic, potential = 0, 0
    for k in range(n):
        velocity = sp.diff(centres[k].subs(to_path), t).subs(from_path)
        omega = sp.diff((base[2] + angles[k]).subs(to_path), t).subs(from_path)
        kinetic += masses[k] * (velocity.T * velocity)[0] / 2 + inertias[k] * omega**2 / 2
        potential += masses[k] * g * centres[k][1]
    kinetic = kinetic.subs({paths[c]: c for c in coords})
    qv = sp.Matrix(vels)
    mass = sp.hessian(kinetic, vels)
    grad_v = sp.Matrix([sp.diff(kinetic, v) for v in vels])
    bias = grad_v.jacobian(coords) * qv - sp.Matrix([sp.diff(kinetic, c) for c in coords])
    gravity = sp.Matrix([sp.diff(potential, c) for c in coords])
    at_rest = {base[0]: 0, base[1]: 0, base[2]: 0, vels[0]: 0, vels[1]: 0, vels[2]: 0}
    joint_vels = vels[3:]

    def point_force(link, distance):
        u = sp.Matrix([sp.cos(angles[link]), sp.sin(angles[link])])
        origin = sp.Matrix([0, 0])
        for k in range(link):
            origin = origin + lengths[k] * sp.Matrix([sp.cos(angles[k]), sp.sin(angles[k])])
        p = world(origin + distance * u)
        jac = sp.Matrix.vstack(p.jacobian(coords), sp.Matrix([[sp.diff(base[2] + angles[link], c)
                                                                for c in coords]]))
        return sp.lambdify([q], jac.T.subs(at_rest), "numpy")

    lam = lambda e: sp.lambdify([q, joint_vels], e.subs(at_rest), "numpy")  # noqa: E731
    return lam(mass), lam(bias), lam(gravity), point_force


@pytest.fixture(scope="module")
def reference():
    return floating_base_lagrangian(LENGTHS, MASSES, INERTIAS, G)


@pytest.fixture(scope="module")
def arm():
    return PlanarArm(LENGTHS, MASSES, gravity=G, link_inertias=INERTIAS)


def random_states(count, seed=1):
    rng = np.random.default_rng(seed)
    return [(rng.uniform(-np.pi, np.pi, 3), rng.uniform(-3, 3, 3), rng.uniform(-10, 10, 3))
            for _ in range(count)]


@pytest.mark.parametrize(("q", "dq", "ddq"), random_states(6))
def test_terms_match_the_sympy_floating_base_lagrangian(reference, arm, q, dq, ddq):
    mass_bar, bias_bar, gravity_bar, point_force = reference
    m_bar = np.array(mass_bar(q, dq), float)
    h_bar = np.array(bias_bar(q, dq), float).ravel()
    g_bar = np.array(gravity_bar(q, dq), float).ravel()
    tol = dict(rtol=0, atol=1e-10)
    # both routes: the sympy-generated closed form (3 links) and the generic NumPy one
    for dyn in (arm.dynamics(q, dq), arm._dynamics_numpy(q, dq)):
        assert_terms_equal(dyn, m_bar, h_bar, g_bar, tol)
    f_ext = np.array([2.0, -1.5, 0.3])
    for contact, (link, distance) in ((None, (2, LENGTHS[2])), (Contact(2, 0.1), (1, 0.1))):
        generalized = np.array(point_force(link, distance)(q), float) @ f_ext
        tau_b, tau_m = arm.external_torques(q, f_ext, contact)
        np.testing.assert_allclose(tau_b, generalized[:3], **tol)
        np.testing.assert_allclose(tau_m, generalized[3:], **tol)
        # (5), with every term from the Lagrangian
        expected = generalized[:3] - m_bar[:3, 3:] @ ddq - h_bar[:3] - g_bar[:3]
        np.testing.assert_allclose(arm.base_wrench(q, dq, ddq, f_ext, contact), expected, **tol)


def assert_terms_equal(dyn, m_bar, h_bar, g_bar, tol):
    n = dyn.mass.shape[0]
    np.testing.assert_allclose(dyn.mass, m_bar[3:, 3:], **tol)
    np.testing.assert_allclose(dyn.coupling, m_bar[:3, 3:], **tol)
    np.testing.assert_allclose(dyn.bias, h_bar[3:], **tol)
    np.testing.assert_allclose(dyn.base_bias, h_bar[:3], **tol)
    np.testing.assert_allclose(dyn.gravity, g_bar[3:], **tol)
    np.testing.assert_allclose(dyn.base_gravity, g_bar[:3], **tol)
    assert dyn.coupling.shape == (3, n)


def test_two_link_arm_terms_match_the_lagrangian():
    lengths, masses, inertias = (0.7, 0.3), (2.0, 0.5), (0.1, 0.0)
    mass_bar, bias_bar, gravity_bar, _ = floating_base_lagrangian(lengths, masses, inertias, G)
    arm = PlanarArm(lengths, masses, gravity=G, link_inertias=inertias)
    rng = np.random.default_rng(11)
    for _ in range(3):
        q, dq = rng.uniform(-3, 3, 2), rng.uniform(-3, 3, 2)
        assert_terms_equal(arm.dynamics(q, dq), np.array(mass_bar(q, dq), float),
                           np.array(bias_bar(q, dq), float).ravel(),
                           np.array(gravity_bar(q, dq), float).ravel(), dict(rtol=0, atol=1e-10))


def test_generated_code_is_up_to_date():
    from fts_analysis.symbolic.planar_codegen import TARGET, generate

    assert TARGET.read_text() == generate(), "run python -m fts_analysis.symbolic.planar_codegen"


def test_generated_kinematics_match_the_numpy_route(arm):
    q, dq, _ = random_states(1, seed=9)[0]
    fast, slow = arm.kinematics(q, dq), arm._kinematics_numpy(q, dq)
    for name in ("x", "jacobian", "base_jacobian", "jdot_qdot"):
        np.testing.assert_allclose(getattr(fast, name), getattr(slow, name), atol=1e-13)


def centre_positions(q, lengths):
    """Link centres and absolute angles, written out independently of PlanarArm."""
    points, angle, origin = [], 0.0, np.zeros(2)
    angles = []
    for qk, lk in zip(q, lengths):
        angle += qk
        u = np.array([np.cos(angle), np.sin(angle)])
        points.append(origin + lk / 2 * u)
        angles.append(angle)
        origin = origin + lk * u
    return np.array(points), np.array(angles), origin


@pytest.mark.parametrize(("q", "dq", "ddq"), random_states(6, seed=7))
def test_base_wrench_is_the_newton_euler_momentum_balance(arm, q, dq, ddq):
    # Accelerations of the centres by a 4th-order finite difference along
    # q(t) = q + dq t + ddq t^2/2
    h = 1e-3
    steps = [-2, -1, 0, 1, 2]
    weights = np.array([-1, 16, -30, 16, -1]) / (12 * h * h)
    samples = [centre_positions(q + dq * s * h + ddq * (s * h) ** 2 / 2, LENGTHS)
               for s in steps]
    p_dd = sum(w * s[0] for w, s in zip(weights, samples))
    theta_dd = sum(w * s[1] for w, s in zip(weights, samples))
    p, _, tip = centre_positions(q, LENGTHS)
    m = np.array(MASSES)
    f_ext = np.array([0.7, 2.0, -0.4])
    weights_f = np.stack([np.zeros(3), -m * G], axis=1)
    linear_rate = (m[:, None] * p_dd).sum(axis=0)
    angular_rate = (m * (p[:, 0] * p_dd[:, 1] - p[:, 1] * p_dd[:, 0])).sum() + np.dot(
        INERTIAS, theta_dd)
    moment_ext = tip[0] * f_ext[1] - tip[1] * f_ext[0] + f_ext[2]
    moment_weights = (p[:, 0] * weights_f[:, 1] - p[:, 1] * weights_f[:, 0]).sum()
    expected = np.array([
        f_ext[0] + weights_f[:, 0].sum() - linear_rate[0],
        f_ext[1] + weights_f[:, 1].sum() - linear_rate[1],
        moment_ext + moment_weights - angular_rate,
    ])
    np.testing.assert_allclose(arm.base_wrench(q, dq, ddq, f_ext), expected, rtol=0, atol=1e-7)


def test_static_base_wrench_is_the_weight():
    arm = PlanarArm([0.5, 0.5, 0.5], [1.0, 1.0, 1.0])
    q = np.array([np.pi / 4, -np.pi / 2, np.pi / 4])
    p, _, _ = centre_positions(q, [0.5] * 3)
    f_b = arm.base_wrench(q, np.zeros(3), np.zeros(3))
    np.testing.assert_allclose(f_b, [0.0, -3 * 9.81, -9.81 * p[:, 0].sum()], atol=1e-12)
    np.testing.assert_allclose(f_b, -arm.dynamics(q, np.zeros(3)).base_gravity, atol=1e-14)


@pytest.mark.parametrize(("contact", "point_index"), [(None, "tip"), (Contact(2, 0.25), 1)])
def test_static_contact_force_adds_r_cross_f(contact, point_index):
    arm = PlanarArm([0.5, 0.5, 0.5], [1.0, 1.0, 1.0])
    q = np.array([0.3, 0.8, -0.5])
    centres, _, tip = centre_positions(q, [0.5] * 3)
    r = tip if point_index == "tip" else centres[point_index]
    f = np.array([3.0, -2.0, 0.0])
    zero = np.zeros(3)
    delta = arm.base_wrench(q, zero, zero, f, contact) - arm.base_wrench(q, zero, zero)
    np.testing.assert_allclose(delta, [3.0, -2.0, r[0] * -2.0 - r[1] * 3.0], atol=1e-12)


def test_forward_dynamics_solves_eq_4(arm):
    q, dq, _ = random_states(1, seed=3)[0]
    tau = np.array([1.0, -2.0, 0.5])
    f = np.array([0.2, 0.1, 0.05])
    ddq = arm.forward_dynamics(q, dq, tau, f)
    dyn = arm.dynamics(q, dq)
    _, tau_m = arm.external_torques(q, f)
    np.testing.assert_allclose(dyn.mass @ ddq + dyn.bias + dyn.gravity, tau + tau_m, atol=1e-12)


def test_kinematics_jacobian_and_jdot_by_finite_differences(arm):
    q, dq, _ = random_states(1, seed=5)[0]
    h = 1e-6
    kin = arm.kinematics(q, dq)
    numeric = np.column_stack([(arm.kinematics(q + h * e).x - arm.kinematics(q - h * e).x) / (2 * h)
                               for e in np.eye(3)])
    np.testing.assert_allclose(kin.jacobian, numeric, atol=1e-8)
    jdot = (arm.kinematics(q + h * dq).jacobian - arm.kinematics(q - h * dq).jacobian) / (2 * h)
    np.testing.assert_allclose(kin.jdot_qdot, jdot @ dq, atol=1e-7)


@pytest.mark.parametrize("elbow", ["up", "down"])
def test_inverse_kinematics_round_trip(elbow):
    arm = PlanarArm([0.5, 0.5, 0.5], [1.0, 1.0, 1.0])
    q = np.array([np.pi / 4, -np.pi / 2, np.pi / 4]) * (1 if elbow == "up" else -1)
    back = arm.inverse_kinematics(arm.kinematics(q).x, elbow=elbow)
    np.testing.assert_allclose(back, q, atol=1e-12)


def test_inverse_kinematics_errors():
    arm = PlanarArm([0.5, 0.5, 0.5], [1.0, 1.0, 1.0])
    with pytest.raises(ConfigurationError, match=r"out of reach: the wrist is 2.5 m"):
        arm.inverse_kinematics([3.0, 0.0, 0.0])
    with pytest.raises(ConfigurationError, match=r"Jacobian J is singular"):
        arm.inverse_kinematics([1.5, 0.0, 0.0])
    with pytest.raises(ConfigurationError, match=r"expected \"up\" or \"down\""):
        arm.inverse_kinematics([1.0, 0.0, 0.0], elbow="sideways")


@pytest.mark.parametrize(("kwargs", "message"), [
    (dict(link_lengths=[0.5, -1], link_masses=[1, 1]), r"link_lengths = \[0.5, -1.0\]"),
    (dict(link_lengths=[0.5, 1], link_masses=[1]), r"link_masses has 1 entries; expected 2"),
    (dict(link_lengths=[0.5], link_masses=[0.0]), r"link_masses = \[0.0\]: every entry"),
])
def test_bad_arm_parameters(kwargs, message):
    with pytest.raises(ConfigurationError, match=message):
        PlanarArm(**kwargs)


def test_bad_contacts():
    arm = PlanarArm([0.5, 0.5, 0.5], [1.0, 1.0, 1.0])
    with pytest.raises(ConfigurationError, match=r"contact link = 4: expected a link from 1 to 3"):
        arm.external_torques(np.zeros(3), np.ones(3), Contact(4, 0.1))
    with pytest.raises(ConfigurationError, match=r"contact distance = 0.7 m: expected 0 to 0.5 m"):
        arm.external_torques(np.zeros(3), np.ones(3), Contact(1, 0.7))


def test_base_gravity_jacobian_by_finite_differences(arm):
    q = np.array([0.4, -1.1, 0.7])
    h, zero = 1e-6, np.zeros(3)
    numeric = np.column_stack([
        (arm.dynamics(q + h * e, zero).base_gravity - arm.dynamics(q - h * e, zero).base_gravity)
        / (2 * h) for e in np.eye(3)])
    np.testing.assert_allclose(arm.base_gravity_jacobian(q), numeric, atol=1e-7)
