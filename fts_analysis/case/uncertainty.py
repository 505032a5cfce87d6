"""[uncertainty]: the set of plants and sensors a case's robust checks range over.

Each key is a half-width around the nominal, the plant and sensor the case states ([plant],
[sensor]; the controller's model where they are absent):

- ``link_masses`` (planar): each link's mass within (1 +- h_i) of nominal, independently;
- ``masses`` [kg] (planar): each link's mass within +- h_i of nominal, independently (added
  after ``link_masses`` and ``mass_scale``; no link's mass may reach 0 anywhere in the set);
- ``mass_scale``: every mass by one common factor (1 +- h);
- ``com`` [m]: each moving link's centre of mass (``plant.com``, in the link's frame: planar
  x, y per link; URDF x, y, z per joint's body) within +- h_i on every axis, independently;
- ``payload`` [kg]: the payload at the tip within +- h of nominal, never below 0;
- ``payload_com`` [m]: the payload's centre of mass (``plant.payload_com``, in the end
  effector's frame: planar x, y; URDF x, y, z) within +- h_i per axis (needs a payload);
- ``sensor_gain``: one number is one common gain error +- h of every axis; a list gives each
  axis its own independent range;
- ``sensor_misalignment`` [rad]: each angle (planar one, spatial three) within +- h;
- ``sensor_bias`` [N, N m]: each axis's bias within +- h, independently;
- ``pd_gain``: the plant's joint PD gains, P and D together, within (1 +- h) of nominal
  (``plant.pd_gain``: a servo's torque-constant error);
- ``delay`` [samples]: ``implementation.delay`` within +- h, never below 0 (needs
  [implementation]; judged where the whole analysis runs: the vertices and the nominal).

A point of the set is a deviation per ``Uncertain`` parameter; ``document_at`` writes it into
the case's [plant] and [sensor] and validates the result, so the point is analysed as any case.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import numpy as np

from fts_analysis.case.schema import validate_document
from fts_analysis.case.sections import rotation_angles, task_axes_of
from fts_analysis.errors import CaseError


@dataclass(frozen=True)
class Uncertain:
    """One uncertain scalar: ``name`` (``link_masses[0]``, ``sensor_gain``, ...), its case key,
    the deviation's range [low, high] and its unit (``1``: relative to nominal)."""

    name: str
    key: str
    low: float
    high: float
    unit: str

    def to_json_dict(self) -> dict:
        return {"name": self.name, "key": self.key, "low": self.low, "high": self.high,
                "unit": self.unit}


def payload_axes(doc: dict) -> int:
    """The entries of plant.payload_com: planar x, y in the tip's frame; URDF x, y, z."""
    return 2 if doc["kind"] == "planar" else 3


def com_shape(doc: dict) -> tuple[int, int]:
    """(links, axes) of plant.com: planar one [x, y] per link, URDF one [x, y, z] per joint."""
    if doc["kind"] == "planar":
        return len(doc["robot"]["link_lengths"]), 2
    return len(doc["robot"]["q0"]), 3


def _widths(section: dict, key: str, size: int, what: str) -> list[float]:
    """h as ``size`` half-widths: one number for every entry, or exactly ``size`` of them."""
    value = section[key]
    if not isinstance(value, list):
        return [float(value)] * size
    if len(value) != size:
        raise CaseError(f"case key 'uncertainty.{key}' has {len(value)} entries; expected one "
                        f"number or {size}, {what}", key=f"uncertainty.{key}")
    return [float(v) for v in value]


def check_sensor_calibration(doc: dict) -> None:
    """[sensor] gain and bias: one number or one per wrench axis; misalignment: one number
    or (spatial and position tasks) three angles. CaseError naming the key otherwise."""
    sensor = doc.get("sensor") or {}
    if doc["kind"] == "one-dof" or not sensor:
        return
    axes = task_axes_of(doc)
    m = len(axes)
    sizes = {"gain": m, "bias": m, "misalignment": rotation_angles(axes)}
    for key, size in sizes.items():
        value = sensor.get(key)
        if isinstance(value, list) and len(value) not in (1, size):
            raise CaseError(f"case key 'sensor.{key}' has {len(value)} entries; expected one "
                            f"number or {size}", key=f"sensor.{key}")


def check_plant(doc: dict) -> None:
    """plant.payload_com: one entry per axis of the end effector's frame (payload_axes);
    plant.com: one point per link (com_shape)."""
    links = (doc.get("plant") or {}).get("com")
    if links is not None:
        count, axes = com_shape(doc)
        what = "link" if doc["kind"] == "planar" else "joint (robot.q0)"
        if len(links) != count:
            raise CaseError(f"case key 'plant.com' has {len(links)} points; expected {count}, "
                            f"one per {what}", key="plant.com")
        for i, point in enumerate(links):
            if len(point) != axes:
                raise CaseError(f"case key 'plant.com[{i}]' has {len(point)} entries; "
                                f"expected {axes} ({'x, y' if axes == 2 else 'x, y, z'} in the "
                                "link's frame)", key="plant.com")
    com = (doc.get("plant") or {}).get("payload_com")
    if com is not None and len(com) != payload_axes(doc):
        axes = "x, y" if payload_axes(doc) == 2 else "x, y, z"
        raise CaseError(f"case key 'plant.payload_com' has {len(com)} entries; expected "
                        f"{payload_axes(doc)} ({axes} in the end effector's frame)",
                        key="plant.payload_com")


def _mass_widths(doc: dict, section: dict) -> list[float]:
    """uncertainty.masses as one half-width per link [kg]; CaseError where the set would take
    a link's mass to 0 or below (after link_masses and mass_scale at their low ends)."""
    if doc["kind"] != "planar":
        raise CaseError(f"case key 'uncertainty.masses' = {section['masses']}: per-link masses "
                        "are planar-only; for a URDF arm use uncertainty.mass_scale",
                        key="uncertainty.masses")
    nominal = (doc.get("plant") or {}).get("link_masses", doc["robot"]["link_masses"])
    widths = _widths(section, "masses", len(nominal), "one per link")
    relative = (_widths(section, "link_masses", len(nominal), "one per link")
                if "link_masses" in section else [0.0] * len(nominal))
    scale = 1.0 - section.get("mass_scale", 0.0)
    for i, (mass, h, r) in enumerate(zip(nominal, widths, relative)):
        lowest = mass * scale * (1.0 - r)
        if h >= lowest:
            name = "masses" if not isinstance(section["masses"], list) else f"masses[{i}]"
            raise CaseError(f"case key 'uncertainty.{name}' = {h:g}: takes link {i + 1}'s mass "
                            f"({lowest:g} kg at the set's low end) to {lowest - h:g} kg; "
                            f"expected below {lowest:g} kg", key="uncertainty.masses")
    return widths


def uncertain_parameters(doc: dict) -> tuple[Uncertain, ...]:
    """The uncertain scalars of a validated document's [uncertainty] (empty without one);
    CaseError where a range does not fit the robot (list sizes)."""
    section = doc.get("uncertainty") or {}
    out: list[Uncertain] = []

    def add(name, key, h, unit, low=None):
        if h > 0:
            out.append(Uncertain(name, f"uncertainty.{key}", -h if low is None else low, h, unit))

    if "link_masses" in section:
        links = len(doc["robot"]["link_masses"])
        for i, h in enumerate(_widths(section, "link_masses", links, "one per link")):
            add(f"link_masses[{i}]", "link_masses", h, "1")
    if "masses" in section:
        for i, h in enumerate(_mass_widths(doc, section)):
            add(f"masses[{i}]", "masses", h, "kg")
    if "com" in section:
        count, axes = com_shape(doc)
        for i, h in enumerate(_widths(section, "com", count, "one per link")):
            for j in range(axes):
                add(f"com[{i}][{j}]", "com", h, "m")
    if "mass_scale" in section:
        add("mass_scale", "mass_scale", section["mass_scale"], "1")
    if "payload" in section:
        nominal = (doc.get("plant") or {}).get("payload", 0.0)
        add("payload", "payload", section["payload"], "kg", max(-section["payload"], -nominal))
    if "payload_com" in section:
        if (doc.get("plant") or {}).get("payload", 0.0) <= 0 and not section.get("payload"):
            raise CaseError(f"case key 'uncertainty.payload_com' = {section['payload_com']}: "
                            "there is no payload to move; set plant.payload > 0 or "
                            "uncertainty.payload", key="uncertainty.payload_com")
        widths = _widths(section, "payload_com", payload_axes(doc), "one per axis of the end "
                         "effector's frame")
        for i, h in enumerate(widths):
            add(f"payload_com[{i}]", "payload_com", h, "m")
    if "pd_gain" in section:
        add("pd_gain", "pd_gain", section["pd_gain"], "1")
    if "delay" in section:
        implementation = doc.get("implementation") or {}
        if "sample_time" not in implementation:
            raise CaseError(f"case key 'uncertainty.delay' = {section['delay']}: an uncertain "
                            "delay is counted in samples and needs [implementation] (set "
                            "implementation.sample_time)", key="uncertainty.delay")
        nominal = implementation.get("delay", 0)
        add("delay", "delay", float(section["delay"]), "samples",
            max(-float(section["delay"]), -float(nominal)))
    axes = task_axes_of(doc)
    m = len(axes)
    if "sensor_gain" in section:
        value = section["sensor_gain"]
        if isinstance(value, list):
            for i, h in enumerate(_widths(section, "sensor_gain", m, "one per wrench axis")):
                add(f"sensor_gain[{i}]", "sensor_gain", h, "1")
        else:
            add("sensor_gain", "sensor_gain", value, "1")
    if "sensor_misalignment" in section:
        angles = rotation_angles(axes)
        widths = _widths(section, "sensor_misalignment", angles, "one angle per rotation axis")
        for i, h in enumerate(widths):
            add(f"sensor_misalignment[{i}]", "sensor_misalignment", h, "rad")
    if "sensor_bias" in section:
        for i, h in enumerate(_widths(section, "sensor_bias", m, "one per wrench axis")):
            add(f"sensor_bias[{i}]", "sensor_bias", h, "N | N m")
    return tuple(out)


def document_at(doc: dict, parameters: tuple[Uncertain, ...], deviations) -> dict:
    """The validated document of the case at one point of its set: [plant] and [sensor]
    moved by ``deviations`` (one per parameter), [uncertainty] removed."""
    point = copy.deepcopy(doc)
    point.pop("uncertainty", None)
    plant = point.setdefault("plant", {})
    sensor = dict(point.get("sensor") or {})
    by_name = dict(zip((p.name for p in parameters), (float(d) for d in deviations)))
    scale = 1.0 + by_name.get("mass_scale", 0.0)
    masses_move = "mass_scale" in by_name or any(
        name.startswith(("link_masses[", "masses[")) for name in by_name)
    if doc["kind"] == "planar" and masses_move:  # (else the model's arm stays the plant)
        masses = plant.get("link_masses", doc["robot"]["link_masses"])
        plant["link_masses"] = [mass * scale * (1.0 + by_name.get(f"link_masses[{i}]", 0.0))
                                + by_name.get(f"masses[{i}]", 0.0)
                                for i, mass in enumerate(masses)]
    elif doc["kind"] == "urdf" and "mass_scale" in by_name:
        plant["mass_scale"] = plant.get("mass_scale", 1.0) * scale
    elif "mass_scale" in by_name:
        plant["mass"] = plant.get("mass", doc["robot"]["mass"]) * scale
    if "delay" in by_name:
        point["implementation"]["delay"] = int(round(
            point["implementation"].get("delay", 0) + by_name["delay"]))
    if "pd_gain" in by_name:
        plant["pd_gain"] = plant.get("pd_gain", 0.0) + by_name["pd_gain"]
    if "payload" in by_name:
        plant["payload"] = max(0.0, plant.get("payload", 0.0) + by_name["payload"])
    if any(name.startswith("com[") for name in by_name):
        count, axes = com_shape(doc)
        nominal = plant.get("com", [[0.0] * axes for _ in range(count)])
        plant["com"] = [[value + by_name.get(f"com[{i}][{j}]", 0.0)
                         for j, value in enumerate(point)] for i, point in enumerate(nominal)]
    com = [by_name.get(f"payload_com[{i}]") for i in range(payload_axes(doc))]
    if any(c is not None for c in com):
        nominal = plant.get("payload_com", [0.0] * len(com))
        plant["payload_com"] = [n + (c or 0.0) for n, c in zip(nominal, com)]
    for key in ("gain", "misalignment", "bias"):
        entries = sorted((name, value) for name, value in by_name.items()
                         if name.startswith(f"sensor_{key}"))
        if entries:
            moved = np.asarray(sensor.get(key, 0.0), dtype=float) + np.array(
                [value for _, value in entries])
            sensor[key] = float(moved[0]) if moved.size == 1 else moved.tolist()
    if sensor:
        point["sensor"] = sensor
    if not plant:  # nothing moved the plant: no [plant] section, the model is the plant
        point.pop("plant")
    return validate_document(point)
