"""The map of the arm's body: the contact port, the perceived stiffness and the environment
margin at points along every link (planar) or every segment between consecutive joint frames
(URDF), plus the tip.

Each point's verdict: ``passive`` (passive, and no one-directional spring up to the cap
destabilizes the loop), ``soft-only`` (passive, but a spring stiffer than the margin does),
``not-passive`` (the port F -> twist at the point is not positive real). The worst point is
the not-passive one with the most negative Re G over its peak, else the smallest margin.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from fts_analysis.analysis.environment import MARGIN_CAP, environment_margin, rigid_coupling
from fts_analysis.analysis.ports import contact_label, perceived_stiffness, port_passivity_check
from fts_analysis.case.sections import PLANAR_TASK, Contact, FrameContact, translation_rows
from fts_analysis.loops.environment import PointMotion, port_rows

MAP_DIRECTIONS = 12  # spring directions per point (half circle; 24 on the half sphere)
MAP_RATIO = 2.0  # stiffness scan step of the map (then bisected to 0.1%)
VERDICTS = ("passive", "soft-only", "not-passive")
ZERO_LENGTH = 1e-9  # [m] a joint segment shorter than this is a single point


@dataclass(frozen=True)
class ContactPoint:
    """One point of the map; ``position`` (2,) or (3,) in base axes at q0 [m]."""

    label: str
    position: list
    passive: bool
    relative_min_eig: float | None
    min_hermitian_eig: float
    at_omega: float
    compliance_min_eig: float
    rank: int
    stiffness_sym_eigs: list | None
    margin: float | None
    margin_direction: list | None
    verdict: str

    def to_json_dict(self) -> dict:
        return dict(self.__dict__)


@dataclass(frozen=True)
class ContactMap:
    """Every point, the arm's joint positions at q0 (k, 2|3) and the worst point's index."""

    name: str
    points: tuple
    arm: list
    cap: float
    sampled: bool
    worst: int
    not_stable: str | None = None  # why no point was mapped: the loop itself is not stable

    @property
    def worst_point(self) -> ContactPoint | None:
        return self.points[self.worst] if self.points else None

    def below(self, stiffness: float) -> list[ContactPoint]:
        """The points whose margin is below ``stiffness`` [N/m] (a not-passive point that
        withstands it is not among them)."""
        return [p for p in self.points if p.margin is not None and p.margin < stiffness]

    def to_json_dict(self) -> dict:
        worst = self.worst_point
        out = {"name": self.name, "cap": self.cap, "sampled": self.sampled,
               "arm": self.arm, "worst": None if worst is None else worst.label,
               "counts": {v: sum(p.verdict == v for p in self.points) for v in VERDICTS},
               "points": [p.to_json_dict() for p in self.points]}
        if self.not_stable is not None:
            out["not_stable"] = self.not_stable
        return out


def _planar_points(model, count: int) -> list:
    points = []
    for link, length in enumerate(model.link_lengths, start=1):
        for i in range(count):
            points.append(Contact(link, float(length) * (i + 0.5) / count))
    return points


def contact_points(loop, count: int) -> list:
    """The contacts of the map (None: the tip), in order from the base."""
    model = loop.model
    if hasattr(model, "link_lengths"):
        return [*_planar_points(model, count), None]
    if hasattr(model, "joint_segments"):
        points = []
        for frame, start, end, rotation, origin in model.joint_segments(loop.q0):
            # a zero-length segment (fixed joints at one origin) is one point, not ``count``
            for i in range(count if np.linalg.norm(end - start) > ZERO_LENGTH else 1):
                world = start + (end - start) * (i + 0.5) / count
                local = np.round(rotation.T @ (world - origin), 9) + 0.0  # no -0.0 in labels
                points.append(FrameContact(frame, tuple(local.tolist())))
        return [*points, None]
    return [None]


def _position(loop, contact) -> list:
    model = loop.model
    if hasattr(model, "contact_placement"):
        position = model.contact_placement(loop.q0, contact)[0]
        return (position[:2] if model.axes == PLANAR_TASK else position).tolist()
    return PointMotion(model, contact, loop.q0).rest[:2].tolist()


def point_margin(loop, contact, implementation=None):
    """The environment margin (analysis/environment.py Margin) at one contact: the softest
    one-directional spring there that destabilizes the loop, scanned as the map scans it."""
    at = replace(loop, contact=contact)
    return environment_margin(rigid_coupling(at, implementation), MAP_DIRECTIONS
                              if len(translation_rows(at.axes)) == 2 else 2 * MAP_DIRECTIONS,
                              MAP_RATIO)


def map_point(loop, contact, implementation=None) -> ContactPoint:
    """The port, the perceived stiffness and the margin at one contact."""
    at = replace(loop, contact=contact)
    a, b = at.linearize_at_rest()

    eigenvalues = np.linalg.eigvals(a)
    check = port_passivity_check(a, b, port_rows(at)[1], eigenvalues, contact, refine=False)
    perceived = perceived_stiffness(at, a, b).to_json_dict()
    margin = point_margin(loop, contact, implementation)
    verdict = ("not-passive" if not check.passed else
               "soft-only" if margin.stiffness is not None else "passive")
    return ContactPoint(
        label="tip" if contact is None else contact_label(contact),
        position=_position(at, contact), passive=bool(check.passed),
        relative_min_eig=check.values["relative"],
        min_hermitian_eig=check.values["min_hermitian_eig"], at_omega=check.values["at_omega"],
        compliance_min_eig=perceived["compliance_sym_eigs"][0], rank=perceived["rank"],
        stiffness_sym_eigs=perceived["stiffness_sym_eigs"], margin=margin.stiffness,
        margin_direction=margin.direction, verdict=verdict)


def _worst(points) -> int:
    def badness(p: ContactPoint):
        if p.verdict == "not-passive":
            return (2, -(p.relative_min_eig or 0.0))
        if p.verdict == "soft-only":
            return (1, -p.margin)
        return (0, 0.0)

    return max(range(len(points)), key=lambda i: badness(points[i]))


def contact_map(case, loop, count: int = 5, not_stable: str | None = None) -> ContactMap:
    """The map of a planar or URDF case (``count`` points per link or segment, plus the tip);
    ``not_stable``: why the loop itself is not stable, and then no point is mapped."""
    if not_stable is not None:
        return ContactMap(case.name, (), arm_polyline(loop), MARGIN_CAP,
                          case.implementation is not None, -1, not_stable)
    points = tuple(map_point(loop, c, case.implementation) for c in contact_points(loop, count))
    return ContactMap(case.name, points, arm_polyline(loop), MARGIN_CAP,
                      case.implementation is not None, _worst(points))


def arm_polyline(loop) -> list:
    """The joint origins and the tip at q0, in base axes, shape (k, 2|3)."""
    model = loop.model
    if hasattr(model, "link_lengths"):
        angles = np.cumsum(loop.q0)
        steps = np.asarray(model.link_lengths)[:, None] * np.column_stack(
            [np.cos(angles), np.sin(angles)])
        return np.vstack([np.zeros(2), np.cumsum(steps, axis=0)]).tolist()
    segments = model.joint_segments(loop.q0)
    tip = model.contact_placement(loop.q0, None)[0]
    rows = [s[1] for s in segments] + [segments[-1][2], tip]
    out = np.array(rows)
    return (out[:, :2] if model.axes == PLANAR_TASK else out).tolist()


CSV_COLUMNS = ("point", "x", "y", "z", "verdict", "passive", "relative_min_eig",
               "min_hermitian_eig", "at_omega", "compliance_min_eig", "rank",
               "environment_margin", "margin_direction")


def csv_rows(result: ContactMap) -> list[list]:
    """One row per point in CSV_COLUMNS order (z empty for planar maps)."""
    rows = []
    for p in result.points:
        xyz = list(p.position) + [""] * (3 - len(p.position))
        direction = "" if p.margin_direction is None else " ".join(
            f"{v:.6g}" for v in p.margin_direction)
        rows.append([p.label, *xyz, p.verdict, int(p.passive), p.relative_min_eig,
                     p.min_hermitian_eig, p.at_omega, p.compliance_min_eig, p.rank,
                     "" if p.margin is None else p.margin, direction])
    return rows


def cap_text(cap: float) -> str:
    """The margin's cap in words: 1e8 -> '1e8', 2.5e7 -> '2.5e7'."""
    mantissa, _, exponent = f"{cap:g}".partition("e")
    return f"{mantissa}e{int(exponent)}" if exponent else mantissa


def margin_text(margin: float | None, cap: float) -> str:
    """A point's margin [N/m]: its value, or 'none up to CAP' where no spring up to the cap
    destabilizes the loop."""
    return f"none up to {cap_text(cap)}" if margin is None else f"{margin:.4g}"


def _label_parts(label: str) -> tuple[str | None, str]:
    """'link 2, 0.25 m from its joint' -> ('link 2', '0.25 m from its joint'); 'frame f at
    (0, 0, 1) m' -> ('frame f', 'at (0, 0, 1) m'); 'tip' -> (None, 'tip')."""
    for prefix, sep, keep in (("frame ", " at ", "at "), ("link ", ", ", "")):
        head, found, tail = label.partition(sep)
        if found and head.startswith(prefix):
            return head, keep + tail
    return None, label


def contact_text(result: ContactMap) -> str:
    """The map as a table for people: the worst point, then every point numbered in the map's
    order (the numbers of the figure), grouped by link; within 100 columns."""
    worst = result.worst_point
    if worst is None:
        return (f"contact map: {result.name or '(unnamed)'}: {result.not_stable}; no contact "
                "point is mapped (an unstable loop has no margins)")
    parts = [_label_parts(p.label) for p in result.points]
    width = max([len(tail) + 2 * (head is not None) for head, tail in parts] + [5]) + 2
    cells = [("#", "point", "verdict", "min Re G/peak", "min eig C", "margin [N/m]")]
    lines = [f"contact map: {result.name or '(unnamed)'}",
             f"  {len(result.points)} points, {'sampled' if result.sampled else 'continuous'} "
             f"margins, cap {cap_text(result.cap)} N/m",
             f"worst: #{result.worst + 1} {worst.label}: {worst.verdict}, margin "
             f"{margin_text(worst.margin, result.cap)} N/m",
             _row(cells[0], width)]
    group = None
    for k, (p, (head, tail)) in enumerate(zip(result.points, parts)):
        if head is not None and head != group:
            lines.append(f"  {head}")
        group = head
        relative = "-" if p.relative_min_eig is None else f"{p.relative_min_eig:.3g}"
        lines.append(_row((str(k + 1), ("  " if head else "") + tail, p.verdict, relative,
                           f"{p.compliance_min_eig:.3g}", margin_text(p.margin, result.cap)),
                          width))
    lines += ["min Re G/peak: the port's least Re G(jw) eigenvalue over its peak (< 0: not "
              "passive);", "min eig C: the smallest eigenvalue of the static compliance at the "
              "point; margin: the softest", "one-directional contact spring that destabilizes "
              f"the loop (none up to {cap_text(result.cap)} N/m: no spring does)."]
    return "\n".join(lines)


def _row(cells, width: int) -> str:
    number, point, verdict, relative, compliance, margin = cells
    return (f"  {number:>3}  {point:<{width}}{verdict:<13}{relative:>13}  {compliance:>10}  "
            f"{margin:>16}")
