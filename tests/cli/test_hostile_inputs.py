"""Hostile input and failing disks: no traceback, no hang, no runaway memory, no clobbered file.

Every case runs the command line in a subprocess under a time and an address-space limit
(tests/hostile.py) and asserts its exit code, exactly one ``error:`` line (none on success),
no traceback, and no temporary file left behind. The runs go through a pool of parallel
subprocesses once per session; each case is then its own test.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import stat
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from tests.hostile import ARM6, Hostile, Run, leftover_temporary_files


def _write(name: str, text: str):
    def prepare(tmp: Path) -> None:
        (tmp / name).write_text(text)
    return prepare


def _arm6(edit) -> str:
    return edit(ARM6.read_text())


def _urdf_case(name: str, text: str, command: str = "check") -> Hostile:
    return Hostile(f"urdf-{name}", [command, "arm6", "--set", "robot.urdf={tmp}/robot.urdf"],
                   says=("robot.urdf",), prepare=_write("robot.urdf", text))


NO_INERTIALS = _arm6(lambda t: re.sub(r"<inertial>.*?</inertial>", "", t, flags=re.S))
NEGATIVE_MASS = _arm6(lambda t: t.replace('mass value="3.7"', 'mass value="-3.7"'))
NAN_MASS = _arm6(lambda t: t.replace('mass value="3.7"', 'mass value="nan"'))
TRIANGLE = _arm6(lambda t: t.replace('izz="0.00666"', 'izz="0.5"'))
LOOP = _arm6(lambda t: t.replace("</robot>", '<joint name="closing" type="revolute">'
                                 '<parent link="tool0"/><child link="ft_sensor"/>'
                                 '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" '
                                 'velocity="1"/></joint></robot>'))
TWO_PARENTS = _arm6(lambda t: t.replace("</robot>", '<joint name="second" type="fixed">'
                                        '<parent link="tool0"/><child link="forearm_link"/>'
                                        '</joint></robot>'))
TWO_JOINTS = """<robot name="two"><link name="base_link"><inertial><mass value="1"/>
<inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
<link name="a"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0"
iyz="0"/></inertial></link><link name="tool0"><inertial><mass value="1"/><inertia ixx="0.1"
iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
<joint name="j1" type="revolute"><parent link="base_link"/><child link="a"/><axis xyz="0 0 1"/>
<limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
<joint name="j2" type="revolute"><parent link="a"/><child link="tool0"/><origin xyz="0.5 0 0"/>
<axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint></robot>"""


def _nested(depth: int) -> str:
    return "[" * depth + "1" + "]" * depth


def _unchanged(name: str, text: str):
    """A check: the file ``name`` still holds ``text``."""
    def check(tmp: Path, run: Run) -> None:
        assert (tmp / name).read_text() == text
    return check


def _is_char_device(path: str):
    def check(tmp: Path, run: Run) -> None:
        assert stat.S_ISCHR(os.stat(path).st_mode), f"{path} was replaced"
    return check


def _readonly_file(tmp: Path) -> None:
    (tmp / "old.html").write_text("old report")
    (tmp / "old.html").chmod(0o444)


def _readonly_folder(tmp: Path) -> None:
    (tmp / "locked").mkdir()
    (tmp / "locked").chmod(0o555)


def _symlinks(tmp: Path) -> None:
    (tmp / "null-link.csv").symlink_to("/dev/null")
    (tmp / "real.csv").write_text("old")
    (tmp / "file-link.csv").symlink_to(tmp / "real.csv")


def _links_kept(tmp: Path, run: Run) -> None:
    assert (tmp / "null-link.csv").is_symlink() and (tmp / "file-link.csv").is_symlink()
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)
    assert (tmp / "real.csv").read_text().startswith("t,x,x_d,fb")


def _unreadable(tmp: Path) -> None:
    (tmp / "secret.toml").write_text('kind = "one-dof"\n')
    (tmp / "secret.toml").chmod(0o000)


def _old_csv(tmp: Path) -> None:
    (tmp / "big.csv").write_text("old table")


def _rows(path: Path, separator: bytes) -> int:
    """How often ``separator`` occurs in a large output file (rows without parsing it)."""
    return path.read_bytes().count(separator)


SHORT = ["--set", "load.duration=0.3"]  # 300 samples: a simulation that writes quickly
GRID_1M = ["--grid", "impedance.inertia=0.2:5:1000", "--grid", "impedance.stiffness=10:1e4:1000"]
STREAMED_MEMORY = 400 * 1024**2  # [bytes] of address space
CORPUS = [
    # -- numbers the loop cannot compute with ---------------------------------------------------
    Hostile("tiny-mass", ["analyze", "one-dof", "--set", "robot.mass=1e-308"],
            says=("robot.mass", "1e-12")),
    Hostile("huge-gravity", ["analyze", "paper-L", "--set", "robot.gravity=1e308"],
            says=("robot.gravity", "1e+12")),
    Hostile("tiny-link", ["check", "paper-L", "--set", "robot.link_lengths=[1e-300, 0.5, 0.5]"],
            says=("robot.link_lengths",)),
    Hostile("huge-angles", ["analyze", "paper-L", "--set", "robot.q0=[1e10, -1e10, 1e10]"],
            says=("robot.q0",)),
    Hostile("singular-in-range", ["analyze", "one-dof", "--set", "impedance.inertia=1e12", "--set",
                                  "impedance.stiffness=1e-12"], says=("cannot be computed",)),
    Hostile("force-1e11-diverges", ["simulate", "paper-L", "--set", "load.force=[1e11, 0, 0]"],
            code=1, says=("diverged at t = ",)),
    Hostile("huge-int", ["analyze", "one-dof", "--set", "robot.mass=" + "9" * 100_000],
            says=("robot.mass",)),
    Hostile("huge-int-4000", ["analyze", "one-dof", "--set", "robot.mass=" + "9" * 4000],
            says=("robot.mass",)),
    Hostile("nested-set", ["analyze", "one-dof", "--set", "robot.mass=" + _nested(50_000)],
            says=("nested",)),
    Hostile("nested-file", ["analyze", "{tmp}/deep.toml"], says=("nested",),
            prepare=_write("deep.toml", 'kind = "one-dof"\nx = ' + _nested(30_000) + "\n")),
    Hostile("force-out-of-workspace", ["analyze", "paper-L", "--set", "load.force=[1e6, 0, 0]"],
            says=("load.force",)),
    Hostile("force-out-of-workspace-urdf",
            ["analyze", "arm6", "--set", "load.force=[1e6, 0, 0, 0, 0, 0]"], says=("load.force",)),
    Hostile("mathtext-name", ["bode", "one-dof", "--set", r"name=$\foo$ \bar", "-o",
                              "{tmp}/bode.svg"], code=0,
            check=lambda tmp, run: (tmp / "bode.svg").stat().st_size > 0),
    Hostile("unreadable-case", ["analyze", "{tmp}/secret.toml"], says=("cannot be read",),
            prepare=_unreadable, unprivileged=True),
    Hostile("case-is-directory", ["analyze", "{tmp}"], says=("directory",)),
    Hostile("case-not-utf8", ["analyze", "{tmp}/bin.toml"], says=("UTF-8",),
            prepare=lambda tmp: (tmp / "bin.toml").write_bytes(b"\xff\xfe\x00kind")),
    # -- output paths ---------------------------------------------------------------------------
    Hostile("output-directory", ["report", "one-dof", "-o", "{tmp}/dir.html"],
            says=("directory",), prepare=lambda tmp: (tmp / "dir.html").mkdir()),
    Hostile("output-readonly-folder", ["bode", "one-dof", "-o", "{tmp}/locked/b.svg"],
            says=("read-only",), prepare=_readonly_folder),
    Hostile("output-readonly-mount", ["simulate", "one-dof", "--csv", "/sys/fts-out.csv"],
            says=("/sys",)),
    Hostile("contacts-csv-directory", ["contacts", "paper-L", "--csv", "{tmp}"],
            says=("--csv", "directory")),
    Hostile("output-proc", ["report", "one-dof", "-o", "/proc/fts-report.html"],
            says=("/proc",)),
    Hostile("output-readonly-file", ["report", "one-dof", "-o", "{tmp}/old.html"],
            says=("read-only",), prepare=_readonly_file,
            check=_unchanged("old.html", "old report")),
    Hostile("output-readonly-file-unprivileged", ["report", "one-dof", "-o", "{tmp}/old.html"],
            says=("read-only",), prepare=_readonly_file, unprivileged=True,
            check=_unchanged("old.html", "old report")),
    Hostile("output-file-size-limit", ["simulate", "one-dof", *SHORT, "--csv", "{tmp}/big.csv"],
            says=("File too large",), prepare=_old_csv, file_size=4_000,
            check=_unchanged("big.csv", "old table")),
    Hostile("csv-dev-null", ["simulate", "one-dof", *SHORT, "--csv", "/dev/null"], code=0,
            check=_is_char_device("/dev/null")),
    Hostile("csv-dev-full", ["simulate", "one-dof", *SHORT, "--csv", "/dev/full"],
            says=("/dev/full", "No space left"), check=_is_char_device("/dev/full")),
    Hostile("csv-dev-stdout", ["simulate", "one-dof", *SHORT, "--csv", "/dev/stdout"], code=0,
            check=lambda tmp, run: run.stdout.startswith("t,x,x_d,fb\n0,0,0,0\n")),
    Hostile("csv-symlinks", ["simulate", "one-dof", *SHORT, "--csv", "{tmp}/null-link.csv",
                             "--plot", "{tmp}/plot.svg"], code=0, prepare=_symlinks),
    Hostile("csv-symlink-to-file", ["simulate", "one-dof", *SHORT, "--csv", "{tmp}/file-link.csv"],
            code=0, prepare=_symlinks, check=_links_kept),
    # -- memory and time ------------------------------------------------------------------------
    Hostile("duration-1e9", ["simulate", "one-dof", "--set", "load.duration=1e9"],
            says=("load.duration", "TB", "1e6 samples")),
    Hostile("duration-1e9-report", ["report", "paper-L", "--set", "load.duration=1e9", "-o",
                                    "{tmp}/r.html"], says=("load.duration",)),
    Hostile("duration-1e5", ["simulate", "paper-L", "--set", "load.duration=1e5"],
            says=("load.duration", "GB")),
    Hostile("delay-1e5", ["analyze", "one-dof", "--set", "implementation.sample_time=0.001",
                          "--set", "implementation.delay=100000"],
            says=("implementation.delay", "200")),
    Hostile("grid-1e12", ["sweep", "one-dof", "--grid", "impedance.inertia=2:5:1000000000000"],
            says=("--grid", "TB", "5e7")),
    Hostile("grid-1e9", ["sweep", "one-dof", "--grid", "impedance.inertia=2:5:40000", "--grid",
                         "impedance.stiffness=10:100:25000"], says=("1e9 points", "5e7")),
    # a 4.9e7-point sweep to CSV or JSON now runs (rows streamed; measured by hand: see
    # README, "Limits"); here 1e6 points to both under a 400 MB address space, which a held
    # table exceeds (before streaming: 444 MB to CSV, 435 MB with --json; streamed: 240 MB)
    Hostile("grid-1M-csv-json-bounded", ["sweep", "one-dof", "--quiet", "--csv",
                                         "{tmp}/map.csv", "--json", *GRID_1M], code=0,
            memory=STREAMED_MEMORY, stdout_file="map.json", check=lambda tmp, run: (
                _rows(tmp / "map.csv", b"\n"), _rows(tmp / "map.json", b"], [")) == (
                1_000_001, 999_999)),
    Hostile("grid-49M-plot", ["sweep", "one-dof", "--plot", "{tmp}/map.png", "--grid",
                              "impedance.inertia=2:5:7000", "--grid",
                              "impedance.stiffness=10:100:7000"],
            says=("4.9e7 points", "GB", "--plot .png")),
    Hostile("sweep-csv-file-size-limit", ["sweep", "one-dof", "--quiet", "--csv",
                                          "{tmp}/big.csv", "--grid",
                                          "impedance.inertia=2:5:10000"],
            says=("--csv", "File too large"), prepare=_old_csv, file_size=100_000,
            check=_unchanged("big.csv", "old table")),
    Hostile("sweep-csv-dev-full", ["sweep", "one-dof", "--quiet", "--csv", "/dev/full", "--grid",
                                   "impedance.inertia=2:5:10000"],
            says=("/dev/full", "No space left"), check=_is_char_device("/dev/full")),
    Hostile("force-1e308", ["simulate", "paper-L", "--set", "load.force=[1e308, 0, 0]"],
            says=("load.force[0]",)),
    Hostile("pd-steps-1e9", ["analyze", "paper-L", "--set", "implementation.sample_time=0.001",
                             "--set", "implementation.pd_sample_time=1e-12"],
            says=("implementation.pd_sample_time", "1000")),
    Hostile("sample-time-1e6", ["simulate", "paper-L", "--set", "implementation.sample_time=1e6"],
            says=("implementation.sample_time",)),
    Hostile("sample-time-1e-12", ["simulate", "one-dof", "--set",
                                  "implementation.sample_time=1e-12"], says=("load.duration",)),
    # -- wrong codes and messages ---------------------------------------------------------------
    Hostile("step-after-duration", ["simulate", "one-dof", "--set", "load.step_time=5"],
            says=("load.step_time", "load.duration")),
    _urdf_case("no-inertials", NO_INERTIALS),
    _urdf_case("negative-mass", NEGATIVE_MASS),
    _urdf_case("nan-mass", NAN_MASS),
    _urdf_case("triangle-inequality", TRIANGLE),
    _urdf_case("kinematic-loop", LOOP),
    _urdf_case("two-parents", TWO_PARENTS),
    _urdf_case("malformed-xml", ARM6.read_text()[:2000]),
    _urdf_case("empty", ""),
    _urdf_case("plain-text", "this is not a robot\n"),
    Hostile("urdf-etc-passwd", ["check", "arm6", "--set", "robot.urdf=/etc/passwd"],
            says=("robot.urdf",)),
    Hostile("urdf-two-joints", ["check", "arm6", "--set", "robot.urdf={tmp}/robot.urdf",
                                "--set", "robot.sensor_frame=base_link"],
            says=("robot.", "2 joints"), prepare=_write("robot.urdf", TWO_JOINTS)),
    Hostile("unknown-command", ["frobnicate"], says=("frobnicate", "analyze")),
    Hostile("unknown-option", ["analyze", "one-dof", "--frobnicate"],
            says=("--frobnicate", "--set")),
    Hostile("sweep-without-grid", ["sweep", "one-dof"], says=("--grid",)),
    Hostile("bad-option-value", ["sweep", "one-dof", "--grid", "impedance.inertia=2:5:3",
                                 "--jobs", "many"], says=("--jobs",)),
    Hostile("missing-case", ["analyze"], says=("case",)),
    Hostile("json-error", ["analyze", "one-dof", "--json", "--set", "robot.mass=-1"],
            says=("robot.mass",),
            check=lambda tmp, run: json.loads(run.stdout) == {
                "error": "case key 'robot.mass' = -1: must be > 0", "key": "robot.mass"}),
    Hostile("json-usage-error", ["check", "one-dof", "--json", "--bogus"], says=("--bogus",),
            check=lambda tmp, run: json.loads(run.stdout)["key"] == "--bogus"),
]


def _check_json(name: str, **expected):
    """A check: the JSON on stdout has the check ``name`` with these fields (or values)."""
    def check(tmp: Path, run: Run) -> None:
        checks = {c["name"]: c for c in json.loads(run.stdout)["checks"]}
        for field, value in expected.items():
            got = checks[name].get(field, checks[name]["values"].get(field))
            assert got == value, (name, field, got)
    return check


def _no_sentinel(tmp: Path, run: Run) -> None:
    """No check passes on the -1 of an answer nobody computed."""
    for check in json.loads(run.stdout)["checks"]:
        assert not (check["passed"] and check["values"].get("error") == -1.0), check


MIMIC_ABC = _arm6(lambda t: t.replace('<joint name="wrist_3_joint" type="revolute">',
                                      '<joint name="wrist_3_joint" type="revolute"><mimic '
                                      'joint="wrist_2_joint" multiplier="abc"/>'))
MIMIC_INF = _arm6(lambda t: t.replace('<joint name="wrist_3_joint" type="revolute">',
                                      '<joint name="wrist_3_joint" type="revolute"><mimic '
                                      'joint="wrist_2_joint" offset="inf"/>'))
LONG_NAME = "b" * 251 + ".svg"  # 255 bytes, the longest file name Linux allows
RANK_ONE = "environment.stiffness=[[179.9, 60.18, 0.0], [60.18, 20.13, 0.0], [0.0, 0.0, 0.0]]"
CONTROL_NAME = r'name="evil\u0000name\u001b[31m"'  # TOML escapes: NUL and ESC
SAMPLED_1MS = ["--set", "implementation.sample_time=0.001"]


def _report_escaped(tmp: Path, run: Run) -> None:
    html = (tmp / "r.html").read_bytes()
    assert b"\x00" not in html and b"\x1b" not in html
    assert b"evil\\x00name\\x1b[31m" in html


# the second corpus (issue 28): the new surface -- loaded points, capped margins, long runs
SECOND_CORPUS = [
    # -- a load on a frame that cannot move ---------------------------------------------------
    Hostile("contact-frame-universe", ["check", "arm6", "--set", "load.contact_frame=universe"],
            says=("load.contact_frame", "'universe'", "tool0")),
    Hostile("contact-frame-root-joint", ["check", "arm6", "--json", "--set",
                                         "load.contact_frame=root_joint"],
            says=("load.contact_frame", "'root_joint'"),
            check=lambda tmp, run: json.loads(run.stdout)["key"] == "load.contact_frame"),
    Hostile("contact-frame-base-link-analyze", ["analyze", "arm6", "--json", "--set",
                                                "load.contact_frame=base_link"], code=0,
            check=_check_json("response_fidelity", passed=False,
                              not_applicable=(
                                  "the loaded point does not move under the case's load (a "
                                  "point fixed to the base above the sensor: the sensor feels "
                                  "the load, but the desired impedance (19) gives the point no "
                                  "motion to compare)"))),
    Hostile("contact-frame-base-link-check", ["check", "arm6", "--set",
                                              "load.contact_frame=base_link"], code=1, errors=0,
            check=lambda tmp, run: "[FAIL] response_fidelity: not applicable: the loaded "
            "point does not move" in run.stdout),
    Hostile("contact-frame-ft-sensor", ["check", "arm6", "--json", "--set",
                                        "load.contact_frame=ft_sensor"], code=1, errors=0,
            check=_check_json("response_fidelity", passed=False, error=None)),
    Hostile("contact-frame-bode", ["bode", "arm6", "--set", "load.contact_frame=ft_sensor",
                                   "-o", "{tmp}/b.svg"], code=0),
    Hostile("contact-distance-0-link-1", ["check", "paper-L", "--json", "--set",
                                          "load.contact_link=1", "--set",
                                          "load.contact_distance=0"], code=1, errors=0,
            check=_check_json("response_fidelity", passed=False, error=None)),
    Hostile("contact-distance-0-link-1-bode", ["bode", "paper-L", "--set", "load.contact_link=1",
                                               "--set", "load.contact_distance=0", "-o",
                                               "{tmp}/b.svg"], code=0),
    Hostile("contact-distance-0-link-1-sweep", ["sweep", "paper-L", "--quiet", "--set",
                                                "load.contact_link=1", "--set",
                                                "load.contact_distance=0", "--grid",
                                                "impedance.stiffness[0]=50:100:2"], code=0),
    # -- requirements beyond what the search can see ------------------------------------------
    Hostile("min-delay-margin-1e6", ["check", "paper-L", "--json", *SAMPLED_1MS, "--set",
                                     "requirements.min_delay_margin=1000000"], code=1, errors=0,
            check=_check_json("delay_margin_requirement", passed=False)),
    Hostile("min-delay-margin-1000-at-50us", ["check", "paper-L", "--json", "--set",
                                              "implementation.sample_time=0.00005", "--set",
                                              "requirements.min_delay_margin=1000"], code=1,
            errors=0, check=_check_json("delay_margin_requirement", passed=False,
                                        at_least=True, cap=200)),
    Hostile("min-environment-stiffness-1e10", ["check", "paper-L", "--set",
                                               "requirements.min_environment_stiffness=1e10"],
            code=1, errors=0, check=lambda tmp, run: "[FAIL] environment_stiffness_margin"
            in run.stdout and "beyond the scan's cap 1e+08 N/m" in run.stdout),
    Hostile("min-environment-stiffness-1e12-json", ["check", "one-dof", "--json", "--set",
                                                    "requirements.min_environment_stiffness="
                                                    "1e12"], code=1, errors=0,
            check=_check_json("environment_stiffness_margin", passed=False, at_least=True,
                              cap=1e8)),
    Hostile("min-environment-stiffness-sweep", ["sweep", "paper-L", "--quiet", "--grid",
                                                "requirements.min_environment_stiffness="
                                                "1e6:1e10:3", "--log",
                                                "requirements.min_environment_stiffness"],
            code=0),
    Hostile("min-sample-time-margin-1e6", ["check", "paper-L", "--json", *SAMPLED_1MS,
                                           "--set", "requirements.min_sample_time_margin=1e6"],
            code=1, errors=0, check=_check_json("sample_time_margin_requirement",
                                                passed=False)),
    Hostile("min-environment-stiffness-report", ["report", "one-dof", "-o", "{tmp}/r.html",
                                                 "--set", "requirements.min_environment_"
                                                 "stiffness=1e10"], code=1, errors=0,
            check=lambda tmp, run: (tmp / "r.html").stat().st_size > 0),
    # -- hangs and runaway runs (the real ones are measured by hand: docs/guide) -----------------
    Hostile("wall-1e12-bounded", ["simulate", "one-dof", "--max-seconds", "2", "--set",
                                  "environment.kind=wall", "--set", "environment.stiffness=1e12"],
            code=1, says=("stopped at t = ", "2 s of wall clock", "--max-seconds")),
    Hostile("max-seconds-zero", ["simulate", "one-dof", "--max-seconds", "0"],
            says=("--max-seconds", "= 0")),
    Hostile("arm6-delay-100", ["check", "arm6", *SAMPLED_1MS, "--set",
                               "implementation.delay=100"], code=1, errors=0),
    Hostile("planar-sweep-time-limit", ["sweep", "paper-L", "--grid",
                                        "impedance.stiffness[0]=50:100:2000", "--grid",
                                        "impedance.stiffness[1]=50:100:2000"],
            says=("--grid", "4e6 points", "h of one core", "4 h")),
    # -- crashes that were "error: unexpected ..." ----------------------------------------------
    Hostile("urdf-mimic-multiplier-abc", ["check", "arm6", "--set",
                                          "robot.urdf={tmp}/robot.urdf"],
            says=("robot.urdf", "robot.urdf", "wrist_3_joint", "<mimic multiplier='abc'>"),
            prepare=_write("robot.urdf", MIMIC_ABC)),
    Hostile("urdf-mimic-offset-inf", ["check", "arm6", "--set", "robot.urdf={tmp}/robot.urdf"],
            says=("robot.urdf", "wrist_3_joint", "<mimic offset='inf'>"),
            prepare=_write("robot.urdf", MIMIC_INF)),
    Hostile("dask-bad-address", ["sweep", "paper-L", "--executor", "dask", "--scheduler",
                                 "not an address", "--grid", "impedance.stiffness[0]=50:100:2"],
            says=("--scheduler", "'not an address'", "tcp://")),
    Hostile("dask-bad-address-json", ["sweep", "paper-L", "--json", "--executor", "dask",
                                      "--scheduler", "not an address", "--grid",
                                      "impedance.stiffness[0]=50:100:2"],
            says=("--scheduler",),
            check=lambda tmp, run: json.loads(run.stdout)["key"] == "--scheduler"),
    # -- wrong answers to valid input ---------------------------------------------------------
    Hostile("wall-normal-tiny", ["check", "paper-L", "--set", "environment.kind=wall", "--set",
                                 "environment.stiffness=1e5", "--set",
                                 "environment.normal=[-1e-200, 0.0]"], code=0),
    Hostile("wall-normal-zero", ["check", "paper-L", "--set", "environment.kind=wall", "--set",
                                 "environment.stiffness=1e5", "--set",
                                 "environment.normal=[0.0, 0.0]"],
            says=("environment.normal", "[0.0, 0.0]", "nonzero")),
    Hostile("sweep-contact-distance-alone", ["sweep", "paper-L", "--quiet", "--set",
                                             "load.contact_link=2", "--grid",
                                             "load.contact_distance=0.1:0.4:3"], code=0),
    Hostile("contact-distance-without-link", ["check", "paper-L", "--set",
                                              "load.contact_distance=0.2"],
            says=("load.contact_distance", "0.2", "load.contact_link")),
    Hostile("report-control-characters", ["report", "one-dof", "-o", "{tmp}/r.html", "--set",
                                          CONTROL_NAME], code=0, check=_report_escaped),
    Hostile("output-name-255-bytes", ["bode", "one-dof", "-o", "{tmp}/" + LONG_NAME], code=0,
            check=lambda tmp, run: (tmp / LONG_NAME).stat().st_size > 0),
    Hostile("rank-one-spring-rounded", ["check", "paper-L", "--set", RANK_ONE], code=0),
    Hostile("spring-not-psd", ["check", "paper-L", "--set",
                               "environment.stiffness=[[1, 2, 0], [2, 1, 0], [0, 0, 1]]"],
            says=("environment.stiffness", "positive semidefinite: smallest eigenvalue -1")),
    # -- messages that name the value the user gave -------------------------------------------
    Hostile("contacts-points-1e9", ["contacts", "paper-L", "--points", "1e9"],
            says=("--points", "'1e9'")),
    Hostile("contacts-points-many", ["contacts", "paper-L", "--points", "many"],
            says=("--points", "'many'")),
    Hostile("sweep-jobs-two", ["sweep", "paper-L", "--grid", "impedance.stiffness[0]=50:100:2",
                               "--jobs", "two"], says=("--jobs", "'two'")),
    Hostile("sample-time-1.0000001", ["check", "paper-L", "--set",
                                      "implementation.sample_time=1.0000001"],
            says=("implementation.sample_time", "= 1.0000001 s", "at most 1 s")),
    Hostile("locked-joint-1e12", ["check", "arm6", "--set",
                                  "robot.locked_joints={wrist_3_joint = 1e12}"],
            says=("robot.locked_joints.wrist_3_joint", "1e+12", "100")),
    Hostile("locked-joint-1e11-revolute", ["check", "arm6", "--set",
                                           "robot.locked_joints={wrist_3_joint = 1e11}"],
            says=("robot.locked_joints.wrist_3_joint", "1e+11")),
    Hostile("locked-finger-5m", ["check", "panda", "--set",
                                 "robot.locked_joints={panda_finger_joint1 = 5.0}"],
            says=("robot.locked_joints.panda_finger_joint1", "5.0", "0 to 0.04")),
]
CORPUS += SECOND_CORPUS


@pytest.fixture(scope="module")
def outcomes() -> dict:
    """Every corpus case run once, four at a time; name -> (folder, Run)."""
    root = Path(tempfile.mkdtemp(prefix="fts-hostile-"))

    def one(case: Hostile):
        folder = root / case.name
        folder.mkdir()
        return case.name, (folder, case.run(folder))

    with ThreadPoolExecutor(max_workers=4) as pool:
        yield dict(pool.map(one, CORPUS))
    for folder in root.rglob("*"):
        if folder.is_dir() and not folder.is_symlink():
            folder.chmod(0o755)
    shutil.rmtree(root)


@pytest.mark.parametrize("case", CORPUS, ids=[c.name for c in CORPUS])
def test_hostile_input(case: Hostile, outcomes) -> None:
    folder, run = outcomes[case.name]
    context = f"exit {run.code}\nstdout: {run.stdout[-2000:]}\nstderr: {run.stderr[-2000:]}"
    assert run.code == case.code, context
    assert "Traceback" not in run.stderr, context
    assert len(run.error_lines) == case.error_count, context
    assert "Warning" not in run.stderr, context  # no Python warning reaches stderr
    for text in case.says:
        assert text in run.error_lines[0], context
    assert not leftover_temporary_files(folder, *(p for p in folder.iterdir() if p.is_dir())), \
        context
    if case.check:
        case.check(folder, run)
