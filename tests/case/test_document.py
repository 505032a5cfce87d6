"""Case files: presets, overrides, derived gains and every kind of bad input."""

import math

import pytest

from fts_analysis.case.document import apply_overrides, load_case, parse_override, preset_names
from fts_analysis.errors import CaseError


def test_one_dof_preset_has_the_issue_values():
    case = load_case("one-dof")
    assert (case.mass, case.impedance.inertia, case.impedance.damping) == (1.0, 5.0, 31.3)
    assert (case.impedance.stiffness, case.controller.p) == (100.0, 5000.0)
    # D = 2 * ratio * sqrt(P M) = 1.4 * sqrt(5000)
    assert case.controller.d == pytest.approx(1.4 * math.sqrt(5000.0), rel=1e-15)
    assert case.variant == "basic"
    assert (case.load.force, case.load.step_time, case.load.duration) == (1.0, 0.0, 3.0)
    assert "one-dof" in preset_names()


def test_explicit_d_takes_precedence_over_damping_ratio():
    case = load_case("one-dof", ["position_controller.d=42"])
    assert case.controller.d == 42.0


def test_damping_ratio_uses_the_case_mass(write_case, one_dof_doc):
    one_dof_doc["robot"]["mass"] = 4.0
    case = load_case(write_case(one_dof_doc))
    assert case.controller.d == pytest.approx(2 * 0.7 * math.sqrt(5000.0 * 4.0), rel=1e-15)


def test_overrides_read_toml_values_and_fall_back_to_strings():
    assert parse_override("impedance.inertia=8") == (["impedance", "inertia"], 8)
    assert parse_override("a.b=[8.0, 8.0, 8.0]") == (["a", "b"], [8.0, 8.0, 8.0])
    assert parse_override("a.b=true") == (["a", "b"], True)
    assert parse_override("admittance.variant=compensated") == (
        ["admittance", "variant"], "compensated")
    doc = apply_overrides({"kind": "one-dof"}, ["name=x y", "robot.mass=2"])
    # an overridden section key records where its value now comes from (issue 12)
    assert doc == {"kind": "one-dof", "name": "x y", "robot": {"mass": 2},
                   "sources": {"robot.mass": "override (--set)"}}


def test_defaults_are_filled_in(write_case, one_dof_doc):
    del one_dof_doc["load"]
    del one_dof_doc["admittance"]
    case = load_case(write_case(one_dof_doc))
    assert case.variant == "basic"
    assert (case.load.force, case.load.step_time, case.load.duration) == (0.0, 0.0, 3.0)


@pytest.mark.parametrize(
    ("override", "message"),
    [
        ("robot.mass=0", r"'robot.mass' = 0: must be > 0"),
        ("robot.mass=-1", r"'robot.mass' = -1: must be > 0"),
        ("impedance.inertia=-5", r"'impedance.inertia' = -5: must be > 0"),
        ("impedance.damping=0", r"'impedance.damping' = 0: must be > 0"),
        ("impedance.stiffness=-1", r"'impedance.stiffness' = -1: must be > 0"),
        ("position_controller.p=0", r"'position_controller.p' = 0: must be > 0"),
        ("position_controller.d=-3", r"'position_controller.d' = -3: must be > 0"),
        ("position_controller.damping_ratio=0", r"'position_controller.damping_ratio' = 0"),
        ("load.step_time=-1", r"'load.step_time' = -1: must be >= 0"),
        ("robot.mass=nan", r"'robot.mass' = nan: expected a finite number"),
        ("impedance.stiffness=inf", r"'impedance.stiffness' = inf: expected a finite number"),
        ("robot.mass=heavy", r"'robot.mass' = 'heavy': expected a number"),
        ("robot.mass=true", r"'robot.mass' = True: expected a number"),
        ("admittance.variant=fancy", r"'admittance.variant' = 'fancy': expected one of"),
        ("robot.colour=3", r"unknown key 'robot.colour'; allowed: mass"),
        ("gripper.mass=3", r"unknown section \[gripper\] for kind 'one-dof'; allowed: admittance"),
        ("kind=hexapod", r"'kind' = 'hexapod': expected one of"),
        ("colour=3", r"unknown case key 'colour'; allowed: kind, name"),
        ("robot.mass", r"--set 'robot.mass': expected section.key=value"),
        ("a.b.c=1", r"expected a key of the form section.key"),
    ],
)
def test_bad_values_name_the_key_and_what_is_allowed(override, message):
    with pytest.raises(CaseError, match=message):
        load_case("one-dof", [override])


def test_missing_required_key(write_case, one_dof_doc):
    del one_dof_doc["impedance"]["stiffness"]
    with pytest.raises(CaseError, match=r"'impedance.stiffness' is missing"):
        load_case(write_case(one_dof_doc))


def test_neither_d_nor_damping_ratio(write_case, one_dof_doc):
    del one_dof_doc["position_controller"]["damping_ratio"]
    with pytest.raises(CaseError, match=r"position_controller.d' is missing; give d or"):
        load_case(write_case(one_dof_doc))


def test_missing_file_and_malformed_toml(write_case):
    with pytest.raises(CaseError, match=r"case 'nope.toml': no such file, and not a preset"):
        load_case("nope.toml")
    with pytest.raises(CaseError, match=r"not valid TOML"):
        load_case(write_case("kind = \n[robot"))
