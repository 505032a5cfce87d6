"""Resource bounds and the error plumbing: refused before any work, with what was needed."""

import numpy as np
import pytest

from fts_analysis.case.document import load_case, parse_override, simulation_samples
from fts_analysis.case.limits import (
    MAX_SAMPLES,
    MAX_SWEEP_POINTS,
    PLOT_BYTES_PER_POINT,
    SWEEP_WORKING_SET,
    check_sweep,
    simulation_bytes_per_sample,
    sweep_bytes,
    sweep_bytes_per_point,
)
from fts_analysis.errors import CaseError, ResourceError, error_key


def test_the_sample_cap_is_the_boundary():
    # 1e6 samples at 1 ms: duration 999.999 s passes, 1000.001 s does not
    assert simulation_samples(load_case("one-dof", ["load.duration=999.999"])) == 1_000_000
    with pytest.raises(ResourceError, match=r"the limit is 1e6 samples \(1000 s"):
        simulation_samples(load_case("one-dof", ["load.duration=1000.002"]))
    # a sampled controller stores one sample per period
    sampled = load_case("one-dof", ["implementation.sample_time=1e-5"])
    with pytest.raises(ResourceError,
                       match=r"3e6 samples .* the limit is 1e6 samples \(1 s at this period"):
        simulation_samples(load_case("one-dof", ["implementation.sample_time=1e-6"]))
    assert simulation_samples(sampled) == 300_001


def test_the_memory_estimate_of_a_simulation_counts_every_stored_column():
    # arm6: 6 joints, 6 task axes -> t, 24 states, 4 x 6 outputs, plus row objects
    assert simulation_bytes_per_sample(6, 6) == 8 * (1 + 12 + 36) + 700
    with pytest.raises(ResourceError, match="1e7 samples .* would need about 10.9 GB"):
        simulation_samples(load_case("arm6", [f"load.duration={(MAX_SAMPLES * 10 - 1) * 1e-3}"
                                              ]))


def test_the_sweep_estimate_counts_only_what_is_held():
    # streamed (the CLI without --plot): the rows are written and dropped, so the cap of
    # 5e7 points is reached before any memory estimate: 5e7 points pass, 1 more does not
    check_sweep(MAX_SWEEP_POINTS, 13, table=False)
    assert sweep_bytes(MAX_SWEEP_POINTS, 13, table=False) == SWEEP_WORKING_SET
    with pytest.raises(ResourceError, match=r"--grid: 1e9 points would need about 20 MB; the "
                                            r"limit is 5e7 points and 2 GB"):
        check_sweep(1e9, 13, table=False)
    # a kept table: 8 bytes per cell (1e6 points of 13 columns: 104 MB + the working set)
    assert sweep_bytes(1e6, 13) == SWEEP_WORKING_SET + 1e6 * 8 * 13
    with pytest.raises(ResourceError, match=r"4.9e7 points would need about 5.12 GB keeping "
                                            r"the table; the limit is 5e7 points and 2 GB"):
        check_sweep(4.9e7, 13)
    # a plot holds the verdict and margin grids and matplotlib's drawing of them
    assert sweep_bytes_per_point(13, table=False, plot="png") == 9 + PLOT_BYTES_PER_POINT["png"]
    check_sweep(6e6, 13, table=False, plot="png")  # 1.8 GB
    with pytest.raises(ResourceError, match=r"3e6 points would need about 2.6 GB with --plot .svg"
                                            r"; the limit"):
        check_sweep(3e6, 13, table=False, plot="svg")


def test_a_delay_and_pd_steps_past_their_caps_are_refused():
    base = ["implementation.sample_time=0.001"]
    load_case("one-dof", [*base, "implementation.delay=200"])
    with pytest.raises(CaseError, match=r"'implementation.delay' = 201: expected 0 to 200"):
        load_case("one-dof", [*base, "implementation.delay=201"])
    load_case("paper-L", [*base, "implementation.pd_sample_time=1e-6"])  # 1000 steps
    with pytest.raises(CaseError, match="2000 PD steps per admittance period"):
        load_case("paper-L", [*base, "implementation.pd_sample_time=5e-7"])


@pytest.mark.parametrize(("text", "message"), [
    ("robot.mass=" + "[" * 100 + "1" + "]" * 100, "nested more than 8 levels"),
    ("robot.mass=" + "[" * 5000 + "1" + "]" * 5000, "nested too deeply"),
    ("robot.mass=" + "1" * 5000, "cannot be read"),
])
def test_hostile_override_values_are_case_errors(text, message):
    with pytest.raises(CaseError, match=message) as caught:
        parse_override(text)
    assert error_key(caught.value) == "robot.mass"
    assert len(str(caught.value)) < 400  # the value is not echoed whole


def test_error_key_reads_the_key_from_the_message():
    assert error_key(CaseError("case key 'robot.mass' = -1: must be > 0")) == "robot.mass"
    assert error_key(CaseError("--grid 'x=1:2:3': unknown numeric key")) == "--grid"
    assert error_key(CaseError("nothing to name")) is None
    assert error_key(CaseError("anything", key="load.force")) == "load.force"


def test_a_stalled_integration_stops_at_its_wall_clock_budget():
    from fts_analysis.api import closed_loop
    from fts_analysis.simulation.continuous import LoadStep, simulate

    case = load_case("one-dof")
    result = simulate(closed_loop(case), LoadStep(np.array([1.0]), 0.0, 3.0), case.axes,
                      seconds=0.0)
    assert not result.success
    assert result.message.startswith("stopped at t = ")
    assert "s of wall clock" in result.message
    assert result.t[-1] < 3.0
