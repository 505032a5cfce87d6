"""The verdict's fast body-contact scan (analysis/body_scan.py) against the map's own scan
(contacts.point_margin: a first-loss scan in k per direction with the spring-locus test)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import fts_analysis as fa
from fts_analysis.analysis.body_scan import _embedded, body_margins, fast_margins
from fts_analysis.analysis.contacts import MAP_DIRECTIONS, contact_points, point_margin
from fts_analysis.analysis.environment import directions
from fts_analysis.loops.build import closed_loop
from fts_analysis.loops.environment import port_rows


@pytest.mark.parametrize(("preset", "count"), [("arm6", 1), ("paper-L", 2)])
def test_fast_margins_equal_the_maps_scan_on_the_same_directions(preset, count):
    loop = closed_loop(fa.load_case(preset))
    fan = directions(loop.axes, MAP_DIRECTIONS if loop.m == 3 else 2 * MAP_DIRECTIONS)
    for contact in contact_points(loop, count):
        at = dataclasses.replace(loop, contact=contact)
        a, b = at.linearize_at_rest()
        fast = fast_margins(a, b, port_rows(at)[0], _embedded(fan, loop.axes))
        exact = point_margin(loop, contact)
        if exact.stiffness is None:
            assert not np.isfinite(fast).any(), contact
            continue
        if loop.m == 3:  # the map refines its worst planar angle: it can only go lower
            assert exact.stiffness <= fast.min() * (1 + 2e-3), contact
        else:
            assert fast.min() == pytest.approx(exact.stiffness, rel=2e-3), contact


def test_the_scan_quotes_the_maps_margin_for_the_softest_point():
    case = fa.load_case("paper-L")
    scan = body_margins(case, closed_loop(case), required=1000.0)
    softest = scan.softest()
    assert scan.exact[softest]
    mapped = fa.contact_map(case, 5).to_json_dict()["points"]
    assert [p["label"] for p in mapped] == list(scan.labels)
    assert scan.margins[softest] == pytest.approx(
        min(p["margin"] for p in mapped if p["margin"] is not None), rel=1e-9)
    below = [p["label"] for p in mapped if p["margin"] is not None and p["margin"] < 1000.0]
    assert [scan.labels[i] for i, m in enumerate(scan.margins)
            if m is not None and m < 1000.0] == below
