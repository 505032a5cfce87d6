"""The text of a sweep table's rows: each row's pieces looked up or formatted, then joined.

The text is byte for byte np.savetxt's (``%.17g``, "," between values, a newline after each
row) or json.dumps's rows (``repr``, null for a non-finite value, "[...]" rows joined by
", "). Most columns of a sweep repeat: a grid axis takes the values of its axis, a 0/1 check
column two values, and the effective stiffness is often a function of one axis. Those are
looked up, each distinct value formatted once; only the other columns' values (typically
``max_real_eig``) go through ``repr`` or ``%.17g``, about 0.35-0.45 us each (CPython's dtoa).
The lookups compare bit patterns, so -0.0, NaN payloads and infinities are never merged.
"""

from __future__ import annotations

import math

import numpy as np

MAX_FLAG_RUN = 16  # adjacent 0/1 columns coded into one integer per row (2**16 texts at most)
SAMPLE = 4096  # rows that first test whether a column is a function of an axis's index
_ONE = np.float64(1.0).view(np.int64)


def _json_number(value: float) -> str:
    return repr(value) if math.isfinite(value) else "null"


class RowText:
    """Formats chunks of a sweep's rows; ``style`` "csv" or "json", ``axes`` the sweep's
    grid axes (its first columns), rows in grid order from the flat point index ``first``."""

    def __init__(self, style: str, axes: tuple = ()) -> None:
        csv = style == "csv"
        self.csv = csv
        self.number = "%.17g".__mod__ if csv else _json_number
        self.zero, self.one = ("0", "1") if csv else ("0.0", "1.0")
        self.separator, self.start, self.end = ("," if csv else ", "), ("" if csv else "["), (
            "\n" if csv else "]")
        self.row_separator = "" if csv else ", "
        self.axes = tuple(np.ascontiguousarray(a.values, dtype=float) for a in axes)
        self.shape = tuple(a.size for a in self.axes)
        self.axis_texts: dict = {}  # axis -> the text of each of its values, made once

    def __call__(self, rows: np.ndarray, first: int = 0) -> str:
        """The text of ``rows`` (shape (k, columns)), the points ``first`` to ``first + k - 1``
        of the grid; it starts with the row separator unless ``first`` is 0."""
        k = rows.shape[0]
        if not k:
            return ""
        slots = _fold(self._groups(rows, self._keys(first, k)), self.start, self.separator,
                      self.end + self.row_separator)
        lists = [_per_row(slot, k) for slot in slots]
        pieces: list = [None] * (k * len(lists))
        for s, texts in enumerate(lists):
            pieces[s::len(lists)] = texts
        if self.row_separator:  # none after the last row
            pieces[-1] = pieces[-1][:-len(self.row_separator)]
        return (self.row_separator if first and self.row_separator else "") + "".join(pieces)

    def _keys(self, first: int, k: int) -> list:
        """Per axis: (its index per row minus the lowest, the lowest, the span), or None
        where the chunk holds too few repeats of the axis's values to look them up."""
        if not self.shape or first + k > math.prod(self.shape):
            return [None] * len(self.shape)  # not this grid's rows
        keys = []
        for key in np.unravel_index(np.arange(first, first + k), self.shape):
            low, high = int(key.min()), int(key.max())
            keys.append((key - low, low, high - low + 1) if 4 * (high - low + 1) <= k else None)
        return keys

    def _groups(self, rows: np.ndarray, keys: list) -> list:
        """The row's pieces in order: ("keys", texts, key per row) or ("rows", texts)."""
        bits = rows.view(np.int64)
        flags = np.all((bits == 0) | (bits == _ONE), axis=0).tolist()  # -0.0 is not a flag
        groups, j = [], 0
        while j < rows.shape[1]:
            if flags[j]:
                stop = j + 1
                while stop < rows.shape[1] and flags[stop] and stop - j < MAX_FLAG_RUN:
                    stop += 1
                groups.append(self._flag_run(rows[:, j:stop]))
                j = stop
                continue
            groups.append(self._axis_keyed(bits[:, j], keys, j)
                          or ("rows", self._numbers(rows[:, j])))
            j += 1
        return groups

    def _flag_run(self, block: np.ndarray) -> tuple:
        """A run of 0/1 columns: one code per row (bit j: column j), each code's text."""
        width = block.shape[1]
        code = np.zeros(block.shape[0], np.uint16)
        for j in range(width):
            code |= (block[:, j] == 1.0).view(np.uint8).astype(np.uint16) << j
        texts = np.empty(1 << width, dtype=object)
        for c in np.flatnonzero(np.bincount(code, minlength=texts.size)).tolist():
            texts[c] = self.separator.join(self.one if (c >> j) & 1 else self.zero
                                           for j in range(width))
        return "keys", texts, code

    def _axis_keyed(self, bits: np.ndarray, keys: list, j: int):
        """("keys", texts, key per row) when the column is a function of one axis's index in
        this chunk: the axis itself, or e.g. a stiffness of that axis alone."""
        if j < len(keys) and keys[j] is not None:
            local, low, span = keys[j]
            values = self.axes[j][low:low + span]
            if np.array_equal(bits, values.view(np.int64)[local]):
                return "keys", self._axis_texts(j)[low:low + span], local
        for axis, key in enumerate(keys):
            if key is None or _function_of(bits[:SAMPLE], key[0][:SAMPLE], key[2]) is None:
                continue
            table = _function_of(bits, key[0], key[2])
            if table is None:
                continue
            present = np.zeros(key[2], bool)
            present[key[0]] = True
            where = np.flatnonzero(present)
            texts = np.empty(key[2], dtype=object)
            texts[where] = list(map(self.number, table[where].view(float).tolist()))
            return "keys", texts, key[0]
        return None

    def _axis_texts(self, axis: int) -> np.ndarray:
        if axis not in self.axis_texts:
            self.axis_texts[axis] = np.array(list(map(self.number, self.axes[axis].tolist())),
                                             dtype=object)
        return self.axis_texts[axis]

    def _numbers(self, values: np.ndarray) -> list:
        """Each value's text (repr, or %.17g), null for a non-finite value in JSON."""
        if self.csv:
            return list(map(self.number, values.tolist()))
        texts = list(map(float.__repr__, values.tolist()))
        for i in np.flatnonzero(~np.isfinite(values)).tolist():
            texts[i] = "null"
        return texts


def _function_of(bits: np.ndarray, key: np.ndarray, size: int) -> np.ndarray | None:
    """The bits of each ``key`` (0 to size - 1) if every row of the same key holds the same
    bits, else None."""
    table = np.zeros(size, np.int64)
    table[key] = bits
    return table if np.array_equal(table[key], bits) else None


def _fold(groups: list, start: str, separator: str, end: str) -> list:
    """The groups with the row's constant text (start, separators, end) folded into the
    looked-up texts next to them; a constant between two "rows" groups stays a slot."""
    constants = [start] + [separator] * (len(groups) - 1) + [end]
    slots: list = []
    for g, group in enumerate(groups):
        before = constants[g]
        if group[0] == "keys":
            slots.append(["keys", before, group[1], group[2], ""])
            continue
        if slots and slots[-1][0] == "keys":
            slots[-1][4] += before
        elif before:
            slots.append(["constant", before])
        slots.append(list(group))
    if slots[-1][0] == "keys":
        slots[-1][4] += constants[-1]
    else:
        slots.append(["constant", constants[-1]])
    return slots


def _per_row(slot: list, k: int) -> list:
    """One text per row of a folded slot."""
    if slot[0] == "rows":
        return slot[1]
    if slot[0] == "constant":
        return [slot[1]] * k
    _, before, texts, key, after = slot
    if before or after:
        texts = texts.copy()
        known = np.flatnonzero(texts != None)  # noqa: E711  (object array: elementwise)
        texts[known] = [before + t + after for t in texts[known].tolist()]
    return texts[key].tolist()
