"""Brent's bounded scalar minimization, as scipy.optimize.minimize_scalar(method="bounded").

The passivity test's refinement (analysis/linear.py) needs one bounded 1-D minimization;
importing scipy.optimize for it costs about 0.18 s CPU on every ``analyze``/``check`` of an
arm. This is the same algorithm (scipy.optimize._optimize._minimize_scalar_bounded, SciPy's
BSD-3-Clause licence, Copyright (c) 2001-2002 Enthought, Inc., 2003 SciPy Developers), step for
step with the same defaults (xatol 1e-5, 500 evaluations), so its result is bitwise the same;
tests/numerics/test_bounded_minimum.py compares them.
"""

from __future__ import annotations

from math import sqrt
from typing import Callable

import numpy as np

SQRT_EPS = sqrt(2.2e-16)
GOLDEN_MEAN = 0.5 * (3.0 - sqrt(5.0))


def bounded_minimum(func: Callable[[float], float], lower: float, upper: float,
                    xatol: float = 1e-5, maxiter: int = 500) -> tuple[float, float]:
    """(x, f(x)) of the minimum of ``func`` on [lower, upper] (finite, lower <= upper)."""
    a, b = lower, upper
    fulc = a + GOLDEN_MEAN * (b - a)
    nfc, xf = fulc, fulc
    rat = e = 0.0
    fx = func(xf)
    num = 1
    ffulc = fnfc = fx
    xm = 0.5 * (a + b)
    tol1 = SQRT_EPS * np.abs(xf) + xatol / 3.0
    tol2 = 2.0 * tol1
    while np.abs(xf - xm) > (tol2 - 0.5 * (b - a)):
        golden = 1
        if np.abs(e) > tol1:  # a parabolic fit
            golden = 0
            r = (xf - nfc) * (fx - ffulc)
            q = (xf - fulc) * (fx - fnfc)
            p = (xf - fulc) * q - (xf - nfc) * r
            q = 2.0 * (q - r)
            if q > 0.0:
                p = -p
            q = np.abs(q)
            r = e
            e = rat
            if (np.abs(p) < np.abs(0.5 * q * r)) and (p > q * (a - xf)) and (p < q * (b - xf)):
                rat = (p + 0.0) / q
                x = xf + rat
                if ((x - a) < tol2) or ((b - x) < tol2):
                    rat = tol1 * (np.sign(xm - xf) + ((xm - xf) == 0))
            else:
                golden = 1
        if golden:  # a golden-section step
            e = a - xf if xf >= xm else b - xf
            rat = GOLDEN_MEAN * e
        x = xf + (np.sign(rat) + (rat == 0)) * np.maximum(np.abs(rat), tol1)
        fu = func(x)
        num += 1
        if fu <= fx:
            if x >= xf:
                a = xf
            else:
                b = xf
            fulc, ffulc = nfc, fnfc
            nfc, fnfc = xf, fx
            xf, fx = x, fu
        else:
            if x < xf:
                a = x
            else:
                b = x
            if (fu <= fnfc) or (nfc == xf):
                fulc, ffulc = nfc, fnfc
                nfc, fnfc = x, fu
            elif (fu <= ffulc) or (fulc == xf) or (fulc == nfc):
                fulc, ffulc = x, fu
        xm = 0.5 * (a + b)
        tol1 = SQRT_EPS * np.abs(xf) + xatol / 3.0
        tol2 = 2.0 * tol1
        if num >= maxiter:
            break
    return xf, fx
