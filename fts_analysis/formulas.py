"""Symbolic results as formulas people read: unicode in one line, not sympy's repr.

``-D*(xdot - xdot_d)**2 - D_d*xdot_d**2`` becomes ``−D (ẋ − ẋ_d)² − D_d ẋ_d²``.
"""

from __future__ import annotations

import re

SUPERSCRIPTS = str.maketrans("0123456789-", "⁰¹²³⁴⁵⁶⁷⁸⁹⁻")
SYMBOLS = ((r"\bxddot_d\b", "ẍ_d"), (r"\bxddot\b", "ẍ"), (r"\bxdot_d\b", "ẋ_d"),
           (r"\bxdot\b", "ẋ"), (r"\bsqrt\b", "√"))


def unicode_formula(expression) -> str:
    """One line of unicode for a sympy expression (or its ``str``): powers as superscripts,
    products as spaces, dots over time derivatives, a true minus sign."""
    text = str(expression)
    for pattern, symbol in SYMBOLS:
        text = re.sub(pattern, symbol, text)
    text = re.sub(r"\*\*(-?\d+)", lambda m: m.group(1).translate(SUPERSCRIPTS), text)
    text = re.sub(r"\*\*\(([^()]*)\)", r"^(\1)", text)
    text = text.replace("*", " ")
    text = re.sub(r"(^|[\s(])-", lambda m: m.group(1) + "−", text)
    return text.replace(" - ", " − ")
