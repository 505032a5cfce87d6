"""Whole-process wall time of the CLI commands of the speed targets (issues 15, 16 and 22).

Every command runs as its own process (``python ROOT/cli.py ...``: imports, start-up and the
first call's costs count), so nothing here imports the package and ``run.py --root DIR``
measures another checkout (a git worktree of an older commit) for before/after tables.
Recorded per item and thread setting: wall and CPU seconds (user + system of the process and
its children, less sensitive to the machine's other load than wall time), peak RSS, bytes
written, and for --json commands the run's own fields (``simulate``: ``n_rhs`` and
``compute_seconds``, the integration's wall time; ``sweep``: ``compute_seconds``,
``points_per_second``).

Run: python benchmarks/run.py --benchmark commands [--only NAME ...] [--root DIR]
(or python benchmarks/bench_commands.py [run.py's options]).
"""

from __future__ import annotations

import sys


def grid(inertia: str, stiffness: str) -> list[str]:
    return ["--grid", f"impedance.inertia{inertia}", "--grid", f"impedance.stiffness{stiffness}"]


ONE_DOF_1E6 = grid("=0.2:5:1000", "=10:1e4:1000")
ONE_DOF_4E6 = grid("=0.2:5:2000", "=10:1e4:2000")
ONE_DOF_QUICK = grid("=0.2:5:100", "=10:1e4:100")
PLANAR_1000 = grid("[0]=0.5:10:40", "[0]=10:1000:25")
PLANAR_QUICK = grid("[0]=0.5:10:4", "[0]=10:1000:5")
SAMPLED = ["--set", "implementation.sample_time=0.001"]
SAMPLED_GRID = ["--grid", "implementation.sample_time=0.0005:0.0015:11"]
COMPLIANT_SENSOR = ["--set", "sensor.stiffness=[1e7, 1e7, 1e7]", "--set",
                    "sensor.damping=[100, 100, 1]", "--set", "sensor.base_mass=0.5", "--set",
                    "sensor.base_inertia=0.01"]
ROBUST_3 = ["--set", "uncertainty.mass_scale=0.05", "--set", "uncertainty.payload=0.5",
            "--set", "uncertainty.sensor_gain=0.01", "--set", "requirements.max_drift=0.05"]
SIMULATE_FIELDS = ("n_rhs", "compute_seconds")
SWEEP_FIELDS = ("points", "compute_seconds", "points_per_second")

# name: (arguments, quick arguments or None (the same), JSON fields, exit codes, target)
COMMANDS = {
    "analyze one-dof": (["analyze", "one-dof"], None, (), (0,), "start-up: about a second"),
    "analyze paper-L": (["analyze", "paper-L"], None, (), (0,), "issue 22: unchanged or better"),
    "analyze paper-L --json": (["analyze", "paper-L", "--json"], None, (), (0,),
                               "the JSON output of the same"),
    "check paper-L": (["check", "paper-L"], None, (), (0,), "start-up"),
    "check arm6": (["check", "arm6"], None, (), (0,),
                   "about 0.8 s (environment margin, requirements)"),
    "check paper-L robust 3 parameters --json": (
        ["check", "paper-L", "--json", *ROBUST_3], None, (), (0, 1),
        "issue 25: <= 5 s wall on 2 cores (8 vertices, the nominal, 2 local searches)"),
    "simulate one-dof": (["simulate", "one-dof", "--json"], None, SIMULATE_FIELDS, (0,),
                         "post-processing"),
    "simulate paper-L": (["simulate", "paper-L", "--json"], None, SIMULATE_FIELDS, (0,),
                         "integration (compute_seconds) <= 20 ms; issue 22: unchanged or better"),
    "simulate arm6": (["simulate", "arm6", "--json"], None, SIMULATE_FIELDS, (0,),
                      "integration (compute_seconds) <= 60 ms"),
    "simulate paper-L sampled --json": (
        ["simulate", "paper-L", "--json", *SAMPLED], None, SIMULATE_FIELDS, (0, 1),
        "issue 23: integration (compute_seconds) <= 0.3 s"),
    "simulate paper-L compliant sampled --json": (
        ["simulate", "paper-L", "--json", *COMPLIANT_SENSOR, *SAMPLED], None, SIMULATE_FIELDS,
        (0, 1), "issue 23: <= 3 s wall, the whole command"),
    "simulate panda --json": (["simulate", "panda", "--json"], None, SIMULATE_FIELDS, (0, 1),
                              "issue 23: compute_seconds / n_rhs <= 50 us, <= 5x the floor"),
    "simulate panda sampled 0.46 ms --json": (
        ["simulate", "panda", "--json", "--set", "implementation.sample_time=0.00046"], None,
        SIMULATE_FIELDS, (0, 1), "issue 23: <= 3 s wall, the whole command"),
    "analyze paper-L sampled": (["analyze", "paper-L", *SAMPLED], None, (), (0,),
                                "<= 0.1 s per design"),
    "analyze paper-L sampled --json": (["analyze", "paper-L", "--json", *SAMPLED], None, (), (0,),
                                       "<= 0.1 s per design (JSON output)"),
    "sweep one-dof 1e6 --json": (
        ["sweep", "one-dof", "--quiet", "--json", *ONE_DOF_1E6],
        ["sweep", "one-dof", "--quiet", "--json", *ONE_DOF_QUICK], SWEEP_FIELDS, (0,),
        "the 1-DOF sweep: >= 1e6 rows/s, memory < 2x output; issue 22: unchanged or better"),
    "sweep one-dof 1e6 --csv": (
        ["sweep", "one-dof", "--quiet", "--csv", "{tmp}/sweep.csv", *ONE_DOF_1E6],
        ["sweep", "one-dof", "--quiet", "--csv", "{tmp}/sweep.csv", *ONE_DOF_QUICK], (), (0,),
        ">= 1e6 rows/s, memory < 2x output"),
    "sweep one-dof 1 pt --json": (
        ["sweep", "one-dof", "--quiet", "--json", "--grid", "impedance.inertia=0.2:5:1",
         "--grid", "impedance.stiffness=10:1e4:1"], None, SWEEP_FIELDS, (0,),
        "the sweep's start-up (rows/s: wall - this)"),
    "sweep one-dof 4e6 --json": (
        ["sweep", "one-dof", "--quiet", "--json", *ONE_DOF_4E6],
        ["sweep", "one-dof", "--quiet", "--json", *ONE_DOF_QUICK], SWEEP_FIELDS, (0,),
        ">= 1e6 rows/s, start-up amortized"),
    "sweep one-dof 4e6 --csv": (
        ["sweep", "one-dof", "--quiet", "--csv", "{tmp}/sweep.csv", *ONE_DOF_4E6],
        ["sweep", "one-dof", "--quiet", "--csv", "{tmp}/sweep.csv", *ONE_DOF_QUICK], (), (0,),
        ">= 1e6 rows/s, start-up amortized"),
    "sweep paper-L 1000 pts --json": (
        ["sweep", "paper-L", "--quiet", "--json", *PLANAR_1000],
        ["sweep", "paper-L", "--quiet", "--json", *PLANAR_QUICK], SWEEP_FIELDS, (0,),
        "the planar sweep, every check per point, every core; issue 22: unchanged or better"),
    "sweep paper-L 1000 pts --json --jobs 1": (
        ["sweep", "paper-L", "--quiet", "--json", "--jobs", "1", *PLANAR_1000],
        ["sweep", "paper-L", "--quiet", "--json", "--jobs", "1", *PLANAR_QUICK], SWEEP_FIELDS,
        (0,), "the planar sweep in one process"),
    "sweep paper-L sampled 44 pts": (
        ["sweep", "paper-L", "--quiet", *SAMPLED_GRID, "--grid", "implementation.delay=0:60:4"],
        None, (), (0,), ">= 20 points/s on 2 cores"),
    "sweep paper-L sampled 176 pts": (
        ["sweep", "paper-L", "--quiet", *SAMPLED_GRID, "--grid", "implementation.delay=0:60:16"],
        ["sweep", "paper-L", "--quiet", *SAMPLED_GRID, "--grid", "implementation.delay=0:60:4"],
        (), (0,), ">= 20 points/s on 2 cores"),
    "report paper": (["report", "paper", "-o", "{tmp}/paper.html"], None, (), (0,),
                     "<= 5 s (issue 16)"),
    "report arm6": (["report", "arm6", "-o", "{tmp}/arm6.html"], None, (), (0,),
                    "a URDF case's report"),
}
ITEMS = {name: spec[4] for name, spec in COMMANDS.items()}


def run(rec) -> None:
    for name, (arguments, quick, fields, codes, _) in COMMANDS.items():
        if rec.quick and quick is not None:
            arguments = quick
        rec.cli(name, arguments, repeat=3, json_fields=fields, exit_codes=codes,
                quick_form=rec.quick and quick is not None)


if __name__ == "__main__":
    import run as runner

    sys.exit(runner.main(["--benchmark", "commands", *sys.argv[1:]]))
