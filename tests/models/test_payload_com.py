"""plant.payload_com: the payload's mass off the end-effector frame's origin. At rest the base
sensor carries the payload's weight m g and its moment about the base, r x m g (closed form)."""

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
