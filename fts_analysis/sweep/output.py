"""Sweep tables written while they are formatted: the JSON object and the CSV file.

The text is byte for byte what ``json.dumps(result.to_json_dict())`` and
``np.savetxt(..., delimiter=",", fmt="%.17g", header=..., comments="")`` write
(sweep_text.RowText formats it). ``CsvRows`` and ``JsonRows`` are sinks of a streamed sweep
(sweep/evaluate.stream_sweep): each chunk's rows are written as the chunk arrives, and no table
is held. Their ``text`` (rows -> bytes) may run in a worker process and their ``write`` here,
in grid order. The JSON object's head (counts, the nearest failure, the compute time) comes
before its rows, so ``JsonRows`` writes the rows' text to a spool (a temporary file) and
``write_json_spooled`` writes the head, then copies the spool.
"""

from __future__ import annotations

import io
import json
import os
import shutil
from typing import BinaryIO, TextIO

import numpy as np

from fts_analysis.errors import OutputError
from fts_analysis.sweep.row_text import RowText

CHUNK_ROWS = 32_768  # rows of a held table formatted at once


class TextSink:
    """A sweep sink that writes text: ``text(rows, first)`` formats the rows of the grid's
    points ``first`` on (pure: a worker process may run it), ``write`` writes such text;
    calling the sink with rows does both, for rows that follow the ones before."""

    def __init__(self, style: str, axes: tuple) -> None:
        self.format, self.encoding = RowText(style, axes), "latin-1" if style == "csv" else "ascii"
        self.done = 0

    def text(self, rows: np.ndarray, first: int) -> bytes:
        return self.format(rows, first).encode(self.encoding)

    def __call__(self, rows: np.ndarray) -> None:
        for start in range(0, rows.shape[0], CHUNK_ROWS):
            self.write(self.text(rows[start:start + CHUNK_ROWS], self.done))
            self.done += min(CHUNK_ROWS, rows.shape[0] - start)

    def write(self, text: bytes) -> None:
        raise NotImplementedError


def write_json(result, stream: TextIO) -> None:
    """``json.dumps(result.to_json_dict())`` and a newline, written chunk by chunk."""
    head = json.dumps(result.summary_json_dict())
    stream.write(head[:-1] + (', "rows": [' if head != "{}" else '"rows": ['))
    rows = RowText("json", result.axes)
    for first in range(0, result.table.shape[0], CHUNK_ROWS):
        stream.write(rows(result.table[first:first + CHUNK_ROWS], first))
    stream.write("]}\n")


def write_csv(result, handle: BinaryIO) -> None:
    """The sweep table as CSV into a binary file object: the header line, then every row
    with %.17g (latin-1, as np.savetxt encodes it)."""
    CsvRows(handle, result.columns, result.axes)(result.table)


class CsvRows(TextSink):
    """A sweep sink: the CSV header at once, then each chunk's rows as it arrives."""

    def __init__(self, handle: BinaryIO, columns: tuple, axes: tuple = ()) -> None:
        super().__init__("csv", axes)
        self.handle = handle
        handle.write((",".join(columns) + "\n").encode("latin-1"))

    def write(self, text: bytes) -> None:
        self.handle.write(text)


class JsonRows(TextSink):
    """A sweep sink: each chunk's rows as JSON text (ASCII), appended to ``spool``."""

    def __init__(self, spool: BinaryIO, axes: tuple = ()) -> None:
        super().__init__("json", axes)
        self.spool = spool

    def write(self, text: bytes) -> None:
        try:
            self.spool.write(text)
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
    spool.flush()
    spool.seek(0)
    target = getattr(stream, "buffer", None)
    if target is not None:
        target.flush()
        spool.seek(_sent(spool, target))
        shutil.copyfileobj(spool, target, 1 << 20)  # what the kernel did not send
        target.flush()
    else:  # a text-only stream (io.StringIO)
        for block in iter(lambda: spool.read(1 << 20), b""):
            stream.write(block.decode("ascii"))
    stream.write("]}\n")


def _sent(spool: BinaryIO, target: BinaryIO) -> int:
    """How many of the spool's first bytes the kernel wrote to ``target``'s file (os.sendfile:
    no copy through this process, about 120 MB for a 1e6-point map); 0 where either has no
    file descriptor or the system cannot (a terminal, not Linux), the count so far where it
    stops."""
    try:
        source, out = spool.fileno(), target.fileno()
        size = os.fstat(source).st_size
    except (AttributeError, OSError, ValueError, io.UnsupportedOperation):
        return 0
    offset = 0
    while offset < size:
        try:
            sent = os.sendfile(out, source, offset, size - offset)
        except (AttributeError, OSError):
            return offset
        if not sent:
            return offset
        offset += sent
    return offset
