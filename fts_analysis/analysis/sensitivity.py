"""model_sensitivity: how far the unloaded tip moves per 1 % model error, every design.

A base sensor turns every model error into a phantom force: the controller subtracts the
gravity it believes the arm has from a base wrench that holds the gravity the arm does have.
Two errors, each by central differences of the full nonlinear equilibrium at +-1 %:

- ``mass``: the plant's masses (and inertias) 1 % above the model's, all together;
- ``sensor_gain``: the sensor reading 1 % high on every axis.

Both act on the loop as the controller's model and ideal sensor would run it, rigid base and
no environment, whatever the case's [plant] and [sensor] state.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from fts_analysis.case.sections import task_axes_of
from fts_analysis.errors import FtsError
from fts_analysis.loops.cartesian import CartesianLoop
from fts_analysis.loops.plant import scaled_plant
from fts_analysis.loops.sensor import sensor_calibration

PERCENT = 0.01  # the error the sensitivity is quoted per


def unloaded_drift(loop: CartesianLoop) -> np.ndarray:
    """x - x_0 (m,) of the loop's unloaded equilibrium."""
    return loop.pose(loop.equilibrium(np.zeros(loop.m))) - loop.x0


def model_sensitivity(loop: CartesianLoop, case, stable: bool = True) -> dict:
    """The unloaded tip's motion (m,) per 1 % mass error and per 1 % sensor-gain error, with
    the task's axes; each the central difference of two nonlinear equilibria. ``mass`` and
    ``sensor_gain`` are None, with the ``reason``, where the loop is not stable (a drift it
    never settles to means nothing) or an equilibrium is lost."""
    out = {"axes": list(task_axes_of(case.document)), "mass": None, "sensor_gain": None,
           "reason": None,
           "per": "1 % error (plant's masses 1 % above the model's; sensor reading 1 % high)",
           "unit": "m | rad", "assumes": "rigid base, unloaded, no environment"}
    if not stable:
        return {**out, "reason": "the loop is not stable"}
    ideal = replace(loop, plant_model=None, plant_path=None, calibration=None, pd_scale=1.0)

    def central(build) -> list[float]:
        up, down = unloaded_drift(build(PERCENT)), unloaded_drift(build(-PERCENT))
        return ((up - down) / 2.0).tolist()

    try:
        out["mass"] = central(lambda e: replace(ideal, plant_model=scaled_plant(case, 1.0 + e)))
        out["sensor_gain"] = central(lambda e: replace(
            ideal, calibration=sensor_calibration({"gain": e}, ideal.axes)))
    except (FtsError, np.linalg.LinAlgError) as err:
        return {**out, "mass": None, "sensor_gain": None, "reason": str(err)}
    return out
