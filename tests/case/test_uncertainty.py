"""[uncertainty] and the [sensor] calibration keys: validated once, one-line errors."""

import numpy as np
import pytest

from fts_analysis.case.document import load_case
from fts_analysis.case.uncertainty import document_at, uncertain_parameters
from fts_analysis.errors import CaseError


@pytest.mark.parametrize("override, match", [
    ("uncertainty.link_masses=-0.1", r"'uncertainty.link_masses' = -0.1: expected 0 to 1"),
    ("uncertainty.link_masses=1.5", r"'uncertainty.link_masses' = 1.5: expected 0 to 1"),
    ("uncertainty.sensor_gain=[0.1, -0.2, 0.1]", r"'uncertainty.sensor_gain\[1\]' = -0.2"),
    ("uncertainty.link_masses=[0.1, 0.1]", r"has 2 entries; expected one number or 3"),
    ("uncertainty.sensor_misalignment=2.0", r"= 2: expected 0 to 1.5708 \(rad\)"),
    ("sensor.misalignment=-1.6", r"'sensor.misalignment' = -1.6: expected -1.5708 to 1.5708"),
    ("sensor.gain=[0.1, 0.2]", r"'sensor.gain' has 2 entries; expected one number or 3"),
    ("uncertainty.delay=1", r"'uncertainty.delay' = 1: an uncertain delay .* needs "
                            r"\[implementation\]"),
    ("uncertainty.masses=-0.1", r"'uncertainty.masses' = -0.1: expected 0 to "),
    ("uncertainty.masses=[0.1, 0.1]", r"'uncertainty.masses' has 2 entries; expected one "
                                      r"number or 3"),
    ("uncertainty.masses=1.0", r"'uncertainty.masses' = 1: takes link 1's mass \(1 kg at the "
                               r"set's low end\) to 0 kg; expected below 1 kg"),
    ("uncertainty.payload_com=0.1", r"'uncertainty.payload_com' = 0.1: there is no payload"),
    ("plant.com=[[0.1, 0.0], [0.0, 0.0]]", r"'plant.com' has 2 points; expected 3, one per "
                                           r"link"),
    ("plant.com=[[0.1, 0.0], [0.0], [0.0, 0.0]]", r"'plant.com\[1\]' has 1 entries; "
                                                  r"expected 2 \(x, y in the link's frame\)"),
    ("plant.com=[0.1, 0.0]", r"'plant.com' = \[0.1, 0.0\]: expected a list of points"),
    ("uncertainty.com=[0.1, 0.1]", r"'uncertainty.com' has 2 entries; expected one number "
                                   r"or 3"),
    ("plant.payload_com=[0.1, 0.0, 0.0]", r"'plant.payload_com' has 3 entries; expected 2 "
                                          r"\(x, y in the end effector's frame\)"),
])
def test_bad_uncertainty_is_one_line_naming_the_key(override, match):
    with pytest.raises(CaseError, match=match) as err:
        load_case("paper-L", [override])
    assert "\n" not in str(err.value)


def test_a_point_of_the_set_is_a_plant_and_a_sensor():
    doc = load_case("paper-L", ["uncertainty.link_masses=[0.1, 0.2, 0.3]",
                                "uncertainty.sensor_gain=0.02", "uncertainty.payload=0.5",
                                "plant.payload=0.2"]).document
    parameters = uncertain_parameters(doc)
    names = [p.name for p in parameters]
    assert names == ["link_masses[0]", "link_masses[1]", "link_masses[2]", "payload",
                     "sensor_gain"]
    payload = parameters[3]
    assert (payload.low, payload.high) == (pytest.approx(-0.2), pytest.approx(0.5))  # >= 0
    point = document_at(doc, parameters, (0.1, -0.2, 0.3, -0.2, 0.02))
    np.testing.assert_allclose(point["plant"]["link_masses"], [1.1, 0.8, 1.3])
    assert point["plant"]["payload"] == pytest.approx(0.0)
    assert point["sensor"]["gain"] == pytest.approx(0.02)
    assert "uncertainty" not in point


def test_absolute_masses_stay_positive_after_the_relative_ranges():
    """link 3 of paper-L is 1 kg: 20 % light and 10 % light in common leaves 0.72 kg, so
    0.75 kg off it is refused (naming the entry) and 0.7 kg is not."""
    base = ["uncertainty.link_masses=[0.0, 0.0, 0.2]", "uncertainty.mass_scale=0.1"]
    with pytest.raises(CaseError, match=r"'uncertainty.masses\[2\]' = 0.75: takes link 3's "
                                        r"mass \(0.72 kg .*\) to -0.03 kg") as err:
        load_case("paper-L", base + ["uncertainty.masses=[0.1, 0.1, 0.75]"])
    assert err.value.key == "uncertainty.masses"
    load_case("paper-L", base + ["uncertainty.masses=[0.1, 0.1, 0.7]"])


def test_urdf_masses_are_refused_as_planar_only():
    with pytest.raises(CaseError, match=r"'uncertainty.masses' = 0.1: per-link masses are "
                                        r"planar-only; for a URDF arm use "
                                        r"uncertainty.mass_scale") as err:
        load_case("arm6", ["uncertainty.masses=0.1"])
    assert "\n" not in str(err.value)


def test_masses_and_payload_com_points_are_written_into_the_plant():
    """Absolute masses [kg] add to the relatively moved ones; the payload's centre of mass
    moves by its deviations from plant.payload_com."""
    doc = load_case("paper-L", ["uncertainty.link_masses=0.1", "uncertainty.masses=[0.0, 0.2, "
                                "0.3]", "plant.payload=0.5", "plant.payload_com=[0.1, 0.0]",
                                "uncertainty.payload_com=[0.02, 0.05]"]).document
    parameters = uncertain_parameters(doc)
    names = [p.name for p in parameters]
    assert names == ["link_masses[0]", "link_masses[1]", "link_masses[2]", "masses[1]",
                     "masses[2]", "payload_com[0]", "payload_com[1]"]
    assert [p.unit for p in parameters[3:]] == ["kg", "kg", "m", "m"]
    point = document_at(doc, parameters, (0.1, -0.1, 0.0, 0.2, -0.3, -0.02, 0.05))
    np.testing.assert_allclose(point["plant"]["link_masses"], [1.1, 0.9 + 0.2, 1.0 - 0.3])
    np.testing.assert_allclose(point["plant"]["payload_com"], [0.08, 0.05])


def test_com_points_move_each_link_on_both_axes():
    """uncertainty.com = [0, 0.01, 0.02]: link 2 within +-1 cm and link 3 within +-2 cm on x
    and y (4 scalars, m), added to plant.com."""
    doc = load_case("paper-L", ["uncertainty.com=[0.0, 0.01, 0.02]",
                                "plant.com=[[0.0, 0.0], [0.1, 0.0], [0.0, 0.0]]"]).document
    parameters = uncertain_parameters(doc)
    assert [(p.name, p.high, p.unit) for p in parameters] == [
        ("com[1][0]", 0.01, "m"), ("com[1][1]", 0.01, "m"), ("com[2][0]", 0.02, "m"),
        ("com[2][1]", 0.02, "m")]
    point = document_at(doc, parameters, (0.01, -0.01, -0.02, 0.02))
    np.testing.assert_allclose(point["plant"]["com"], [[0.0, 0.0], [0.11, -0.01], [-0.02, 0.02]])
