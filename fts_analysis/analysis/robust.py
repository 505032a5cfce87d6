"""The robust checks of a case with [uncertainty]: the verdict over the whole set of plants
and sensors (case/uncertainty.py), each with its worst case.

- ``robust_stable``: the loop on every plant of the set is stable. Every vertex of the box is
  analysed (up to MAX_VERTICES), then a bounded local search (scipy's Powell) starts from the
  SEARCH_STARTS least stable vertices toward a larger real part: the least stable plant need
  not be a vertex. Method "search": the worst point found, not a bound.
- ``robust_drift``: the largest unloaded drift |x - x_0| over the set against
  ``requirements.max_drift``. The drift is linear in every error to first order (the phantom
  force is), and a linear function's largest magnitude over a box is at a vertex: with every
  vertex analysed, method "bound" (exact to first order; the values are the nonlinear
  equilibria at the vertices). With more vertices than MAX_VERTICES, the vertices the
  first-order drift names worst per axis, method "search". Its ``curve``: the drift at
  CURVE_FRACTIONS of the worst point's deviations (0: the nominal, 1: the worst point), the
  drift against the error's size that the report draws (straight where first order holds).
- ``robust_requirements``: each requirement's check (response fidelity, decay, ...) at its
  worst vertex; method "search".

Points are evaluated through numerics/executor.ordered_map, so a sweep's processes or Dask
cluster can spread them; a point whose equilibrium is lost counts as unstable.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import replace

import numpy as np

from fts_analysis.analysis.checks import Check
from fts_analysis.analysis.requirements import requirements_of
from fts_analysis.case.uncertainty import Uncertain, uncertain_parameters
from fts_analysis.numerics.executor import ordered_map

MAX_VERTICES = 256  # every vertex up to 8 uncertain scalars
SEARCH_STARTS = 2  # local searches of robust_stable, from the least stable vertices
SEARCH_EVALUATIONS = 20  # loop evaluations per local search
LOST = 1e9  # [1/s] what the local search sees where a point's equilibrium is lost
CURVE_FRACTIONS = (0.0, 0.25, 0.5, 0.75, 1.0)  # of the worst drift's deviations
REQUIREMENT_CHECKS = ("response_fidelity", "decay_rate", "stiffness_error",
                      "sample_time_margin_requirement", "delay_margin_requirement")


def vertices(parameters: tuple[Uncertain, ...]) -> list[tuple[float, ...]]:
    """Every corner of the box of deviations (2^k of them)."""
    return list(itertools.product(*((p.low, p.high) for p in parameters)))


def first_order_vertices(parameters, slopes: np.ndarray) -> list[tuple[float, ...]]:
    """The corners the first-order drift (slopes (k, m): d drift / d deviation) names worst
    per axis and sign: 2 m of them."""
    corners = []
    for axis in range(slopes.shape[1]):
        for sign in (1.0, -1.0):
            corners.append(tuple(p.high if sign * s >= 0 else p.low
                                 for p, s in zip(parameters, slopes[:, axis])))
    return list(dict.fromkeys(corners))


def _instability(point: dict) -> float:
    """The largest real part of a point (inf where its equilibrium was lost)."""
    value = point.get("max_real_eig")
    return math.inf if value is None else float(value)


def _drift(point: dict, m: int) -> np.ndarray:
    drift = point.get("drift")
    return np.full(m, np.inf) if drift is None else np.abs(np.asarray(drift, dtype=float))


def _named(parameters, deviations) -> dict:
    return {p.name: float(d) for p, d in zip(parameters, deviations)}


def point_text(values: dict) -> str:
    """A point of the [uncertainty] set in words: "mass_scale = 0.05, payload = 0.5", or "the
    nominal" where no parameter deviates (every half-width 0)."""
    return ", ".join(f"{k} = {v:.4g}" for k, v in values.items()) or "the nominal"


def _point(parameters, deviations) -> str:
    return point_text(_named(parameters, deviations))


def robust_checks(case, evaluate, m: int, executor: str = "local", jobs: int = 1,
                  scheduler: str | None = None, search_evaluations: int = SEARCH_EVALUATIONS
                  ) -> tuple[tuple[Check, ...], dict]:
    """The robust checks of ``case`` and their JSON ``robust``.

    ``evaluate(doc, parameters, deviations, full)`` analyses one point (analysis/run.py
    robust_point): a dict with ``stable``, ``max_real_eig``, ``drift`` (m,) and, with
    ``full``, ``requirements`` ({check: {"passed", "slack", "detail"}}).
    """
    doc = case.document
    parameters = uncertain_parameters(doc)
    corners = vertices(parameters)
    method = "bound"
    if len(corners) > MAX_VERTICES:
        method = "search"
        corners = first_order_vertices(parameters, _slopes(doc, parameters, evaluate, m))
    # the nominal first; a corner that is the nominal (every low end 0, or no scalar) once
    points = list(dict.fromkeys([tuple(0.0 for _ in parameters)] + corners))
    results = list(ordered_map(evaluate, [(doc, parameters, p, True) for p in points],
                               executor, jobs, scheduler))
    evaluations = len(points)
    stable_point, stable_value, searched = _stability_search(
        doc, parameters, evaluate, points, results, search_evaluations)
    # a vertex whose loop as it runs (sampled, compliant, coupled) is unstable although its
    # continuous rigid loop is stable: that vertex is the worst case
    runs_unstable = [i for i, r in enumerate(results)
                     if not r["stable"] and r.get("max_real_eig") is not None]
    as_runs = None
    if runs_unstable and stable_value < 0.0:
        worst = max(runs_unstable, key=lambda i: results[i]["max_real_eig"])
        stable_point, stable_value = points[worst], float(results[worst]["max_real_eig"])
        as_runs = results[worst].get("unstable_part")
    checks = [_stable_check(parameters, stable_point, stable_value, evaluations + searched,
                            as_runs)]
    robust = {"parameters": [p.to_json_dict() for p in parameters],
              "robust_stable": {"worst": {"values": _named(parameters, stable_point),
                                          "value": None if math.isinf(stable_value)
                                          else stable_value},
                                "method": "search", "evaluations": evaluations + searched}}
    sampled = [i for i, r in enumerate(results) if r.get("max_abs_z") is not None]
    if sampled:  # [implementation]: the sampled loop's spectral radius at every full point
        worst = max(sampled, key=lambda i: results[i]["max_abs_z"])
        robust["robust_stable"]["sampled"] = {
            "worst": {"values": _named(parameters, points[worst]),
                      "value": results[worst]["max_abs_z"]},
            "measure": "largest |z| of the sampled loop", "evaluations": len(sampled)}
        checks[0] = replace(checks[0], detail=checks[0].detail + (
            f"; sampled: largest |z| {results[worst]['max_abs_z']:.6g} at "
            f"{_point(parameters, points[worst])}"))
    drift_check, robust["robust_drift"], worst = _drift_check(
        parameters, points, results, m, requirements_of(doc).max_drift, method)
    robust["robust_drift"]["curve"] = _drift_curve(doc, parameters, evaluate, points[worst],
                                                   (results[0], results[worst]),
                                                   (executor, jobs, scheduler))
    checks.append(drift_check)
    requirements_check, robust["robust_requirements"] = _requirements_check(
        parameters, points, results)
    checks.append(requirements_check)
    return tuple(checks), robust


def _slopes(doc, parameters, evaluate, m: int) -> np.ndarray:
    """d drift / d deviation (k, m) by central differences at 1 % of each half-width."""
    rows = []
    for i, p in enumerate(parameters):
        step = 0.01 * max(abs(p.low), abs(p.high))
        ends = []
        for sign in (1.0, -1.0):
            deviations = [0.0] * len(parameters)
            deviations[i] = sign * step
            drift = evaluate(doc, parameters, tuple(deviations), False).get("drift")
            ends.append(np.zeros(m) if drift is None else np.asarray(drift))
        rows.append((ends[0] - ends[1]) / (2 * step))
    return np.array(rows)


def _stability_search(doc, parameters, evaluate, points, results, budget: int):
    """(worst deviations, largest real part, loop evaluations of the search): from the
    SEARCH_STARTS least stable points, Powell within the box toward a larger real part."""
    from scipy.optimize import minimize  # scipy.optimize: only with [uncertainty]

    order = sorted(range(len(points)), key=lambda i: -_instability(results[i]))
    best = (points[order[0]], _instability(results[order[0]]))
    bounds = [(p.low, p.high) for p in parameters]
    count = 0

    low, high = [b[0] for b in bounds], [b[1] for b in bounds]

    def objective(x):
        nonlocal count, best
        count += 1
        point = tuple(float(v) for v in np.clip(x, low, high))
        value = _instability(evaluate(doc, parameters, point, False))
        if value > best[1]:
            best = (point, value)
        return -value if math.isfinite(value) else -LOST

    if math.isfinite(best[1]) and parameters:  # every half-width 0: the nominal alone
        for i in order[:SEARCH_STARTS]:
            minimize(objective, np.array(points[i], dtype=float), method="Powell",
                     bounds=bounds, options={"maxfev": budget, "xtol": 1e-3})
    return best[0], best[1], count


def _stable_check(parameters, point, value: float, evaluations: int,
                  as_runs: str | None = None) -> Check:
    """robust_stable at the worst point; ``as_runs`` names the part of the loop as it runs
    (sampled_stable, ...) that is unstable there although the rigid continuous loop is not."""
    stable = math.isfinite(value) and value < 0.0 and as_runs is None
    shown = "no equilibrium" if math.isinf(value) else f"largest real part {value:.6g} 1/s"
    if as_runs is not None:
        shown += f" of the continuous loop, but {as_runs} fails there"
    return Check("robust_stable", bool(stable),
                 f"over the [uncertainty] set ({evaluations} plants analysed): least stable at "
                 f"{_point(parameters, point)}: {shown}",
                 {"value": None if math.isinf(value) else value, "stable": bool(stable),
                  "worst": _named(parameters, point), "evaluations": evaluations})


def _drift_check(parameters, points, results, m, limit, method):
    drifts = np.array([_drift(r, m) for r in results])
    per_axis = drifts.max(axis=0)
    where = drifts.argmax(axis=0)
    worst_axis = int(np.argmax(per_axis))
    worst = int(where[worst_axis])
    value = float(per_axis[worst_axis])
    drift_at = results[worst].get("drift")
    robust = {"worst": {"values": _named(parameters, points[worst]), "value": value,
                        "drift": drift_at},
              "per_axis": [{"value": float(per_axis[i]), "drift": results[int(where[i])]
                            .get("drift"), "values": _named(parameters, points[int(where[i])])}
                           for i in range(m)],
              "limit": limit, "method": method, "evaluations": len(points)}
    passed = limit is None or value <= limit
    limit_text = ("no requirements.max_drift: reported only" if limit is None
                  else f"limit {limit:g} m or rad")
    detail = (f"largest unloaded drift over the [uncertainty] set: {value:.4g} "
              f"({'bound' if method == 'bound' else 'worst found'}, at "
              f"{point_text(robust['worst']['values'])}); "
              f"{limit_text}")
    return Check("robust_drift", bool(passed), detail,
                 {"drift": value, "limit": limit, "method": method}), robust, worst


def _drift_curve(doc, parameters, evaluate, worst, ends: tuple, where: tuple) -> dict:
    """The unloaded drift at CURVE_FRACTIONS of the ``worst`` deviations: the ``ends`` are
    the nominal's and the worst point's own results, the inner fractions new equilibria
    (evaluated ``where`` = (executor, jobs, scheduler))."""
    inner, moves = CURVE_FRACTIONS[1:-1], any(worst)
    if moves:
        moved = [r.get("drift") for r in ordered_map(
            evaluate, [(doc, parameters, tuple(f * d for d in worst), False) for f in inner],
            *where)]
    else:  # the worst point is the nominal (a set of zero widths): nothing to evaluate
        moved = [ends[0].get("drift")] * len(inner)
    drifts = [ends[0].get("drift"), *moved, ends[1].get("drift")]
    return {"fractions": list(CURVE_FRACTIONS), "at": _named(parameters, worst),
            "drift": [None if d is None else [float(v) for v in d] for d in drifts],
            "evaluations": len(inner) if moves else 0}


def _requirements_check(parameters, points, results):
    worst: dict = {}
    for point, result in zip(points, results):
        for name, entry in (result.get("requirements") or {}).items():
            slack = entry.get("slack")
            key = -math.inf if not entry["passed"] else (math.inf if slack is None else slack)
            if name not in worst or key < worst[name]["_key"]:
                worst[name] = {"_key": key, "values": _named(parameters, point),
                               "passed": bool(entry["passed"]), "value": slack,
                               "detail": entry.get("detail", "")}
    failing = [name for name, entry in worst.items() if not entry["passed"]]
    lost = sum(1 for r in results if r.get("requirements") is None)
    passed = not failing and lost == 0
    table = {name: {k: v for k, v in entry.items() if k != "_key"}
             for name, entry in worst.items()}
    detail = ("every requirement holds at every analysed point of the [uncertainty] set"
              if passed else "fails over the [uncertainty] set: " + "; ".join(
                  [f"{n} at {table[n]['values']}" for n in failing]
                  + ([f"{lost} points without an equilibrium"] if lost else [])))
    return (Check("robust_requirements", bool(passed), detail,
                  {"failing": failing, "points_lost": lost}),
            {"worst": table, "method": "search", "evaluations": len(points)})
