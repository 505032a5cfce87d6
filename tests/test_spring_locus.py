"""The continuous environment-margin scan decided from the spring's rank-one structure
(analysis/spring_locus.py) against the eigenvalues of A_0 + k Delta spring by spring."""

from __future__ import annotations

import zlib
from dataclasses import replace

import numpy as np
import pytest

from fts_analysis import api
from fts_analysis.analysis import spring_locus
from fts_analysis.analysis.environment import MARGIN_CAP, environment_margin, rigid_coupling
from fts_analysis.analysis.linear import hurwitz_rows
from fts_analysis.case import load_case
from tests.test_spring_scan import random_design

DESIGNS = [("paper-L", random_design(zlib.crc32(f"locus {i}".encode()))) for i in range(8)] + [
    ("paper-H", ["load.contact_link=1", "load.contact_distance=0.45"]),
    ("paper-L", ["position_controller.damping_ratio=0.01"]),
    ("arm6", ["load.contact_frame=forearm_link"]),
    ("arm6", ["load.contact_frame=upper_arm_link",
              "impedance.stiffness=[30.0, 2000.0, 500.0, 50.0, 2.0, 900.0]"])]


def line(case, overrides, angle=0.3):
    coupled = rigid_coupling(api.closed_loop(load_case(case, overrides)))
    t = 2 if coupled.m == 3 else 3
    direction = np.array([np.cos(angle), np.sin(angle), 0.4][:t])
    return coupled, direction / np.linalg.norm(direction), coupled.spring_line(
        direction / np.linalg.norm(direction))


@pytest.mark.parametrize("case, overrides", DESIGNS)
def test_locus_scans_equal_the_spring_by_spring_scans(case, overrides):
    coupled = rigid_coupling(api.closed_loop(load_case(case, overrides)))
    fast = environment_margin(coupled, count=6)
    reference = environment_margin(replace(coupled, spring_tests=None), count=6)
    assert np.array_equal(fast.scan, reference.scan)


@pytest.mark.parametrize("sigma", [0.5, 5.0, 50.0])
@pytest.mark.parametrize("case, overrides", DESIGNS[-4:])
def test_line_crossings_put_an_eigenvalue_on_the_line(case, overrides, sigma):
    """At every crossing an eigenvalue of A_0 + k Delta has Re = -sigma (to 1e-6 of its
    size); and between two springs of a fine grid where the count of eigenvalues right of
    the line changes there is a crossing."""
    _, _, (free, delta) = line(case, overrides)
    u, v = spring_locus._rank_one(delta)
    crossings = spring_locus._line_crossings(free, u, v, sigma)
    for k in crossings[(crossings > 1e-2) & (crossings < 1e8)]:
        lam = np.linalg.eigvals(free + k * delta)
        assert np.min(np.abs(lam.real + sigma) / np.maximum(1.0, np.abs(lam))) < 1e-6
    grid = np.geomspace(1e-2, 1e8, 400)
    right = [(np.linalg.eigvals(free + k * delta).real > -sigma).sum() for k in grid]
    for i in np.nonzero(np.diff(right))[0]:
        assert np.any((crossings >= grid[i]) & (crossings <= grid[i + 1]))


@pytest.mark.parametrize("case, overrides", DESIGNS[-4:])
def test_magnitude_bound_bounds_every_eigenvalue(case, overrides):
    _, _, (free, delta) = line(case, overrides)
    u, v = spring_locus._rank_one(delta)
    bound = spring_locus._magnitude_bound(free, u, v, MARGIN_CAP)
    for k in [*np.geomspace(1e-2, MARGIN_CAP, 30)]:
        assert np.abs(np.linalg.eigvals(free + k * delta)).max() <= bound


def test_not_rank_one_or_not_finite_keeps_the_batched_eigenvalues():
    _, _, (free, delta) = line("paper-L", [])
    noisy = delta + 1e-6 * np.abs(delta).max() * np.eye(delta.shape[0])
    assert spring_locus.locus_tests(free, noisy, MARGIN_CAP) is None
    assert spring_locus.locus_tests(free, 0.0 * delta, MARGIN_CAP) is None
    assert spring_locus.locus_tests(free, np.full_like(delta, np.nan), MARGIN_CAP) is None
    assert spring_locus.locus_tests(np.full_like(free, np.inf), delta, MARGIN_CAP) is None


def test_an_eigenvalue_in_the_strip_sends_its_interval_to_the_reference(monkeypatch):
    """A rotational impedance of 1e-4 N m/rad puts an admittance pole at about -1e-5 1/s,
    inside the strip between Re = -1e-9 and -1e-9 Lambda: every spring there is decided by
    the eigenvalues themselves (here: stable, as the reference says)."""
    _, _, (free, delta) = line("paper-L", ["impedance.stiffness=[100.0, 100.0, 1e-4]"])
    strips = []
    original = spring_locus._in_strip
    monkeypatch.setattr(spring_locus, "_in_strip",
                        lambda lam, lines: strips.append(original(lam, lines)) or strips[-1])
    ks = np.geomspace(1e-2, 1e8, 57)
    answers = spring_locus.locus_tests(free, delta, MARGIN_CAP)(ks)
    assert strips and all(strips)
    assert np.array_equal(answers, hurwitz_rows(np.linalg.eigvals(free + ks[:, None, None]
                                                                  * delta)))
