"""Numeric case keys set by number, as sweeps and tune address them: ``section.key`` for a
number, ``section.key[i]`` for a component of a vector key (a matrix key's i-th diagonal entry),
and a whole vector or matrix key scaled by one factor. Each edit copies only what it changes;
``validated`` checks the document that results as a case.
"""

from __future__ import annotations

import math
import re

from fts_analysis.case.document import build_case
from fts_analysis.case.schema import (
    SCHEMAS,
    Integer,
    Matrix,
    Number,
    NumberOrVector,
    Stiffness,
    Vector,
    validate_document,
)
from fts_analysis.errors import CaseError, FtsError

KEY_PATTERN = re.compile(r"^(?P<key>[a-z_]+\.[a-z_0-9]+)(\[(?P<index>\d+)\])?$")


def numeric_keys(kind: str) -> dict:
    """Numeric keys of a kind: dotted key -> "scalar", "integer", "vector" or "matrix"."""
    shapes = {Number: "scalar", Integer: "integer", Vector: "vector", Matrix: "matrix",
              Stiffness: "scalar or matrix", NumberOrVector: "scalar or vector"}
    return {f"{section}.{key}": shapes[type(field)]
            for section, fields in SCHEMAS[kind].items() for key, field in fields.items()
            if type(field) in shapes}


def key_shape(doc: dict, dotted: str) -> str:
    """"scalar", "integer", "vector" or "matrix": the shape of a numeric key in this case
    (the [environment] stiffness is a number or a matrix, a [sensor] gain or an
    [uncertainty] range a number or a vector, as the case gives it)."""
    shape = numeric_keys(doc["kind"])[dotted]
    if shape in ("scalar or matrix", "scalar or vector"):
        section, key = dotted.split(".")
        given = isinstance(doc.get(section, {}).get(key), list)
        shape = (shape.split(" or ")[1] if given else "scalar")
    return shape


def parse_key(where: str, label: str, doc: dict,
              whole: bool = False) -> tuple[str, str, int | None]:
    """(section, key, index) of a label such as ``impedance.stiffness[0]``; CaseError naming
    ``where`` for an unknown key, a missing or extra index or one out of range. ``whole``: the
    label names a whole vector or matrix key (set, so it can be scaled), without an index."""
    match = KEY_PATTERN.match(label)
    keys = numeric_keys(doc["kind"])
    dotted = match["key"] if match else label
    if not match or dotted not in keys:
        raise CaseError(f"{where}: unknown numeric key '{label}' for kind '{doc['kind']}'; "
                        f"allowed: {', '.join(sorted(keys))} (vectors and matrices as key[i])")
    section, key = dotted.split(".")
    index = None if match["index"] is None else int(match["index"])
    shape = key_shape(doc, dotted)
    if whole:
        if index is not None:
            raise CaseError(f"{where}: a scale factor applies to a whole key; write "
                            f"'{dotted}*' (without [{index}])")
        if shape == "integer":
            raise CaseError(f"{where}: '{dotted}' takes whole numbers; it cannot be scaled")
        if doc.get(section, {}).get(key) is None:
            raise CaseError(f"{where}: '{dotted}' is not set in this case")
        return section, key, None
    if shape in ("scalar", "integer") and index is not None:
        raise CaseError(f"{where}: '{dotted}' is a number; it takes no [index]")
    if shape not in ("scalar", "integer"):
        if index is None:
            raise CaseError(f"{where}: '{dotted}' is a {shape}; address a component as "
                            f"{dotted}[i]")
        size = len(doc.get(section, {}).get(key) or [])
        if size == 0:
            raise CaseError(f"{where}: '{dotted}' is not set in this case")
        if index >= size:
            raise CaseError(f"{where}: index {index} out of range; '{dotted}' has {size} "
                            f"entries (0 to {size - 1})")
    return section, key, index


def with_value(doc: dict, section: str, key: str, index: int | None, value) -> dict:
    """A copy of ``doc`` with one key, one component or one diagonal entry set to ``value``."""
    doc = dict(doc)
    table = doc[section] = dict(doc.get(section, {}))
    if index is None:
        table[key] = value
        return doc
    current = table[key]
    if current and isinstance(current[0], list):  # a matrix: its diagonal entry
        rows = [list(r) for r in current]
        rows[index][index] = value
        table[key] = rows
    else:
        entries = list(current)
        entries[index] = value
        table[key] = entries
    return doc


def with_scaled(doc: dict, section: str, key: str, factor: float) -> dict:
    """A copy of ``doc`` with every entry of one key (number, vector or matrix) times
    ``factor``."""
    doc = dict(doc)
    table = doc[section] = dict(doc.get(section, {}))
    value = table[key]
    if isinstance(value, list):
        table[key] = [[float(v) * factor for v in row] if isinstance(row, list)
                      else float(row) * factor for row in value]
    else:
        table[key] = float(value) * factor
    return doc


def document_at(doc: dict, targets: tuple, values) -> dict:
    """A copy of ``doc`` with each target (a sweep's GridAxis, tune's FreeParameter: its
    section, key, index and ``whole``) at its value: rounded on an integer key; a free
    parameter's ``factor`` multiplies the key's every entry as the case gives it (copies only
    what changes)."""
    for target, value in zip(targets, values):
        if getattr(target, "factor", False):
            doc = with_scaled(doc, target.section, target.key, float(value))
        else:
            value = int(round(value)) if target.whole else float(value)
            doc = with_value(doc, target.section, target.key, target.index, value)
    return doc


def value_of(doc: dict, section: str, key: str, index: int | None) -> float:
    """The case's own value of a key or entry (a matrix key's diagonal entry); NaN if unset."""
    value = doc.get(section, {}).get(key)
    if value is None:
        return math.nan  # the case does not set it (e.g. a sweep that adds [implementation])
    if index is None:
        return float(value)
    entry = value[index]
    return float(entry[index] if isinstance(entry, list) else entry)


def validated(doc: dict, where: str) -> dict:
    """``doc`` validated and built as a case; CaseError prefixed by ``where`` if it is none."""
    try:
        doc = validate_document(doc)
        build_case(doc)
    except FtsError as err:
        raise CaseError(f"{where}: {err}") from None
    return doc
