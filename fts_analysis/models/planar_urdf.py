"""The planar n-link arm of PlanarArm written as a URDF: joints about z, links along x, point
masses at the link centres (inertia about z as given; a rod along x, so I_yy = I_zz and the
tensor is a rigid body's), frames ``link1..n`` at the joints and
``tip`` at the end. Used for plants that differ from the controller's model (a payload at the
tip) and to check the URDF path against PlanarArm.
"""

from __future__ import annotations


def planar_urdf(lengths, masses, inertias=None, payload: float = 0.0,
                payload_com=(0.0, 0.0), com=None) -> str:
    """URDF text of the arm; ``payload`` [kg] is a point mass at the tip (omitted when 0),
    ``payload_com`` [m] off the tip's origin in the tip's frame (x along the last link, y
    across it); ``com`` [m]: one (x, y) per link, its mass off the link's centre in its frame."""
    inertias = inertias if inertias is not None else [0.0] * len(lengths)
    com = com if com is not None else [(0.0, 0.0)] * len(lengths)
    links, joints, parent, offset = ['<link name="base_link"/>'], [], "base_link", 0.0
    for i, (length, mass, izz, (dx, dy)) in enumerate(zip(lengths, masses, inertias, com),
                                                      start=1):
        links.append(f'<link name="link{i}"><inertial><origin xyz="{length / 2 + dx!r} '
                     f'{float(dy)!r} 0"/>'
                     f'<mass value="{mass!r}"/><inertia ixx="1e-9" iyy="{max(izz, 1e-9)!r}" '
                     f'izz="{izz!r}" '
                     'ixy="0" ixz="0" iyz="0"/></inertial></link>')
        joints.append(f'<joint name="joint{i}" type="revolute"><parent link="{parent}"/>'
                      f'<child link="link{i}"/><origin xyz="{offset!r} 0 0"/><axis xyz="0 0 1"/>'
                      '<limit lower="-100" upper="100" effort="1000" velocity="100"/></joint>')
        parent, offset = f"link{i}", length
    tip = ('<link name="tip"/>' if payload <= 0 else
           f'<link name="tip"><inertial><origin xyz="{float(payload_com[0])!r} '
           f'{float(payload_com[1])!r} 0"/><mass value="{payload!r}"/><inertia ixx="0" iyy="0" '
           'izz="0" ixy="0" ixz="0" iyz="0"/></inertial></link>')
    links.append(tip)
    joints.append(f'<joint name="tip_joint" type="fixed"><parent link="{parent}"/>'
                  f'<child link="tip"/><origin xyz="{offset!r} 0 0"/></joint>')
    return ('<?xml version="1.0"?>\n<robot name="planar">\n' + "\n".join(links + joints)
            + "\n</robot>\n")
