"""The compliant sensor's fused plant (fast/compliant.py) against CompliantLoop's own code.

The readable code (``fused_evaluation=False``) is the reference: the accelerations and the
sensor's reading agree to 1e-12 relative, at random states and loads, for the planar arm
(through its URDF) and a spatial URDF arm, at the tip; a contact runs the readable code.
"""

from __future__ import annotations

import dataclasses
import zlib

import numpy as np
import pytest

from fts_analysis.case.document import load_case
from fts_analysis.case.sections import Contact
from fts_analysis.loops.build import closed_loop
from fts_analysis.loops.composed import compose

RTOL = 1e-12
SENSOR = ["sensor.base_mass=0.5", "sensor.base_inertia=0.01"]
CASES = {
    "paper-L": ("paper-L", ["sensor.stiffness=[1e7, 1e7, 1e7]", "sensor.damping=[100, 100, 1]"]),
    "paper-L (28), soft": ("paper-L", ["sensor.stiffness=[1e5, 2e5, 1e4]",
                                       "admittance.variant=compensated"]),
    "arm6": ("arm6", ["sensor.stiffness=[1e7, 1e7, 1e7, 1e5, 1e5, 1e5]",
                      "sensor.damping=[100, 100, 100, 1, 1, 1]"]),
}


def _compliant(name):
    preset, overrides = CASES[name]
    case = load_case(preset, overrides + SENSOR)
    return compose(case, closed_loop(case)).base.compliant


@pytest.mark.parametrize("name", list(CASES))
def test_the_fused_plant_equals_the_readable_code(name):
    fused = _compliant(name)
    general = dataclasses.replace(fused, fused_evaluation=False)
    assert fused.plant_twin is not None and general.plant_twin is None
    k, n = fused.m, fused.n
    rng = np.random.default_rng(zlib.crc32(name.encode()))
    rest = fused.rest_state()
    for trial in range(40):
        base = rest[:k] + 1e-5 * rng.normal(size=k)
        q = fused.loop.q0 + 0.05 * rng.normal(size=n)
        dbase, dq = 1e-3 * rng.normal(size=k), 0.3 * rng.normal(size=n)
        tau = 10.0 * rng.normal(size=n)
        f = np.zeros(k) if trial % 4 == 0 else 5.0 * rng.normal(size=k)
        got = fused.plant_response(base, q, dbase, dq, tau, f)
        want = general.plant_response(base, q, dbase, dq, tau, f)
        for a, b in zip(got, want):
            np.testing.assert_allclose(a, b, rtol=RTOL, atol=RTOL * np.abs(b).max())


def test_a_contact_runs_the_readable_code():
    compliant = _compliant("paper-L")
    loop = dataclasses.replace(compliant.loop, contact=Contact(2, 0.3))
    assert dataclasses.replace(compliant, loop=loop).plant_twin is None
