"""tune: the free parameters' values for which ``check`` passes the design, with the best
objective: differential evolution over the box (SciPy, seeded; each generation's designs
spread over the executor: processes or a Dask cluster), then Nelder-Mead from the best points
(each start in a worker of its own). ``budget`` caps the designs evaluated.

The search runs in the unit box (tuning/space.py), so a log-scale parameter is searched, and
polished, in log space. Every design is judged by ``analyze`` (tuning/points.py); the tuned
one is analysed in full at the end, as ``check`` analyses it.
"""

from __future__ import annotations

import math
import time
from typing import Callable

import numpy as np
from scipy.optimize import differential_evolution
from scipy.optimize import minimize as scipy_minimize

from fts_analysis.analysis.requirements import requirements_of
from fts_analysis.analysis.run import analyze
from fts_analysis.case.sections import Case
from fts_analysis.errors import CaseError
from fts_analysis.numerics.executor import ordered_map
from fts_analysis.tuning.objective import COMPUTED, SENSE, Goal, named_check
from fts_analysis.tuning.points import Evaluator, analysis_of, evaluate
from fts_analysis.tuning.result import TuneResult, tuned_document
from fts_analysis.tuning.space import parse_free

DEFAULT_BUDGET = 600
MAX_BUDGET = 1_000_000
GLOBAL_SHARE = 0.7  # of the budget, for differential evolution; the rest polishes
POLISH_STARTS = 2  # Nelder-Mead from the best design and the best one apart from it
POLISH_STEP = 0.05  # the first simplex's edge, in the unit box
POLISH_APART = 0.1  # a second start lies this far (unit box, max norm) from the first
UNIT_DIGITS = 12  # unit coordinates are rounded so that a design is a stable cache key


def tune(case: Case, free: list[str], log: list[str] | tuple = (),
         minimize: str | None = None, maximize: str | None = None, strict: bool = False,
         seed: int = 0, budget: int = DEFAULT_BUDGET, executor: str = "local", jobs: int = 1,
         scheduler: str | None = None,
         progress: Callable[[int, int, int, object], None] | None = None) -> TuneResult:
    """Search the free parameters (``--free`` texts, ``--log`` keys) of ``case`` (its
    ``--set`` values applied) for the design ``check`` passes with the best objective:
    the smallest slack over the checks (maximised), or the value of the check
    ``minimize`` / ``maximize``. ``strict`` (or requirements.strict): a warned design does
    not pass. ``progress(evaluations, budget, feasible, best Point)`` after each batch.
    CaseError (before any search) for bad input."""
    started = time.perf_counter()
    doc = case.document
    strict = strict or requirements_of(doc).strict
    goal = _goal(minimize, maximize)
    parameters = parse_free(list(free), list(log), doc)
    _check_search(doc, parameters, strict, budget, jobs)
    before = analyze(case)
    _check_goal(goal, before)
    evaluator = Evaluator(doc, parameters, goal, strict)
    search = _Search(evaluator, budget, executor, jobs, scheduler, progress)
    search.run(seed)
    best = search.best()
    tuned = tuned_document(doc, parameters, best.values, goal, seed)
    after = analysis_of(tuned, goal, strict, full=True)
    return TuneResult.of(parameters, goal, strict, seed, budget, before, after, tuned,
                         [p.start(doc) for p in parameters], best.values,
                         search.evaluations, search.feasible, time.perf_counter() - started)


def _goal(minimize_: str | None, maximize: str | None) -> Goal:
    if minimize_ is not None and maximize is not None:
        raise CaseError(f"--minimize '{minimize_}' and --maximize '{maximize}': give one "
                        "objective (or neither: the smallest slack is maximised)",
                        key="--minimize")
    if minimize_ is not None:
        return Goal(SENSE[0], minimize_)
    return Goal(SENSE[1], maximize)


def _check_search(doc: dict, free: tuple, strict: bool, budget: int, jobs: int) -> None:
    if not 1 <= budget <= MAX_BUDGET:
        raise CaseError(f"--budget = {budget}: expected a whole number of evaluations from 1 "
                        f"to {MAX_BUDGET}", key="--budget")
    if jobs < 0:
        raise CaseError(f"--jobs = {jobs}: expected a whole number >= 0", key="--jobs")
    sampled = bool(doc.get("implementation")) or any(p.section == "implementation"
                                                     for p in free)
    if strict and not sampled:
        raise CaseError("--strict: this case is continuous, and every continuous design warns "
                        "that it was judged as an ideal continuous controller only (sampling), "
                        "so none passes --strict; add [implementation] (e.g. --set "
                        "implementation.sample_time=0.001) or tune without --strict",
                        key="--strict")


def _check_goal(goal: Goal, before) -> None:
    """The named check must be one the case reports (or one tune computes without a limit)."""
    if goal.name is None or named_check(before, goal.name) is not None:
        return
    names = sorted({c.name for c in before.checks} | set(COMPUTED[:1]))
    option = "--minimize" if goal.sense == SENSE[0] else "--maximize"
    raise CaseError(f"{option} '{goal.name}': this case reports no such check; expected one "
                    f"of {', '.join(names)}", key=option)


class _Search:
    """The designs evaluated so far (by unit-box point) and the two phases of the search."""

    def __init__(self, evaluator: Evaluator, budget: int, executor: str, jobs: int,
                 scheduler: str | None, progress) -> None:
        self.evaluator, self.budget = evaluator, budget
        self.executor, self.jobs, self.scheduler = executor, jobs, scheduler
        self.progress = progress
        self.points: dict = {}  # unit point -> Point, in the order evaluated

    @property
    def evaluations(self) -> int:
        return len(self.points)

    @property
    def feasible(self) -> int:
        return sum(p.feasible for p in self.points.values())

    def best(self):
        return min(self.points.values(), key=lambda p: p.score)

    def _map(self, function: Callable, arguments: list) -> list:
        return list(ordered_map(function, arguments, self.executor, self.jobs, self.scheduler))

    def _report(self) -> None:
        if self.progress is not None and self.points:
            self.progress(self.evaluations, self.budget, self.feasible, self.best())

    def scores(self, units) -> list[float]:
        """The scores of a batch of unit points: new ones evaluated on the executor (at most
        what the budget has left; the rest score +inf)."""
        keys = [_key(u) for u in units]
        new = list(dict.fromkeys(k for k in keys if k not in self.points))
        new = new[:max(self.budget - self.evaluations, 0)]
        for key, point in zip(new, self._map(evaluate, [(self.evaluator, k) for k in new])):
            self.points[key] = point
        self._report()
        return [self.points[k].score if k in self.points else math.inf for k in keys]

    def run(self, seed: int) -> None:
        dimension = len(self.evaluator.free)
        share = max(int(self.budget * GLOBAL_SHARE), 1)
        population = min(max(15, 5 * dimension), max(share // 4, 5))
        popsize = max(math.ceil(population / dimension), 1)
        generations = max(share // (popsize * dimension) - 1, 0)
        if popsize * dimension <= self.budget:
            differential_evolution(
                lambda u: self.scores([u])[0], [(0.0, 1.0)] * dimension, popsize=popsize,
                maxiter=generations, tol=1e-7, atol=0.0, rng=seed, polish=False,
                init="latinhypercube", updating="deferred",
                workers=lambda _, units: self.scores(list(units)))
        else:  # a budget below one population: a seeded sample of the box
            self.scores(list(np.random.default_rng(seed).random((self.budget, dimension))))
        self.polish()

    def polish(self) -> None:
        """Nelder-Mead from the best designs, each start in a worker, splitting what is
        left of the budget; their designs join the record."""
        left = self.budget - self.evaluations
        starts = self._starts()
        if left < len(self.evaluator.free) + 2 or not starts:
            return
        each = left // len(starts)
        runs = self._map(polish_from, [(self.evaluator, s, each) for s in starts])
        for run in runs:
            for key, point in run:
                if key not in self.points and self.evaluations < self.budget:
                    self.points[key] = point
        self._report()

    def _starts(self) -> list[tuple]:
        ranked = sorted(self.points.items(), key=lambda item: item[1].score)
        starts = [ranked[0][0]] if ranked else []
        for key, _ in ranked[1:]:
            if len(starts) >= POLISH_STARTS:
                break
            if np.max(np.abs(np.subtract(key, starts[0]))) >= POLISH_APART:
                starts.append(key)
        return starts


def _key(unit) -> tuple:
    return tuple(round(float(u), UNIT_DIGITS) for u in np.clip(unit, 0.0, 1.0))


def polish_from(evaluator: Evaluator, start: tuple, budget: int) -> list:
    """Nelder-Mead in the unit box from ``start``, at most ``budget`` designs; the
    (unit point, Point) pairs it evaluated, in order. Runs in a worker, so top level."""
    seen: dict = {}

    def score(unit) -> float:
        key = _key(unit)
        if key not in seen:
            if len(seen) >= budget:
                return math.inf
            seen[key] = evaluate(evaluator, key)
        return seen[key].score

    x0 = np.array(start)
    simplex = [x0]
    for i in range(x0.size):
        vertex = x0.copy()
        vertex[i] += POLISH_STEP if x0[i] + POLISH_STEP <= 1.0 else -POLISH_STEP
        simplex.append(vertex)
    scipy_minimize(score, x0, method="Nelder-Mead", bounds=[(0.0, 1.0)] * x0.size,
             options={"initial_simplex": np.array(simplex), "maxfev": budget,
                      "xatol": 1e-6, "fatol": 1e-12})
    return list(seen.items())
