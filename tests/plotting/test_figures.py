"""Figures read by their data: symmetric-log pole maps, sweep maps with units, the design
point and a labelled verdict colour bar."""

import numpy as np

from fts_analysis.case.document import load_case
from fts_analysis.plotting.poles import pole_map_figure
from fts_analysis.plotting.sweep import axis_label, sweep_figure
from fts_analysis.sweep import evaluate as sweep


def test_poles_over_decades_get_symmetric_log_axes_and_the_loop_named():
    poles = np.array([-1e3 + 800j, -1e3 - 800j, -1.0 + 1.0j, -1.0 - 1.0j])
    ax = pole_map_figure(poles, np.array([-1.0 + 1.0j, -1.0 - 1.0j]),
                         label="ideal continuous loop").axes[0]
    assert ax.get_xscale() == "symlog" and ax.get_yscale() == "symlog"
    assert "ideal continuous loop" in ax.get_legend_handles_labels()[1]
    close = pole_map_figure(np.array([-2.0 + 1j, -2.0 - 1j]), np.array([-1.0, -1.5])).axes[0]
    assert close.get_xscale() == "linear"


def test_sweep_map_has_units_the_design_point_and_a_verdict_colour_bar():
    case = load_case("one-dof")
    axes = sweep.parse_grids(["impedance.inertia=0.5:10:6", "position_controller.p=100:9000:5"],
                             case.document, [], plot="svg", table=False)
    result = sweep.stream_sweep(case.document, axes, grids=True)
    figure = sweep_figure(result)
    verdict = figure.axes[0]
    assert verdict.get_ylabel() == "impedance.inertia [kg]"
    assert verdict.get_xlabel() == "position_controller.p [N/m]"
    star = [line for line in verdict.get_lines() if line.get_label() == "the case's own design"]
    assert star and np.allclose(star[0].get_xydata(), [[5000.0, 5.0]])  # P, M_d of the preset
    bars = [ax for ax in figure.axes if [t.get_text() for t in ax.get_yticklabels()]
            == ["unstable", "a check\nfails", "pass"]]
    assert len(bars) == 1
    assert axis_label("planar", "impedance.stiffness[0]") == "impedance.stiffness[0] [N/m]"
    assert axis_label("planar", "impedance.stiffness[2]") == "impedance.stiffness[2] [N m/rad]"
