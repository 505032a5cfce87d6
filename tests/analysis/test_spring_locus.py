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
from fts_analysis.case.document import load_case
from tests.analysis.test_spring_scan import random_design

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


STIFF_PD = ["impedance.inertia=[3.765139206326778, 7.899026517039708, 2.9595970204265503]",
            "impedance.damping=[0.00020109522313555177, 2.432653123478191, 0.6102794108147476]",
            "impedance.stiffness=[2.7616816180344457, 73.23849423878895, 2.3627897275823]",
            "position_controller.p=[614956.2560354258, 816157.2950935167, 14006.477481435264]",
            "position_controller.damping_ratio=0.9769462885593204", "load.contact_link=1",
            "load.contact_distance=0.019596830886897097",
            "robot.link_inertias=[0.0011712218307438575, 0.001682642731692594, "
            "0.0019185264336210818]"]


def test_a_stiff_pd_on_light_links_keeps_the_reference_margin():
    """||A_0|| = 2.7e7 (a stiff PD on light links) with a free admittance mode at 0.9 rad/s:
    crossings from the zeros of v^T (z - S^2)^-1 u (S^2 squares the norm) fell 0.35 % early,
    past BAND, and the margin came out 1.8253 N/m instead of 1.8296 (found by a second-route
    check). From the pencil of diag(S, -S) the margin is the spring-by-spring scan's, and
    line 1's crossings put an eigenvalue on it to 1e-9 of the eigenvalue's size."""
    coupled = rigid_coupling(api.closed_loop(load_case("paper-L", STIFF_PD)))
    fast = environment_margin(coupled)
    reference = environment_margin(replace(coupled, spring_tests=None))
    assert fast.stiffness == reference.stiffness
    assert np.array_equal(fast.scan, reference.scan)
    free, delta = coupled.spring_line(np.asarray(fast.direction))
    u, v = spring_locus._rank_one(delta)
    sigma = 1e-9
    for k in spring_locus._line_crossings(free, u, v, sigma):
        lam = np.linalg.eigvals(free + k * delta)
        assert np.min(np.abs(lam.real + sigma) / np.maximum(1.0, np.abs(lam))) < 1e-9
