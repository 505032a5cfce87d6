"""Every name of the package that the in-process benchmarks use, imported here and only here.

The CLI benchmarks (bench_commands.py) need none of these: they run ``cli.py``. The in-process
ones (bench_analyze, bench_simulation, bench_controller, bench_planar_model, bench_urdf_model,
bench_urdf_loop, bench_sweep, bench_tune) time pieces no command exposes (a right-hand side, one
controller step, a scan, the rows' text, a grid of check), so they reach into the package
through this module; when module paths change, this file is the one to update. The public API
(the package root) comes first, then the internals, then two helpers: the general loop (no
fused twin) and the simulation clock read in CPU time.
"""

from __future__ import annotations

import contextlib
import dataclasses
import types

# The public entry points
from fts_analysis import AdmittanceController, analyze, build_case, closed_loop, load_case, simulate  # noqa: F401

# Internals
from fts_analysis.analysis.environment import environment_margin, rigid_coupling  # noqa: F401
from fts_analysis.case.overrides import with_scaled, with_value  # noqa: F401
from fts_analysis.case.schema import validate_document  # noqa: F401
from fts_analysis.case.sections import Contact  # noqa: F401
from fts_analysis.loops.build import planar_loop  # noqa: F401
from fts_analysis.models.base import base_wrench_from_terms, tip_torques  # noqa: F401
from fts_analysis.models.planar_arm import PlanarArm  # noqa: F401
from fts_analysis.numerics.threads import one_blas_thread, single_threaded  # noqa: F401
from fts_analysis.simulation import continuous as _simulation
from fts_analysis.simulation.continuous import DEFAULT_ATOL, DEFAULT_RTOL, LoadStep, _sample_outputs  # noqa: F401
from fts_analysis.simulation.continuous import simulate as simulate_loop  # noqa: F401
from fts_analysis.sweep.evaluate import parse_grids, run_sweep, stream_sweep  # noqa: F401
from fts_analysis.sweep.grid import document_at  # noqa: F401
from fts_analysis.sweep.output import CsvRows, JsonRows  # noqa: F401
from fts_analysis.sweep.points import evaluate_chunk  # noqa: F401
from fts_analysis.sweep.row_text import RowText  # noqa: F401
from fts_analysis.sweep.stream import chunk_points, chunk_size  # noqa: F401


def load_step(case) -> LoadStep:
    """The case's load step, as fts_analysis.simulate builds it."""
    import numpy as np

    return LoadStep(np.asarray(case.load.force, dtype=float), case.load.step_time,
                    case.load.duration)


def general_loop(loop):
    """The same loop on the general CartesianLoop code (no fused evaluation)."""
    return dataclasses.replace(loop, fused_evaluation=False)


@contextlib.contextmanager
def integration_clock(clock):
    """simulation/continuous.py's clock (``compute_seconds``, the integration's span) read from
    ``clock`` (time.process_time: the same span in CPU time) inside the block."""
    saved = _simulation.time
    _simulation.time = types.SimpleNamespace(perf_counter=clock)
    try:
        yield
    finally:
        _simulation.time = saved

