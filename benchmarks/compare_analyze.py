"""Dump `analyze`'s JSON for many designs, to compare two checkouts result by result.

Run by hand, once per tree, then compare the two files (the package is imported from
PYTHONPATH's first entry; with an editable install, set it for both trees):
    PYTHONPATH=/work/main python benchmarks/compare_analyze.py /tmp/main.jsonl
    PYTHONPATH=. python benchmarks/compare_analyze.py /tmp/new.jsonl
    python benchmarks/compare_analyze.py --compare /tmp/main.jsonl /tmp/new.jsonl
Not a timing benchmark (run.py does not run it); it records each design's analyze CPU time.

The designs: every preset with [implementation], [sensor], [environment] and requirement
variants, and seeded random perturbations of paper-L, paper-H, one-dof and arm6 (gains,
impedance, sample time, delay, filter). Each line holds the case, its overrides and either
the whole JSON of the analysis or the error it raised.
"""

from __future__ import annotations

import json
import sys
import time

import numpy as np

SAMPLED = "implementation.sample_time=0.001"
VARIANTS = [(p, o) for p in ("paper-L", "paper-H", "arm6", "one-dof") for o in (
    [], [SAMPLED], ["implementation.sample_time=0.003"], [SAMPLED, "implementation.delay=3"],
    [SAMPLED, "implementation.filter_cutoff=100.0", "implementation.filter_order=2"],
    ["environment.stiffness=1e5"], [SAMPLED, "environment.stiffness=1e4"],
    [SAMPLED, "requirements.min_environment_stiffness=1e3"])] + [
    ("paper-L", [SAMPLED, "implementation.pd_sample_time=0.0005"]),
    ("paper-L", [SAMPLED, "sensor.stiffness=[1e7, 1e7, 1e6]", "sensor.damping=[100.0, 100.0, 10.0]",
                 "sensor.base_mass=0.5", "sensor.base_inertia=0.01"]),
    ("paper-L", [SAMPLED, "sensor.stiffness=[1e7, 1e7, 1e6]", "sensor.base_mass=0.5",
                 "sensor.base_inertia=0.01"]),
    ("paper-L", [SAMPLED, "environment.kind=wall", "environment.stiffness=1e5"]),
    ("paper-L", ["load.contact_link=1", "load.contact_distance=0.25"]),
    ("paper-L", [SAMPLED, "load.contact_link=1", "load.contact_distance=0.25"]),
    ("paper-L", [SAMPLED, "load.contact_link=2", "load.contact_distance=0.3"]),
    ("arm6", ["load.contact_frame=forearm_link"]),
    ("arm6", [SAMPLED, "load.contact_frame=forearm_link"]),
    ("ur5", []), ("ur5", [SAMPLED]), ("panda", [SAMPLED])]


def random_variants(count: int, seed: int = 15) -> list:
    """Designs near the presets: gains and impedance within a factor 2, sample times 0.3-2 ms,
    sometimes a delay or a filter, and the load's point moved onto an inner link (where the
    continuous loop has a finite margin too)."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(count):
        preset = ["paper-L", "paper-H", "one-dof", "paper-L", "arm6"][i % 5]
        m = {"one-dof": 1, "arm6": 6}.get(preset, 3)

        def scaled(values):
            return [round(v * float(np.exp(rng.uniform(-0.7, 0.7))), 6) for v in values]

        stiffness = {1: [100.0], 3: [100.0, 100.0, 10.0], 6: [500.0] * 3 + [50.0] * 3}[m]
        damping = {1: [31.3], 3: [31.3, 31.3, 9.9], 6: [200.0] * 3 + [14.142] * 3}[m]
        if m == 1:
            stiffness, damping = stiffness[0], damping[0]
        over = [f"impedance.stiffness={scaled([stiffness])[0] if m == 1 else scaled(stiffness)}",
                f"impedance.damping={scaled([damping])[0] if m == 1 else scaled(damping)}",
                f"implementation.sample_time={np.exp(rng.uniform(np.log(3e-4), np.log(2e-3))):.6g}"]
        if m == 3:
            over.append(f"position_controller.p={scaled([5000.0, 5000.0, 1000.0])}")
            if rng.random() < 0.5:
                over += [f"load.contact_link={int(rng.integers(1, 3))}",
                         f"load.contact_distance={rng.uniform(0.1, 0.5):.4g}"]
        if m == 6 and rng.random() < 0.5:
            over.append("load.contact_frame=forearm_link")
        if rng.random() < 0.3:
            over.append(f"implementation.delay={int(rng.integers(0, 4))}")
        if rng.random() < 0.2:
            over += [f"implementation.filter_cutoff={np.exp(rng.uniform(3, 6)):.5g}",
                     "implementation.filter_order=1"]
        out.append((preset, over))
    return out


def dump(path: str, count: int) -> None:
    from internals import analyze, load_case

    with open(path, "w") as handle:
        for preset, over in VARIANTS + random_variants(count):
            start = time.process_time()
            try:
                result = analyze(load_case(preset, over)).to_json_dict()
            except Exception as error:  # the error is a result too
                result = {"error": f"{type(error).__name__}: {error}"}
            row = {"case": preset, "set": over, "result": result,
                   "cpu": time.process_time() - start}
            handle.write(json.dumps(row, sort_keys=True, default=str) + "\n")


def compare(first: str, second: str) -> int:
    rows = [[json.loads(line) for line in open(p)] for p in (first, second)]
    bad = 0
    for a, b in zip(*rows):
        if a["result"] != b["result"]:
            bad += 1
            keys = [k for k in a["result"] if a["result"].get(k) != b["result"].get(k)]
            print("DIFFERENT", a["case"], a["set"], keys)
    cpu = [sum(r["cpu"] for r in rs) for rs in rows]
    print(f"{len(rows[0])} designs, {bad} different; CPU {cpu[0]:.2f} s -> {cpu[1]:.2f} s")
    return 1 if bad or len(rows[0]) != len(rows[1]) else 0


if __name__ == "__main__":
    if sys.argv[1] == "--compare":
        sys.exit(compare(sys.argv[2], sys.argv[3]))
    dump(sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 40)
