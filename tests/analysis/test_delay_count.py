"""The winding count of analysis/delay_count.py against the dense eigenvalues of the whole map
(the reference route): every "stable" it decides must be the dense one, on presets and random
cores, and the margins of sampled_verdict must not depend on which route decided a scan."""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from fts_analysis import api
from fts_analysis.analysis import sampled
from fts_analysis.analysis.delay_count import delay_core, stable_at_delay
from fts_analysis.analysis.sampled import (
    UNIT_CIRCLE_TOLERANCE,
    discrete_system,
    period_parts,
    sampled_verdict,
)
from fts_analysis.case.document import load_case
from fts_analysis.case.sections import Implementation

RADIUS = 1.0 - UNIT_CIRCLE_TOLERANCE


def dense_stable(phi: np.ndarray) -> bool:
    return bool(np.abs(np.linalg.eigvals(phi)).max() < RADIUS)


def delay_map(a, b, c, delay):
    """The map at ``delay`` samples from its core, built by hand: x+ = A x + B line_last,
    line+ = (C x, line[:-1]) (at delay 0: x+ = (A + B C) x)."""
    nc, m = b.shape
    if delay == 0:
        return a + b @ c
    size = nc + m * delay
    phi = np.zeros((size, size))
    phi[:nc, :nc], phi[:nc, size - m:], phi[nc:nc + m, :nc] = a, b, c
    phi[nc + m:, nc:size - m] = np.eye(m * (delay - 1))
    return phi


@pytest.mark.parametrize("overrides", [
    [],
    ["implementation.filter_cutoff=20.0", "implementation.filter_order=2"],  # a Jordan block
    ["implementation.pd_sample_time=0.0005"],
    ["sensor.stiffness=[1e7, 1e7, 1e6]", "sensor.base_mass=0.5", "sensor.base_inertia=0.01",
     "sensor.damping=[300.0, 300.0, 30.0]"],
])
def test_paper_l_verdicts_are_the_dense_ones_at_every_delay(overrides):
    """Delays 1-40 at three periods: the maps the sweeps scan (stable and unstable ones)."""
    case = load_case("paper-L", ["implementation.sample_time=0.001", *overrides])
    loop = api.closed_loop(case)
    from fts_analysis.analysis.compliance import compliant_plant
    from fts_analysis.loops.compliant import compliant_loop

    compliant = compliant_loop(case, loop)
    plant = None if compliant is None else compliant_plant(compliant)
    decided, verdicts = 0, set()
    for period in (4e-4, 7e-4, 1.1e-3):
        impl = replace(case.implementation, sample_time=period)
        if impl.pd_sample_time is not None:
            impl = replace(impl, pd_sample_time=period / 2)
        parts = period_parts(loop, impl, plant=plant)
        one = discrete_system(loop, replace(impl, delay=1), parts=parts)[0]
        core = delay_core(one, loop.m, RADIUS)
        assert core is not None
        for delay in range(1, 41):
            verdict = stable_at_delay(core, delay)
            if verdict is None:
                continue
            decided += 1
            verdicts.add(verdict)
            phi = discrete_system(loop, replace(impl, delay=delay), parts=parts)[0]
            assert verdict == dense_stable(phi), (period, delay)
    assert decided >= 118 and verdicts == {True, False}


def test_random_cores_give_the_dense_verdicts():
    """Random cores with eigenvalues up to 0.999 and loop gains around 1, delays 1-30."""
    rng = np.random.default_rng(20261213)
    decided, stable = 0, 0
    for trial in range(12):
        nc, m = int(rng.integers(2, 9)), int(rng.integers(1, 4))
        q = np.linalg.qr(rng.standard_normal((nc, nc)))[0]
        a = q @ np.diag(rng.uniform(0.3, 0.999, nc) * rng.choice([-1, 1], nc)) @ q.T
        a += 0.05 * np.triu(rng.standard_normal((nc, nc)), 1)  # non-normal
        b, c = rng.standard_normal((nc, m)), rng.standard_normal((m, nc))
        c *= rng.uniform(0.002, 0.05) / np.abs(c @ b).max()
        core = delay_core(delay_map(a, b, c, 1), m, RADIUS)
        if core is None:
            continue
        for delay in range(1, 31):
            verdict = stable_at_delay(core, delay)
            if verdict is not None:
                decided += 1
                stable += verdict
                assert verdict == dense_stable(delay_map(a, b, c, delay)), (trial, delay)
    assert decided > 200 and 0 < stable < decided


def test_the_hand_built_map_is_the_sampled_one():
    """delay_map's layout is discrete_system's (the core read back from the map at d = 1)."""
    loop = api.closed_loop(load_case("paper-L"))
    impl = Implementation(1e-3, delay=1)
    one = discrete_system(loop, impl)[0]
    nc = one.shape[0] - loop.m
    a, b, c = one[:nc, :nc], one[:nc, nc:], one[nc:, :nc]
    assert not one[nc:, nc:].any()
    for delay in (0, 2, 7):
        full = discrete_system(loop, replace(impl, delay=delay))[0]
        np.testing.assert_allclose(delay_map(a, b, c, delay), full, rtol=0, atol=1e-12)


def test_a_root_on_the_circle_is_left_undecided():
    """A scalar core whose map at delay 2 has a root on |z| = r exactly: no verdict."""
    # x+ = a x + b u, u = x two samples before: z^3 - a z^2 - b; put z = -r on it
    a = 0.5
    b = -RADIUS ** 3 - a * RADIUS ** 2
    core = delay_core(delay_map(np.array([[a]]), np.array([[b]]), np.array([[1.0]]), 1), 1,
                      RADIUS)
    assert stable_at_delay(core, 2) is None


def test_a_core_with_a_pole_on_the_circle_is_not_used():
    assert delay_core(delay_map(np.array([[1.0]]), np.array([[0.1]]), np.array([[1.0]]), 1),
                      1, RADIUS) is None


@pytest.mark.parametrize("overrides", [
    ["implementation.sample_time=0.0006", "implementation.delay=60"],
    ["implementation.sample_time=0.001", "implementation.delay=30"],
    ["implementation.sample_time=0.0008", "implementation.delay=40",
     "admittance.variant=compensated"],
])
def test_margins_are_those_of_the_dense_scans(overrides, monkeypatch):
    """sampled_verdict with the count, and with every scan on the dense eigenvalues."""
    case = load_case("paper-L", overrides)
    loop = api.closed_loop(case)
    counted = sampled_verdict(loop, case.implementation)
    monkeypatch.setattr(sampled, "COUNTED_FROM", 10**9)
    dense = sampled_verdict(loop, case.implementation)
    assert counted.stable and counted.largest_delay > case.implementation.delay
    assert (counted.largest_delay, counted.largest_period) == (dense.largest_delay,
                                                               dense.largest_period)
    assert counted.checks == dense.checks


GANTRY = Path(__file__).parents[1] / "data" / "gantry.toml"


def test_double_roots_of_two_equal_axes_keep_the_dense_margins(monkeypatch):
    """An x-y gantry with identical, decoupled x and y axes: every delay root is double. At
    a delay of 22 samples the dense map is stable (largest |z| = 1 - 1.8e-5) while a double
    root just inside the circle turns f_d a full turn between two grid points; such a count
    is never trusted ("unstable" goes to the eigenvalues), so the margins are the dense
    scans' (the count alone gave 21 samples and a FAIL; found by a second-route check)."""
    case = load_case(str(GANTRY), ["implementation.sample_time=0.001", "implementation.delay=21",
                                   "impedance.inertia=[4.6188720703125, 4.6188720703125, 1.0]"])
    loop = api.closed_loop(case)
    counted = sampled_verdict(loop, case.implementation)
    monkeypatch.setattr(sampled, "COUNTED_FROM", 10**9)
    dense = sampled_verdict(loop, case.implementation)
    assert dense.largest_delay == 22
    assert (counted.largest_delay, counted.largest_period) == (dense.largest_delay,
                                                               dense.largest_period)
    assert counted.checks == dense.checks
