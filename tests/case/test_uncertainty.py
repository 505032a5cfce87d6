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
