"""The batched environment-margin scans against the one-spring-at-a-time reference: the same
scan answers and margins on random designs, continuous and sampled, and the batched one-period
maps against discrete_system's own (analysis/spring_scan.py, analysis/margins.py)."""

from __future__ import annotations

import zlib

import numpy as np
import pytest

from fts_analysis import api
from fts_analysis.analysis.environment import environment_margin, rigid_coupling
from fts_analysis.analysis.margins import first_loss, scan_steps
from fts_analysis.case.document import load_case
from fts_analysis.case.sections import PLANAR_TASK


def test_scan_steps_are_the_values_the_one_by_one_scan_tests():
    seen = []

    def stable(value):
        seen.append(value)
        return True

    assert first_loss(stable, 1e-2, 1e8, 1.5, 1e-3) is None
    assert seen == scan_steps(1e-2, 1e8, 1.5) and seen[-1] == 1e8
    assert scan_steps(1.0, 1e-3, 1 / 1.02)[-1] == 1e-3 and scan_steps(1.0, 1.0, 1.5) == []


@pytest.mark.parametrize("seed", range(40))
def test_batched_first_loss_equals_the_one_by_one_scan(seed):
    """Random stable sets (a union of intervals in log k): the same margin either way."""
    rng = np.random.default_rng(seed)
    edges = np.sort(rng.uniform(-2.5, 8, size=2 * int(rng.integers(0, 4))))

    def stable(value):
        return bool(np.searchsorted(edges, np.log10(value)) % 2 == 0)

    def many(values):
        return np.array([stable(v) for v in values])

    assert first_loss(stable, 1e-2, 1e8, 1.5, 1e-3, many) == first_loss(
        stable, 1e-2, 1e8, 1.5, 1e-3)
    one_by_one = 0.0 if not stable(1e-2) else first_loss(stable, 1e-2, 1e8, 1.5, 1e-3)
    assert first_loss(stable, 1e-2, 1e8, 1.5, 1e-3, many, unstable_start=0.0) == one_by_one
    assert first_loss(stable, 1e-2, 1e8, 1.5, 1e-3, unstable_start=0.0) == one_by_one


def random_design(seed: int) -> list[str]:
    """paper-L within a factor 2 in gains and impedance, 0.3-2 ms, sometimes a delay, a
    filter or the load's point on an inner link (a finite continuous margin)."""
    rng = np.random.default_rng(seed)

    def scaled(values):
        return [round(v * float(np.exp(rng.uniform(-0.7, 0.7))), 6) for v in values]

    over = [f"impedance.stiffness={scaled([100.0, 100.0, 10.0])}",
            f"impedance.damping={scaled([31.3, 31.3, 9.9])}",
            f"position_controller.p={scaled([5000.0, 5000.0, 1000.0])}",
            f"implementation.sample_time={np.exp(rng.uniform(np.log(3e-4), np.log(2e-3))):.6g}"]
    if rng.random() < 0.6:
        over += [f"load.contact_link={int(rng.integers(1, 3))}",
                 f"load.contact_distance={rng.uniform(0.1, 0.5):.4g}"]
    if rng.random() < 0.3:
        over.append(f"implementation.delay={int(rng.integers(1, 3))}")
    if rng.random() < 0.3:
        over += [f"implementation.filter_cutoff={np.exp(rng.uniform(3, 6)):.5g}",
                 "implementation.filter_order=1"]
    return over


DESIGNS = [random_design(zlib.crc32(f"spring scan {i}".encode())) for i in range(10)] + [
    ["implementation.sample_time=0.001", "load.contact_link=1", "load.contact_distance=0.25"],
    ["implementation.sample_time=0.001", "implementation.delay=3"]]


@pytest.mark.parametrize("overrides", DESIGNS)
def test_batched_scans_equal_the_reference_scans(overrides):
    """Every direction's margin, continuous and sampled, equal to the reference's (which
    re-assembles the coupled loop for every spring and tests it on its own)."""
    case = load_case("paper-L", overrides)
    loop = api.closed_loop(case)
    for implementation in (None, case.implementation):
        coupled = rigid_coupling(loop, implementation)
        assert coupled.spring_tests is not None
        fast = environment_margin(coupled, count=5)
        reference = environment_margin(coupled.reference(), count=5)
        assert np.array_equal(fast.scan, reference.scan)
        assert (fast.stiffness, fast.direction) == (reference.stiffness, reference.direction)


@pytest.mark.parametrize("overrides", DESIGNS[:4])
def test_batched_one_period_maps_are_discrete_systems(overrides):
    """The spectral radius of Phi(k) against that of discrete_system on the re-assembled loop,
    from soft to stiff springs along random directions: to 1e-7, a hundredth of GUARD (the two
    zero-order holds differ by up to 4e-8 at 1e8 N/m, where expm scales a norm of 1e5)."""
    case = load_case("paper-L", overrides)
    loop = api.closed_loop(case)
    rng = np.random.default_rng(zlib.crc32(repr(overrides).encode()))
    coupled = rigid_coupling(loop, case.implementation)
    line = coupled.spring_tests.__self__
    from fts_analysis.loops.environment import Environment, spring_along

    for _ in range(3):
        angle = rng.uniform(0, np.pi)
        direction = np.array([np.cos(angle), np.sin(angle)])
        ks = 10.0 ** rng.uniform(-2, 8, size=4)
        rows = line.unit_rows(direction)
        d_ddq = line.blocks.ddq_f @ rows
        r1 = line._rows(line._blocks_at(1.0, d_ddq, line.blocks.base_wrench_f @ rows)) - line._r0
        maps = line._maps(ks, (d_ddq, r1))
        for k, phi in zip(ks, maps):
            spring = Environment(spring_along(direction, k, PLANAR_TASK), np.zeros((3, 3)))
            lam_ref = coupled.eigenvalues_with(spring)
            assert np.abs(np.abs(np.linalg.eigvals(phi)).max()
                          - np.abs(lam_ref).max()) < 1e-7


def test_radii_near_the_unit_circle_go_to_the_reference(monkeypatch):
    """A soft rotational impedance (0.02 N m/rad: |z| = 1 - 5e-6 at 1 ms) keeps every spring's
    radius within GUARD of the unit circle's tolerance, so the reference decides each one."""
    case = load_case("paper-L", ["implementation.sample_time=0.001",
                                 "impedance.stiffness=[100.0, 100.0, 0.02]"])
    loop = api.closed_loop(case)
    coupled = rigid_coupling(loop, case.implementation)
    line = coupled.spring_tests.__self__
    calls = []
    reference = line.reference_stable
    monkeypatch.setattr(line, "reference_stable", lambda d, k: calls.append(k) or reference(d, k))
    fast = environment_margin(coupled, count=3)
    assert len(calls) > 100
    assert np.array_equal(fast.scan, environment_margin(coupled.reference(), count=3).scan)


def test_a_sampled_pd_keeps_the_reference_route():
    case = load_case("paper-L", ["implementation.sample_time=0.001",
                                 "implementation.pd_sample_time=0.0005"])
    assert rigid_coupling(api.closed_loop(case), case.implementation).spring_tests is None


def test_a_failed_decomposition_check_falls_back(monkeypatch):
    """A reference map 1e-6 away from the decomposition's at the check spring: no batched
    test for any direction, and the scan runs the reference test instead."""
    case = load_case("paper-L", ["implementation.sample_time=0.001", "load.contact_link=1",
                                 "load.contact_distance=0.25"])
    coupled = rigid_coupling(api.closed_loop(case), case.implementation)
    line = coupled.spring_tests.__self__
    direction = np.array([1.0, 0.0])
    assert line.tests(direction) is not None
    exact = line.reference_matrix
    monkeypatch.setattr(line, "reference_matrix", lambda d, k: exact(d, k) * (1 + 1e-6))
    monkeypatch.setattr(line, "_checked", None)
    assert line.tests(direction) is None and line.tests(np.array([0.6, 0.8])) is None
    assert environment_margin(coupled, only=direction).stiffness == environment_margin(
        coupled.reference(), only=direction).stiffness


def test_long_delay_line_scan_counts_windings_and_agrees_with_the_eigenvalues():
    """arm6 at 0.2 ms with 70 samples of delay (444 states, beyond TRUSTED_FROM): the scan
    decides each spring by the winding count on the map at one sample of delay; the margin
    along the worst direction is the eigenvalue reference's (measured: 3.39e4 N/m, the
    reference re-assembles and takes 444-state eigenvalues per spring)."""
    case = load_case("arm6", ["implementation.sample_time=0.0002", "implementation.delay=70"])
    loop = api.closed_loop(case)
    coupled = rigid_coupling(loop, case.implementation)
    direction = np.array([-0.5151066139877163, -0.8479623672228089, 0.125])
    fast = environment_margin(coupled, only=direction)
    assert fast.stiffness == pytest.approx(33897.33, rel=2e-3)
    reference = environment_margin(coupled.reference(), only=direction)
    assert fast.stiffness == pytest.approx(reference.stiffness, rel=1e-9)
