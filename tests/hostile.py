"""Running the command line on hostile input: a subprocess under a time and memory limit.

``run_cli`` starts ``python -m fts_analyze.cli`` with one BLAS thread, an address-space limit
(RLIMIT_AS), an optional file-size limit (RLIMIT_FSIZE) and file privileges, and a timeout; it
returns the exit code and both streams (stdout goes to a file instead where a case writes a
large output there). The corpus in test_hostile_inputs.py runs its cases through it in
a small pool of parallel subprocesses.
"""

from __future__ import annotations

import ctypes
import os
import resource
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

MEMORY_LIMIT = 3 * 1024**3  # [bytes] address space of one run (NumPy, SciPy, Pinocchio: ~1 GB)
TIME_LIMIT = 60.0  # [s] of one run; validation failures take well under a second of work
ARM6 = Path(__file__).resolve().parents[1] / "fts_analysis" / "case" / "presets" / "arm6.urdf"


@dataclass
class Run:
    """The outcome of one run: exit code, stdout and stderr (text)."""

    code: int
    stdout: str
    stderr: str
    seconds: float = 0.0

    @property
    def error_lines(self) -> list[str]:
        return [line for line in (self.stdout + "\n" + self.stderr).splitlines()
                if line.startswith("error:")]


def _drop_file_privileges() -> None:
    """As root: drop CAP_DAC_OVERRIDE and CAP_DAC_READ_SEARCH from the bounding set, so the
    program run next obeys file modes like any user (prctl PR_CAPBSET_DROP)."""
    if os.geteuid() != 0:
        return
    libc = ctypes.CDLL(None, use_errno=True)
    for capability in (1, 2):  # CAP_DAC_OVERRIDE, CAP_DAC_READ_SEARCH
        if libc.prctl(24, capability, 0, 0, 0) != 0:
            raise OSError(ctypes.get_errno(), "prctl(PR_CAPBSET_DROP)")


def run_cli(args: list[str], cwd: Path, file_size: int | None = None,
            unprivileged: bool = False, memory: int = MEMORY_LIMIT,
            stdout_file: Path | None = None, pycache: Path | None = None) -> Run:
    """``fts-analyze ARGS`` in a subprocess (see the module docstring); ``unprivileged``: file
    modes apply even when the tests run as root; ``memory``: the address-space limit [bytes];
    ``stdout_file``: stdout is written there (Run.stdout is then empty); ``pycache``: a
    folder the runs share for compiled modules (PYTHONPYCACHEPREFIX), so that each run does
    not compile the package again (0.03-0.08 s of CPU a run where no .pyc may be written)."""

    def limits() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (memory, memory))
        if file_size is not None:
            resource.setrlimit(resource.RLIMIT_FSIZE, (file_size, file_size))
        if unprivileged:
            _drop_file_privileges()

    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1",
               PYTHONDONTWRITEBYTECODE="1", COLUMNS="80")
    if pycache is not None:
        del env["PYTHONDONTWRITEBYTECODE"]
        env["PYTHONPYCACHEPREFIX"] = str(pycache)
    started = time.perf_counter()
    out = open(stdout_file, "wb") if stdout_file else subprocess.PIPE
    try:
        done = subprocess.run([sys.executable, "-m", "fts_analyze.cli", *args], cwd=cwd,
                              env=env, stdout=out, stderr=subprocess.PIPE, timeout=TIME_LIMIT,
                              preexec_fn=limits)
    finally:
        if stdout_file:
            out.close()
    return Run(done.returncode, (done.stdout or b"").decode(errors="replace"),
               done.stderr.decode(errors="replace"), time.perf_counter() - started)


@dataclass
class Hostile:
    """One corpus case: the arguments ({tmp} is the case's own folder), what to prepare there,
    the exit code, text the error line must contain, and a check of its own."""

    name: str
    args: list[str]
    code: int = 2
    says: tuple[str, ...] = ()
    prepare: Callable[[Path], None] | None = None
    check: Callable[[Path, Run], None] | None = None
    file_size: int | None = None
    unprivileged: bool = False
    memory: int = MEMORY_LIMIT
    stdout_file: str | None = None  # a file name in the case's folder
    errors: int | None = None  # error lines expected (default: none on exit 0, else one)

    @property
    def error_count(self) -> int:
        return self.errors if self.errors is not None else (0 if self.code == 0 else 1)

    def run(self, tmp: Path) -> Run:
        if self.prepare:
            self.prepare(tmp)
        args = [a.replace("{tmp}", str(tmp)) for a in self.args]
        return run_cli(args, tmp, self.file_size, self.unprivileged, self.memory,
                       tmp / self.stdout_file if self.stdout_file else None,
                       tmp.parent / "pycache")  # the corpus's folder, shared by its cases


def leftover_temporary_files(*folders: Path) -> list[Path]:
    """Temporary files an interrupted write might leave: .fts-XXXXXXXX.tmp and probes."""
    found = []
    for folder in folders:
        if folder.is_dir():
            found += [p for p in folder.iterdir() if p.name.startswith(".")
                      and (p.name.endswith(".tmp") or p.name.startswith(".fts-probe."))]
    return found
