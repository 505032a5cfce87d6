"""The environment part ([environment]) and the environment stiffness margin, against
independent routes: the static closed form of a rank-one compliance, the root locus of the
spring's loop gain, and a 1-DOF sampled loop written out by hand in discrete time."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm

from fts_analysis import api
from fts_analysis.analysis.environment import (
    MARGIN_CAP,
    environment_margin,
    rigid_coupling,
)
from fts_analysis.analysis.ports import perceived_stiffness
from fts_analysis.case.document import load_case
from fts_analysis.loops.environment import port_rows
from tests.cli_runs import run_with_overrides


def run_cli(command, overrides):
    return run_with_overrides(command[0], command[1], overrides)

LINK1 = ["load.contact_link=1", "load.contact_distance=0.25"]


def test_link1_margin_is_the_static_loss_of_a_rank_one_compliance():
    """On link 1 the point gives way against some force directions: the spring k n n^T
    makes the static loop singular where 1 + k n^T C n = 0, so the margin is
    -1 / (smallest eigenvalue of sym C on the translations), along its eigenvector."""
    loop = api.closed_loop(load_case("paper-L", LINK1))
    a, b = loop.linearize_at_rest()
    c = perceived_stiffness(loop, a, b).compliance[:2, :2]
    w, v = np.linalg.eigh((c + c.T) / 2)
    assert w[0] < 0
    expected = -1.0 / w[0]
    margin = environment_margin(rigid_coupling(loop))
    assert expected * (1 - 2e-3) <= margin.stiffness <= expected * 1.01
    assert abs(abs(np.dot(margin.direction, v[:, 0])) - 1.0) < 5e-3


def root_locus_margin(a, b, c_p, direction) -> float:
    """Smallest k > 0 with 1 + k g(jw) = 0, g = n^T C_p (jw - A)^-1 B n: at w = 0 (static)
    or where g(jw) is real and negative, on a fine frequency grid refined by bisection."""
    t = direction.size
    n3 = np.zeros(c_p.shape[0])
    n3[:t] = direction

    def g(omega):
        return n3 @ c_p @ np.linalg.solve(1j * omega * np.eye(a.shape[0]) - a, b @ n3)

    candidates = []
    if g(0.0).real < 0:
        candidates.append(-1.0 / g(0.0).real)
    omega = np.logspace(-3, 5, 20000)
    values = np.array([g(w) for w in omega])
    for i in np.nonzero(np.sign(values[:-1].imag) != np.sign(values[1:].imag))[0]:
        lo, hi = omega[i], omega[i + 1]
        for _ in range(60):
            mid = np.sqrt(lo * hi)
            lo, hi = (mid, hi) if np.sign(g(mid).imag) == np.sign(g(lo).imag) else (lo, mid)
        value = g(lo)
        if value.real < 0:
            candidates.append(-1.0 / value.real)
    return min(candidates) if candidates else np.inf


@pytest.mark.parametrize("case, overrides", [("paper-L", LINK1),
                                             ("arm6", ["load.contact_frame=forearm_link"])])
def test_margin_agrees_with_the_root_locus(case, overrides):
    loop = api.closed_loop(load_case(case, overrides))
    margin = environment_margin(rigid_coupling(loop))
    assert margin.stiffness is not None
    a, b = loop.linearize_at_rest()
    expected = root_locus_margin(a, b, port_rows(loop)[0], np.asarray(margin.direction))
    assert margin.stiffness == pytest.approx(expected, rel=2e-3)


def one_dof_by_hand(case, k: float) -> np.ndarray:
    """The one-period map of the 1-DOF sampled loop on a spring k, written out directly.

    (13) is discretized exactly with F_b held; F_b = -tau (10) is read with the last held
    torque; the sampled PD holds tau = P (e - x) + D (e' - x') over each PD period while
    M x'' = tau - k x runs exactly. State (x, x', tau, e, e')."""
    mass, imp, impl = case.mass, case.impedance, case.implementation
    loop = api.closed_loop(case)
    p, d = float(loop.p[0, 0]), float(loop.d[0, 0])
    period, h = impl.sample_time, impl.pd_sample_time
    steps = int(round(period / h))

    def hold(a, b, span):
        block = np.zeros((3, 3))
        block[:2, :2], block[:2, 2] = a, b
        full = expm(block * span)
        return full[:2, :2], full[:2, 2]

    inertia = imp.inertia - mass
    phi_a, gamma_a = hold(np.array([[0, 1], [-imp.stiffness / inertia, -imp.damping / inertia]]),
                          np.array([0, 1 / inertia]), period)
    phi_p, gamma_p = hold(np.array([[0, 1], [-k / mass, 0]]), np.array([0, 1 / mass]), h)
    columns = []
    for start in np.eye(5):
        x, tau, s = start[:2], start[2], start[3:]
        s = phi_a @ s + gamma_a * (-tau)
        for _ in range(steps):
            tau = p * (s[0] - x[0]) + d * (s[1] - x[1])
            x = phi_p @ x + gamma_p * tau
        columns.append(np.concatenate([x, [tau], s]))
    return np.column_stack(columns)


def test_one_dof_sampled_spring_margin_matches_the_discrete_loop_by_hand():
    case = load_case("one-dof", ["implementation.sample_time=0.001",
                                 "implementation.pd_sample_time=0.0005"])

    def radius(k):
        return np.abs(np.linalg.eigvals(one_dof_by_hand(case, k))).max()

    lo, hi = 1.0, 1.0
    while radius(hi) < 1.0:
        lo, hi = hi, hi * 2
    for _ in range(60):
        mid = np.sqrt(lo * hi)
        lo, hi = (mid, hi) if radius(mid) < 1.0 else (lo, mid)
    margin = environment_margin(rigid_coupling(api.closed_loop(case), case.implementation))
    assert margin.stiffness == pytest.approx(lo, rel=2e-3)
    # and the library's coupled map has the hand-built map's spectrum at a soft spring
    from fts_analysis.loops.environment import Environment

    soft = Environment(np.full((1, 1), 1e4), np.zeros((1, 1)))
    lam = rigid_coupling(api.closed_loop(case), case.implementation).eigenvalues_with(soft)
    by_hand = np.linalg.eigvals(one_dof_by_hand(case, 1e4))
    assert np.sort_complex(lam[np.abs(lam) > 1e-9]) == pytest.approx(
        np.sort_complex(by_hand[np.abs(by_hand) > 1e-9]), abs=1e-9)


def test_continuous_tip_of_paper_l_has_no_margin_up_to_the_cap():
    """The tip port is passive: no spring up to the cap destabilizes the continuous loop."""
    margin = environment_margin(rigid_coupling(api.closed_loop(load_case("paper-L"))))
    assert margin.stiffness is None and margin.cap == MARGIN_CAP


def test_check_fails_an_environment_beyond_the_margin():
    # the free-space step response of this sampled loop overshoots by 0.35 of K_d^-1 F
    # (response_fidelity, issue 12): relaxed here, where the environment margin is the point
    sampled = ["implementation.sample_time=0.001", "implementation.pd_sample_time=0.0005",
               "environment.kind=wall", "environment.normal=[0.0, 1.0]",
               "requirements.max_response_error=0.4"]
    soft = run_cli(["check", "paper-L"], [*sampled, "environment.stiffness=1e5"])
    stiff = run_cli(["check", "paper-L"], [*sampled, "environment.stiffness=1e7"])
    assert soft.exit_code == 0, soft.output
    assert stiff.exit_code == 1
    assert "[FAIL] coupled_stable" in stiff.output
    assert "[FAIL] environment_stiffness_margin" in stiff.output


def test_required_minimum_environment_stiffness():
    low = run_cli(["check", "paper-L"], [*LINK1, "requirements.min_environment_stiffness=100"])
    high = run_cli(["check", "paper-L"], [*LINK1, "requirements.min_environment_stiffness=1000"])
    assert "[pass] environment_stiffness_margin" in low.output
    assert "[FAIL] environment_stiffness_margin" in high.output and high.exit_code == 1


@pytest.mark.parametrize("key, value, message", [
    ("environment.normal", "[1.0, 0.0, 0.0]", "environment.normal"),
    ("environment.stiffness", "[1.0, 2.0]", "environment.stiffness"),
    ("environment.kind", "glue", "environment.kind"),
    ("environment.damping", "-1.0", "environment.damping"),
])
def test_bad_environment_input(key, value, message):
    overrides = ["environment.kind=wall"] if key == "environment.normal" else []
    result = run_cli(["analyze", "paper-L"],
                     [*overrides, "environment.stiffness=100.0", f"{key}={value}"]
                     if key != "environment.stiffness" else [f"{key}={value}"])
    assert result.exit_code == 2
    assert message in result.output


def test_sweep_over_environment_stiffness(tmp_path):
    """Sweeps take environment.* keys: on link 1 the coupled loop is stable below the static
    margin (329 N/m along the worst direction) and not above it."""
    from fts_analyze.cli import app

    from tests.cli_runs import runner

    out = tmp_path / "sweep.csv"
    result = runner.invoke(app, ["sweep", "paper-L", "--set", LINK1[0], "--set", LINK1[1],
                                 "--set", "environment.kind=wall",
                                 "--set", "environment.normal=[0.92, 0.39]",
                                 "--set", "environment.stiffness=1.0",
                                 "--grid", "environment.stiffness=100:1000:2",
                                 "--csv", str(out), "--quiet"])
    assert result.exit_code in (0, 1), result.output
    rows = out.read_text().splitlines()
    header = rows[0].split(",")
    column = header.index("coupled_stable")
    assert [r.split(",")[column] for r in rows[1:]] == ["1", "0"]
