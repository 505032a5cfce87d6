"""fast/: tested twins of the closed loop's hot paths, found through one registry.

A twin evaluates the same equations as the readable loop in loops/cartesian.py, fused for one
model kind (scalar code around the generated terms of the 3-link arm; the fewest passes over a
URDF arm's Pinocchio data), with the readable loop's signatures and results: ``rhs``,
``setpoints``, ``plant``, ``admittance``, ``measured_wrench`` and the batched
``sample_outputs`` (and, on the 3-link arm, ``joint_torque`` and the sampled plant's
``plant_at`` and ``held_accelerations``); a compliant sensor's plant
has its own (``sensor_twin_for``: ``plant_response``, fast/compliant.py), and a loop no twin
covers may still have one of ``plant`` alone (``plant_twin_for``: a redundant URDF arm with a
miscalibrated sensor).
``CartesianLoop`` asks once (CompliantLoop ``sensor_twin_for``) and each of those methods
hands over to the twin in its first lines; nothing replaces a method. A twin that does not cover a
loop (a [plant], a miscalibrated sensor, another link count, a position task) is None, and
the readable loop runs. tests/fast/ holds every twin to the readable loop to 1e-12
(``CartesianLoop(..., fused_evaluation=False)`` is the reference).

May import: numerics, generated, case, models, errors (never loops: a twin reads the loop it
is given by its public fields).
"""

from __future__ import annotations

from fts_analysis.fast import compliant, planar3, urdf

TWINS = {"planar": planar3.fused_loop, "urdf": urdf.fused_urdf}  # model kind -> twin builder
# model kind -> the builder of a twin of ``plant`` alone, for loops TWINS does not cover
PLANT_TWINS = {"urdf": urdf.fused_urdf_plant}
# the plant arm's kind -> the builder of a compliant sensor's plant (loops/compliant.py)
SENSOR_TWINS = {"urdf": compliant.fused_plant}


def twin_for(loop):
    """The tested twin of ``loop``'s evaluations for its model's kind, or None where no twin
    covers the loop (then the readable loop in loops/cartesian.py runs)."""
    build = TWINS.get(loop.model.kind)
    return None if build is None else build(loop)


def plant_twin_for(loop):
    """The tested twin of ``loop.plant`` alone (a redundant URDF arm whose loop the whole twin
    does not cover: its set-point map and admittance stay in loops/), or None."""
    build = PLANT_TWINS.get(loop.model.kind)
    return None if build is None else build(loop)


def sensor_twin_for(compliant_loop):
    """The tested twin of a CompliantLoop's ``plant_response`` for its plant arm's kind, or
    None (then loops/compliant.py runs its own code)."""
    build = SENSOR_TWINS.get(compliant_loop.arm.kind)
    return None if build is None else build(compliant_loop)
