"""Case files: load a TOML design or a built-in preset, apply ``--set`` overrides, validate.

Flow: path or preset name -> raw document -> overrides -> schema check -> frozen ``Case``.
"""

from __future__ import annotations

import copy
import math
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from fts_analysis.errors import CaseError
from fts_analysis.schema import validate_document


@dataclass(frozen=True)
class Impedance:
    """Desired impedance (11)/(19): inertia M_d, damping D_d, stiffness K_d."""

    inertia: float
    damping: float
    stiffness: float


@dataclass(frozen=True)
class PositionController:
    """PD position controller (7): stiffness gain P and damping gain D."""

    p: float
    d: float


@dataclass(frozen=True)
class Load:
    """A constant external force F_ext, applied as a step at ``step_time`` for ``duration``."""

    force: float
    step_time: float
    duration: float


@dataclass(frozen=True)
class OneDofCase:
    """The 1-DOF design of Section III: a mass M on a base force sensor."""

    name: str
    mass: float
    impedance: Impedance
    controller: PositionController
    variant: str
    load: Load
    document: dict = field(repr=False, compare=False)  # resolved, as ``show`` prints it

    kind = "one-dof"


def preset_names() -> list[str]:
    """Names of the built-in presets, sorted."""
    files = resources.files("fts_analysis.presets").iterdir()
    return sorted(f.name[:-5] for f in files if f.name.endswith(".toml"))


def preset_description(name: str) -> str:
    """The ``name`` key of a preset: a one-line description."""
    return _read_preset(name).get("name", "")


def _read_preset(name: str) -> dict:
    text = resources.files("fts_analysis.presets").joinpath(f"{name}.toml").read_text()
    return tomllib.loads(text)


def read_document(source: str) -> dict:
    """The raw TOML document of a case file path or a preset name."""
    path = Path(source)
    if path.is_file():
        try:
            return tomllib.loads(path.read_text(encoding="utf-8"))
        except (tomllib.TOMLDecodeError, UnicodeDecodeError) as err:
            raise CaseError(f"case file '{source}': not valid TOML ({err})") from None
    if source in preset_names():
        return _read_preset(source)
    raise CaseError(
        f"case '{source}': no such file, and not a preset (presets: {', '.join(preset_names())})"
    )


def parse_override(text: str) -> tuple[list[str], object]:
    """Split ``section.key=value``; the value is read as TOML, else kept as a plain string."""
    if "=" not in text:
        raise CaseError(f"--set '{text}': expected section.key=value")
    dotted, raw = (part.strip() for part in text.split("=", 1))
    path = dotted.split(".")
    if not dotted or any(not part for part in path) or len(path) > 2:
        raise CaseError(f"--set '{text}': expected a key of the form section.key or key")
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw
    return path, value


def apply_overrides(doc: dict, overrides: list[str]) -> dict:
    """A copy of ``doc`` with every ``section.key=value`` override applied in order."""
    doc = copy.deepcopy(doc)
    for text in overrides:
        path, value = parse_override(text)
        if len(path) == 1:
            doc[path[0]] = value
            continue
        section = doc.setdefault(path[0], {})
        if not isinstance(section, dict):
            raise CaseError(f"--set '{text}': '{path[0]}' is not a section")
        section[path[1]] = value
    return doc


def load_case(source: str, overrides: list[str] | tuple[str, ...] = ()) -> OneDofCase:
    """Load, override and validate a case; the single entry point for every command."""
    doc = validate_document(apply_overrides(read_document(source), list(overrides)))
    return build_case(doc)


def build_case(doc: dict) -> OneDofCase:
    """The typed case of a validated document."""
    return _one_dof_case(doc)


def _one_dof_case(doc: dict) -> OneDofCase:
    mass = doc["robot"]["mass"]
    pc = doc["position_controller"]
    if "d" in pc:
        d = pc["d"]
    elif "damping_ratio" in pc:
        d = 2.0 * pc["damping_ratio"] * math.sqrt(pc["p"] * mass)
    else:
        raise CaseError(
            "case key 'position_controller.d' is missing; give d or damping_ratio"
        )
    imp = doc["impedance"]
    load = doc["load"]
    return OneDofCase(
        name=doc["name"],
        mass=mass,
        impedance=Impedance(imp["inertia"], imp["damping"], imp["stiffness"]),
        controller=PositionController(pc["p"], d),
        variant=doc["admittance"]["variant"],
        load=Load(load["force"], load["step_time"], load["duration"]),
        document=doc,
    )
