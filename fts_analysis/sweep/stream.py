"""Running a sweep chunk by chunk: compute a chunk, hand its rows on, drop it.

The grid's points are made per chunk from the flat point index (never the whole grid at
once); chunks are evaluated here, in a process pool or on a Dask cluster, with a bounded
number in flight, and handed on in grid order to the tally and the sinks (callables that take
a chunk's rows: the CSV writer, the JSON spool, a table being filled). What is held at the
end is what SweepTally keeps, plus whatever a sink keeps.

What evaluates a chunk is given (sweep/evaluate.stream_sweep: sweep/points.evaluate_chunk,
every sweep); without it, the 1-DOF closed forms (sweep/closed_form_rows.py), so that a 1-DOF
map loads none of the analysis.
"""

from __future__ import annotations

import ctypes
import fcntl
import math
import multiprocessing
import os
import pickle
import sys
import time
from dataclasses import replace
from multiprocessing import BufferTooShort
from typing import Callable, Iterable, Iterator

import numpy as np

from fts_analysis.analysis.one_dof_batch import prepare
from fts_analysis.numerics.executor import ordered_map
from fts_analysis.sweep.closed_form_rows import closed_form_rows
from fts_analysis.sweep.columns import hardware_sections, judged_points, sweep_columns
from fts_analysis.sweep.grid import value_at
from fts_analysis.sweep.summary import SweepSummary, SweepTally

CHUNK = {"one-dof": 32_768, "planar": 64, "urdf": 16}  # 1-DOF chunks stay in cache (measured best)


def chunk_points(axes: tuple, first: int, stop: int) -> np.ndarray:
    """Points ``first`` to ``stop`` - 1 of the grid in C order, shape (k, axes): the rows of
    grid.grid_points(axes)[first:stop], without making the whole grid."""
    shape = tuple(a.values.size for a in axes)
    index = np.unravel_index(np.arange(first, stop), shape)
    return np.stack([a.values[i] for a, i in zip(axes, index)], axis=-1)


def chunk_size(doc: dict, axes: tuple) -> int:
    """Points per chunk: 8 where the points go through ``analyze`` one by one (hardware
    sections, or a 1-DOF grid the closed forms do not cover: columns.judged_points); 1-DOF
    chunks of a two-axis grid hold whole rows of it where a row fits
    (closed_form_rows.grid_block then computes the terms of one axis once per value)."""
    if hardware_sections(doc, axes) or (doc["kind"] == "one-dof" and judged_points(doc, axes)):
        return 8
    step, row = CHUNK[doc["kind"]], axes[-1].values.size
    if doc["kind"] == "one-dof" and len(axes) == 2 and row <= step:
        return step // row * row
    return step


def stream_rows(doc: dict, axes: tuple, sinks: Iterable[Callable[[np.ndarray], None]] = (),
                executor: str = "local", scheduler: str | None = None,
                progress: Callable[[int, int], None] | None = None, jobs: int = 0,
                grids: bool = False, overlap: bool = False, contacts: bool = False,
                evaluate: Callable | None = None) -> SweepSummary:
    """Evaluate every grid point of a validated case document; each chunk's rows go to every
    sink in grid order, then are dropped.

    ``executor``, ``scheduler``, ``jobs`` and ``progress`` as in sweep.run_sweep; ``grids``
    keeps the verdict and margin grids (for the plot). A sink is a callable that takes a
    chunk's rows, or a text sink (sweep_output.TextSink: ``text(rows, first)`` and
    ``write``). ``overlap``: with ``jobs`` = 0 a 1-DOF grid of more than four chunks is
    computed, and its text sinks' text formatted, in worker processes (_workers) while this
    one writes. ``compute_seconds``: in this process, the time spent computing (not in the
    tally and the sinks); with worker processes or Dask, the sweep's wall time (their
    computing overlaps the writing here). Neither includes the one-time derivation of the
    1-DOF closed forms. ``contacts``: every judged point runs the body-contact scan
    (sweep --contacts; otherwise only where the case requires body contacts); ``evaluate``
    computes a chunk's rows, ``evaluate(doc, axes, points)`` (picklable; with ``contacts``
    already bound), None: closed_form_rows, for a sweep that judged_points leaves to the
    closed forms only.
    """
    columns, checks = sweep_columns(doc, axes)
    if evaluate is None:
        if judged_points(doc, axes):
            raise ValueError("stream_rows: this sweep's points go through analyze; pass "
                             "evaluate (sweep.evaluate.stream_sweep does)")
        evaluate = closed_form_rows
    tally = SweepTally(doc["kind"], doc["admittance"]["variant"], axes, columns, checks,
                       tuple(value_at(doc, a) for a in axes), grids)
    total = math.prod(a.values.size for a in axes)
    step = chunk_size(doc, axes)
    bounds = ((first, min(first + step, total)) for first in range(0, total, step))
    if doc["kind"] == "one-dof":
        prepare(doc["admittance"]["variant"])  # one-time symbolic derivation, not timed
    sinks = list(sinks)
    texts = [s for s in sinks if hasattr(s, "text")]
    parts, elsewhere = _ordered_parts(doc, axes, bounds, -(-total // step), executor,
                                      scheduler, jobs, texts if overlap else None, evaluate)
    start, handling, done = time.perf_counter(), 0.0, 0
    for rows, made in parts:
        begin = time.perf_counter()
        tally.add(rows)
        made = iter(made or [sink.text(rows, done) for sink in texts])
        for sink in sinks:
            if hasattr(sink, "text"):
                sink.write(next(made))
            else:
                sink(rows)
        handling += time.perf_counter() - begin
        done += rows.shape[0]
        if progress:
            progress(done, total)
    seconds = time.perf_counter() - start
    return replace(tally.summary(seconds if elsewhere else seconds - handling),
                   verdict_scope=verdict_scope(doc, axes, contacts))


def verdict_scope(doc: dict, axes: tuple, contacts: bool) -> str:
    """What the map's verdict column covers, in one sentence."""
    if not judged_points(doc, axes):
        return ("the verdict of check at each point, from the closed forms of Section III "
                "(the checks, the effective stiffness, the requirements' step response and "
                "decay; continuous, so a passing point warns: sampling)")
    required = (doc.get("requirements") or {}).get("contacts")
    if doc["kind"] == "one-dof" or required == "off":
        return "the verdict of check at each point"
    if contacts or required == "required":
        return "the verdict of check at each point, body contacts included"
    return ("the verdict of check at each point, leaving out body contacts (the body-contact "
            "scan runs at sweep points with --contacts or requirements.contacts = "
            "\"required\")")


def _ordered_parts(doc, axes, bounds, chunks, executor, scheduler, jobs,
                   texts, evaluate) -> tuple[Iterator[tuple], bool]:
    """(the chunks' (rows, their text per text sink or None) in grid order, whether they are
    computed in other processes); ``bounds`` yields (first, stop) of each of ``chunks``;
    ``texts``: the text sinks that worker processes may format for, None: no overlap;
    ``evaluate``: what computes a chunk's rows, with the sweep's options (picklable)."""

    if executor == "dask":
        return ((rows, None) for rows in _chunks_by(evaluate, doc, axes, bounds, executor,
                                                    1, scheduler)), True
    cores = os.cpu_count() or 1
    if jobs == 0 and not judged_points(doc, axes):  # vectorised: workers beside the writer
        if texts is not None and _beside_pays(doc, axes, executor, jobs, chunks):
            return _beside(doc, axes, bounds, texts, _workers(cores), evaluate), True
        jobs = 1
    if jobs == 0:  # automatic: every core for planar grids, worth a pool past a few chunks
        jobs = cores if chunks > 4 else 1
    if jobs <= 1 or chunks <= 1:
        return ((evaluate(doc, axes, chunk_points(axes, *b)), None) for b in bounds), False
    return ((rows, None) for rows in _chunks_by(evaluate, doc, axes, bounds, executor,
                                                jobs, scheduler)), True


def _chunks_by(evaluate, doc, axes, bounds, executor, jobs, scheduler) -> Iterator[np.ndarray]:
    """The chunks' rows from the shared executor (numerics/executor.py), in grid order."""
    return ordered_map(evaluate, ((doc, axes, chunk_points(axes, *b)) for b in bounds),
                       executor, jobs, scheduler)


def forks_workers(doc: dict, axes: tuple, executor: str = "local", jobs: int = 0) -> bool:
    """Whether stream_rows with ``overlap`` computes this sweep in worker processes
    beside the writer (_beside)."""
    chunks = -(-math.prod(a.values.size for a in axes) // chunk_size(doc, axes))
    return _beside_pays(doc, axes, executor, jobs, chunks)


def _beside_pays(doc: dict, axes: tuple, executor: str, jobs: int, chunks: int) -> bool:
    return (executor == "local" and jobs == 0 and not judged_points(doc, axes) and chunks > 4
            and sys.platform == "linux" and _workers(os.cpu_count() or 1) > 0)


def beside(function: Callable, *args) -> Callable[[], object]:
    """Start ``function(*args)`` in a forked child process (Linux); the returned callable
    waits for its result and returns it, or raises its error. Elsewhere it runs when called."""
    if sys.platform != "linux":
        return lambda: function(*args)

    context = multiprocessing.get_context("fork")
    receive, send = context.Pipe(duplex=False)
    child = context.Process(target=_result_into, args=(function, args, send), daemon=True)
    child.start()
    send.close()

    def result():
        try:
            return pickle.loads(_receive(receive, child)[8:])
        finally:
            child.join()
            receive.close()

    return result


def _result_into(function, args, send) -> None:
    try:
        send.send_bytes(_RESULT + pickle.dumps(function(*args)))
    except Exception as err:  # noqa: BLE001  (handed to the parent, raised there)
        send.send_bytes(_FAILED + pickle.dumps(err))
    finally:
        send.close()


def _workers(cores: int) -> int:
    """Worker processes for a 1-DOF sweep with outputs: one per core (each computes its
    chunks and formats their text; this process only tallies and writes); none on one core
    or on a busy machine (load average of twice the cores or more), where the route's extra
    CPU (pipes, page faults: about 0.3 s per 1e6 rows) costs more than a second core gives.
    Measured on 2 cores at load 4.3-6.7, 1e6 rows to JSON: 3.44 s wall, 2.20 s CPU with
    workers against 2.93 s, 1.89 s in one process (CSV: 3.26 / 2.04 against 2.77 / 1.76 s)."""
    return cores if cores > 1 and os.getloadavg()[0] < 2 * cores else 0


def _beside(doc, axes, bounds, texts, workers, evaluate) -> Iterator[tuple]:
    """The chunks computed, and their text formatted, by ``workers`` forked child processes
    (chunk i by child i % workers), sent back through one pipe each and taken in grid order.
    The pipes' buffers bound what is in flight (a child waits while this process writes),
    and unlike a process pool this adds no threads here (each would reserve a malloc arena
    and a stack: about 116 MB of address space, measured)."""

    width = len(sweep_columns(doc, axes)[0])
    bounds = list(bounds)
    context = multiprocessing.get_context("fork")
    children, pipes = [], []
    try:
        for w in range(workers):
            receive, send = context.Pipe(duplex=False)
            _widen(send)
            child = context.Process(target=_compute_into, daemon=True,
                                    args=(doc, axes, bounds[w::workers], texts, send,
                                          evaluate))
            child.start()
            send.close()
            children.append(child)
            pipes.append(receive)
        spaces = [[bytearray(1 << 20)] for _ in texts]  # each text sink's, reused
        for i in range(len(bounds)):
            rows = _receive(pipes[i % workers], children[i % workers])
            yield (np.frombuffer(rows, offset=8).reshape(width, -1).T,
                   [_receive(pipes[i % workers], children[i % workers], space)
                    for space in spaces])
    finally:  # also when a sink fails: the children stop
        for child in children:
            if child.is_alive():
                child.kill()
            child.join()
        for pipe in pipes:
            pipe.close()


PIPE_BYTES = 1 << 20  # Linux's default /proc/sys/fs/pipe-max-size for unprivileged users


def _widen(connection) -> None:
    """A child's pipe holds up to PIPE_BYTES (64 kB by default): a finished chunk's rows then
    go in while this process still writes the other child's (Linux; elsewhere as it is)."""
    try:
        fcntl.fcntl(connection.fileno(), getattr(fcntl, "F_SETPIPE_SZ", 1031), PIPE_BYTES)
    except (ImportError, OSError):
        pass


def _receive(pipe, child, space: list | None = None):
    """The next message of a child of _beside, its error raised here; with ``space`` (a
    list holding one bytearray), read into that buffer (a new one if it is too short) and
    returned as a view of it, valid until the next message into it (text is only written:
    a fresh message per chunk would cost page faults)."""
    try:
        if space is None:
            message = pipe.recv_bytes()
        else:
            try:
                message = memoryview(space[0])[:pipe.recv_bytes_into(space[0])]
            except BufferTooShort as short:
                message = short.args[0]
                space[0] = bytearray(2 * len(message))
    except EOFError:
        raise RuntimeError(f"the sweep's worker process ended unexpectedly (exit code "
                           f"{child.join(5) or child.exitcode})") from None
    if message[:8] == _FAILED:
        raise pickle.loads(message[8:])
    return message


_ROWS, _RESULT, _FAILED = b"rows....", b"result..", b"failed.."  # 8 bytes: rows stay aligned


def _compute_into(doc, axes, bounds, texts, send, evaluate) -> None:
    """A child of _beside: each of its chunks' rows (column by column) into ``send``, each
    followed by its text for every text sink; or the error."""
    _keep_freed_memory()
    try:
        for first, stop in bounds:
            rows = evaluate(doc, axes, chunk_points(axes, first, stop))
            # formatted before anything is sent: a send waits for the parent, which then
            # reads the whole chunk at once instead of waiting on this child's formatting
            # while the other child's finished chunk waits on the parent
            text = [sink.text(rows, first) for sink in texts]
            send.send_bytes(_ROWS + np.ascontiguousarray(rows.T).tobytes())
            for piece in text:
                send.send_bytes(piece)
    except Exception as err:  # noqa: BLE001  (handed to the parent, raised there)
        send.send_bytes(_FAILED + pickle.dumps(err))
    finally:
        send.close()


def _keep_freed_memory() -> None:
    """In a worker: glibc's malloc keeps freed memory for the next chunk instead of mapping
    each large NumPy temporary afresh and trimming the heap (measured on 1e6 rows to JSON:
    189,000 -> 52,000 minor page faults, 0.3 s less system time). Other C libraries: nothing."""
    try:
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError):
        return
    mallopt(-3, 32 << 20)  # M_MMAP_THRESHOLD (its maximum): blocks below it come from the heap
    mallopt(-1, 1 << 30)  # M_TRIM_THRESHOLD: freed memory stays in the process
