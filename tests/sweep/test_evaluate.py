"""Sweeps against the paper's closed-form boundaries, the point-by-point analysis and each other."""

import json

import numpy as np
import pytest
from fts_analyze.cli import app
from typer.testing import CliRunner

from fts_analysis.analysis.one_dof import analyze_one_dof
from fts_analysis.case.document import build_case, load_case, read_document
from fts_analysis.case.schema import validate_document
from fts_analysis.numerics.quartic import rightmost_root, routh_hurwitz
from fts_analysis.sweep.evaluate import parse_grids, run_sweep

runner = CliRunner()


def sweep_of(preset, grids, logs=(), overrides=()):
    doc = load_case(preset, list(overrides)).document
    return doc, run_sweep(doc, parse_grids(grids, doc, logs))


def test_basic_map_is_unstable_exactly_where_target_inertia_is_at_most_the_mass():
    # M = 1 kg in the one-dof preset; the grid puts points on both sides and on M_d = M itself
    doc, result = sweep_of("one-dof", ["impedance.inertia=0.25:3:12",
                                       "impedance.stiffness=1:5e4:25"], ["impedance.stiffness"])
    m_d = result.column("impedance.inertia")
    mass = doc["robot"]["mass"]
    assert (m_d == mass).any()
    np.testing.assert_array_equal(result.column("stable") > 0, m_d > mass)
    np.testing.assert_array_equal(result.column("passive") > 0, m_d > mass)
    stable_margin = result.column("max_real_eig")[m_d > mass]
    assert (stable_margin < 0).all()
    assert (result.column("max_real_eig")[m_d < mass] > 0).all()


def test_compensated_map_fails_exactly_where_target_stiffness_reaches_p():
    # P = 5000 N/m in the one-dof preset; (18) needs K_d < P
    doc, result = sweep_of("one-dof", ["impedance.stiffness=200:10000:50",
                                       "impedance.inertia=2:8:4"],
                           overrides=["admittance.variant=compensated"])
    k_d = result.column("impedance.stiffness")
    p = doc["position_controller"]["p"]
    assert (k_d == p).any()
    np.testing.assert_array_equal(result.column("stable") > 0, k_d < p)
    np.testing.assert_array_equal(result.column("stiffness_bound") > 0, k_d < p)
    # (18) reaches the desired stiffness where it is defined (closed form of the analysis)
    defined = k_d != p
    np.testing.assert_allclose(result.column("effective_stiffness")[defined], k_d[defined],
                               rtol=1e-10)


@pytest.mark.parametrize("variant", ["basic", "compensated"])
def test_vectorised_verdicts_match_the_point_by_point_analysis(variant):
    """Second route: analyze_one_dof (state space, numerical eigenvalues and passivity test)."""
    rng = np.random.default_rng(7)
    grids = ["impedance.inertia=0.3:6:7", "position_controller.p=20:2000:6"]
    overrides = [f"admittance.variant={variant}", "impedance.stiffness=150",
                 f"impedance.damping={rng.uniform(1, 50):.6g}"]
    doc, result = sweep_of("one-dof", grids, overrides=overrides)
    for row in result.table:
        point = dict(zip(result.columns, row.tolist()))
        case = load_case("one-dof", overrides + [
            f"impedance.inertia={point['impedance.inertia']!r}",
            f"position_controller.p={point['position_controller.p']!r}"])
        analysis = analyze_one_dof(case)
        checks = {c.name: c.passed for c in analysis.checks}
        for name in result.check_names:
            assert bool(point[name]) == checks.get(name, False), name
        if analysis.eigenvalues.size:
            worst = analysis.eigenvalues.real.max()
            assert point["max_real_eig"] == pytest.approx(worst, rel=1e-9, abs=1e-9)
        if analysis.effective_stiffness is not None:  # None: unstable, not meaningful
            assert point["effective_stiffness"] == pytest.approx(
                analysis.effective_stiffness, rel=1e-9)


@pytest.mark.parametrize("grids", [
    ["load.force=-1e12:1e12:3"],
    ["load.duration=1:3:4", "requirements.max_response_error=0.1:0.3:3"],
    ["load.force=-2:2:5", "impedance.inertia=0.2:5:9"],
    ["impedance.inertia=0.2:5:9", "load.step_time=0:1:4"]])
def test_axes_outside_the_verdict_give_every_row_its_point_analysis(grids):
    """A swept key that the linear verdict does not read (load.*, requirements.*) leaves the
    batch verdict of a smaller shape than the grid (this crashed with a broadcast error);
    every row must still be analyze_one_dof's at its point (second route, as above)."""
    doc, result = sweep_of("one-dof", grids)
    assert result.table.shape[0] == np.prod([int(g.rsplit(":", 1)[1]) for g in grids])
    for row in result.table:
        point = dict(zip(result.columns, row.tolist()))
        case = load_case("one-dof", [f"{key}={value!r}" for key, value in point.items()
                                     if key in {a.label for a in result.axes}])
        analysis = analyze_one_dof(case)
        checks = {c.name: c.passed for c in analysis.checks}
        for name in result.check_names:
            assert bool(point[name]) == checks.get(name, False), name
        if analysis.eigenvalues.size:
            assert point["max_real_eig"] == pytest.approx(analysis.eigenvalues.real.max(),
                                                          rel=1e-9, abs=1e-9)


def test_rightmost_root_and_routh_hurwitz_against_companion_eigenvalues():
    rng = np.random.default_rng(11)
    coefficients = 10.0 ** rng.uniform(-3, 6, size=(5, 4000))
    coefficients *= np.where(rng.uniform(size=(5, 4000)) < 0.15, -1.0, 1.0)
    z = rightmost_root(*coefficients)
    for i in range(0, 4000, 7):
        roots = np.roots(coefficients[:, i])
        scale = np.abs(roots).max()
        # certified to 1e-7 of the largest root modulus (rightmost_root's docstring)
        assert abs(z[i].real - roots.real.max()) <= 1e-7 * scale
        assert routh_hurwitz(*coefficients[:, i:i + 1])[0] == (roots.real.max() < 0)


def test_planar_sweep_points_match_analyze():
    doc, result = sweep_of("paper-L", ["impedance.inertia[0]=0.2:4:5"])
    from fts_analysis.api import analyze

    for row in result.table:
        point = dict(zip(result.columns, row.tolist()))
        case = load_case("paper-L", [f"impedance.inertia=[{point['impedance.inertia[0]']!r}, "
                                     "5.0, 5.0]"])
        analysis = analyze(case)
        checks = {c.name: c.passed for c in analysis.checks}
        for name in result.check_names:
            assert bool(point[name]) == checks[name], name
        assert point["max_real_eig"] == pytest.approx(analysis.eigenvalues.real.max(), rel=1e-9)
    # the small-signal stiffness at rest is the series stiffness to O(1/P) (0.07 N/m with L)
    k_x = result.column("effective_stiffness_x")[result.column("stable") > 0]
    np.testing.assert_allclose(k_x, 100.0, atol=0.5)


def test_dask_cluster_gives_the_same_table_as_the_local_run():
    distributed = pytest.importorskip("distributed")
    doc = validate_document(read_document("one-dof"))
    axes = parse_grids(["impedance.inertia=0.5:3:40", "impedance.damping=1:100:30"], doc)
    planar = validate_document(read_document("paper-H"))
    planar_axes = parse_grids(["impedance.stiffness[1]=20:400:5"], planar)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        for d, a in ((doc, axes), (planar, planar_axes)):
            local = run_sweep(d, a)
            remote = run_sweep(d, a, executor="dask", scheduler=cluster.scheduler_address)
            np.testing.assert_array_equal(remote.table, local.table)
            assert remote.columns == local.columns


def test_process_pool_gives_the_same_table():
    doc = validate_document(read_document("paper-L"))
    axes = parse_grids(["impedance.damping[0]=5:80:130"], doc)
    np.testing.assert_array_equal(run_sweep(doc, axes, jobs=2).table,
                                  run_sweep(doc, axes, jobs=1).table)


def test_cli_sweep_writes_csv_plot_and_json(tmp_path):
    csv, plot = tmp_path / "map.csv", tmp_path / "map.svg"
    out = runner.invoke(app, ["sweep", "one-dof", "--grid", "impedance.inertia=0.5:2:4",
                              "--grid", "impedance.stiffness=10:1000:3", "--log",
                              "impedance.stiffness", "--csv", str(csv), "--plot", str(plot),
                              "--json", "--quiet"])
    assert out.exit_code == 0, out.output
    summary = json.loads(out.stdout)
    assert summary["points"] == 12 and summary["stable_points"] == 6  # M_d = 1.5, 2 > M = 1
    header, *rows = csv.read_text().splitlines()
    columns = header.split(",")
    assert columns[:4] == ["impedance.inertia", "impedance.stiffness", "stable", "max_real_eig"]
    assert "passive" in columns and "inertia_condition" in columns
    assert len(rows) == 12
    first = dict(zip(columns, map(float, rows[0].split(","))))
    assert first["impedance.inertia"] == 0.5 and first["stable"] == 0.0
    assert [float(r.split(",")[1]) for r in rows[:3]] == pytest.approx([10.0, 100.0, 1000.0])
    assert plot.read_text().lstrip().startswith("<?xml")


@pytest.mark.parametrize(("grid", "extra", "message"), [
    ("impedance.mass=1:2:3", [], "unknown numeric key 'impedance.mass'"),
    ("impedance.inertia=1:2:0", [], "count = 0; expected a whole number >= 1"),
    ("impedance.inertia=1:2:x", [], "count must be a whole number >= 1, got 'x'"),
    ("impedance.inertia=a:2:3", [], "start and stop must be numbers"),
    ("impedance.inertia=3:2:4", ["--log", "impedance.inertia"], "--log needs start <= stop"),
    ("impedance.inertia=0:2:4", ["--log", "impedance.inertia"], "--log needs start and stop > 0"),
    ("impedance.inertia=-1:2:4", [], "impedance.inertia = -1: case key 'impedance.inertia'"),
    ("impedance.inertia", [], "expected section.key=start:stop:count"),
    ("impedance.inertia=1:2:3", ["--log", "impedance.damping"], "--log 'impedance.damping'"),
    ("admittance.variant=1:2:3", [], "unknown numeric key 'admittance.variant'"),
])
def test_bad_grids_exit_2_with_one_line(grid, extra, message):
    out = runner.invoke(app, ["sweep", "one-dof", "--grid", grid, *extra])
    assert out.exit_code == 2
    assert message in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize(("grid", "message"), [
    ("impedance.stiffness=1:2:3", "is a matrix; address a component as impedance.stiffness[i]"),
    ("impedance.stiffness[3]=1:2:3", "index 3 out of range"),
    ("robot.gravity[0]=1:2:3", "'robot.gravity' is a number; it takes no [index]"),
    ("robot.q0[1]=-1:1:3", "robot.elbow"),
])
def test_bad_planar_grids(grid, message):
    out = runner.invoke(app, ["sweep", "paper-L", "--grid", grid])
    assert out.exit_code == 2
    assert message in out.stderr


def test_sweep_case_document_is_left_unchanged():
    doc = validate_document(read_document("paper-L"))
    before = json.dumps(doc, sort_keys=True)
    run_sweep(doc, parse_grids(["impedance.inertia[2]=0.2:1:3"], doc))
    assert json.dumps(doc, sort_keys=True) == before
    build_case(doc)


def test_json_names_the_failing_point_nearest_to_the_design():
    # design M_d = 5 kg; the grid 0.2..8 kg in steps of 0.2 fails at M_d <= M = 1 kg,
    # so the nearest failure is M_d = 1.0, (5 - 1) / (8 - 0.2) of the range away
    out = runner.invoke(app, ["sweep", "one-dof", "--grid", "impedance.inertia=0.2:8:40",
                              "--json", "--quiet"])
    design = json.loads(out.stdout)["design"]
    assert design["point"] == {"impedance.inertia": 5.0}
    assert design["nearest_failure"]["impedance.inertia"] == pytest.approx(1.0)
    assert design["distance"] == pytest.approx(4.0 / 7.8, rel=1e-12)
    everywhere_fine = runner.invoke(app, ["sweep", "one-dof", "--grid",
                                          "impedance.inertia=2:8:4", "--json", "--quiet"])
    assert json.loads(everywhere_fine.stdout)["design"]["nearest_failure"] is None


def test_sample_time_sweep_switches_at_the_analysis_bound():
    """The [implementation] checks enter the table (each point through analyze); the
    sampled_stable column flips exactly at the bisection's largest stable sample time."""
    from fts_analysis.analysis.sampled import sampled_verdict
    from fts_analysis.api import closed_loop
    from fts_analysis.case.sections import Implementation
    from fts_analysis.plotting.sweep import verdict_grid

    doc, result = sweep_of("paper-L", ["implementation.sample_time=0.0009:0.0012:4"])
    bound = sampled_verdict(closed_loop(load_case("paper-L")),
                            Implementation(5e-4)).largest_period
    periods = result.column("implementation.sample_time")
    np.testing.assert_array_equal(result.column("sampled_stable") > 0, periods < bound)
    np.testing.assert_array_equal(result.column("max_abs_z") < 1.0, periods < bound)
    np.testing.assert_array_equal(verdict_grid(result) == 0, periods > bound)  # unstable
    assert result.columns[-2:] == ("max_abs_z", "verdict") and "delay_margin" in result.check_names


def test_integer_keys_sweep_whole_numbers_only():
    doc, result = sweep_of("paper-L", ["implementation.delay=0:60:4"],
                           overrides=["implementation.sample_time=0.001"])
    np.testing.assert_array_equal(result.column("implementation.delay"), [0, 20, 40, 60])
    # not monotone: paper-L at 1 kHz is unstable for delays of 18 to 23 samples and again
    # from 55 (tests/analysis/test_sampled.py), stable in between
    assert list(result.column("sampled_stable")) == [1.0, 0.0, 1.0, 0.0]
    out = runner.invoke(app, ["sweep", "paper-L", "--set", "implementation.sample_time=0.001",
                              "--grid", "implementation.delay=0:5:4"])
    assert out.exit_code == 2 and "takes whole numbers" in out.stderr


@pytest.mark.parametrize("name, overrides, grid", [
    ("paper-L", ["implementation.sample_time=0.0006"], "implementation.delay=0:60:3"),
    ("paper-L", ["admittance.variant=compensated", "implementation.sample_time=0.001"],
     "impedance.stiffness[0]=100:8000:3"),  # the last point's loop is not built
    ("paper-L", ["implementation.sample_time=0.001", "sensor.stiffness=[1e7, 1e7, 1e6]",
                 "sensor.base_mass=0.5", "sensor.base_inertia=0.01",
                 "sensor.damping=[300.0, 300.0, 30.0]"], "implementation.delay=0:20:2"),
    ("paper-L", ["plant.payload=0.5", "requirements.max_response_error=0.01"],
     "implementation.sample_time=0.0005:0.0015:2"),
])
def test_sampled_sweep_rows_are_those_of_the_full_analysis(name, overrides, grid):
    """A Cartesian sweep point leaves out the views only people read; its row is the one the
    whole analyze (requirements, sampled views, Bode data too) gives, to the bit."""
    from fts_analysis.api import analyze
    from fts_analysis.sweep.columns import VERDICT_CODES, sweep_columns
    from fts_analysis.sweep.grid import document_at
    from fts_analysis.sweep.points import _judged_row, _row
    from fts_analysis.sweep.stream import chunk_points

    doc = load_case(name, overrides).document
    axes = parse_grids([grid], doc, [], table=False)
    columns, _ = sweep_columns(doc, axes)
    for point in chunk_points(axes, 0, axes[0].values.size):
        result = analyze(build_case(validate_document(document_at(doc, axes, point))),
                         environment_margin=False)
        stiffness = (None if result.effective_stiffness is None else
                     np.diag(np.atleast_2d(result.effective_stiffness)))
        whole = _row(columns, axes, point, result.checks, result.stable, result.eigenvalues,
                     stiffness, (result.extra or {}).get("sampled", {}).get(
                         "max_abs_eigenvalue", np.nan), VERDICT_CODES[result.verdict])
        np.testing.assert_array_equal(_judged_row(doc, axes, columns, point, False), whole)


def test_a_sampled_planar_maps_verdict_is_that_of_check_at_its_points(tmp_path):
    """sweep --csv of a sampled planar grid: response_fidelity, decay_rate and verdict columns
    equal what check --json says at the same parameters (a second route: one process each)."""
    import csv
    import json

    from fts_analyze.cli import app
    from typer.testing import CliRunner

    runner = CliRunner()
    table = tmp_path / "map.csv"
    base = ["--set", "implementation.sample_time=0.001"]
    out = runner.invoke(app, ["sweep", "paper-L", *base, "--grid",
                              "position_controller.p[0]=1000:8000:3", "--quiet", "--csv",
                              str(table)])
    assert out.exit_code == 0, out.output
    rows = list(csv.DictReader(table.open()))
    assert {"response_fidelity", "decay_rate", "verdict"} <= set(rows[0])
    codes = {"pass": 2.0, "warn": 1.0, "fail": 0.0}
    for row in rows:
        p0 = float(row["position_controller.p[0]"])
        checked = json.loads(runner.invoke(app, [
            "check", "paper-L", "--json", *base, "--set",
            f"position_controller.p=[{p0!r}, 5000.0, 1000.0]"]).stdout)
        verdicts = {c["name"]: c["passed"] for c in checked["checks"]}
        assert float(row["response_fidelity"]) == float(verdicts["response_fidelity"])
        assert float(row["decay_rate"]) == float(verdicts["decay_rate"])
        # check runs the body-contact scan, the map does not (no --contacts): compare the
        # verdict without the body_contacts warning
        warned = [w for w in checked["warnings"] if w["name"] != "body_contacts"]
        expected = "fail" if not checked["passed"] else ("warn" if warned else "pass")
        assert float(row["verdict"]) == codes[expected]


def test_a_map_over_a_requirement_has_its_check_and_agrees_with_check():
    """sweep over requirements.min_environment_stiffness: the map has the environment margin's
    column, and at each point every check column equals what check --json says there (the
    1e10 N/m point lies beyond the scan's 1e8 N/m cap, so it fails)."""
    from fts_analyze.cli import app
    from typer.testing import CliRunner

    runner = CliRunner()
    key = "requirements.min_environment_stiffness"
    out = runner.invoke(app, ["sweep", "paper-L", "--grid", f"{key}=1e3:1e10:2", "--quiet",
                              "--json"])
    assert out.exit_code == 0, out.output
    summary = json.loads(out.stdout)
    columns = summary["columns"]
    assert "environment_stiffness_margin" in columns
    for row in summary["rows"]:
        checked = json.loads(runner.invoke(app, ["check", "paper-L", "--json", "--set",
                                                 f"{key}={row[0]!r}"]).stdout)
        for check in checked["checks"]:
            if check["name"] in columns:
                assert row[columns.index(check["name"])] == float(check["passed"]), check
        assert {c["name"] for c in checked["checks"]} - {"body_contacts"} <= set(columns)
    assert [row[columns.index("environment_stiffness_margin")] for row in summary["rows"]] \
        == [1.0, 0.0]
