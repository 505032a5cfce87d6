"""Sweep tables written while they are formatted: the JSON object and the CSV file.

The text is byte for byte what ``json.dumps(result.to_json_dict())`` and
``np.savetxt(..., delimiter=",", fmt="%.17g", header=..., comments="")`` write, but rows are
formatted CHUNK_ROWS at a time and written at once. ``CsvRows`` and ``JsonRows`` are sinks of
a streamed sweep (sweep_stream.stream_sweep): each chunk's rows are written as the chunk
arrives, and no table is held. The JSON object's head (counts, the nearest failure, the
compute time) comes before its rows, so ``JsonRows`` writes the rows' text to a spool (a
temporary file) and ``write_json_spooled`` writes the head, then copies the spool.
Speed: a row of a 1-DOF sweep is mostly 0/1 columns and a few floats. Each run of adjacent
0/1 columns of a chunk is coded as one integer per row and its text looked up, and a column of
few distinct values (a grid axis) formats each of them once, so mostly only the computed floats
go through ``repr`` (JSON) or ``%.17g`` (CSV).
"""

from __future__ import annotations

import json
import shutil
from itertools import chain
from typing import BinaryIO, Callable, Iterator, TextIO

import numpy as np

CHUNK_ROWS = 8192
MAX_FLAG_RUN = 60  # 0/1 columns coded into one int64 per row


def _column_runs(chunk: np.ndarray) -> list[tuple[int, int, bool]]:
    """(start, stop, flags) runs of adjacent columns; ``flags``: every value is 0 or 1."""
    # -0.0 is not a flag: json.dumps and %.17g write its sign
    flags = (np.all((chunk == 1.0) | ((chunk == 0.0) & ~np.signbit(chunk)), axis=0)
             if chunk.size else [])
    runs: list[tuple[int, int, bool]] = []
    for j, flag in enumerate(flags):
        flag = bool(flag)
        if runs and runs[-1][2] and flag and j - runs[-1][0] < MAX_FLAG_RUN:
            runs[-1] = (runs[-1][0], j + 1, True)
        elif flag:
            runs.append((j, j + 1, True))
        else:
            runs.append((j, j + 1, False))
    return runs


def _flag_texts(block: np.ndarray, zero: str, one: str, separator: str) -> list[str]:
    """The text of each row of a block of 0/1 columns, e.g. "1.0, 0.0, 1.0"."""
    width = block.shape[1]
    codes = block.astype(np.int64) @ (np.int64(1) << np.arange(width, dtype=np.int64))
    unique, index = np.unique(codes, return_inverse=True)
    texts = [separator.join(one if (code >> j) & 1 else zero for j in range(width))
             for code in unique.tolist()]
    return np.array(texts, dtype=object)[index.ravel()].tolist()


def _few_texts(values: np.ndarray, number: Callable[[float], str],
               null: str | None) -> list[str] | None:
    """The text of each value of a column of few distinct values (a grid axis), each
    distinct value formatted once; None for any other column. Zeros are never looked up
    (np.unique merges 0.0 and -0.0)."""
    unique, index = np.unique(values, return_inverse=True)
    if unique.size * 4 > values.size or np.any(values == 0.0):
        return None
    texts = list(map(number, unique.tolist()))
    if null is not None:
        for i in np.flatnonzero(~np.isfinite(unique)).tolist():
            texts[i] = null
    return np.array(texts, dtype=object)[index.ravel()].tolist()


def _chunk_text(chunk: np.ndarray, spec: str, null: str | None, zero: str, one: str,
                separator: str, row_template: str, row_separator: str) -> str:
    """The text of a chunk's rows, joined by ``row_separator``, in one ``%`` formatting.

    ``spec`` formats a number ("%r": repr, as json.dumps; "%.17g", as np.savetxt); ``null``
    replaces non-finite values where given (JSON). Looked-up texts (0/1 runs, few distinct
    values) enter as "%s"; any other column enters as its floats, formatted by ``spec``
    itself, unless it holds a value that ``null`` replaces.
    """
    if not chunk.shape[0]:
        return ""
    number = spec.__mod__
    fields, sources = [], []
    for start, stop, flags in _column_runs(chunk):
        if flags:
            fields.append("%s")
            sources.append(_flag_texts(chunk[:, start:stop], zero, one, separator))
            continue
        values = chunk[:, start]
        texts = _few_texts(values, number, null)
        if texts is not None:
            fields.append("%s")
            sources.append(texts)
        elif null is None or np.isfinite(values).all():
            fields.append(spec)
            sources.append(values.tolist())
        else:
            fields.append("%s")
            texts = list(map(number, values.tolist()))
            for i in np.flatnonzero(~np.isfinite(values)).tolist():
                texts[i] = null
            sources.append(texts)
    template = row_separator.join([row_template % separator.join(fields)] * chunk.shape[0])
    return template % tuple(chain.from_iterable(zip(*sources)))


def json_row_chunks(table: np.ndarray) -> Iterator[str]:
    """The rows of ``table`` as JSON text, one string per chunk (to be joined with ", ")."""
    for first in range(0, table.shape[0], CHUNK_ROWS):
        yield _chunk_text(table[first:first + CHUNK_ROWS], "%r", "null", "0.0", "1.0", ", ",
                          "[%s]", ", ")


def write_json(result, stream: TextIO) -> None:
    """``json.dumps(result.to_json_dict())`` and a newline, written chunk by chunk."""
    head = json.dumps(result.summary_json_dict())
    stream.write(head[:-1] + (', "rows": [' if head != "{}" else '"rows": ['))
    for i, text in enumerate(json_row_chunks(result.table)):
        stream.write(", " + text if i else text)
    stream.write("]}\n")


def write_csv(result, handle: BinaryIO) -> None:
    """The sweep table as CSV into a binary file object: the header line, then every row
    with %.17g (latin-1, as np.savetxt encodes it)."""
    CsvRows(handle, result.columns)(result.table)


class CsvRows:
    """A sweep sink: the CSV header at once, then each chunk's rows as it arrives."""

    def __init__(self, handle: BinaryIO, columns: tuple) -> None:
        self.handle = handle
        handle.write((",".join(columns) + "\n").encode("latin-1"))

    def __call__(self, table: np.ndarray) -> None:
        for first in range(0, table.shape[0], CHUNK_ROWS):
            text = _chunk_text(table[first:first + CHUNK_ROWS], "%.17g", None, "0", "1", ",",
                               "%s\n", "")
            self.handle.write(text.encode("latin-1"))


class JsonRows:
    """A sweep sink: each chunk's rows as JSON text (ASCII), appended to ``spool``."""

    def __init__(self, spool: BinaryIO) -> None:
        self.spool = spool
        self.first = True

    def __call__(self, table: np.ndarray) -> None:
        from fts_analysis.errors import OutputError

        try:
            for text in json_row_chunks(table):
                self.spool.write((text if self.first else ", " + text).encode("ascii"))
                self.first = False
        except OSError as err:
            raise OutputError(f"--json: the temporary file that holds the rows until the "
                              f"summary is known cannot be written ({err.strerror or err}; "
                              "it is in TMPDIR)", key="--json") from None


def write_json_spooled(summary, spool: BinaryIO, stream: TextIO) -> None:
    """The JSON object of a streamed sweep: its head from ``summary`` (a SweepSummary), the
    rows JsonRows wrote to ``spool``, and a newline; the bytes of write_json."""
    head = json.dumps(summary.summary_json_dict())
    stream.write(head[:-1] + ', "rows": [')
    stream.flush()
    spool.seek(0)
    target = getattr(stream, "buffer", None)
    if target is not None:
        shutil.copyfileobj(spool, target, 1 << 20)
        target.flush()
    else:  # a text-only stream (io.StringIO)
        for block in iter(lambda: spool.read(1 << 20), b""):
            stream.write(block.decode("ascii"))
    stream.write("]}\n")
