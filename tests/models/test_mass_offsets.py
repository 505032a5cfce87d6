"""plant.payload_com and plant.com: a payload's or a link's mass off where the model puts it.
At rest the base sensor carries each weight m g and its moment about the base, r x m g
(closed form); a moved link's body is the URDF with that link's <inertial> moved (second
route: Pinocchio's parser)."""

import numpy as np
import pytest

from fts_analysis.case.document import load_case
from fts_analysis.loops.plant import planar_pinocchio_arm
from fts_analysis.models.urdf_arm import load_urdf_arm
from tests.models.test_urdf_arm import ARM6, Q0

pytest.importorskip("pinocchio")
MASS = 0.7


def _rest_wrench(arm, q):
    return arm.base_wrench(q, np.zeros(arm.n_joints), np.zeros(arm.n_joints))


def test_urdf_payload_offset_adds_r_cross_mg_at_the_base():
    """arm6 (spatial, base_link axes): a 0.7 kg payload at the tool frame's origin adds its
    weight to the force rows; moved by r (tool axes) it adds (R_tool r) x F to the moment rows
    and leaves the force rows as they were (to 1e-9 N, N m)."""
    com = np.array([0.05, -0.03, 0.12])
    arms = [load_urdf_arm(str(ARM6), "base_link", "tool0", Q0, (0.0, 0.0, -9.81),
                          payload=payload, payload_com=offset)
            for payload, offset in ((0.0, np.zeros(3)), (MASS, np.zeros(3)), (MASS, com))]
    empty, at_origin, moved = (_rest_wrench(arm, Q0) for arm in arms)
    weight = at_origin - empty
    np.testing.assert_allclose(np.abs(weight[:3]), [0.0, 0.0, MASS * 9.81], atol=1e-9)
    tip, rotation = arms[0].contact_placement(Q0)
    np.testing.assert_allclose(weight[3:], np.cross(tip, weight[:3]), atol=1e-9)
    np.testing.assert_allclose(moved[:3], at_origin[:3], atol=1e-9)
    np.testing.assert_allclose(moved[3:] - at_origin[3:], np.cross(rotation @ com, weight[:3]),
                               atol=1e-9)


def test_planar_payload_offset_in_the_tip_frame():
    """paper-L: (x, y) in the tip's frame, x along the last link: the moment about z changes
    by (R(phi) r) x F, F = the payload's weight (0, -m g) as the sensor reads it."""
    robot = load_case("paper-L").robot
    q = np.array(robot.q0)
    com = (0.1, 0.04)
    empty, at_origin, moved = (_rest_wrench(planar_pinocchio_arm(robot, None, payload, offset),
                                            q)
                               for payload, offset in ((0.0, (0, 0)), (MASS, (0, 0)),
                                                       (MASS, com)))
    weight = at_origin - empty
    np.testing.assert_allclose(np.abs(weight[:2]), [0.0, MASS * 9.81], atol=1e-9)
    phi = q.sum()
    r = np.array([np.cos(phi) * com[0] - np.sin(phi) * com[1],
                  np.sin(phi) * com[0] + np.cos(phi) * com[1]])
    np.testing.assert_allclose(moved[:2], at_origin[:2], atol=1e-9)
    assert moved[2] - at_origin[2] == pytest.approx(r[0] * weight[1] - r[1] * weight[0],
                                                    abs=1e-9)


def test_urdf_link_com_offset_is_the_urdf_with_the_inertial_moved(tmp_path):
    """arm6's forearm (elbow_joint's body, 3rd joint) 3 cm / -2 cm / 5 cm off: the plant's
    rest wrench and mass matrix equal those of arm6.urdf with the forearm's <inertial>
    origin moved by the same offset (1e-9), and differ from the unmoved arm's."""
    offset = [0.03, -0.02, 0.05]
    com = [[0.0] * 3 for _ in range(6)]
    com[2] = offset
    text = ARM6.read_text()
    moved_text = text.replace('<origin xyz="0 0 0.25"/><mass value="2.275"/>',
                              '<origin xyz="0.03 -0.02 0.3"/><mass value="2.275"/>')
    assert moved_text != text
    moved_file = tmp_path / "arm6_moved.urdf"
    moved_file.write_text(moved_text)
    q = Q0 + 0.3
    plant = load_urdf_arm(str(ARM6), "base_link", "tool0", q, (0.0, 0.0, -9.81), com=com)
    second = load_urdf_arm(str(moved_file), "base_link", "tool0", q, (0.0, 0.0, -9.81))
    model = load_urdf_arm(str(ARM6), "base_link", "tool0", q, (0.0, 0.0, -9.81))
    np.testing.assert_allclose(_rest_wrench(plant, q), _rest_wrench(second, q), atol=1e-9)
    zero = np.zeros(6)
    np.testing.assert_allclose(plant.dynamics(q, zero).mass, second.dynamics(q, zero).mass,
                               atol=1e-9)
    assert np.abs(_rest_wrench(plant, q) - _rest_wrench(model, q)).max() > 0.1


def test_planar_link_com_offset_adds_r_cross_its_weight():
    """paper-L's link 2 (1 kg) 5 cm along and 2 cm across itself: the base moment changes by
    (R(q1 + q2) d) x w, w its weight as the sensor reads it; the force rows stay."""
    robot = load_case("paper-L").robot
    q = np.array(robot.q0)
    offset = (0.05, 0.02)
    per_kg = (_rest_wrench(planar_pinocchio_arm(robot, None, 1.0), q)
              - _rest_wrench(planar_pinocchio_arm(robot), q))  # 1 kg's weight, as read
    weight = robot.link_masses[1] * per_kg[:2]
    at_centre = _rest_wrench(planar_pinocchio_arm(robot), q)
    moved = _rest_wrench(planar_pinocchio_arm(robot, com=[(0, 0), offset, (0, 0)]), q)
    phi = q[0] + q[1]
    r = np.array([np.cos(phi) * offset[0] - np.sin(phi) * offset[1],
                  np.sin(phi) * offset[0] + np.cos(phi) * offset[1]])
    np.testing.assert_allclose(moved[:2], at_centre[:2], atol=1e-9)
    assert moved[2] - at_centre[2] == pytest.approx(r[0] * weight[1] - r[1] * weight[0],
                                                    abs=1e-9)
