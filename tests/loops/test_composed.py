"""[sensor] with [implementation] analysed: the sampled controller on the compliant base's
linearization (analysis/compliance.compliant_plant in sampled.discrete_system)."""

from __future__ import annotations

import numpy as np
import pytest

from fts_analysis import api
from fts_analysis.analysis.compliance import compliant_plant
from fts_analysis.analysis.sampled import discrete_matrix
from fts_analysis.case.document import load_case
from fts_analysis.loops.compliant import compliant_loop

SENSOR = ["sensor.stiffness=[1e7, 1e7, 1e6]", "sensor.damping=[300.0, 300.0, 30.0]",
          "sensor.base_mass=0.5", "sensor.base_inertia=0.01"]


def test_compliant_plant_rebuilds_the_continuous_compliant_loop():
    """PlantLinear + the admittance at rest has the eigenvalues of the compliant loop's own
    central-difference linearization (two routes through the same physics)."""
    case = load_case("paper-L", SENSOR)
    loop = api.closed_loop(case)
    compliant = compliant_loop(case, loop)
    plant = compliant_plant(compliant)
    blocks = loop.rest_blocks()
    m, size = loop.m, plant.a.shape[0]
    inertia_inv = np.linalg.inv(blocks.inertia)
    admittance = np.hstack([blocks.jb_inv_t @ plant.c,
                            blocks.jb_inv_t @ plant.d_setpoint])
    admittance[:, size:size + m] += (blocks.jb_inv_t @ blocks.setpoint_gravity
                                     - blocks.stiffness)
    admittance[:, size + m:] -= blocks.damping
    a = np.zeros((size + 2 * m, size + 2 * m))
    a[:size, :size], a[:size, size:] = plant.a, plant.b_setpoint
    a[size:size + m, size + m:] = np.eye(m)
    a[size + m:] = inertia_inv @ admittance
    lam = np.sort_complex(np.linalg.eigvals(a))
    reference = np.sort_complex(np.linalg.eigvals(compliant.linearize_at_rest()[0]))
    slow = np.abs(reference) < 1e3
    assert np.allclose(lam[np.abs(lam) < 1e3], reference[slow], rtol=1e-5, atol=1e-6)


def test_sampled_on_a_stiff_sensor_approaches_the_rigid_sampled_loop():
    stiff = ["sensor.stiffness=[1e9, 1e9, 1e8]", "sensor.damping=[3e4, 3e4, 3e3]",
             "sensor.base_mass=0.5", "sensor.base_inertia=0.01",
             "implementation.sample_time=0.001"]
    case = load_case("paper-L", stiff)
    loop = api.closed_loop(case)
    plant = compliant_plant(compliant_loop(case, loop))
    compliant = np.abs(np.linalg.eigvals(discrete_matrix(loop, case.implementation, plant))).max()
    rigid = np.abs(np.linalg.eigvals(discrete_matrix(loop, case.implementation))).max()
    assert abs(compliant - rigid) < 1e-4
    result = api.analyze(case)
    sampled = next(c for c in result.checks if c.name == "sampled_stable")
    assert sampled.passed and abs(sampled.values["max_abs_eigenvalue"] - compliant) < 1e-12


def test_requirements_read_the_sampled_loop_on_the_compliant_sensor():
    """With [sensor] and [implementation], the z table, the step response and the requirement
    checks read the same discrete loop that sampled_stable decides on: its largest |z| is
    sampled_stable's (they disagreed before: 0.99980 against 0.99894), and its DC compliance
    C (I - Phi)^-1 Gamma is the continuous compliant loop's -C A^-1 B (a zero-order hold keeps
    the DC gain; 1e-8 relative covers the central-difference plant)."""
    from fts_analysis.analysis.response import loop_models

    case = load_case("paper-L", [*SENSOR, "implementation.sample_time=0.001",
                                 "implementation.delay=3"])
    result = api.analyze(case)
    radius = result.extra["sampled"]["max_abs_eigenvalue"]
    assert np.abs(result.sampled_eigenvalues).max() == pytest.approx(radius, rel=1e-12)
    loop = api.closed_loop(case)
    _, running = loop_models(loop, case, *loop.linearize_at_rest())
    size = running.a.shape[0]
    sampled_dc = running.c @ np.linalg.solve(np.eye(size) - running.a, running.b)
    continuous = load_case("paper-L", SENSOR)
    c_loop = api.closed_loop(continuous)
    _, on_sensor = loop_models(c_loop, continuous, *c_loop.linearize_at_rest())
    continuous_dc = on_sensor.c @ -np.linalg.solve(on_sensor.a, on_sensor.b)
    np.testing.assert_allclose(sampled_dc, continuous_dc, atol=1e-8 * np.abs(continuous_dc).max())
