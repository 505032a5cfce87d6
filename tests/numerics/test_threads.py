"""One BLAS thread from the CLI and inside the library's entry points, unless the user chose.

Each case runs in a fresh interpreter (the thread count of a loaded BLAS is process state), with
the thread variables removed from its environment so that the default (one thread per core)
would show if the limit did not take effect. On a one-core machine the default is already 1
and the tests cannot tell, so they skip there.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from fts_analysis.numerics.threads import MARKER, THREAD_VARIABLES

pytest.importorskip("threadpoolctl")  # a dependency; absent only in a stale environment
pytestmark = pytest.mark.skipif((os.cpu_count() or 1) < 2,
                                reason="one core: BLAS runs on one thread anyway")

REPORT_THREADS = """
import atexit, json, sys
def report():
    from threadpoolctl import threadpool_info
    sys.stderr.write("THREADS " + json.dumps(
        [i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"]) + "\\n")
atexit.register(report)
"""


def run_python(code: str, **variables: str) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k not in THREAD_VARIABLES and k != MARKER}
    env.update(variables)
    return subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                          text=True, timeout=120)


def blas_threads(stderr: str) -> list[int]:
    line = next(x for x in stderr.splitlines() if x.startswith("THREADS "))
    return json.loads(line.split(" ", 1)[1])


CLI = REPORT_THREADS + """
from fts_analyze.cli import main
sys.argv = ["fts-analyze", "analyze", "one-dof", "--json"]
main()
"""


def test_cli_runs_blas_on_one_thread():
    done = run_python(CLI)
    threads = blas_threads(done.stderr)
    assert json.loads(done.stdout)["stable"] is True
    assert len(threads) >= 1 and threads == [1] * len(threads)


def test_cli_keeps_a_thread_count_the_user_set():
    threads = blas_threads(run_python(CLI, OPENBLAS_NUM_THREADS="2").stderr)
    assert threads == [2] * len(threads)


LIBRARY = """
import json
import fts_analysis.analysis.run as run
from threadpoolctl import threadpool_info
from fts_analysis.api import analyze
from fts_analysis.case.document import load_case

seen, original = {}, run.analyze_one_dof
def spy(*args, **kwargs):
    seen["inside"] = [i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"]
    return original(*args, **kwargs)
run.analyze_one_dof = spy  # where analyze looks it up
import scipy.linalg
seen["before"] = [i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"]
analyze(load_case("one-dof", []))
seen["after"] = [i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"]
print(json.dumps(seen))
"""


def test_library_entry_points_limit_blas_and_restore_it():
    seen = json.loads(run_python(LIBRARY).stdout)
    assert seen["inside"] == [1] * len(seen["inside"]) and seen["inside"]
    assert min(seen["after"]) > 1 and seen["before"] == seen["after"]


def test_library_keeps_a_thread_count_the_user_set():
    seen = json.loads(run_python(LIBRARY, OPENBLAS_NUM_THREADS="2").stdout)
    assert seen["inside"] == [2] * len(seen["inside"]) and seen["inside"]
