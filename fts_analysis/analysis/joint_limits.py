"""How far the loaded equilibrium is from the joint limits of a URDF arm.

The load moves the arm from q0 to its equilibrium q_eq; a joint that then sits near its
``<limit>`` stops on the hardware before the impedance is reached. For every joint of the
analysed chain with a limit, the distance of q_eq to the nearer end is measured, in the
joint's unit (rad or m) and as a share of its range (upper - lower). The nearest joint is
the one with the smallest share (so revolute and prismatic joints compare). The verdict warns
(``joint_limits``) when a joint is closer than ``requirements.joint_limit_margin`` of its range
(default 0.05, i.e. 5 %: 0.31 rad for a +-3.14 rad elbow, 0.15 rad for a 3 rad range).
"""

from __future__ import annotations

import numpy as np

from fts_analysis.models.urdf_source import joint_limits

JOINT_LIMIT_MARGIN = 0.05  # share of a joint's range; requirements.joint_limit_margin


def margin_of(doc: dict) -> float:
    """requirements.joint_limit_margin of a validated case document (default 0.05)."""
    return float((doc.get("requirements") or {}).get("joint_limit_margin", JOINT_LIMIT_MARGIN))


def limit_distances(model, q: np.ndarray, margin: float) -> dict:
    """The distances of ``q`` (n,) to the limits of a free-flyer Pinocchio ``model`` (the
    chain after locks), for the JSON: the nearest joint (``joint``, ``position``, ``side``,
    ``limit``, ``distance`` in ``unit``, ``share`` of its range, ``margin`` in ``unit``),
    ``within_margin`` (the joints closer than the margin) and ``distances`` (every limited
    joint: distance in its unit). ``joint`` None where no joint has a limit."""
    limits = joint_limits(model)
    rows = []
    for i, value in enumerate(np.asarray(q, dtype=float)):
        name = model.names[2 + i]
        if name not in limits:
            continue
        lower, upper, unit = limits[name]
        span = upper - lower
        side, limit = ("lower", lower) if value - lower <= upper - value else ("upper", upper)
        distance = abs(float(value) - limit)
        share = distance / span if span > 0 else 0.0
        rows.append({"joint": name, "position": float(value), "side": side, "limit": limit,
                     "distance": distance, "unit": unit, "share": share,
                     "margin": margin * span})
    if not rows:
        return {"joint": None, "reason": "no joint of the chain has a <limit>",
                "margin_share": margin, "within_margin": [], "distances": {}}
    nearest = min(rows, key=lambda r: r["share"])
    return {**nearest, "margin_share": margin,
            "within_margin": [r["joint"] for r in rows if r["share"] < margin],
            "distances": {r["joint"]: r["distance"] for r in rows}}
