"""CartesianLoop.equilibrium: Broyden's method from the rest prediction against the load
continuation (the previous route, kept as ``continuation``), to 1e-10."""

import numpy as np
import pytest

from fts_analysis import api
from fts_analysis.case.document import load_case
from fts_analysis.errors import ConfigurationError


def counted(loop):
    calls = [0]
    inner = loop.rhs

    def rhs(t, z, f_ext):
        calls[0] += 1
        return inner(t, z, f_ext)

    object.__setattr__(loop, "rhs", rhs)
    return calls


@pytest.mark.parametrize("preset, overrides", [
    ("one-dof", []), ("paper-L", []), ("paper-H", []), ("arm6", []),
    ("paper-L", ["admittance.variant=compensated"]),
    ("arm6", ["admittance.variant=compensated", "admittance.solver=exact"]),
    ("paper-L", ["load.contact_link=2", "load.contact_distance=0.25"]),
])
def test_the_secant_equilibrium_is_the_continuations(preset, overrides):
    case = load_case(preset, overrides)
    loop = api.closed_loop(case)
    force = np.atleast_1d(np.asarray(case.load.force, dtype=float))
    calls = counted(loop)
    fast = loop._secant(force, 1e-12)  # raises where it would hand over to the continuation
    secant_calls, calls[0] = calls[0], 0
    np.testing.assert_allclose(loop.equilibrium(force), fast, rtol=0, atol=1e-13)  # warm starts
    calls[0] = 0
    slow = loop.continuation(force)
    np.testing.assert_allclose(fast, slow, rtol=0, atol=1e-10)
    assert secant_calls < calls[0]
    # a static equilibrium: every rate of the full loop vanishes there
    assert np.abs(loop.rhs(0.0, fast, force)).max() < 1e-6


def test_a_load_the_secant_cannot_take_falls_back_to_the_continuation():
    case = load_case("paper-L", ["load.force=[4.0, -2.0, 0.5]"])
    loop = api.closed_loop(case)
    force = np.asarray(case.load.force, dtype=float)
    with pytest.raises(ConfigurationError):
        loop._secant(force, 1e-12)
    np.testing.assert_allclose(loop.equilibrium(force), loop.continuation(force), atol=1e-10)
