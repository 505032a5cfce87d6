"""One BLAS thread for the small-matrix work, unless the user chose a thread count.

Every matrix this package factorizes is 1x1 to about 30x30. On such sizes OpenBLAS's worker
threads only add synchronisation, and on a shared, loaded machine a call that waits for a
descheduled worker thread costs milliseconds instead of microseconds (measured: a 9x9
``dgetrs`` with a matrix right-hand side 7.5 ms instead of 7 us; ``simulate paper-L`` 49.6 s
instead of 3.0 s). So:

- the CLI calls :func:`limit_environment` before NumPy is imported: the thread variables are
  set to 1, which also holds in the sweep's worker processes;
- the library's entry points (``api.analyze``, ``api.simulate``, sweep chunks) run inside
  :func:`one_blas_thread`, which limits the BLAS libraries already loaded through
  ``threadpoolctl`` for the duration of the call and restores them afterwards.

A user who sets any of ``THREAD_VARIABLES`` keeps that choice: neither function overrides it.
"""

from __future__ import annotations

import contextlib
import functools
import os
import sys
from typing import Callable, Iterator, TypeVar

THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS",
                    "BLIS_NUM_THREADS", "VECLIB_MAXIMUM_THREADS", "GOTO_NUM_THREADS")
MARKER = "FTS_ANALYZE_SET_THREADS"  # set alongside the variables that this package chose

F = TypeVar("F", bound=Callable)
_active = [0]  # depth of nested one_blas_thread blocks: only the outermost one limits


def user_chose_threads() -> bool:
    """True when the environment holds a thread count that this package did not set."""
    if os.environ.get(MARKER) == "1":
        return False
    return any(os.environ.get(name) for name in THREAD_VARIABLES)


def limit_environment() -> bool:
    """Set every BLAS/OpenMP thread variable to 1 unless the user set one; True if set.

    Effective only before NumPy (and SciPy) load their BLAS, so it does nothing once NumPy is
    imported; child processes inherit it.
    """
    if user_chose_threads() or "numpy" in sys.modules:
        return False  # the user's choice; or too late, and one_blas_thread must do it
    for name in THREAD_VARIABLES:
        os.environ[name] = "1"
    os.environ[MARKER] = "1"
    return True


@contextlib.contextmanager
def one_blas_thread() -> Iterator[None]:
    """Run the block on one BLAS thread (restored afterwards), unless the user chose a count.

    Costs about a millisecond (threadpoolctl inspects the loaded libraries), so it wraps
    whole analyses and simulations, never an inner loop.
    """
    if _active[0] or user_chose_threads() or os.environ.get(MARKER) == "1":
        yield  # already limited; or the user's choice; or the CLI's, from the environment
        return
    import scipy.linalg  # noqa: F401  (load SciPy's own BLAS first, so that it is limited too)
    from threadpoolctl import threadpool_limits  # here: only once BLAS libraries are loaded

    _active[0] += 1
    try:
        with threadpool_limits(limits=1, user_api="blas"):
            yield
    finally:
        _active[0] -= 1


def single_threaded(function: F) -> F:
    """Decorator: ``function`` runs inside :func:`one_blas_thread`."""

    @functools.wraps(function)
    def wrapper(*args, **kwargs):
        with one_blas_thread():
            return function(*args, **kwargs)

    return wrapper  # type: ignore[return-value]
