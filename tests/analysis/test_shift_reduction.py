"""The sampled frequency response with the delay line eliminated, against the dense solve."""

import numpy as np
import pytest

from fts_analysis.analysis.response import sampled_frequency_response
from fts_analysis.analysis.shift_reduction import dense_response, discrete_response, shift_roots


def delayed_system(rng, core, inputs, outputs, delay, lanes):
    """A random core with ``lanes`` delay lines of ``delay`` copies fed by core combinations."""
    size = core + lanes * delay
    phi = np.zeros((size, size))
    phi[:core, :core] = rng.normal(size=(core, core)) * 0.3
    gamma = np.zeros((size, inputs))
    gamma[:core] = rng.normal(size=(core, inputs))
    for lane in range(lanes):
        first = core + lane * delay
        phi[first, :core] = rng.normal(size=core)  # the newest entry: a combination, not a copy
        gamma[first] = rng.normal(size=inputs)
        for k in range(1, delay):
            phi[first + k, first + k - 1] = 1.0
        phi[:core, first + delay - 1] += rng.normal(size=core) * 0.2  # the oldest is used
    c = rng.normal(size=(outputs, size))
    return phi, gamma, c


@pytest.mark.parametrize("core, delay, lanes", [(6, 0, 1), (6, 1, 1), (8, 5, 3), (12, 30, 3)])
def test_the_reduced_response_is_the_dense_one(core, delay, lanes):
    rng = np.random.default_rng(core + delay)
    phi, gamma, c = delayed_system(rng, core, 3, 3, delay, lanes if delay else 0)
    z = np.exp(1j * np.linspace(0.01, np.pi, 50))
    want = dense_response(phi, gamma, c, z)
    got = discrete_response(phi, gamma, c, z)
    assert len(shift_roots(phi, gamma)) == lanes * max(delay - 1, 0)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-10 * np.abs(want).max())


def test_a_cycle_of_copies_stays_in_the_core():
    phi = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.2, 0.0, 0.5]])
    gamma, c = np.array([[0.0], [0.0], [1.0]]), np.eye(3)
    assert shift_roots(phi, gamma) == {}
    z = np.exp(1j * np.linspace(0.1, 3.0, 7))
    np.testing.assert_allclose(discrete_response(phi, gamma, c, z),
                               dense_response(phi, gamma, c, z), atol=1e-12)


def test_paper_l_with_a_delay_the_sampled_frequency_response_is_unchanged():
    from fts_analysis import api
    from fts_analysis.analysis.response import loop_models
    from fts_analysis.case.document import load_case

    case = load_case("paper-L", ["implementation.sample_time=0.001", "implementation.delay=12",
                                 "implementation.filter_cutoff=100.0"])
    loop = api.closed_loop(case)
    a, b = loop.linearize_at_rest()
    _, running = loop_models(loop, case, a, b)
    response = sampled_frequency_response(running)
    period = running.period
    z = np.exp(1j * response.omega * period)
    dense = dense_response(running.a, running.b, running.c, z)
    want = np.diagonal(dense, axis1=1, axis2=2)
    assert len(shift_roots(running.a, running.b)) == 3 * 11
    np.testing.assert_allclose(response.achieved, want, rtol=0,
                               atol=1e-10 * np.abs(want).max())
