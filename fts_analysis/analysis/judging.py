"""The numbers ``check`` judges a step response by: the requirements' default limits and the
samples of a continuous step response over its horizon.

In a module of their own (nothing imported) so that the 1-DOF map from the closed forms
(analysis/one_dof_batch.py, sweep/closed_form_rows.py) reads the same numbers as
analysis/requirements.py and analysis/response.py without loading the analysis: a 1-DOF sweep
then starts without SciPy's linear algebra or the loops.
"""

from __future__ import annotations

DEFAULTS = {"max_response_error": 0.25, "min_decay_ratio": 0.5}  # [requirements] defaults
STEP_SAMPLES = 4000  # output samples of a continuous step response over its horizon
