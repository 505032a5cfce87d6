"""Nonlinear simulations against the environment margin, on both sides of every finite one,
and the coupled eigenvalues against the simulated growth rates."""

from __future__ import annotations

import numpy as np
import pytest

from fts_analysis import api
from fts_analysis.analysis.environment import (
    coupled_eigenvalues,
    environment_margin,
    rigid_coupling,
)
from fts_analysis.case.document import load_case
from fts_analysis.loops.environment import environment_of

SAMPLED = ["implementation.sample_time=0.001", "implementation.pd_sample_time=0.001"]
TIP_WALL = [*SAMPLED, "load.force=[0.0, 1.0, 0.0]", "load.duration=0.3",
            "environment.kind=wall"]  # the wall faces the push: normal (0, -1)
LINK1_WALL = ["load.contact_link=1", "load.contact_distance=0.25",
              "load.force=[0.92, 0.39, 0.0]", "load.duration=3.0", "environment.kind=wall",
              "environment.normal=[0.92, 0.39]"]  # the point gives way into this wall


def margin_along(overrides, direction, sampled=True):
    case = load_case("paper-L", overrides)
    coupling = rigid_coupling(api.closed_loop(case), case.implementation if sampled else None)
    return environment_margin(coupling, only=np.asarray(direction)).stiffness


def test_tip_wall_continuous_is_stable_for_a_very_stiff_wall():
    """The tip port is passive: a 1e7 N/m wall is met, and the contact settles."""
    case = load_case("paper-L", ["environment.kind=wall", "environment.stiffness=1e7",
                                 "load.duration=1.0"])
    result = api.simulate(case)
    assert result.success and result.contact["settled"]
    assert result.contact["contact_losses"] == 0
    assert result.contact["final_force"][0] == pytest.approx(-1.0, rel=1e-3)  # carries 1 N


def test_tip_wall_sampled_below_and_above_the_sampled_margin():
    margin = margin_along(SAMPLED, [0.0, 1.0])
    assert 1e6 < margin < 2e6  # N/m along y, paper-L all sampled at 1 kHz
    below = api.simulate(load_case("paper-L", [*TIP_WALL, f"environment.stiffness={0.7 * margin}"]))
    above = api.simulate(load_case("paper-L", [*TIP_WALL, f"environment.stiffness={1.3 * margin}"]))
    assert below.contact["settled"] and below.contact["contact_losses"] == 0
    assert below.contact["final_force"][1] == pytest.approx(-1.0, rel=1e-2)
    assert not above.contact["settled"] and above.contact["contact_losses"] > 3  # chatter


def wall_force(result, case):
    from fts_analysis.loops.composed import compose

    parts = compose(case, api.closed_loop(case))
    size = parts.base.rest().size
    return np.array([np.linalg.norm(parts.force(z[:size])) for z in result.states])


def test_link1_wall_continuous_below_and_above_its_margin():
    """On link 1 the continuous loop has a finite margin (the point gives way into the wall):
    below it the contact force settles, above it grows at the coupled loop's positive real
    eigenvalue."""
    margin = margin_along(LINK1_WALL, [0.92, 0.39], sampled=False)
    assert 250 < margin < 400
    low, high = (load_case("paper-L", [*LINK1_WALL, f"environment.stiffness={k}"])
                 for k in (0.3 * margin, 6.0 * margin))
    f_low, f_high = wall_force(api.simulate(low), low), wall_force(api.simulate(high), high)
    assert f_low[-1] < 0.5 and f_high[-1] > 5.0
    t1, t2, t3 = 2000, 2500, 3000  # ms
    settle = np.log((f_low[t3] - f_low[t2]) / (f_low[t2] - f_low[t1])) / 0.5
    assert settle < 0  # converging


def test_link1_growth_rate_matches_the_coupled_eigenvalue():
    """In contact, f = c + a exp(lambda t) once the growing mode dominates (a small load keeps
    the arm in its linear range): three equally spaced samples give lambda."""
    margin = margin_along(LINK1_WALL, [0.92, 0.39], sampled=False)
    high = load_case("paper-L", [*LINK1_WALL, f"environment.stiffness={6.0 * margin}",
                                 "load.force=[0.000092, 0.000039, 0.0]"])
    f_high = wall_force(api.simulate(high), high)
    t1, t2, t3 = 2000, 2500, 3000  # ms
    rate = np.log((f_high[t3] - f_high[t2]) / (f_high[t2] - f_high[t1])) / 0.5
    lam = coupled_eigenvalues(api.closed_loop(high), environment_of(high))
    growing = lam.real.max()
    assert growing > 0 and abs(lam[np.argmax(lam.real)].imag) < 1e-9
    assert rate == pytest.approx(growing, rel=1e-2)


def test_sampled_growth_rate_matches_the_coupled_spectrum():
    """A bilateral spring above the sampled margin: successive differences of the tip's y
    grow at ln|z| per sample of the coupled one-period map's largest eigenvalue (z near -1)."""
    margin = margin_along(SAMPLED, [0.0, 1.0])
    overrides = [*SAMPLED, "load.force=[0.0, 1.0, 0.0]", "load.duration=0.4",
                 f"environment.stiffness=[1.0, {1.3 * margin}, 0.0]"]
    case = load_case("paper-L", overrides)
    z = coupled_eigenvalues(api.closed_loop(case), environment_of(case), case.implementation)
    worst = z[np.argmax(np.abs(z))]
    assert worst.real < 0 and abs(worst) > 1
    result = api.simulate(case)
    y = result.pose[:, 1]
    steps = np.abs(np.diff(y))  # the mode is a complex pair near -1: compare envelopes
    slope = np.log(steps[340:390].max() / steps[50:100].max()) / 290
    assert slope == pytest.approx(np.log(abs(worst)), rel=2e-2)


def test_sensor_with_implementation_simulates_the_composed_loop():
    """[sensor] with [implementation]: the sampled controller on the compliant base. At
    1 kHz it follows the continuous controller on the same base to a few percent."""
    sensor = ["sensor.stiffness=[1e6, 1e6, 1e5]", "sensor.damping=[100.0, 100.0, 10.0]",
              "sensor.base_mass=0.5", "sensor.base_inertia=0.01", "load.duration=0.1"]
    sampled = api.simulate(load_case("paper-L", [*sensor, "implementation.sample_time=0.001"]))
    continuous = api.simulate(load_case("paper-L", sensor))
    assert sampled.success and continuous.success
    assert sampled.states.shape[1] == continuous.states.shape[1]  # (xi, q, xi', q', x_d, x_d')
    x_s, x_c = sampled.pose[-1] - sampled.x0, continuous.pose[-1] - continuous.x0
    assert x_s[0] == pytest.approx(x_c[0], rel=5e-2)
