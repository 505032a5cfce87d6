"""No check passes on an answer nobody computed: every check of every preset and of variants
that reach the corners (a loaded point fixed to the base, a sampled controller, the other
admittance variant, a margin beyond its search) is walked, and a passing check carries no
sentinel (-1 for an error, None for a number it claims) unless it says its margin is at
least a cap (issue 28)."""

from __future__ import annotations

import pytest

from fts_analysis import api
from fts_analysis.analysis.checks import Check
from fts_analysis.case.document import load_case

NUMBERS = ("error", "margin", "largest", "ratio", "max_real_eig", "min_eig",
           "max_abs_eigenvalue", "drift")
CASES = [(name, ()) for name in ("one-dof", "paper-L", "paper-H", "arm6", "ur5", "panda")] + [
    ("one-dof", ("admittance.variant=compensated",)),
    ("paper-L", ("admittance.variant=compensated",)),
    ("paper-L", ("load.contact_link=1", "load.contact_distance=0")),
    ("paper-L", ("load.contact_link=1", "load.contact_distance=0", "load.force=[0, 0, 0]")),
    ("paper-L", ("implementation.sample_time=0.00005", "requirements.min_delay_margin=150")),
    ("paper-L", ("requirements.min_environment_stiffness=1e7",)),
    ("arm6", ("load.contact_frame=base_link",)),
    ("arm6", ("load.contact_frame=ft_sensor",)),
    ("arm6", ("implementation.sample_time=0.001",)),
]


def sentinels(check: Check) -> list[str]:
    """What a passing ``check`` claims without having computed it."""
    values, found = check.values, []
    if values.get("at_least"):
        return found  # a capped margin: None means "at least the cap", and says so
    for key in NUMBERS:
        if key in values and (values[key] is None or values[key] == -1.0):
            found.append(f"{key} = {values[key]!r}")
    return found


@pytest.mark.parametrize(("preset", "overrides"), CASES,
                         ids=[f"{p}{'+' if o else ''}{'+'.join(o)}" for p, o in CASES])
def test_no_check_passes_with_a_sentinel(preset, overrides):
    result = api.analyze(load_case(preset, list(overrides)))
    for check in result.checks:
        if check.passed:
            assert not sentinels(check), (check.name, check.detail, check.values)
        if check.not_applicable is not None:
            assert not check.passed and check.detail.startswith("not applicable: ")
            assert check.to_json_dict()["not_applicable"] == check.not_applicable


def test_the_walk_finds_the_sentinel_it_guards_against():
    """The old answer for a point on the base: response_fidelity passed with error -1."""
    old = Check("response_fidelity", True, "largest |x - x_des| / |x_des(inf)| = -1",
                {"error": -1.0, "limit": 0.25})
    assert sentinels(old) == ["error = -1.0"]
    assert "not_applicable" not in Check("stable", True, "").to_json_dict()
    with pytest.raises(ValueError):
        Check("x", True, "", {}, "cannot pass")
