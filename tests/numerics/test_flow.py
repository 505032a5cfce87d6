"""The desired response (19) by one expm and a recurrence, against an expm per sample and the
1-DOF closed form; tolerance 1e-12 of the static offset."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import expm

from fts_analysis.case.sections import Impedance
from fts_analysis.numerics.flow import linear_flow
from fts_analysis.simulation.continuous import desired_response


def expm_per_sample(impedance: Impedance, force: np.ndarray, times: np.ndarray) -> np.ndarray:
    """The direct route: exp(A t) for every sample, as the simulation computed it before."""
    m = force.size
    inverse = np.linalg.inv(impedance.inertia)
    a = np.block([[np.zeros((m, m)), np.eye(m)],
                  [-inverse @ impedance.stiffness, -inverse @ impedance.damping]])
    static = np.linalg.solve(impedance.stiffness, force)
    start = np.concatenate([-static, np.zeros(m)])
    return np.array([static + (expm(a * max(t, 0.0)) @ start)[:m] for t in times])


def random_impedance(rng, m: int) -> Impedance:
    def spd(scale):
        root = rng.normal(size=(m, m))
        return scale * (root @ root.T / m + np.eye(m))

    return Impedance(spd(5.0), spd(30.0), spd(100.0))


GRIDS = {
    "simulation grid, step at 0.5 s": np.linspace(0.0, 3.0, 3001) - 0.5,
    "step at 0": np.linspace(0.0, 3.0, 3001),
    "short grid": np.linspace(0.0, 0.01, 4),
    "uneven times": np.array([0.0, 0.1, 0.15, 0.4, 1.3, 2.9]),
    "two samples": np.array([-0.1, 0.2]),
}


@pytest.mark.parametrize("grid", GRIDS.values(), ids=GRIDS.keys())
@pytest.mark.parametrize("m", [1, 3, 6])
def test_recurrence_matches_an_expm_per_sample(grid, m):
    rng = np.random.default_rng(m)
    impedance = random_impedance(rng, m)
    force = rng.normal(size=m)
    fast = desired_response(impedance, force, grid)
    reference = expm_per_sample(impedance, force, grid)
    scale = np.abs(np.linalg.solve(impedance.stiffness, force)).max()
    assert fast.shape == (grid.size, m)
    np.testing.assert_allclose(fast, reference, rtol=0, atol=1e-12 * scale)
    np.testing.assert_array_equal(fast[grid <= 0], 0.0)


def test_one_dof_matches_the_underdamped_closed_form():
    mass, damping, stiffness, force = 5.0, 31.3, 100.0, 1.0
    times = np.linspace(0.0, 3.0, 3001)
    impedance = Impedance(np.full((1, 1), mass), np.full((1, 1), damping),
                          np.full((1, 1), stiffness))
    omega, zeta = math.sqrt(stiffness / mass), damping / (2 * math.sqrt(stiffness * mass))
    damped = omega * math.sqrt(1 - zeta ** 2)
    exact = force / stiffness * (1 - np.exp(-zeta * omega * times) * (
        np.cos(damped * times) + zeta * omega / damped * np.sin(damped * times)))
    got = desired_response(impedance, np.array([force]), times)[:, 0]
    np.testing.assert_allclose(got, exact, rtol=0, atol=1e-12 * force / stiffness)


def test_critically_damped_flow_is_exact():
    """A defective A (a double eigenvalue), where an eigendecomposition would lose digits."""
    a = np.array([[0.0, 1.0], [-4.0, -4.0]])  # (s + 2)^2
    times = np.linspace(0.0, 2.0, 2001)
    start = np.array([1.0, 0.0])
    exact = np.column_stack([(1 + 2 * times) * np.exp(-2 * times),
                             -4 * times * np.exp(-2 * times)])
    np.testing.assert_allclose(linear_flow(a, start, times), exact, rtol=0, atol=1e-13)
