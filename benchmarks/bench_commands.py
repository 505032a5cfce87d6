"""Whole-process wall time of the CLI commands that issue 15 targets, idle and under load.

Run by hand: python benchmarks/bench_commands.py [--repeat N] [--only NAME ...] [--root DIR]

Every command runs as its own process (`python DIR/cli.py ...`, so imports, start-up and the
first call's costs count), with the BLAS thread variables as shipped (none set: the CLI picks
one thread itself) and with OPENBLAS_NUM_THREADS=1 set by hand, each idle and with two
busy-loop processes running beside it (on a 2-core machine: every core taken). The table
gives the median wall time, the CPU time (user + system, less sensitive to the machine's other
load than wall time), the peak memory (max RSS) and the output size; ``uptime``'s load
is printed before each block. ``--root`` runs another checkout's cli.py (e.g. an older commit
in a git worktree) for before/after tables.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS",
                    "BLIS_NUM_THREADS", "VECLIB_MAXIMUM_THREADS", "GOTO_NUM_THREADS",
                    "FTS_ANALYZE_SET_THREADS")

COMMANDS = {  # name: (arguments, what the issue asks)
    "analyze one-dof": (["analyze", "one-dof"], "start-up: about a second"),
    "check paper-L": (["check", "paper-L"], "start-up"),
    "check arm6": (["check", "arm6"], "about 0.8 s (environment margin, requirements)"),
    "simulate one-dof": (["simulate", "one-dof", "--json"], "post-processing"),
    "simulate paper-L": (["simulate", "paper-L", "--json"], "integration <= 20 ms"),
    "simulate arm6": (["simulate", "arm6", "--json"], "integration <= 60 ms"),
    "analyze paper-L sampled": (["analyze", "paper-L", "--set",
                                 "implementation.sample_time=0.001"], "<= 0.1 s per design"),
    "analyze paper-L sampled --json": (["analyze", "paper-L", "--json", "--set",
                                        "implementation.sample_time=0.001"],
                                       "<= 0.1 s per design (JSON output)"),
    "sweep paper-L sampled 44 pts": (
        ["sweep", "paper-L", "--quiet", "--grid", "implementation.sample_time=0.0005:0.0015:11",
         "--grid", "implementation.delay=0:60:4"], ">= 20 points/s on 2 cores"),
    "sweep paper-L sampled 176 pts": (
        ["sweep", "paper-L", "--quiet", "--grid", "implementation.sample_time=0.0005:0.0015:11",
         "--grid", "implementation.delay=0:60:16"], ">= 20 points/s on 2 cores"),
    "sweep one-dof 1e6 --json": (
        ["sweep", "one-dof", "--quiet", "--json", "--grid", "impedance.inertia=0.2:5:1000",
         "--grid", "impedance.stiffness=10:1e4:1000"], ">= 1e6 rows/s, memory < 2x output"),
    "sweep one-dof 1e6 --csv": (
        ["sweep", "one-dof", "--quiet", "--csv", "{tmp}/sweep.csv", "--grid",
         "impedance.inertia=0.2:5:1000", "--grid", "impedance.stiffness=10:1e4:1000"],
        ">= 1e6 rows/s, memory < 2x output"),
    "sweep one-dof 1 pt --json": (
        ["sweep", "one-dof", "--quiet", "--json", "--grid", "impedance.inertia=0.2:5:1",
         "--grid", "impedance.stiffness=10:1e4:1"], "the sweep's start-up (rows/s: wall - this)"),
    "sweep one-dof 4e6 --json": (
        ["sweep", "one-dof", "--quiet", "--json", "--grid", "impedance.inertia=0.2:5:2000",
         "--grid", "impedance.stiffness=10:1e4:2000"], ">= 1e6 rows/s, start-up amortized"),
    "sweep one-dof 4e6 --csv": (
        ["sweep", "one-dof", "--quiet", "--csv", "{tmp}/sweep.csv", "--grid",
         "impedance.inertia=0.2:5:2000", "--grid", "impedance.stiffness=10:1e4:2000"],
        ">= 1e6 rows/s, start-up amortized"),
    "report paper": (["report", "paper", "-o", "{tmp}/paper.html"], "<= 5 s (issue 16)"),
    "report arm6": (["report", "arm6", "-o", "{tmp}/paper.html"], "a URDF case's report"),
}


def run_once(root: Path, arguments: list[str], env: dict, tmp: str) -> tuple:
    """(wall seconds, peak RSS [MB], bytes written to stdout and to files, CPU seconds of the
    process and its children: user + system)."""
    arguments = [a.replace("{tmp}", tmp) for a in arguments]
    out_path = Path(tmp) / "stdout"
    with open(out_path, "wb") as out:
        started = time.perf_counter()
        process = subprocess.Popen([sys.executable, str(root / "cli.py"), *arguments],
                                   stdout=out, stderr=subprocess.DEVNULL, env=env)
        _, status, usage = os.wait4(process.pid, 0)
        seconds = time.perf_counter() - started
    process.returncode = os.waitstatus_to_exitcode(status)
    cpu = usage.ru_utime + usage.ru_stime
    written = out_path.stat().st_size + sum(
        Path(tmp, name).stat().st_size for name in ("sweep.csv", "paper.html")
        if Path(tmp, name).exists())
    for name in ("sweep.csv", "paper.html"):
        Path(tmp, name).unlink(missing_ok=True)
    return seconds, usage.ru_maxrss / 1024.0, written, cpu


def busy_loops(count: int) -> list[subprocess.Popen]:
    return [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(count)]


def uptime() -> str:
    return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--only", nargs="*", help="command names (substrings) to run")
    parser.add_argument("--root", type=Path, default=ROOT, help="checkout whose cli.py to run")
    parser.add_argument("--load", type=int, default=2, help="busy-loop processes when loaded")
    args = parser.parse_args()
    names = [n for n in COMMANDS if not args.only or any(o in n for o in args.only)]
    clean = {k: v for k, v in os.environ.items() if k not in THREAD_VARIABLES}
    settings = {"shipped": clean, "OPENBLAS=1": {**clean, "OPENBLAS_NUM_THREADS": "1"}}
    results = {}
    for loaded in (False, True):
        loops = busy_loops(args.load) if loaded else []
        try:
            time.sleep(1.0 if loaded else 0.0)
            print(f"# {'loaded' if loaded else 'idle'}: {uptime()}", file=sys.stderr)
            with tempfile.TemporaryDirectory() as tmp:
                for name in names:
                    for setting, env in settings.items():
                        runs = [run_once(args.root, COMMANDS[name][0], env, tmp)
                                for _ in range(args.repeat)]
                        results[name, setting, loaded] = (
                            statistics.median(r[0] for r in runs), max(r[1] for r in runs),
                            runs[0][2], statistics.median(r[3] for r in runs))
                        print(f"  {name} [{setting}] {results[name, setting, loaded][0]:.2f} s",
                              file=sys.stderr)
        finally:
            for loop in loops:
                loop.kill()
                loop.wait()
    print(f"root {args.root}, median of {args.repeat}, {os.cpu_count()} cores, "
          f"loaded = {args.load} busy-loop processes")
    print(f"| {'command':30s} | threads    | idle [s] | loaded [s] | CPU idle/loaded [s] | "
          f"peak RSS [MB] | output [MB] | target |")
    print(f"|{'-' * 32}|------------|----------|------------|---------------------|"
          f"---------------|-------------|--------|")
    for name in names:
        for setting in settings:
            idle, loaded = results[name, setting, False], results[name, setting, True]
            cpu = f"{idle[3]:.2f} / {loaded[3]:.2f}"
            print(f"| {name:30s} | {setting:10s} | {idle[0]:8.2f} | {loaded[0]:10.2f} | "
                  f"{cpu:>19s} | {max(idle[1], loaded[1]):13.0f} | {idle[2] / 1e6:11.1f} | "
                  f"{COMMANDS[name][1]} |")


if __name__ == "__main__":
    main()
