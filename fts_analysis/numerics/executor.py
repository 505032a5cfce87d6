"""The executor: independent calls spread over worker processes or a Dask cluster, their results
handed back in submission order. Sweeps, tune and the robust checks share it; it knows nothing
of cases (a low layer, beside numerics).

``ordered_map(function, arguments, executor, jobs, scheduler)`` calls ``function(*args)`` for
each tuple of ``arguments``:
- ``executor="local"``: in this process (``jobs <= 1``) or a process pool of ``jobs`` workers;
- ``executor="dask"``: on the distributed cluster at ``scheduler`` (the optional extra).
At most a few calls per worker are submitted ahead, so a long iterable costs bounded memory.
"""

from __future__ import annotations

from collections import deque
from concurrent.futures import ProcessPoolExecutor
from typing import Callable, Iterable, Iterator

from fts_analysis.errors import CaseError, clip

EXECUTORS = ("local", "dask")
IN_FLIGHT_PER_WORKER = 2  # calls submitted ahead per worker: keeps workers busy, memory bounded


def ordered_map(function: Callable, arguments: Iterable[tuple], executor: str = "local",
                jobs: int = 1, scheduler: str | None = None) -> Iterator:
    """``function(*args)`` for each of ``arguments``, in their order (see the module)."""
    if executor == "dask":
        return _on_dask(function, arguments, scheduler)
    if executor != "local":
        raise CaseError(f"--executor '{clip(executor)}': expected one of "
                        f"{', '.join(EXECUTORS)}", key="--executor")
    if jobs <= 1:
        return (function(*args) for args in arguments)
    return _in_pool(function, arguments, jobs)


def _in_order(submit: Callable, arguments: Iterable[tuple], window: int) -> Iterator:
    """Results of the futures ``submit(*args)`` in submission order, at most ``window``
    submitted and not yet handed on."""
    pending: deque = deque()
    for args in arguments:
        pending.append(submit(*args))
        if len(pending) >= window:
            yield pending.popleft().result()
    while pending:
        yield pending.popleft().result()


def _in_pool(function: Callable, arguments: Iterable[tuple], jobs: int) -> Iterator:
    pool = ProcessPoolExecutor(max_workers=jobs)
    try:
        yield from _in_order(lambda *args: pool.submit(function, *args), arguments,
                            IN_FLIGHT_PER_WORKER * jobs)
    finally:  # also when the consumer fails: nothing more is computed
        pool.shutdown(wait=True, cancel_futures=True)


def _on_dask(function: Callable, arguments: Iterable[tuple], scheduler: str | None) -> Iterator:
    try:
        import distributed  # noqa: F401
    except ImportError:
        raise CaseError("--executor dask needs the optional extra: pip install "
                        "'fts-analyze[dask]'") from None
    if not scheduler:
        raise CaseError("--executor dask needs --scheduler ADDRESS (e.g. tcp://host:8786)",
                        key="--scheduler")
    return _dask_results(function, arguments, scheduler)


def _dask_results(function: Callable, arguments: Iterable[tuple], scheduler: str) -> Iterator:
    from distributed import Client  # Dask: the optional extra, only with --executor dask

    try:
        client = Client(scheduler, timeout="10s")
    except (OSError, TimeoutError) as err:
        raise CaseError(f"--scheduler '{clip(scheduler)}': cannot connect ({err})",
                        key="--scheduler") from None
    except (ValueError, TypeError) as err:  # Dask's parse of the address
        raise CaseError(f"--scheduler '{clip(scheduler)}': not a scheduler address ({err}); "
                        "expected PROTOCOL://HOST:PORT, e.g. tcp://host:8786",
                        key="--scheduler") from None
    with client:
        workers = max(sum(client.nthreads().values()), 1)
        yield from _in_order(lambda *args: client.submit(function, *args, pure=False),
                            arguments, IN_FLIGHT_PER_WORKER * workers)
