"""The generated Section III closed forms: what the generator writes, and equal to sympy's own
evaluation at random parameters (relative 1e-12)."""

from __future__ import annotations

import numpy as np
import pytest

from fts_analysis.generated.section3_forms import FUNCTIONS, PROOFS
from fts_analysis.symbolic import section3
from fts_analysis.symbolic.section3_codegen import TARGET, generate


def test_generated_module_is_up_to_date():
    assert TARGET.read_text() == generate(), (
        "run python -m fts_analysis.symbolic.section3_codegen")


@pytest.mark.parametrize("variant", ["basic", "compensated"])
def test_generated_forms_equal_sympy_at_random_points(variant):
    rng = np.random.default_rng(3)
    symbols = (section3.M, section3.M_d, section3.D_d, section3.K_d, section3.P, section3.D)
    admittance = section3.velocity_admittance(variant)
    proofs = {p.name: p for p in (section3.lyapunov_proof(variant),
                                  section3.storage_proof(variant))}
    for _ in range(5):
        values = tuple(float(v) for v in rng.uniform(0.5, 50.0, size=6))
        subs = dict(zip(symbols, values))

        def exact(expressions):
            return np.array([float(e.subs(subs)) for e in expressions])

        functions = FUNCTIONS[variant]
        checks = {"characteristic": exact(admittance.characteristic),
                  "dissipation": exact(admittance.dissipation),
                  "compliance": exact([admittance.compliance])}
        for name, proof in proofs.items():
            for label in ("mass_form", "stiffness_form"):
                form = getattr(proof, label)
                checks[f"{name}_{label}"] = exact([form[0, 0], form[0, 1], form[1, 1]])
        for key, expected in checks.items():
            got = np.atleast_1d(np.asarray(functions[key](*values), dtype=float))
            np.testing.assert_allclose(got, expected, rtol=1e-12,
                                       atol=1e-12 * np.abs(expected).max(), err_msg=key)
        for name, proof in proofs.items():
            holds, derivative, expected = PROOFS[(variant, name)]
            assert (holds, derivative, expected) == (proof.holds, str(proof.derivative),
                                                     str(proof.expected))
