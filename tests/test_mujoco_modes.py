"""Free-vibration frequencies of the MuJoCo chain against the exact frequency equations.

The chain linearised about the straight line (:func:`multibody.mujoco.linear_frequencies`:
MuJoCo's own mass matrix, the joint stiffnesses EI/h and k_n) against the Euler-Bernoulli beam's
exact frequencies, whose equations the report's code verification holds once
(:mod:`comparisons.studies.code_verification`): the free-free beam with the head mass (no
string spring, Exudyn's check) and the beam with the string spring at the nock (FD's check).

Measured relative errors (N = 16, 32, 64 segments): free-free -7.0e-6, -4.6e-5, -1.8e-4 at
16; -4.4e-7, -2.8e-6, -1.0e-5 at 32 (71.869, 212.806, 433.142 Hz); observed order in N 3.8-4.1
for the three modes (the rigid rods with their rotary inertia h^2/12 converge in the
eigenvalues as h^4, although the piecewise straight shape is O(h^2)); softer than exact. With
the string spring: 1.1e-7, 3.2e-8, -2.4e-6 at 32 segments.
"""

import numpy as np
import pytest

pytest.importorskip("mujoco", reason="the MuJoCo model is the mujoco extra")

from bowarrow.case_file import load_case
from comparisons.studies.code_verification import (
    exudyn_exact_frequencies,
    fd_exact_modes,
    free_case,
)
from multibody.mujoco import linear_frequencies


def bending(case, n):
    """The three lowest nonzero frequencies [rad/s] (the rigid modes, 0, dropped)."""
    w = linear_frequencies(case, n, button=False)
    return w[w > 1.0][:3]


@pytest.fixture(scope="module")
def free_free():
    return load_case("kooi1998-linear", {"bow.lateral_stiffness": 0.0})


def test_free_free_frequencies_match_the_exact_equation_and_converge_as_h4(free_free):
    exact = exudyn_exact_frequencies(free_free, 3)
    errors = {n: (bending(free_free, n) - exact) / exact for n in (16, 32, 64)}
    # bounds about twice the measured errors at 32 segments
    assert np.all(np.abs(errors[32]) < [1e-6, 6e-6, 2e-5]), errors[32]
    assert np.all(errors[32] < 0)
    for coarse, fine in ((16, 32), (32, 64)):
        order = np.log2(errors[coarse] / errors[fine])
        assert np.all((3.7 <= order) & (order <= 4.3)), (order, errors)


def test_string_spring_frequencies_match_the_exact_equation():
    case = free_case(1e-3)
    exact = np.array([omega for _, omega, _ in fd_exact_modes(case, 3)])
    error = (bending(case, 32) - exact) / exact
    assert np.all(np.abs(error) < [5e-7, 2e-7, 5e-6]), error
    # the third mode, away from a sign change of its error: order 4 again (measured 4.08)
    third = [(bending(case, n)[2] - exact[2]) / exact[2] for n in (16, 32)]
    assert 3.7 <= np.log2(third[0] / third[1]) <= 4.3


def test_the_registrys_min_space_resolves_the_first_three_modes_within_2_percent(free_free):
    from bowarrow import models

    exact = exudyn_exact_frequencies(free_free, 3)
    n = models.MUJOCO.min_space
    assert np.abs(bending(free_free, n) / exact - 1).max() < 2e-2       # measured 1.65 %
    assert np.abs(bending(free_free, n - 1) / exact - 1).max() > 2e-2   # measured 4.3 %


def test_the_button_spring_stiffens_the_chain(free_free):
    # the stability limit counts the button: with it the highest frequency is higher
    case = load_case("kooi1998-linear")
    with_button = linear_frequencies(case, 16)
    without = linear_frequencies(case, 16, button=False)
    assert with_button[-1] > without[-1]
    assert np.all(with_button >= without - 1e-6 * without[-1])
