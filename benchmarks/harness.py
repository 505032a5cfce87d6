"""The benchmarks' one harness: what every benchmark records, how, and the JSON it is written to.

A benchmark module (``bench_*.py``) declares ``ITEMS`` (name: what it measures, or the speed
target it checks) and ``run(rec)``; for each item it calls one of

- ``rec.cli(name, arguments)``: the whole command ``python ROOT/cli.py ARGUMENTS`` as a
  subprocess, ``repeat`` times: wall seconds, CPU seconds of the process and its children
  (user + system, from ``os.wait4``), peak RSS, bytes written, and the fields of its JSON
  output named in ``json_fields`` (e.g. ``n_rhs``, ``compute_seconds``);
- ``rec.measure(name, call)``: ``call()`` in this process, ``repeat`` times (after
  ``warmup`` calls), wall (``time.perf_counter``) and CPU (``time.process_time``) seconds,
  divided by ``number`` calls per repeat;
- ``rec.add(name, wall=[...], cpu=[...])``: numbers the benchmark measured itself (e.g. a
  result's ``compute_seconds``, or CPU time read through the code's own clock).

Every record also holds the thread setting, ``os.getloadavg()`` before and after, the repeat
count and the item's target. ``run.py`` runs each benchmark module in a fresh process per
thread setting (the BLAS reads its thread variables when NumPy loads): ``shipped`` (none of
the variables set: the CLI picks one thread itself, the library's entry points run on one
through threadpoolctl, anything else gets OpenBLAS's default) and
``OPENBLAS_NUM_THREADS=1``; and writes one JSON file with the provenance (git commit and
dirty flag of the checkout measured, Python, NumPy and SciPy versions, CPU, cores).

Only the standard library here: no package code is imported by the harness.
"""

from __future__ import annotations

import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from importlib import metadata
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
SCHEMA = "fts-analyze-benchmarks/1"
THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS",
                    "BLIS_NUM_THREADS", "VECLIB_MAXIMUM_THREADS", "GOTO_NUM_THREADS",
                    "NUMEXPR_NUM_THREADS", "FTS_ANALYZE_SET_THREADS")
THREAD_SETTINGS = ("shipped", "OPENBLAS_NUM_THREADS=1")


def thread_environment(setting: str, base: dict | None = None) -> dict:
    """The environment of a thread setting: every BLAS thread variable removed ("shipped"),
    or removed and OPENBLAS_NUM_THREADS=1 set."""
    env = {k: v for k, v in (os.environ if base is None else base).items()
           if k not in THREAD_VARIABLES}
    if setting == "OPENBLAS_NUM_THREADS=1":
        env["OPENBLAS_NUM_THREADS"] = "1"
    elif setting != "shipped":
        raise ValueError(f"unknown thread setting {setting!r}; known: {THREAD_SETTINGS}")
    return env


def checkout_environment(root: Path, env: dict, shim: Path) -> dict:
    """``env`` with PYTHONPATH set so that both packages come from ``root``: fts_analysis
    (``root/fts_analysis``) and fts_analyze, the CLI package, whose files are ``root`` itself
    (pyproject's ``package-dir``). An editable install maps fts_analyze to the checkout it
    was installed from whatever the working directory, so ``shim`` holds a link
    ``fts_analyze -> root`` ahead of it on the path."""
    link = shim / "fts_analyze"
    if not link.is_symlink():
        link.symlink_to(root, target_is_directory=True)
    paths = [str(root), str(shim)] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p]
    return {**env, "PYTHONPATH": os.pathsep.join(paths)}


def optional(items: dict, name: str) -> bool:
    return isinstance(items.get(name), dict) and bool(items[name].get("optional"))


def wanted(name: str, items: dict, only: list[str] | None) -> bool:
    """Whether ``--only`` selects an item: one of its strings is a substring of the name, or
    is the name itself after a leading "=" (all items when none is given). An item marked
    optional in ITEMS runs only when a string matches it and no item that is not optional
    (``--only general``, not ``--only controller``), or names it with "="."""
    if not only:
        return not optional(items, name)
    hits = [o for o in only if (name == o[1:] if o.startswith("=") else o in name)]
    if not optional(items, name):
        return bool(hits)
    return any(o.startswith("=") or not any(o in other for other in items
                                            if not optional(items, other)) for o in hits)


def load() -> list[float]:
    """The 1, 5 and 15 minute load averages."""
    return [round(x, 2) for x in os.getloadavg()]


def summary(values: list[float]) -> dict:
    if not values:
        return {}
    return {"min": min(values), "median": statistics.median(values), "max": max(values)}


class Recorder:
    """Collects one benchmark module's records under one thread setting."""

    def __init__(self, benchmark: str, threads: str, root: Path, only: list[str] | None = None,
                 repeat: int | None = None, quick: bool = False, items: dict | None = None):
        self.benchmark, self.threads, self.root = benchmark, threads, Path(root)
        self.only, self.repeat_override, self.quick = only, repeat, quick
        self.items = items or {}
        self.records: list[dict] = []
        self._tmp = tempfile.TemporaryDirectory(prefix="fts-bench-")
        self.tmp = Path(self._tmp.name)

    def wanted(self, name: str) -> bool:
        return wanted(name, self.items, self.only)

    def repeats(self, default: int, quick: int = 1) -> int:
        if self.repeat_override is not None:
            return self.repeat_override
        return quick if self.quick else default

    def _target(self, name: str) -> str:
        item = self.items.get(name, "")
        return item.get("target", "") if isinstance(item, dict) else item

    def add(self, name: str, wall: list[float] | None = None, cpu: list[float] | None = None,
            repeat: int | None = None, load_before: list[float] | None = None,
            unit: str = "s", **extra) -> dict:
        """Record numbers measured by the benchmark itself (seconds per call unless ``unit``
        says otherwise: e.g. "us per call", "points/s")."""
        wall, cpu = list(wall or []), list(cpu or [])
        record = {"benchmark": self.benchmark, "name": name, "threads": self.threads,
                  "repeat": repeat if repeat is not None else max(len(wall), len(cpu), 1),
                  "unit": unit, "wall": wall, "cpu": cpu, "wall_summary": summary(wall),
                  "cpu_summary": summary(cpu), "load_before": load_before or load(),
                  "load_after": load(), "target": self._target(name), "extra": extra}
        self.records.append(record)
        line = f"  {self.benchmark}: {name} [{self.threads}]"
        if wall:
            line += f" wall median {statistics.median(wall):.4g} {unit}"
        if cpu:
            line += f", CPU median {statistics.median(cpu):.4g} {unit}"
        print(line, file=sys.stderr, flush=True)
        return record

    def measure(self, name: str, call, repeat: int = 5, number: int = 1, warmup: int = 1,
                scale: float = 1.0, unit: str = "s", **extra) -> dict | None:
        """Time ``call()`` in this process: ``repeat`` timings of ``number`` calls each, after
        ``warmup`` calls; each timing is divided by ``number`` and multiplied by ``scale``
        (1e6 and unit "us" for microseconds per call)."""
        if not self.wanted(name):
            return None
        repeat = self.repeats(repeat)
        before = load()
        for _ in range(warmup):
            call()
        wall, cpu = [], []
        for _ in range(repeat):
            started, started_cpu = time.perf_counter(), time.process_time()
            for _ in range(number):
                call()
            cpu.append((time.process_time() - started_cpu) / number * scale)
            wall.append((time.perf_counter() - started) / number * scale)
        return self.add(name, wall, cpu, repeat, before, unit=unit, number=number, **extra)

    def cli(self, name: str, arguments: list[str], repeat: int = 3,
            json_fields: tuple[str, ...] = (), exit_codes: tuple[int, ...] = (0,),
            **extra) -> dict | None:
        """Time the whole process ``python ROOT/cli.py ARGUMENTS`` (``{tmp}`` in an argument
        is a scratch directory), in this process's environment (the thread setting)."""
        if not self.wanted(name):
            return None
        repeat = self.repeats(repeat)
        before = load()
        runs = [run_cli(self.root, arguments, dict(os.environ), self.tmp) for _ in range(repeat)]
        bad = [r["exit_code"] for r in runs if r["exit_code"] not in exit_codes]
        if bad:
            raise RuntimeError(f"{name}: cli.py {' '.join(arguments)} exited {bad[0]}: "
                               f"{runs[0]['stderr'][-500:]}")
        fields = {}
        if json_fields:
            outputs = [json.loads(r["stdout"]) for r in runs]
            fields = {f: [o.get(f) for o in outputs] for f in json_fields}
        return self.add(name, [r["wall"] for r in runs], [r["cpu"] for r in runs], repeat,
                        before, command=["cli.py", *arguments],
                        peak_rss_mb=max(r["peak_rss_mb"] for r in runs),
                        output_bytes=runs[0]["output_bytes"], **fields, **extra)


def run_cli(root: Path, arguments: list[str], env: dict, tmp: Path) -> dict:
    """One run of ``python ROOT/cli.py ...``: wall and CPU seconds (user + system of the
    process and its children), peak RSS [MB], bytes written to stdout and to files in
    ``tmp``, exit code, stdout text (kept when it is JSON) and the end of stderr."""
    work = Path(tempfile.mkdtemp(dir=tmp))
    arguments = [a.replace("{tmp}", str(work)) for a in arguments]
    out_path, err_path = work / "stdout", work / "stderr"
    with open(out_path, "wb") as out, open(err_path, "wb") as err:
        started = time.perf_counter()
        process = subprocess.Popen([sys.executable, str(Path(root) / "cli.py"), *arguments],
                                   stdout=out, stderr=err, env=env, cwd=work)
        _, status, usage = os.wait4(process.pid, 0)
        wall = time.perf_counter() - started
    process.returncode = os.waitstatus_to_exitcode(status)
    written = sum(p.stat().st_size for p in work.iterdir() if p.name != "stderr")
    stdout = out_path.read_text(errors="replace") if "--json" in arguments else ""
    stderr = err_path.read_text(errors="replace")[-2000:]
    for path in work.iterdir():
        path.unlink()
    work.rmdir()
    return {"wall": wall, "cpu": usage.ru_utime + usage.ru_stime,
            "peak_rss_mb": usage.ru_maxrss / 1024.0, "output_bytes": written,
            "exit_code": process.returncode, "stdout": stdout, "stderr": stderr}


def git_state(root: Path) -> dict:
    """The checkout's commit, whether tracked files differ from it, and its untracked count."""
    def git(*args):
        done = subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True)
        return done.stdout.strip() if done.returncode == 0 else None

    commit = git("rev-parse", "HEAD")
    if commit is None:
        return {"commit": None, "dirty": None}
    status = git("status", "--porcelain") or ""
    lines = status.splitlines()
    return {"commit": commit, "subject": git("log", "-1", "--format=%s"),
            "dirty": any(not line.startswith("??") for line in lines),
            "untracked_files": sum(line.startswith("??") for line in lines)}


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


def version(name: str) -> str | None:
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return None


def provenance(root: Path) -> dict:
    """Where and on what the numbers were measured (versions of the interpreter running
    the benchmarks, which also runs every subprocess)."""
    return {"root": str(root), "git": git_state(root), "python": platform.python_version(),
            "python_executable": sys.executable, "numpy": version("numpy"),
            "scipy": version("scipy"), "pin": version("pin"), "platform": platform.platform(),
            "cpu": cpu_model(), "cores": os.cpu_count(),
            "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
            "blas_environment": {k: os.environ[k] for k in THREAD_VARIABLES if k in os.environ}}


def blas_info() -> list[dict]:
    """threadpoolctl's view of the loaded BLAS libraries (version, kernel, threads), from
    the process that calls it after NumPy and SciPy's linear algebra are imported."""
    try:
        import numpy  # noqa: F401
        import scipy.linalg  # noqa: F401
        import threadpoolctl
    except ImportError:
        return []
    return [{k: info.get(k) for k in ("internal_api", "version", "architecture", "num_threads",
                                      "filepath")}
            for info in threadpoolctl.threadpool_info()]


def write_json(path: str | None, document: dict) -> None:
    text = json.dumps(document, indent=1, sort_keys=False, default=float) + "\n"
    if path in (None, "-"):
        sys.stdout.write(text)
    else:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        Path(path).write_text(text)
