"""The report's code verification (comparisons.studies.code_verification) against the standalone
tests it repeats: the same computation gives the same numbers and uses the same bounds, and a
broken input (a wrong expected value, a solver that is off) makes its check fail."""


import numpy as np
import pytest

import fd_model.arrow
import test_fd_solver as fd_solver
from bowarrow.case_file import load_case
from comparisons.report import code_verification as report
from comparisons.studies import code_verification as cv


@pytest.fixture(scope="module")
def quick():
    return cv.run("quick")


def test_the_bounds_are_the_standalone_tests(quick):
    # the standalone tests take the manufactured solution, the frequency equations and these
    # windows from code_verification (one copy); the report's checks must keep their bounds
    assert cv.ORDER_WINDOW == (1.9, 2.1) and cv.FD_FREQUENCY_TOLERANCE == 1e-3
    assert cv.MMS_SPACE["full"] == tuple((n, 2e-6) for n in (16, 32, 64))
    assert cv.MMS_TIME["full"] == tuple((1024, dt) for dt in (3e-4, 1.5e-4, 7.5e-5, 3.75e-5))
    assert cv.PEKALSKI_LEVELS["full"] == ((32, 4e-5), (64, 2e-5), (128, 1e-5))
    by_name = {c.name: c for c in quick.checks}
    assert (by_name["fd_mms_space"].lower, by_name["fd_mms_space"].upper) == (1.9, 2.1)
    assert by_name["fd_vs_pekalski"].upper == 3e-3            # test_against_pekalski_modal_solution
    assert by_name["fd_energy"].upper == 1e-5                 # test_energy_balance_standard_case_shrinks
    assert by_name["exudyn_energy"].upper == 3.5e-3           # test_energy_balance_closes_...
    assert by_name["exudyn_frequency_1"].upper / by_name["exudyn_frequency_1"].expected - 1 \
        == pytest.approx(6e-6)                                # test_bending_frequencies_match_...


def test_every_quick_check_passes_in_under_ten_seconds(quick):
    names = [c.name for c in quick.checks]
    assert names == ["fd_mms_space", "fd_mms_time", "fd_frequency_1", "exudyn_frequency_1",
                     "fd_vs_pekalski", "fd_energy", "exudyn_energy", "fd_mirror"]
    assert quick.passed, [(c.name, c.measured, c.detail) for c in quick.failed]
    # the standard FD and Exudyn runs are solved here (the report reuses its own): still < 10 s
    # on a machine shared with another worker
    assert quick.wall_time_s < 10.0


def test_pekalski_and_the_energy_checks_measure_what_the_tests_measure(quick):
    by_name = {c.name: c for c in quick.checks}
    errors, peak = cv.pekalski_errors(((128, 1e-5),))
    assert by_name["fd_vs_pekalski"].measured == errors[0][0] / peak
    standard = fd_model.arrow.solve(load_case("kooi1998-linear"))
    residual = np.abs(standard.energy_residual()).max()
    assert by_name["fd_energy"].measured == pytest.approx(
        residual / fd_solver._lateral_scale(standard), rel=1e-12)


def test_a_wrong_expected_value_fails_its_check():
    case = load_case("kooi1998-linear")
    exact = cv.exudyn_exact_frequencies(case, 1)[0]
    from multibody.arrow.modes import bending_frequencies

    measured = bending_frequencies(case, cv.EXUDYN_ELEMENTS)[0]
    right = cv._frequency_check("f", "exudyn", "f", exact, measured, 6e-6, "", "")
    wrong = cv._frequency_check("f", "exudyn", "f", exact * 1.001, measured, 6e-6, "", "")
    assert right.passed and not wrong.passed


def test_a_broken_solver_fails_the_checks_and_the_report_says_which(monkeypatch):
    solve = fd_model.arrow.solve

    def off(case, *args, **kwargs):          # 1 % too much deflection, as a wrong stiffness would
        result = solve(case, *args, **kwargs)
        result.field_y = result.field_y * 1.01
        result.series = dict(result.series, y_nock=result.series["y_nock"] * 1.01)
        return result

    monkeypatch.setattr(fd_model.arrow, "solve", off)
    standard = solve(load_case("kooi1998-linear"))       # the unbroken run as the reference
    found = cv.run("quick", {"fd": standard, "exudyn": None})
    failed = {c.name for c in found.failed}
    assert {"fd_mms_space", "fd_vs_pekalski", "fd_mirror"} <= failed, failed
    assert "exudyn_frequency_1" not in failed
    line = report.status_line(found.as_dict())
    assert line.startswith("FAILED:") and "fd_mirror" in line


def test_a_check_that_raises_is_a_failed_check(monkeypatch):
    def broken(*args, **kwargs):
        raise RuntimeError("made up")

    monkeypatch.setattr(cv, "pekalski_errors", broken)
    check = next(c for c in cv.run("quick").checks if c.name == "fd_vs_pekalski")
    assert not check.passed and "RuntimeError: made up" in check.detail


def test_the_full_verification_passes_every_check():
    """--verification full: the standalone tests' own sequences, every check within its bound."""
    full = cv.run("full")
    assert full.mode == "full" and len(full.checks) >= 8
    assert full.passed, [(c.name, c.measured, c.detail) for c in full.failed]
