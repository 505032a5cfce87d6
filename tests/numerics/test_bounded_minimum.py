"""bounded_minimum against scipy.optimize.minimize_scalar(method="bounded"): bitwise equal."""

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from fts_analysis.numerics.bounded_minimum import bounded_minimum

FUNCTIONS = [
    (lambda x: (x - 0.3) ** 2, -2.0, 3.0),
    (lambda x: np.sin(3.0 * x) + 0.1 * x * x, -4.0, 4.0),  # several local minima
    (lambda x: abs(x - 1.0), 0.0, 5.0),  # not smooth
    (lambda x: -x, 0.0, 1.0),  # at the bound
    (lambda x: np.exp(x) - 2.0 * x, 1.0, 1.0),  # an empty interval
    (lambda x: np.float64(np.cos(x) ** 3 - x / 7.0), -10.0, 10.0),
]


@pytest.mark.parametrize("func, lower, upper", FUNCTIONS)
def test_bounded_minimum_is_scipys(func, lower, upper):
    want = minimize_scalar(func, bounds=(lower, upper), method="bounded")
    x, fun = bounded_minimum(func, lower, upper)
    assert x == want.x and fun == want.fun


def test_the_passivity_refinement_does_not_import_scipy_optimize():
    import subprocess
    import sys

    code = ("import sys; from fts_analysis.case.document import load_case; "
            "from fts_analysis import api;"
            "api.analyze(load_case('paper-L')); print('scipy.optimize' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
