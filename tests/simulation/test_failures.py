"""A loop that cannot be evaluated where the state has gone stops the run as data on the result
(``success`` False, ``diverged_at``, a message saying why), whichever of the loop's refusals it
is: an FtsError of its own, or an exactly singular matrix (np.linalg.LinAlgError, as the
admittance's inertia J_b^T Lambda_d - M_c J^-1 gives at a singularity)."""

import numpy as np
import pytest

from fts_analysis import api
from fts_analysis.case.document import load_case
from fts_analysis.loops.cartesian import CartesianLoop
from fts_analysis.loops.controller import AdmittanceController

REACH = 2e-3  # [m]: paper-L's set-point moves about 10 mm under its load; it fails beyond this


def _fails_beyond_reach(method, x_d_of):
    def guarded(self, *args):
        if np.abs(x_d_of(self, *args) - self.x0 if isinstance(self, CartesianLoop)
                  else x_d_of(self, *args) - self.loop.x0).max() > REACH:
            raise np.linalg.LinAlgError("Singular matrix")
        return method(self, *args)
    return guarded


@pytest.mark.parametrize("overrides", [[], ["implementation.sample_time=0.0005"]])
def test_a_singular_matrix_stops_the_run_where_it_happens(monkeypatch, overrides):
    monkeypatch.setattr(CartesianLoop, "rhs", _fails_beyond_reach(
        CartesianLoop.rhs, lambda loop, t, z, f: loop.split(z)[2]))
    monkeypatch.setattr(AdmittanceController, "step", _fails_beyond_reach(
        AdmittanceController.step, lambda controller, *args: controller.x_d))
    result = api.simulate(load_case("paper-L", overrides))
    assert not result.success and result.diverged_at is not None
    assert "singular" in result.message and result.message.startswith("diverged at t =")
    # it happened after the load step, once the set-point had moved REACH: the samples up to
    # there are kept (the sampled run's last one is the period whose step failed)
    assert result.diverged_at > 0.0 and result.t.size > 1
    assert np.abs(result.setpoint[:-1] - result.x0).max() <= REACH
