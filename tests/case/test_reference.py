"""The case-key reference (docs/reference/case-keys.md) is the generator's output and names
every key of every schema; it goes stale when a key is added without regenerating it."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest

from fts_analysis.case import reference


def committed_reference() -> Path:
    """docs/reference/case-keys.md of the repository this test runs in."""
    return reference.repository_root(Path(__file__)) / reference.OUTPUT


def dotted_keys(schemas: dict) -> set[str]:
    return {f"{section}.{key}" for schema in schemas.values()
            for section, fields in schema.items() for key in fields}


def test_committed_reference_is_the_generators_output():
    path = committed_reference()
    assert path.is_file(), f"{path} is missing; write it with: {reference.REGENERATE}"
    assert path.read_text(encoding="utf-8") == reference.case_keys_markdown(), (
        f"{reference.OUTPUT} is stale (the schema or the generator changed); regenerate it "
        f"with: {reference.REGENERATE}")


def test_every_dotted_key_of_every_schema_is_documented():
    text = committed_reference().read_text(encoding="utf-8")
    keys = dotted_keys(reference.SCHEMAS)
    assert "impedance.inertia" in keys and len(keys) > 50
    missing = sorted(key for key in keys if f"`{key}`" not in text)
    assert not missing, f"keys missing from {reference.OUTPUT}: {missing}"
    for key in [*reference.TOP_LEVEL, *(f"sweeps[].{k}" for k in reference.SWEEP_KEYS)]:
        assert f"`{key}`" in text


def test_every_kind_and_section_has_a_heading():
    text = reference.case_keys_markdown()
    for kind, schema in reference.SCHEMAS.items():
        assert f"## Kind `{kind}`" in text
        for section in schema:
            assert f"### `{kind}`: `[{section}]`" in text


def test_a_key_added_to_a_schema_changes_the_output(monkeypatch):
    before = reference.case_keys_markdown()
    schemas = copy.deepcopy(reference.SCHEMAS)
    schemas["planar"]["impedance"] = {**schemas["planar"]["impedance"],
                                      "added_for_the_test": reference.Number(unit="kg")}
    monkeypatch.setattr(reference, "SCHEMAS", schemas)
    after = reference.case_keys_markdown()
    assert after != before
    assert "`impedance.added_for_the_test`" in after
    # a key without a paper symbol or meaning gets "—" rather than failing the generator
    row = next(line for line in after.splitlines() if "`impedance.added_for_the_test`" in line)
    assert row.count("—") >= 2


@pytest.mark.parametrize("field", [
    "Number", "Vector", "Matrix", "Choice", "Integer", "Text", "Stiffness", "NumberTable"])
def test_every_field_type_is_described(field):
    used = {type(f).__name__ for schema in reference.SCHEMAS.values()
            for fields in schema.values() for f in fields.values()}
    if field not in used:
        pytest.skip(f"no schema uses {field}")
    example = next(f for schema in reference.SCHEMAS.values() for fields in schema.values()
                   for f in fields.values() if type(f).__name__ == field)
    kind, allowed = reference.describe(example)
    assert kind != field and allowed, (field, kind, allowed)


def test_main_writes_the_file_under_the_given_root(tmp_path, capsys):
    written = reference.main([str(tmp_path)])
    assert written == tmp_path / reference.OUTPUT
    assert written.read_text(encoding="utf-8") == reference.case_keys_markdown()
    assert str(written) in capsys.readouterr().out
