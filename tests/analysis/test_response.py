"""analysis/response.py: the blocked step-response recurrence against the step-by-step one."""

import numpy as np
import pytest

from fts_analysis.analysis.response import _recurrence
from fts_analysis.numerics.flow import FLOW_BLOCK


def step_by_step(phi, gamma, c, steps):
    out, state = [c @ np.zeros(phi.shape[0])], np.zeros(phi.shape[0])
    for _ in range(steps):
        state = phi @ state + gamma
        out.append(c @ state)
    return np.array(out)


@pytest.mark.parametrize("size, steps, radius", [
    (4, 0, 0.9), (4, 1, 0.9), (6, FLOW_BLOCK - 1, 0.99), (6, FLOW_BLOCK, 0.99),
    (12, 4000, 0.999), (9, 20000, 0.9995), (5, 300, 1.002),  # the last grows: an unstable map
])
def test_blocked_recurrence_matches_the_step_by_step_one(size, steps, radius):
    rng = np.random.default_rng(size + steps)
    q, _ = np.linalg.qr(rng.normal(size=(size, size)))
    phi = radius * q @ np.diag(rng.uniform(0.3, 1.0, size)) @ q.T
    phi[0, 1] += 0.1  # not normal
    phi *= radius / np.abs(np.linalg.eigvals(phi)).max()
    gamma, c = rng.normal(size=size), rng.normal(size=(3, size))
    want = step_by_step(phi, gamma, c, steps)
    got = _recurrence(phi, gamma, c, steps)
    assert got.shape == want.shape == (steps + 1, 3)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12 * max(1.0, np.abs(want).max()))
