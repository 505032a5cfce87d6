"""A starting case for a URDF arm (``fts-analyze init``): a document that analyses, each value
with its [sources] entry saying where it came from.

- The end effector: the one given, else a tool0-like frame at the tip of the longest chain
  (models/urdf_inspect.end_effector_candidate); joints off the chain from the base link to it
  (a gripper's fingers) are locked at 0, or at the middle of their limits where 0 is outside.
- q0: the given one, else the most regular of ``SAMPLES`` poses drawn (seeded, so the same
  file gives the same case) inside the middle ``1 - 2 EDGE`` of every limited joint's range
  ([-pi/2, pi/2] for a joint without limits, [-pi, pi] for a multi-turn one): the pose with
  the smallest max(cond J, cond J_b), the quantity the check ``jacobian_condition`` bounds.
- The target inertia: ``INERTIA_FACTOR`` times the diagonal of the arm's inertia as the
  admittance sees it (J_b^-T Lambda_c, the matrix ``inertia_condition`` compares), each axis at
  least a tenth of the largest of its kind and a rotational one at least ``ROTATIONAL_FLOOR``
  m^2 times the largest translational one (the measured sample-time limit of arm6's case
  grew from 0.4 to 0.85 ms with five times larger rotational targets), then scaled up until
  ``inertia_condition`` holds with that factor of room (its smallest passing scale).
- The target stiffness: K_d = omega_d^2 Lambda_d (``OMEGA_D``), damping ratio 1
  (impedance.damping_ratio: critical damping per mode, by double diagonalization).
- The joint PD: P = omega_p^2 diag(M(q0)) (``OMEGA_P``, the joint loop about ten times faster
  than the impedance), doubled until P - J^T K_d J is positive definite (``stiffness_bound``),
  D by double diagonalization with ratio 0.7 (the paper's Section V).
- The load: the force along x that moves the tip ``LOAD_OFFSET`` against K_d.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fts_analysis.analysis.cartesian import inertia_condition, smallest_passing_inertia
from fts_analysis.case.document import build_case
from fts_analysis.case.schema import validate_document
from fts_analysis.case.sections import TASKS
from fts_analysis.case.toml_text import case_toml, relative_paths
from fts_analysis.errors import CaseError
from fts_analysis.loops.build import cartesian_loop
from fts_analysis.models.urdf_arm import load_urdf_arm
from fts_analysis.models.urdf_inspect import inspect_urdf
from fts_analysis.models.urdf_source import resolve_uri

SAMPLES = 400
EDGE = 0.15  # share of a joint's range kept free at either end by the q0 search
INERTIA_FACTOR = 2.0
OMEGA_D = 5.0  # [rad/s] target impedance's natural frequency
OMEGA_P = 60.0  # [rad/s] joint PD's
LOAD_OFFSET = 0.01  # [m]
ROTATIONAL_FLOOR = 0.02  # [m^2] rotational target inertia per kg of the translational one
GRAVITY = [0.0, 0.0, -9.81]


@dataclass(frozen=True)
class StartingCase:
    """``document`` (the case, paths as given), ``notes`` (what init chose and why)."""

    document: dict
    notes: tuple

    def toml(self, folder=None) -> str:
        """TOML text; ``folder``: the case file's folder, robot.urdf written relative to it."""
        header = "".join(f"# {note}\n" for note in self.notes)
        return header + case_toml(relative_paths(self.document, folder))


def _round_up(value: float, digits: int = 2) -> float:
    if value <= 0:
        return value
    scale = 10 ** (math.floor(math.log10(value)) - digits + 1)
    return float(f"{math.ceil(value / scale - 1e-9) * scale:.{digits + 2}g}")


def _chain_to(joints: list, frame: str) -> list:
    """Moving joints (no mimic) from the root link to ``frame``; CaseError if not a link."""
    parent = {j["child"]: j for j in joints}
    links = {j["child"] for j in joints} | {j["parent"] for j in joints}
    if frame not in links:
        raise CaseError(f"--end-effector '{frame}': not a link of the URDF; expected one of "
                        f"{', '.join(sorted(links))}", key="--end-effector")
    chain, link = [], frame
    while link in parent:
        joint = parent[link]
        if joint["type"] != "fixed" and joint["mimic"] is None:
            chain.append(joint["name"])
        link = joint["parent"]
    return chain[::-1]


def _lock_value(joint: dict) -> float:
    lower, upper = joint["lower"], joint["upper"]
    if lower is None or lower <= 0.0 <= upper:
        return 0.0
    return 0.5 * (lower + upper)


def _search_range(joint: dict) -> tuple[float, float]:
    if joint["lower"] is None or joint["type"] == "continuous":
        return -math.pi / 2, math.pi / 2
    span = joint["upper"] - joint["lower"]
    low, high = joint["lower"] + EDGE * span, joint["upper"] - EDGE * span
    if joint["type"] == "revolute" and low < -math.pi and high > math.pi:
        return -math.pi, math.pi  # a multi-turn joint: one turn is every pose
    return low, high


def _regular_pose(arm, ranges: list) -> np.ndarray:
    """The pose of SAMPLES seeded draws with the smallest max(cond J, cond J_b)."""
    rng = np.random.default_rng(0)
    low, high = np.array(ranges).T
    best, best_q = math.inf, None
    for _ in range(SAMPLES):
        q = low + (high - low) * rng.random(low.size)
        kin = arm.kinematics(q)
        score = max(np.linalg.cond(kin.jacobian), np.linalg.cond(kin.base_jacobian))
        if score < best:
            best, best_q = score, q
    return np.round(best_q, 4)


def starting_case(urdf: str, task: str = "spatial", end_effector: str | None = None,
                  sensor_frame: str | None = None, q0=None, sample_time: float | None = None,
                  xacro_args: dict | None = None) -> StartingCase:
    """The starting case of the arm in ``urdf`` (a path or package:// URI) for ``task``."""
    if task not in TASKS:
        raise CaseError(f"--task '{task}': expected one of {', '.join(TASKS)}", key="--task")
    info = inspect_urdf(urdf, xacro_args)
    joints = {j["name"]: j for j in info["joints"]}
    notes, picked = [], end_effector is None
    if picked:
        end_effector = info["end_effector_candidate"]
        notes.append(f"end effector: {end_effector} (picked: the tip of the longest chain, "
                     "a tool0-like frame where there is one; choose with --end-effector)")
    chain = _chain_to(info["joints"], end_effector)
    axes = TASKS[task]
    if len(chain) < len(axes):
        raise CaseError(f"--task '{task}': the chain from {info['base_link']} to "
                        f"{end_effector} has {len(chain)} joints; the {task} task needs at "
                        f"least {len(axes)}", key="--task")
    locked = {name: _lock_value(joints[name]) for name in info["movable_joints"]
              if name not in chain}
    if locked:
        notes.append("locked off the chain (robot.locked_joints): " + ", ".join(
            f"{k} = {v:g}" for k, v in locked.items()))
    source = urdf if urdf.startswith("package://") else str(resolve_uri(urdf).resolve())
    arm = load_urdf_arm(source, info["base_link"], end_effector, np.zeros(len(chain)),
                        GRAVITY, task, sensor_frame, locked_joints=locked,
                        xacro_args=xacro_args)
    searched = q0 is None
    if searched:
        q0 = _regular_pose(arm, [_search_range(joints[name]) for name in chain])
        notes.append("q0: the most regular of %d seeded poses inside the middle %d %% of each "
                     "joint's range (joints: %s)" % (SAMPLES, round(100 * (1 - 2 * EDGE)),
                                                     ", ".join(chain)))
    elif len(q0) != len(chain):
        raise CaseError(f"--q0 has {len(q0)} entries; expected {len(chain)}, one per joint of "
                        f"the chain ({', '.join(chain)})", key="--q0")
    q0 = np.asarray(q0, dtype=float)
    doc = _document(info, source, end_effector, sensor_frame, q0, task, locked, xacro_args,
                    sample_time)
    _design(doc, arm, q0, len(axes))
    doc["sources"] = _sources(doc, info, picked, searched)
    build_case(validate_document(doc))  # what init writes loads (CaseError otherwise)
    return StartingCase(doc, tuple(notes))


def _document(info, source, end_effector, sensor_frame, q0, task, locked, xacro_args,
              sample_time) -> dict:
    m = len(TASKS[task])
    robot = {"urdf": source, "base_link": info["base_link"], "end_effector": end_effector,
             "q0": q0.tolist(), "task": task, "gravity": GRAVITY}
    if sensor_frame is not None:
        robot["sensor_frame"] = sensor_frame
    if locked:
        robot["locked_joints"] = locked
    if xacro_args:
        robot["xacro_args"] = dict(xacro_args)
    doc = {"kind": "urdf", "name": f"{info['robot'] or 'arm'}: starting case (fts-analyze init)",
           "robot": robot,
           "impedance": {"inertia": [1.0] * m, "stiffness": [1.0] * m, "damping_ratio": 1.0},
           "position_controller": {"p": [1.0] * len(q0), "damping_ratio": 0.7},
           "admittance": {"variant": "basic", "solver": "first-order"},
           "load": {"force": [0.0] * m, "step_time": 0.0, "duration": 3.0}}
    if sample_time is not None:
        doc["implementation"] = {"sample_time": float(sample_time)}
    return doc


def _rotational(axes: tuple) -> np.ndarray:
    return np.array([a in ("rx", "ry", "rz", "phi") for a in axes])


def _design(doc: dict, arm, q0: np.ndarray, m: int) -> None:
    """Fill the impedance, the joint PD and the load of ``doc`` in place (module docstring)."""
    probe = dict(doc, impedance=dict(doc["impedance"], inertia=[1.0] * m))
    loop = cartesian_loop(build_case(validate_document(probe)))
    reflected = np.eye(m) - np.array(inertia_condition(loop).values["matrix"])
    diagonal = np.abs(np.diag((reflected + reflected.T) / 2))
    rotational = _rotational(loop.model.axes)
    for group in (rotational, ~rotational):
        top = diagonal[group].max() if group.any() else 0.0
        diagonal[group] = np.maximum(diagonal[group], 0.1 * top if top > 0 else 1e-3)
    if rotational.any() and (~rotational).any():
        floor = ROTATIONAL_FLOOR * diagonal[~rotational].max()
        diagonal[rotational] = np.maximum(diagonal[rotational], floor)
    base = np.diag(diagonal)
    scale, _ = smallest_passing_inertia(base, reflected)
    inertia = [_round_up(v) for v in INERTIA_FACTOR * max(scale, 1.0) * diagonal]
    stiffness = [_round_up(OMEGA_D ** 2 * v) for v in inertia]
    kin = arm.kinematics(q0)
    mass = arm.dynamics(q0, np.zeros(q0.size)).mass
    p = OMEGA_P ** 2 * np.diag(mass)
    jk = kin.jacobian.T @ np.diag(stiffness) @ kin.jacobian
    for _ in range(20):
        if np.linalg.eigvalsh(np.diag(p) - jk)[0] > 0:
            break
        p = 2.0 * p
    doc["impedance"] = {"inertia": inertia, "stiffness": stiffness, "damping_ratio": 1.0}
    doc["position_controller"] = {"p": [_round_up(v) for v in p], "damping_ratio": 0.7}
    force = [0.0] * m
    force[0] = _round_up(LOAD_OFFSET * stiffness[0])
    doc["load"] = dict(doc["load"], force=force)


def _sources(doc: dict, info: dict, picked: bool, searched: bool) -> dict:
    out = {
        "robot.urdf": f"given to init ({info['robot'] or 'robot'})",
        "robot.base_link": "init: the URDF's root link",
        "robot.end_effector": ("init: picked, the tip of the longest chain" if picked
                               else "given to init (--end-effector)"),
        "robot.q0": ("init: the most regular seeded pose away from the limits (smallest "
                     "max(cond J, cond J_b))" if searched else "given to init (--q0)"),
        "robot.gravity": "init: -9.81 m/s^2 along the base's z",
        "robot.task": "given to init (--task)",
        "admittance.solver": "init: the paper's first-order solution of (27)",
        "load.step_time": "init: the load steps on at t = 0",
        "load.duration": "init: 3 s, several periods of the target impedance",
        "impedance.inertia": f"init: {INERTIA_FACTOR:g} x the arm's inertia as the admittance "
                             "sees it (J_b^-T Lambda_c at q0), inertia_condition with room",
        "impedance.stiffness": f"init: omega_d^2 Lambda_d, omega_d = {OMEGA_D:g} rad/s",
        "impedance.damping_ratio": "init: critical damping of every target mode",
        "position_controller.p": f"init: omega_p^2 diag(M(q0)), omega_p = {OMEGA_P:g} rad/s "
                                 "(doubled until P > J^T K_d J)",
        "position_controller.damping_ratio": "init: 0.7, the paper's Section V",
        "admittance.variant": "init: the paper's basic admittance (13)/(24)",
        "load.force": f"init: the force along x that moves the tip {LOAD_OFFSET * 1e3:g} mm",
    }
    if "locked_joints" in doc["robot"]:
        out["robot.locked_joints"] = ("init: off the chain to the end effector, at 0 or "
                                      "the middle of the limits")
    if "xacro_args" in doc["robot"]:
        out["robot.xacro_args"] = "given to init (--xacro-arg)"
    if "sensor_frame" in doc["robot"]:
        out["robot.sensor_frame"] = "given to init (--sensor-frame)"
    if "implementation" in doc:
        out["implementation.sample_time"] = "given to init (--sample-time)"
    return out
