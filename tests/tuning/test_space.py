"""Free parameters: their spellings, their boxes and the bad input each is refused for."""

import math

import numpy as np
import pytest

from fts_analysis.case.document import load_case
from fts_analysis.errors import CaseError
from fts_analysis.tuning.space import document_at, parse_free


def paper_doc(*overrides):
    return load_case("paper-L", list(overrides)).document


def test_an_entry_a_factor_and_a_scalar_set_what_they_name():
    doc = paper_doc("position_controller.p=[5000.0, 5000.0, 500.0]")
    free = parse_free(["position_controller.p[0]=300:50000", "impedance.inertia*=0.5:10",
                       "load.duration=1:5"], ["position_controller.p[0]"], doc)
    tuned = document_at(doc, free, (1234.0, 2.0, 4.0))
    # (a validated vector key is a diagonal matrix: [i] is its diagonal entry)
    assert np.diag(tuned["position_controller"]["p"]).tolist() == [1234.0, 5000.0, 500.0]
    assert np.diag(tuned["impedance"]["inertia"]).tolist() == [10.0, 10.0, 10.0]
    assert np.count_nonzero(tuned["impedance"]["inertia"]) == 3
    assert tuned["load"]["duration"] == 4.0
    assert doc["position_controller"]["p"][0][0] == 5000.0  # the case itself is not changed
    assert [p.start(doc) for p in free] == [5000.0, 1.0, 3.0]


def test_a_factor_scales_every_entry_of_a_matrix():
    doc = load_case("paper-L", ["impedance.stiffness=[[100.0, 10.0, 0.0], [10.0, 100.0, 0.0], "
                                "[0.0, 0.0, 10.0]]"]).document
    free = parse_free(["impedance.stiffness*=0.5:2"], [], doc)
    rows = document_at(doc, free, (2.0,))["impedance"]["stiffness"]
    assert rows == [[200.0, 20.0, 0.0], [20.0, 200.0, 0.0], [0.0, 0.0, 20.0]]


@pytest.mark.parametrize("log", [False, True])
def test_unit_coordinates_span_the_box_and_invert(log):
    doc = paper_doc()
    (p,) = parse_free(["position_controller.p[0]=300:50000"],
                      ["position_controller.p[0]"] if log else [], doc)
    assert p.value(0.0) == pytest.approx(300.0, rel=1e-12)
    assert p.value(1.0) == pytest.approx(50000.0, rel=1e-12)
    middle = math.sqrt(300.0 * 50000.0) if log else (300.0 + 50000.0) / 2
    assert p.value(0.5) == pytest.approx(middle, rel=1e-12)
    assert p.unit(p.value(0.3)) == pytest.approx(0.3, abs=1e-12)


def test_an_integer_key_takes_whole_values():
    doc = paper_doc("implementation.sample_time=0.001")
    (p,) = parse_free(["implementation.delay=0:4"], [], doc)
    assert p.whole and p.value(0.6) == 2.0
    assert document_at(doc, (p,), (2.0,))["implementation"]["delay"] == 2


@pytest.mark.parametrize("free, log, words", [
    (["robot.wings=1:2"], [], ["unknown numeric key 'robot.wings'", "allowed:"]),
    (["position_controller.p[0]=5:5"], [], ["LO = 5 >= HI = 5"]),
    (["position_controller.p[0]=900:300"], [], ["LO = 900 >= HI = 300"]),
    (["position_controller.p[0]=0:300"], ["position_controller.p[0]"], ["--log needs LO > 0"]),
    (["position_controller.p[0]=-10:300"], ["position_controller.p[0]"],
     ["--log needs LO > 0"]),
    (["position_controller.p[0]=1:3", "position_controller.p[0]=2:4"], [],
     ["already freed by 'position_controller.p[0]'"]),
    (["position_controller.p*=0.5:2", "position_controller.p[1]=2:4"], [],
     ["already freed by 'position_controller.p*'"]),
    (["position_controller.p[0]=-100:300"], [], ["at -100", "position_controller.p"]),
    (["impedance.inertia[0]=0.5:1e20"], [], ["impedance.inertia"]),
    (["position_controller.p[7]=1:2"], [], ["index 7 out of range"]),
    (["position_controller.p=1:2"], [], ["is a matrix", "position_controller.p[i]"]),
    (["position_controller.p[0]*=1:2"], [], ["a scale factor applies to a whole key"]),
    (["position_controller.p[0]=a:2"], [], ["LO and HI must be numbers"]),
    (["position_controller.p[0]=1:2:3"], [], ["expected LO:HI"]),
    (["position_controller.p[0]"], [], ["expected KEY=LO:HI"]),
    (["position_controller.p[0]=1:2"], ["impedance.inertia*"], ["--log 'impedance.inertia*'",
                                                               "not a free parameter"]),
    ([], [], ["give at least one free parameter"]),
])
def test_bad_free_parameters_are_refused_naming_them(free, log, words):
    with pytest.raises(CaseError) as err:
        parse_free(free, log, paper_doc())
    for word in words:
        assert word in str(err.value)
    assert "\n" not in str(err.value)


def test_an_integer_key_is_not_scaled_nor_given_a_fractional_box():
    doc = paper_doc("implementation.sample_time=0.001")
    with pytest.raises(CaseError, match="whole numbers"):
        parse_free(["implementation.delay=0:2.5"], [], doc)
    with pytest.raises(CaseError, match="cannot be scaled"):
        parse_free(["implementation.delay*=1:2"], [], doc)
