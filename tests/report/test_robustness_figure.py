"""The report's figure of drift against the model error's size ([uncertainty])."""

import re

from fts_analyze.cli import app
from typer.testing import CliRunner


def test_a_report_with_uncertainty_draws_the_drift_curve(tmp_path):
    out = tmp_path / "robust.html"
    run = CliRunner().invoke(app, ["report", "paper-L", "-o", str(out), "--set",
                                   "uncertainty.link_masses=0.1", "--set",
                                   "requirements.max_drift=0.01"])
    assert run.exit_code == 1, run.output  # robust_drift fails: 3 cm in y against 1 cm
    html = out.read_text()
    figure = re.search(r'<figure class="figure" id="drift-1">(.*?)</figure>', html, re.S)
    assert figure is not None
    caption = re.search(r"<figcaption>(.*?)</figcaption>", figure.group(1), re.S).group(1)
    assert re.match(r'<b class="figure-number">Figure \d+\.</b> Unloaded drift', caption)
    assert "robust_drift: FAIL" in caption
    assert re.search(r'<svg role="img" aria-label="Unloaded drift', figure.group(1))
    # the y panel in mm, max_drift drawn there (10 mm within 1.5 x the 30 mm drift)
    assert "y [mm]" in figure.group(1)
