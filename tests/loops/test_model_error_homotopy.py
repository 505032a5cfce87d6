"""Equilibria by homotopy in the model error: from plant = model to the case's [plant]."""

import json

import numpy as np
import pytest
from fts_analyze.cli import app
from typer.testing import CliRunner

from fts_analysis import api
from fts_analysis.case.document import load_case
from fts_analysis.errors import ConfigurationError
from fts_analysis.loops.build import planar_loop

runner = CliRunner()
LIGHT = "plant.link_masses=[0.8, 0.8, 0.8]"  # links 20 % lighter than the model


def test_light_plant_is_analysed_and_its_drift_is_a_simulations():
    """The 20 %-light plant: Newton from rest fails (main exited 2); the homotopy finds the
    equilibrium, and the nonlinear simulation without load settles there (to 1e-4). 12 s
    suffice: the slowest mode decays at 0.99 1/s, so 0.39 rad of transient is down to 3e-6
    (a 30 s run agrees to 5e-13, measured once)."""
    out = runner.invoke(app, ["check", "paper-L", "--set", LIGHT, "--json"])
    assert out.exit_code in (0, 1), out.stdout
    checks = {c["name"]: c for c in json.loads(out.stdout)["checks"]}
    drift = np.array(checks["plant_stable"]["values"]["drift"])
    run = api.simulate(load_case("paper-L", [LIGHT, "load.force=[0.0, 0.0, 0.0]",
                                             "load.duration=12.0"]))
    assert run.success
    np.testing.assert_allclose(run.final_offset, drift, atol=1e-4)
    assert abs(drift[2]) > 0.3  # the tip really turns by ~0.39 rad: not a trivial root


def test_homotopy_passes_through_the_plants_between():
    """Half the model error (0.9 kg links, which Newton finds from rest) is the same root as
    the homotopy's own loop at share 0.5."""
    light = planar_loop(load_case("paper-L", [LIGHT]))
    half = planar_loop(load_case("paper-L", ["plant.link_masses=[0.9, 0.9, 0.9]"]))
    zeros = np.zeros(3)
    np.testing.assert_allclose(light.at_share(0.5).continuation(zeros), half.equilibrium(zeros),
                               atol=1e-9)


def test_failure_names_the_model_error_continuation():
    """A plant three times the model's weight sags out of reach on the way: the message says
    which continuation stopped, and where."""
    loop = planar_loop(load_case("paper-L", ["plant.link_masses=[3.0, 3.0, 3.0]"]))
    with pytest.raises(ConfigurationError, match=r"model-error continuation .* stopped at 0\.\d+ "
                       "of the error"):
        loop.continuation(np.zeros(3))
