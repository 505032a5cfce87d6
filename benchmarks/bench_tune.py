"""tune: the two problems of issue 26, each as a whole ``cli.py tune --json`` process (wall and
CPU seconds; the run's evaluations, objective and its own seconds), and the best point of a
log grid of ``check`` over the same box, computed in process, that the tuned design must match
or beat:

- sampled paper-L (1 ms), P[0] and P[1] over [300, 5e4] (log), minimize the stiffness error,
  against a 30 x 30 grid; target <= 2 min on 2 cores;
- panda at 1 kHz, one factor on every joint gain over [0.02, 2] and one on the target inertia
  over [0.5, 10] (log), minimize the stiffness error, against a 16 x 16 grid; target <= 10
  min on 2 cores, and within 2 % of the grid's best.

Each grid point goes through ``analyze`` as a sweep point (the checks of ``check``, hence its
pass/fail); its stiffness error is max_i |K_eff,ii - K_d,ii| / K_d,ii, as check's JSON gives it.

Run: python benchmarks/run.py --benchmark tune (or python benchmarks/bench_tune.py [options]).
"""

from __future__ import annotations

import sys
import time

PAPER = ["tune", "paper-L", "--set", "implementation.sample_time=0.001",
         "--free", "position_controller.p[0]=300:50000",
         "--free", "position_controller.p[1]=300:50000",
         "--log", "position_controller.p[0]", "--log", "position_controller.p[1]",
         "--minimize", "stiffness_error", "--seed", "1", "--json", "--quiet"]
PANDA = ["tune", "panda", "--set", "implementation.sample_time=0.001",
         "--free", "position_controller.p*=0.02:2", "--free", "impedance.inertia*=0.5:10",
         "--log", "position_controller.p*", "--log", "impedance.inertia*",
         "--minimize", "stiffness_error", "--seed", "1", "--json", "--quiet"]
FIELDS = ("found", "objective", "evaluations", "seconds", "best")

ITEMS = {
    "tune paper-L sampled P[0], P[1] --json": "issue 26: <= 2 min on 2 cores",
    "tune panda 1 kHz two factors --json": "issue 26: <= 10 min on 2 cores",
    "grid paper-L sampled 30 x 30 of check": "the best stiffness error tune must match or beat",
    "grid panda 1 kHz 16 x 16 of check": "tune within 2 % of its best stiffness error",
}


def grid_best(preset: str, overrides: list[str], axes: list, count: int) -> dict:
    """The best stiffness error of passing points of a count x count log grid: ``axes`` are
    (section, key, index or "*" for a factor, low, high)."""
    import numpy as np
    from internals import analyze, build_case, load_case, validate_document, with_scaled, with_value

    doc = load_case(preset, overrides).document
    best, feasible = {"stiffness_error": None, "at": None}, 0
    for a in np.geomspace(axes[0][3], axes[0][4], count):
        for b in np.geomspace(axes[1][3], axes[1][4], count):
            point = doc
            for (section, key, index, _, _), value in zip(axes, (a, b)):
                point = (with_scaled(point, section, key, float(value)) if index == "*" else
                         with_value(point, section, key, index, float(value)))
            result = analyze(build_case(validate_document(point)), environment_margin=False,
                             contacts=False)
            if result.verdict == "fail":
                continue
            feasible += 1
            k_eff = np.diag(np.atleast_2d(result.effective_stiffness))
            k_d = np.diag(np.atleast_2d(result.desired_stiffness))
            error = float(np.max(np.abs(k_eff - k_d) / k_d))
            if best["stiffness_error"] is None or error < best["stiffness_error"]:
                best = {"stiffness_error": error, "at": [float(a), float(b)]}
    return {**best, "feasible_points": feasible, "points": count * count}


def run(rec) -> None:
    rec.cli("tune paper-L sampled P[0], P[1] --json", PAPER, repeat=rec.repeats(1),
            json_fields=FIELDS)
    rec.cli("tune panda 1 kHz two factors --json", PANDA, repeat=rec.repeats(1),
            json_fields=FIELDS)
    grids = {
        "grid paper-L sampled 30 x 30 of check": (
            "paper-L", [("position_controller", "p", 0, 300, 50000),
                        ("position_controller", "p", 1, 300, 50000)], 30),
        "grid panda 1 kHz 16 x 16 of check": (
            "panda", [("position_controller", "p", "*", 0.02, 2),
                      ("impedance", "inertia", "*", 0.5, 10)], 16),
    }
    for name, (preset, axes, count) in grids.items():
        if not rec.wanted(name):
            continue
        count = 4 if rec.quick else count
        start, cpu = time.perf_counter(), time.process_time()
        best = grid_best(preset, ["implementation.sample_time=0.001"], axes, count)
        rec.add(name, [time.perf_counter() - start], [time.process_time() - cpu], **best)


if __name__ == "__main__":
    import run as runner

    sys.exit(runner.main(["--benchmark", "tune", *sys.argv[1:]]))
