"""The compiled march (fd_model.arrow.compiled, numba, optional) against the Python step: the
same runs to rounding, case by case; and the choice of the path (the Python path stays the
default of short runs and the one without numba, so the rest of the suite tests it)."""

import numpy as np
import pytest

import fd_model.arrow
from bowarrow.case_file import load_case
from bowarrow.errors import OptionError, SolverError

pytest.importorskip("numba")

CASES = {
    "standard": ("kooi1998-linear", {}),
    "tabulated bow": ("kooi1998-modern", {}),
    "smooth fingers, hinged head": ("kooi1998-linear", {"release.finger_path": "smooth",
                                                         "model.head": "hinged"}),
    "preload and protrusion (stop branch)": ("kooi1998-linear", {
        "grip.button_preload": 0.5, "grip.button_protrusion": 5e-4}),
    "bilateral": ("kooi1998-linear", {"grip.contact": "bilateral"}),
    "no contact, past t_g": ("kooi1998-linear", {"grip.contact": "none",
                                                  "model.end_time": 0.022}),
    "rigid (Python steps)": ("kooi1998-linear", {"grip.contact": "rigid"}),
}


@pytest.mark.parametrize("name", CASES)
def test_compiled_march_gives_the_python_steps_results(name):
    """Same steps, switches and contact intervals; the paths and energies to rounding, as the
    switch location passes it on (the factorizations' orders of operations differ): measured
    3e-12 of the peak on the standard case; 6e-8 with the preload, where a grazing switch's
    location, which stops at a switching function 1e-9 of its bracket's (SWITCH_VALUE_TOL),
    moves by 1e-9 s. Bounds 1e-5 of the peak and 1e-7 s. The location's iterations may
    differ by a few."""
    preset, overrides = CASES[name]
    case = load_case(preset, overrides)
    py = fd_model.arrow.solve(case, compiled=False)
    nb = fd_model.arrow.solve(case, compiled=True)
    for key in ("steps", "located_switches", "deferred_switches"):
        assert nb.counters[key] == py.counters[key], key
    assert abs(nb.counters["solves"] - py.counters["solves"]) <= 0.01 * py.counters["solves"]
    assert len(nb.events["contact_intervals"]) == len(py.events["contact_intervals"])
    assert np.allclose(nb.events["contact_intervals"], py.events["contact_intervals"],
                       rtol=0, atol=1e-7)
    for key in ("y_nock", "y_head", "R"):
        scale = max(np.abs(py.series[key]).max(), 1e-300)
        assert np.abs(nb.series[key] - py.series[key]).max() <= 1e-5 * scale, key
    for key, column in py.energy.items():
        scale = max(np.abs(column).max(), 1e-300)
        assert np.abs(nb.energy[key] - column).max() <= 1e-5 * scale, key


def test_compiled_march_fails_as_the_python_step():
    """A buckling arrow stops with the same error, naming the same first time."""
    case = load_case("kooi1998-linear", {"arrow.bending_stiffness": 0.5})
    messages = []
    for compiled in (False, True):
        with pytest.raises(SolverError) as err:
            fd_model.arrow.solve(case, compiled=compiled)
        messages.append(str(err.value))
    assert messages[0] == messages[1]
    assert "buckles" in messages[0]


def test_the_path_is_chosen_by_the_run_length_and_refused_when_unknown():
    case = load_case("kooi1998-linear")
    with pytest.raises(OptionError, match="compiled = 'yes'"):
        fd_model.arrow.solve(case, compiled="yes")
    from fd_model.arrow.solver import COMPILED_MIN_STEPS, compiled_march
    assert compiled_march(None, case, 1e-5, None) is None              # 1790 steps: Python
    assert compiled_march(None, case, 0.01 / COMPILED_MIN_STEPS, None) is not None
    assert compiled_march(True, case, 1e-5, lambda t, x: (0 * x, [])) is None   # a source
    assert compiled_march(False, case, 1e-7, None) is None


@pytest.mark.parametrize("n", [4, 5, 6, 9, 130])
def test_banded_cholesky_against_a_dense_solve(n):
    """factor_solve on a random symmetric positive definite matrix with three super-diagonals
    against a dense solve (LAPACK), to 1e-12 relative."""
    from fd_model.arrow.compiled import factor_solve

    rng = np.random.default_rng(n)
    upper = np.zeros((4, n))                      # LAPACK: upper[3 + i - j, j] = A[i, j]
    for k in range(1, 4):
        upper[3 - k, k:] = rng.uniform(-1, 1, n - k) if n > k else []
    upper[3] = 8.0 + rng.uniform(0, 1, n)         # diagonally dominant
    rhs = rng.uniform(-1, 1, n)
    out, inv = np.empty(n), np.empty(n)
    assert factor_solve(upper.T.copy(), rhs, out, inv) == 0
    dense = np.diag(upper[3])
    for k in range(1, 4):
        dense += np.diag(upper[3 - k, k:], k) + np.diag(upper[3 - k, k:], -k)
    exact = np.linalg.solve(dense, rhs)
    assert np.abs(out - exact).max() <= 1e-12 * np.abs(exact).max()
    upper[3, n // 2] = -1.0                        # not positive definite: the minor's order
    assert factor_solve(upper.T.copy(), rhs, out, inv) > 0
