"""In-process CPU time of `analyze` and of its environment-margin scans (issue 15's "sampled
analysis: 0.1 s or less per design for paper-L").

Run by hand: python benchmarks/bench_analyze.py [--repeat N] [CASE [OVERRIDE ...]]
(default: paper-L with implementation.sample_time=0.001). One warm-up call, then N timed
calls of each item in this process; prints min and median of time.process_time (CPU, less
sensitive to the machine's other load than wall time), the thread setting and ``uptime``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import time


def timed(call, repeat: int) -> tuple[float, float]:
    call()
    times = []
    for _ in range(repeat):
        start = time.process_time()
        call()
        times.append(time.process_time() - start)
    return min(times), statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("case", nargs="?", default="paper-L")
    parser.add_argument("overrides", nargs="*", default=["implementation.sample_time=0.001"])
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    from fts_analysis.analysis.environment import environment_margin, rigid_coupling
    from fts_analysis.api import analyze, closed_loop
    from fts_analysis.case.document import load_case

    case = load_case(args.case, args.overrides)
    loop = closed_loop(case)
    from fts_analysis.numerics.threads import single_threaded  # as api.analyze runs the scans

    items = {"analyze": lambda: analyze(case),
             "analyze without the margin": lambda: analyze(case, environment_margin=False),
             "continuous margin scan": single_threaded(
                 lambda: environment_margin(rigid_coupling(loop)))}
    if case.implementation is not None:
        items["sampled margin scan"] = single_threaded(lambda: environment_margin(
            rigid_coupling(loop, case.implementation)))
    print(f"{args.case} {' '.join(args.overrides)}; OPENBLAS_NUM_THREADS="
          f"{os.environ.get('OPENBLAS_NUM_THREADS', '(unset)')};"
          f" {subprocess.run(['uptime'], capture_output=True, text=True).stdout.strip()}")
    print("| item | CPU min [ms] | CPU median [ms] |\n|---|---|---|")
    for name, call in items.items():
        low, middle = timed(call, args.repeat)
        print(f"| {name} | {low * 1e3:.1f} | {middle * 1e3:.1f} |")


if __name__ == "__main__":
    main()
