"""uncertainty.* and sensor.gain / misalignment / bias are sweepable; their columns are the
checks check reports at the point."""

import csv

from fts_analyze.cli import app
from typer.testing import CliRunner

runner = CliRunner()


def _rows(tmp_path, *args):
    out = tmp_path / "map.csv"
    result = runner.invoke(app, ["sweep", "paper-L", *args, "--csv", str(out)])
    assert result.exit_code in (0, 1), result.stdout
    with out.open() as handle:
        return list(csv.DictReader(handle))


def test_sensor_gain_sweep_has_the_plant_stable_column(tmp_path):
    rows = _rows(tmp_path, "--grid", "sensor.gain=-0.02:0.02:3")
    assert [r["plant_stable"] for r in rows] == ["1", "1", "1"]


def test_uncertainty_sweep_judges_robust_drift_per_point(tmp_path):
    """max_drift 0.03 rad: a +-1 % gain error moves phi by 0.0192 rad (passes), +-2 % by
    0.0386 rad (fails): the column flips between the two points, as check does."""
    rows = _rows(tmp_path, "--grid", "uncertainty.sensor_gain=0.01:0.02:2",
                 "--set", "requirements.max_drift=0.03")
    assert [r["robust_drift"] for r in rows] == ["1", "0"]
    assert all(r["robust_stable"] == "1" for r in rows)
