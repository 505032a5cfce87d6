"""Whole-process wall time of `fts-analyze report paper` (target: 5 s or less).

Runs the command REPEATS times per setting: BLAS threads as set by OPENBLAS_NUM_THREADS=1,
unset (the CLI's own default), and 2; each idle and under load (LOAD busy-loop processes).
Prints one table: the median and the best wall time, and the CPU time of the process tree.

    python benchmarks/bench_report.py [REPEATS] [LOAD]
"""

from __future__ import annotations

import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

SETTINGS = (("OPENBLAS_NUM_THREADS=1", "1"), ("unset (CLI default)", None),
            ("OPENBLAS_NUM_THREADS=2", "2"))


def run_once(threads: str | None, output: str) -> tuple[float, float]:
    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    if threads is not None:
        env["OPENBLAS_NUM_THREADS"] = threads
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(["fts-analyze", "report", "paper", "-o", output], env=env, check=True,
                   stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def busy_loops(count: int) -> list[subprocess.Popen]:
    return [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(count)]


def main() -> None:
    repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    load = int(sys.argv[2]) if len(sys.argv) > 2 else 2
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        output = os.path.join(folder, "paper.html")
        for loaded in (False, True):
            loops = busy_loops(load) if loaded else []
            try:
                for label, threads in SETTINGS:
                    runs = [run_once(threads, output) for _ in range(repeats)]
                    walls = [w for w, _ in runs]
                    rows.append((f"{load} busy loops" if loaded else "no extra load", label,
                                 statistics.median(walls), min(walls),
                                 statistics.median(c for _, c in runs)))
            finally:
                for loop in loops:
                    loop.kill()
                    loop.wait()
    print(f"report paper, {repeats} runs each, {os.cpu_count()} cores, load average before: "
          f"{os.getloadavg()[0]:.2f}")
    print(f"{'load':<16}{'BLAS threads':<26}{'median s':>10}{'best s':>9}{'CPU s':>8}")
    for load_text, label, median, best, cpu in rows:
        print(f"{load_text:<16}{label:<26}{median:>10.2f}{best:>9.2f}{cpu:>8.2f}")


if __name__ == "__main__":
    main()
