"""The public entry points, one import away: what ``fts_analysis`` exports at its root and the
command line calls. Each is defined in the layer it belongs to; this module only gathers them.
"""

from __future__ import annotations

from fts_analysis.analysis.run import analyze, contact_map
from fts_analysis.errors import finite_numerics
from fts_analysis.loops.build import closed_loop
from fts_analysis.simulation.run import simulate

__all__ = ["analyze", "closed_loop", "contact_map", "finite_numerics", "simulate"]
