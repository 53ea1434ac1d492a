"""The MuJoCo model (multibody.mujoco): the result it returns, its energy balance and its
momentum, and what it refuses.

Energy: the largest |work supplied - change of stored energy| on kooi1998-linear over the peak
lateral energy (lateral kinetic, bending, string and button springs), 16 segments, measured
8.2e-3, 3.9e-3, 2.1e-3 at steps 4, 2, 1 us: first order in the step (observed 1.06, 0.89), as
MuJoCo's semi-implicit Euler is (its bias forces use the velocity of the step before). The
forward momentum m_s v_cm equals the bow's impulse int E dt to 1.2e-5, 6.1e-6, 3.0e-6 of the
final impulse at the same steps (first order for the same reason).
"""

import math

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid

pytest.importorskip("mujoco", reason="the MuJoCo model is the mujoco extra")

from bowarrow import models
from bowarrow.case_file import load_case
from bowarrow.errors import CaseError, OptionError, SolverError
from bowarrow.result import ENERGY_COLUMNS, TIMESERIES_COLUMNS, Result
from comparisons.cli import main
from multibody.mujoco import solve


@pytest.fixture(scope="module")
def case():
    return load_case("kooi1998-linear")


@pytest.fixture(scope="module")
def steps(case):
    """16 segments at 4, 2 and 1 us."""
    return {step: solve(case, n_segments=16, step=step) for step in (4e-6, 2e-6, 1e-6)}


def lateral_peak(result):
    e = result.energy
    return (e["lateral_kinetic"] + e["bending"] + e["string_spring"] + e["button_spring"]).max()


def test_the_result_is_complete(steps):
    r = steps[2e-6]
    assert r.model == "mujoco" and set(r.series) == set(TIMESERIES_COLUMNS)
    assert set(r.energy) <= set(ENERGY_COLUMNS)
    assert r.method["order_space"] == models.MUJOCO.orders["space"]
    assert r.method["order_time"] == models.MUJOCO.orders["time"]
    assert r.resolution == {"n_segments": 16, "step": 2e-6}
    for key in ("t_r", "t_l", "t_f", "t_g"):
        assert r.events[key] is not None and math.isfinite(r.events[key])
    # the run ends on this chain's own t_g, located inside the step
    assert r.t[-1] == r.events["t_g"]
    assert r.series["s"][-1] == pytest.approx(r.case.bow.draw_length, abs=1e-9)
    k = np.searchsorted(r.t, r.events["t_l"])
    assert r.t[k] == r.events["t_l"]
    assert r.series["s"][k] == pytest.approx(r.case.bow.draw_length - r.case.bow.brace_height,
                                              abs=1e-9)
    assert np.all(r.series["E"][r.t >= r.events["t_l"]] == 0)
    assert r.field_y.shape == (len(r.field_t), 65)
    assert np.allclose(r.field_y[:, 0], r.series["y_nock"], atol=1e-12)
    assert np.allclose(r.field_y[:, -1], r.series["y_head"], atol=1e-12)
    assert len(r.events["contact_peak_force"]) == len(r.events["contact_intervals"])
    assert r.events["t_f"] == r.events["contact_intervals"][-1][1]


def test_the_finger_release_holds_the_nock_on_the_path(steps):
    from bowarrow.forward import ForwardMotion

    r = steps[2e-6]
    during = r.t <= r.events["t_r"]
    path = ForwardMotion(r.case).nock_path(r.t[during])[0]
    assert np.abs(r.series["y_nock"][during] - path).max() < 1e-12


def test_energy_balance_closes_at_first_order_in_the_step(steps):
    ratio = {step: np.abs(r.energy_residual()).max() / lateral_peak(r) for step, r in steps.items()}
    assert ratio[1e-6] < 4e-3, ratio                       # measured 2.1e-3
    for coarse, fine in ((4e-6, 2e-6), (2e-6, 1e-6)):
        assert 0.7 <= math.log2(ratio[coarse] / ratio[fine]) <= 1.4, ratio


def test_forward_momentum_is_the_bow_impulse(steps, case):
    for step, r in steps.items():
        impulse = cumulative_trapezoid(r.series["E"], r.t, initial=0.0)
        error = np.abs(case.arrow.mass * r.series["v_cm"] - impulse).max() / impulse[-1]
        assert error < 6.0 * step, (step, error)          # measured 3.0 step (per second)
    # the nock's speed is not the centre of mass's (bending and chord shortening)
    r = steps[2e-6]
    assert np.abs(r.series["v"] - r.series["v_cm"]).max() > 1e-3 * r.series["v_cm"][-1]


def test_the_result_directory_round_trips(steps, tmp_path):
    r = steps[4e-6]
    r.write(tmp_path / "mj", figure=False)
    back = Result.read(tmp_path / "mj")
    assert back.model == "mujoco"
    assert np.allclose(back.series["y_nock"], r.series["y_nock"])


def test_paradox_run_takes_the_model_from_the_registry(tmp_path, capsys):
    assert main(["run", "kooi1998-linear", "--model", "mujoco", "--out", str(tmp_path / "m"),
                 "--opt", "n_segments=16", "--opt", "step=4e-6"]) == 0
    assert (tmp_path / "m" / "summary.json").exists()
    assert "t_f" in capsys.readouterr().out


@pytest.mark.parametrize("values, words", [
    ({"grip.contact": "rigid"}, "grip.contact"),
    ({"model.axial_force": False}, "model.axial_force"),
])
def test_cases_it_cannot_represent_are_refused_naming_the_key(values, words):
    with pytest.raises(CaseError, match=words):
        solve(load_case("kooi1998-linear", values))


@pytest.mark.parametrize("values, words", [
    ({"model.head": "hinged"}, "model.head"),
    ({"release.kind": "offset", "release.offset": -1e-3}, "release.kind")])
def test_pekalskis_head_and_start_are_refused(values, words):
    with pytest.raises(CaseError, match=words):
        solve(load_case("kooi1998-linear", values))


@pytest.mark.parametrize("options, words", [
    ({"n_segments": 1}, "n_segments"), ({"step": -1.0}, "step"), ({"bogus": 1}, "bogus"),
    ({"button": "circle-cable"}, "button"), ({"plunger_mass": 0.0}, "plunger_mass"),
])
def test_bad_options_are_refused_naming_the_option(case, options, words):
    with pytest.raises(OptionError, match=words):
        solve(case, **options)


def test_the_bilateral_button_pulls_as_well_as_pushes():
    case = load_case("kooi1998-linear", {"grip.contact": "bilateral", "model.end_time": 4e-3})
    r = solve(case, n_segments=16, step=4e-6)
    assert r.series["R"].max() > 0 > r.series["R"].min()
    assert np.abs(r.energy_residual()).max() < 1e-2 * lateral_peak(r)


def test_a_step_above_the_stability_limit_is_refused_before_any_step(case):
    with pytest.raises(SolverError, match=r"stability limit 2/omega_max = .* n_segments = 32"):
        solve(case, n_segments=32, step=2e-5)


def test_a_buckling_arrow_fails_by_the_growth_bound():
    case = load_case("table1-as-printed")
    with pytest.raises(SolverError, match=r"MuJoCo deflection .* above max_growth = 30; .* "
                                          r"buckles"):
        solve(case, n_segments=16, step=4e-6)


def test_a_protruding_button_starts_the_arrow_on_the_case_line():
    case = load_case("kooi1998-linear", {"grip.button_protrusion": 5e-4,
                                         "grip.button_preload": 0.5, "model.end_time": 1e-3})
    r = solve(case, n_segments=16, step=4e-6)
    assert np.allclose(r.field_y[0], case.initial_deflection(r.field_x), atol=1e-15)
    assert np.abs(r.energy_residual()).max() < 1e-2 * lateral_peak(r)


def test_the_soft_arrow_balances_through_t_g_with_the_button_pressed():
    # the soft arrow presses the button with 8.4 N as the nock passes it: the button keeps the
    # energy it holds at t_g (0.056 J, a quarter of the peak lateral energy; dropping it at the
    # last record left a residual of 0.29 of it). Measured 7.7e-3 at 16 segments, 4 us.
    r = solve(load_case("easton-1514-soft"), n_segments=16, step=4e-6)
    assert r.energy["button_spring"][-1] > 0.1 * lateral_peak(r)
    assert np.abs(r.energy_residual()).max() < 1.2e-2 * lateral_peak(r)
