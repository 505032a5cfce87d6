"""Running a sweep chunk by chunk: compute a chunk, hand its rows on, drop it.

The grid's points are made per chunk from the flat point index (never the whole grid at
once); chunks are evaluated here, in a process pool or on a Dask cluster, with a bounded
number in flight, and handed on in grid order to the tally and the sinks (callables that take
a chunk's rows: the CSV writer, the JSON spool, a table being filled). What is held at the
end is what SweepTally keeps, plus whatever a sink keeps.
"""

from __future__ import annotations

import math
import pickle
import sys
import time
from collections import deque
from typing import Callable, Iterable, Iterator

import numpy as np

from fts_analysis.errors import CaseError
from fts_analysis.sweep_summary import SweepSummary, SweepTally

IN_FLIGHT_PER_WORKER = 2  # chunks submitted ahead per worker: keeps workers busy, memory bounded


def chunk_points(axes: tuple, first: int, stop: int) -> np.ndarray:
    """Points ``first`` to ``stop`` - 1 of the grid in C order, shape (k, axes): the rows of
    grid.grid_points(axes)[first:stop], without making the whole grid."""
    shape = tuple(a.values.size for a in axes)
    index = np.unravel_index(np.arange(first, stop), shape)
    return np.stack([a.values[i] for a, i in zip(axes, index)], axis=-1)


def chunk_size(doc: dict, axes: tuple) -> int:
    from fts_analysis.sweep import CHUNK, hardware_sections

    return 8 if hardware_sections(doc, axes) else CHUNK[doc["kind"]]


def stream_sweep(doc: dict, axes: tuple, sinks: Iterable[Callable[[np.ndarray], None]] = (),
                 executor: str = "local", scheduler: str | None = None,
                 progress: Callable[[int, int], None] | None = None, jobs: int = 0,
                 grids: bool = False, overlap: bool = False) -> SweepSummary:
    """Evaluate every grid point of a validated case document; each chunk's rows go to every
    sink in grid order, then are dropped.

    ``executor``, ``scheduler``, ``jobs`` and ``progress`` as in sweep.run_sweep; ``grids``
    keeps the verdict and margin grids (for the plot). ``overlap`` (sinks that write text):
    with ``jobs`` = 0 a 1-DOF grid of more than four chunks is computed in one worker process
    while this one writes, where the machine is not busy (_free_core). ``compute_seconds``: in this
    process, the time spent computing (not in the tally and the sinks); with worker processes
    or Dask, the sweep's wall time (their computing overlaps the writing here). Neither
    includes the one-time derivation of the 1-DOF closed forms.
    """
    from fts_analysis.grid import value_at
    from fts_analysis.sweep import sweep_columns

    columns, checks = sweep_columns(doc, axes)
    tally = SweepTally(doc["kind"], doc["admittance"]["variant"], axes, columns, checks,
                       tuple(value_at(doc, a) for a in axes), grids)
    total = math.prod(a.values.size for a in axes)
    step = chunk_size(doc, axes)
    bounds = ((first, min(first + step, total)) for first in range(0, total, step))
    if doc["kind"] == "one-dof":
        from fts_analysis.analysis.one_dof_batch import prepare

        prepare(doc["admittance"]["variant"])  # one-time symbolic derivation, not timed
    sinks = list(sinks)
    parts, elsewhere = _ordered_parts(doc, axes, bounds, -(-total // step), executor,
                                      scheduler, jobs, overlap)
    start, handling, done = time.perf_counter(), 0.0, 0
    for rows in parts:
        begin = time.perf_counter()
        tally.add(rows)
        for sink in sinks:
            sink(rows)
        handling += time.perf_counter() - begin
        done += rows.shape[0]
        if progress:
            progress(done, total)
    seconds = time.perf_counter() - start
    return tally.summary(seconds if elsewhere else seconds - handling)


def _ordered_parts(doc, axes, bounds, chunks, executor, scheduler, jobs,
                   overlap) -> tuple[Iterator[np.ndarray], bool]:
    """(the chunks' rows in grid order, whether they are computed in other processes);
    ``bounds`` yields (first, stop) of each of ``chunks``."""
    import os

    from fts_analysis.sweep import evaluate_chunk

    if executor == "dask":
        return _on_dask(doc, axes, bounds, scheduler), True
    cores = os.cpu_count() or 1
    if jobs == 0 and doc["kind"] == "one-dof":  # vectorised: one worker, to overlap writing
        if overlap and chunks > 4 and sys.platform == "linux" and _free_core(cores):
            return _beside(doc, axes, bounds), True
        jobs = 1
    if jobs == 0:  # automatic: every core for planar grids, worth a pool past a few chunks
        jobs = cores if chunks > 4 else 1
    if jobs <= 1 or chunks <= 1:
        return (evaluate_chunk(doc, axes, chunk_points(axes, *b)) for b in bounds), False
    return _in_pool(doc, axes, bounds, jobs), True


def _free_core(cores: int) -> bool:
    """More than one core and a load average below twice their number: only then does a
    worker beside the writer pay. Measured on 2 cores, 1e6 rows to CSV in process: at load 3
    1.4x faster (1.36-1.43 s wall against 1.90-1.99 s, 16 % more CPU); at load 6.4-12.5
    slower (7-20 % more CPU, 0.3 s more wall)."""
    import os

    return cores > 1 and os.getloadavg()[0] < 2 * cores


def _beside(doc, axes, bounds) -> Iterator[np.ndarray]:
    """The chunks computed by one forked child process and sent back through a pipe, in grid
    order. The pipe's buffer bounds what is in flight (the child waits while this process
    writes), and unlike a process pool this adds no threads here (each would reserve a
    malloc arena and a stack: about 116 MB of address space, measured)."""
    import multiprocessing

    from fts_analysis.sweep import sweep_columns

    width = len(sweep_columns(doc, axes)[0])
    context = multiprocessing.get_context("fork")
    receive, send = context.Pipe(duplex=False)
    child = context.Process(target=_compute_into, args=(doc, axes, bounds, send), daemon=True)
    child.start()
    send.close()
    try:
        while True:
            try:
                message = receive.recv_bytes()
            except EOFError:
                raise RuntimeError(f"the sweep's worker process ended unexpectedly (exit code "
                                   f"{child.join(5) or child.exitcode})") from None
            if message[:8] == _END:
                return
            if message[:8] == _FAILED:
                raise pickle.loads(message[8:])
            yield np.frombuffer(message, offset=8).reshape(-1, width)
    finally:  # also when a sink fails: the child stops
        if child.is_alive():
            child.kill()
        child.join()
        receive.close()


_ROWS, _END, _FAILED = b"rows....", b"end.....", b"failed.."  # 8 bytes: rows stay aligned


def _compute_into(doc, axes, bounds, send) -> None:
    """The child of _beside: every chunk's rows into ``send``, then the end (or the error)."""
    from fts_analysis.sweep import evaluate_chunk

    try:
        for first, stop in bounds:
            rows = np.ascontiguousarray(evaluate_chunk(doc, axes, chunk_points(axes, first,
                                                                               stop)))
            send.send_bytes(_ROWS + rows.tobytes())
        send.send_bytes(_END)
    except Exception as err:  # noqa: BLE001  (handed to the parent, raised there)
        send.send_bytes(_FAILED + pickle.dumps(err))
    finally:
        send.close()


def _in_order(submit: Callable, bounds: Iterable, window: int) -> Iterator[np.ndarray]:
    """Results of ``submit(first, stop)`` futures in submission order, at most ``window``
    submitted and not yet handed on."""
    pending: deque = deque()
    for first, stop in bounds:
        pending.append(submit(first, stop))
        if len(pending) >= window:
            yield pending.popleft().result()
    while pending:
        yield pending.popleft().result()


def _in_pool(doc, axes, bounds, jobs) -> Iterator[np.ndarray]:
    from concurrent.futures import ProcessPoolExecutor

    from fts_analysis.sweep import evaluate_chunk

    pool = ProcessPoolExecutor(max_workers=jobs)
    try:
        yield from _in_order(lambda first, stop: pool.submit(
            evaluate_chunk, doc, axes, chunk_points(axes, first, stop)), bounds,
            IN_FLIGHT_PER_WORKER * jobs)
    finally:  # also when a sink fails: nothing more is computed
        pool.shutdown(wait=True, cancel_futures=True)


def _on_dask(doc, axes, bounds, scheduler) -> Iterator[np.ndarray]:
    try:
        import distributed  # noqa: F401
    except ImportError:
        raise CaseError("--executor dask needs the optional extra: pip install "
                        "'fts-analyze[dask]'") from None
    if not scheduler:
        raise CaseError("--executor dask needs --scheduler ADDRESS (e.g. tcp://host:8786)")
    return _dask_parts(doc, axes, bounds, scheduler)


def _dask_parts(doc, axes, bounds, scheduler) -> Iterator[np.ndarray]:
    from distributed import Client

    from fts_analysis.sweep import evaluate_chunk

    try:
        client = Client(scheduler, timeout="10s")
    except (OSError, TimeoutError) as err:
        raise CaseError(f"--scheduler '{scheduler}': cannot connect ({err})") from None
    with client:
        workers = max(sum(client.nthreads().values()), 1)
        yield from _in_order(lambda first, stop: client.submit(
            evaluate_chunk, doc, axes, chunk_points(axes, first, stop), pure=False), bounds,
            IN_FLIGHT_PER_WORKER * workers)
