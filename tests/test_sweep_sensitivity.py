"""The sweeps' sensitivity analysis (issue 17 item 3) through the sweep machinery, on functions
with known indices: Sobol' first- and total-order indices of the Ishigami function, and Morris's
elementary effects and Sobol' indices of a linear function, which are exact.

The functions are a test-only "model" (a :class:`comparisons.studies.sweep.Evaluation`) of three
case keys, x1 = release.finger_offset, x2 = bow.lateral_stiffness - 10, x3 =
grip.button_stiffness - 10, each uniform on [-pi, pi]: every point is still built and validated
as a case, run through the runner, cached, and analysed by SALib."""

import math
from dataclasses import dataclass

import numpy as np
import pytest

from comparisons.studies import sweep

pytest.importorskip("SALib", reason="SALib is the tuning extra (pip install -e '.[test]')")

A, B = 7.0, 0.1
#: Ishigami (a = 7, b = 0.1): V = a^2/8 + b pi^4/5 + b^2 pi^8/18 + 1/2, and its indices
#: (Ishigami and Homma 1990; Sobol' and Levitan 1999)
V1 = 0.5 * (1 + B * math.pi**4 / 5) ** 2
V2 = A**2 / 8
V13 = B**2 * math.pi**8 * (1 / 18 - 1 / 50)
V = V1 + V2 + V13
S1 = (V1 / V, V2 / V, 0.0)
ST = ((V1 + V13) / V, V2 / V, V13 / V)
#: the linear function c . x: S1 = ST = c_i^2 / sum c^2 (equal ranges); its elementary effects
#: are c_i times the range in SALib's unscaled units (2 pi), with no spread
C = (1.0, 2.0, 3.0)
KEYS = ("release.finger_offset", "bow.lateral_stiffness", "grip.button_stiffness")
SHIFT = (0.0, 10.0, 10.0)


@dataclass
class Values:
    """What the test model returns in place of a Result (the runner reads ``message``)."""

    x: tuple
    message: str = "evaluated"


def evaluate(case):
    """The test model: the three coordinates of the point."""
    values = (case.release.finger_offset, case.bow.lateral_stiffness, case.grip.button_stiffness)
    return Values(tuple(v - s for v, s in zip(values, SHIFT)))


def functions(result) -> dict:
    x1, x2, x3 = result.x
    return {"quantities": {"ishigami": math.sin(x1) + A * math.sin(x2) ** 2
                           + B * x3**4 * math.sin(x1),
                           "linear": sum(c * x for c, x in zip(C, result.x))}}


MODEL = {"functions": sweep.Evaluation(evaluate, {}, functions, {"ishigami": "1", "linear": "1"})}


def spec(design: str, samples: int) -> sweep.Spec:
    axes = tuple(sweep.Axis(key, "", bounds=(s - math.pi, s + math.pi))
                 for key, s in zip(KEYS, SHIFT))
    return sweep.Spec("kooi1998-linear", ("functions",), design, axes, samples, seed=3)


def indices(found: sweep.Sweep, quantity: str, measure: str) -> tuple[np.ndarray, np.ndarray]:
    rows = [r for r in found.sensitivity if r["quantity"] == quantity and r["measure"] == measure]
    assert [r["parameter"] for r in rows] == list(KEYS)
    return np.array([r["value"] for r in rows]), np.array([r["confidence"] for r in rows])


def run(tmp_path, design, samples):
    return sweep.run(spec(design, samples), tmp_path / design, MODEL, executor_kind="threads",
                     progress=lambda text: None)


def test_sobol_indices_of_the_ishigami_function_through_the_sweep(tmp_path):
    found = run(tmp_path, "sobol", 1024)
    assert len(found.points) == 1024 * 5
    s1, s1_conf = indices(found, "ishigami", "S1")
    st, st_conf = indices(found, "ishigami", "ST")
    # Saltelli's scheme with 1024 base samples: within 0.03 of the exact indices, and SALib's
    # bootstrap intervals of that size
    np.testing.assert_allclose(s1, S1, atol=0.03)
    np.testing.assert_allclose(st, ST, atol=0.03)
    assert (s1_conf < 0.1).all() and (st_conf < 0.1).all()
    ranks = {r["parameter"]: r["rank"] for r in found.sensitivity
             if r["quantity"] == "ishigami" and r["measure"] == "S1"}
    assert ranks == {KEYS[1]: 1, KEYS[0]: 2, KEYS[2]: 3}
    s1, _ = indices(found, "linear", "S1")
    np.testing.assert_allclose(s1, np.square(C) / np.square(C).sum(), atol=0.01)


def test_morris_elementary_effects_of_a_linear_function_are_exact(tmp_path):
    found = run(tmp_path, "morris", 20)
    assert len(found.points) == 20 * 4
    mu_star, _ = indices(found, "linear", "mu_star")
    mu, _ = indices(found, "linear", "mu")
    sigma, _ = indices(found, "linear", "sigma")
    np.testing.assert_allclose(mu_star, np.array(C) * 2 * math.pi, rtol=1e-9)
    np.testing.assert_allclose(mu, np.array(C) * 2 * math.pi, rtol=1e-9)
    np.testing.assert_allclose(sigma, 0.0, atol=1e-8)
    # Ishigami: x3 acts only with x1 (its effects change sign with sin x1: |mu| << mu*)
    mu_star, _ = indices(found, "ishigami", "mu_star")
    mu, _ = indices(found, "ishigami", "mu")
    assert mu_star[2] > 0 and abs(mu[2]) < 0.5 * mu_star[2]
    again = run(tmp_path, "morris", 20)                        # every run from the cache
    assert found.cached == 0 and again.cached == len(set(found.keys.values()))
    assert again.sensitivity == found.sensitivity


def test_lhs_gives_rbd_fast_first_order_indices(tmp_path):
    found = run(tmp_path, "lhs", 1000)
    s1, _ = indices(found, "linear", "S1")
    np.testing.assert_allclose(s1, np.square(C) / np.square(C).sum(), atol=0.05)
    s1, _ = indices(found, "ishigami", "S1")
    np.testing.assert_allclose(s1, S1, atol=0.08)
