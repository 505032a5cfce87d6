"""In-process time of `analyze` and of its environment-margin scans (issue 15's "sampled
analysis: 0.1 s or less per design for paper-L").

One warm-up call, then timed calls of each item in this process (wall and CPU time; CPU is
less sensitive to the machine's other load). The scans run inside one BLAS thread, as
fts_analysis.analyze runs them. Package names come from internals.py.

Run: python benchmarks/run.py --benchmark analyze [--only NAME ...]
(or python benchmarks/bench_analyze.py [run.py's options]).
"""

from __future__ import annotations

import sys

SAMPLED = ["implementation.sample_time=0.001"]
DESIGNS = {"paper-L": [], "paper-L sampled": SAMPLED}
ITEMS = {}
for _design in DESIGNS:
    ITEMS[f"in-process analyze {_design}"] = ("<= 0.1 s per design" if "sampled" in _design
                                              else "the continuous analysis")
    ITEMS[f"in-process analyze {_design} without the margin"] = "the analysis but the scans"
    ITEMS[f"in-process continuous margin scan {_design}"] = "24 directions"
ITEMS["in-process sampled margin scan paper-L sampled"] = "the sampled loop's scan"


def run(rec) -> None:
    from internals import (
        analyze,
        closed_loop,
        environment_margin,
        load_case,
        rigid_coupling,
        single_threaded,
    )

    for design, overrides in DESIGNS.items():
        case = load_case("paper-L", overrides)
        loop = closed_loop(case)
        rec.measure(f"in-process analyze {design}", lambda: analyze(case), repeat=7)
        rec.measure(f"in-process analyze {design} without the margin",
                    lambda: analyze(case, environment_margin=False), repeat=7)
        rec.measure(f"in-process continuous margin scan {design}", single_threaded(
            lambda: environment_margin(rigid_coupling(loop))), repeat=7)
        if case.implementation is not None:
            rec.measure(f"in-process sampled margin scan {design}", single_threaded(
                lambda: environment_margin(rigid_coupling(loop, case.implementation))),
                repeat=7)


if __name__ == "__main__":
    import run as runner

    sys.exit(runner.main(["--benchmark", "analyze", *sys.argv[1:]]))
