"""The Exudyn model on the standard case: forward motion against the shared rigid s(t).

The elastic arrow's nock leads its centre of mass by (a) the axial compression under the bow
force, at most twice the static value for a suddenly applied load on a bar, 2 E_max l / EA, and
(b) the chord shortening of the bent shaft, 1/2 int y'^2 dx. The string leaves when the *nock*
reaches D = l_0, so t_l may come earlier than the rigid t_l by at most that lead over the speed;
the centre of mass itself follows the rigid motion up to the energy that goes into axial and
lateral vibration.
"""


import numpy as np
import pytest

import multibody.arrow
from bowarrow.case_file import load_case
from bowarrow.forward import ForwardMotion
from bowarrow.result import TIMESERIES_COLUMNS
from comparisons.studies.code_verification import EXUDYN_ENERGY_TOLERANCE, peak_lateral_energy


@pytest.fixture(scope="module")
def standard():
    case = load_case("kooi1998-linear")
    result = multibody.arrow.solve(case)
    return case, result, ForwardMotion(case), result.energy


def _max_shortening(result):
    x = result.field_x
    slope = np.gradient(result.field_y, x, axis=1)
    return float(np.max(0.5 * np.trapezoid(slope**2, x, axis=1)))


def test_result_is_complete(standard):
    case, result, motion, _ = standard
    assert set(result.series) == set(TIMESERIES_COLUMNS)
    assert result.model == "exudyn" and result.status == 0
    assert result.counters["newton_step_cuts"] == 0
    # t_r is the shared one (the nock path is prescribed on the shared rigid s(t))
    assert result.events["t_r"] == pytest.approx(motion.events.t_r, rel=1e-12)
    # events are located: the nock is at the event level at the recorded event time, to the
    # event tolerance (1e-10 s) times the speed (< 50 m/s), plus round-off
    t, s = result.series["t"], result.series["s"]
    k_l = int(np.argmin(np.abs(t - result.events["t_l"])))
    assert t[k_l] == result.events["t_l"]
    assert s[k_l] == pytest.approx(case.bow.draw_length - case.bow.brace_height, abs=1e-8)
    assert t[-1] == result.events["t_g"]
    assert s[-1] == pytest.approx(case.grip_position, abs=1e-8)
    # E drops to zero at t_l and stays there
    assert np.all(result.series["E"][t > result.events["t_l"]] == 0)
    # one peak |R| per contact interval, the largest the series' (2.09 N, the third long one)
    peaks, intervals = result.events["contact_peak_force"], result.events["contact_intervals"]
    assert len(peaks) == len(intervals) > 3
    assert max(peaks) == np.abs(result.series["R"]).max() > 1


def test_string_leaves_within_axial_elasticity(standard):
    case, result, motion, _ = standard
    e_max = float(case.bow.force(case.bow.draw_length))
    lead_axial = 2 * e_max * case.arrow.length / case.arrow.axial_stiffness
    lead = lead_axial + _max_shortening(result)
    dt = motion.events.t_l - result.events["t_l"]
    bound = lead / motion.exit_speed
    # the nock leads the centre of mass, which lags the rigid arrow (its draw length, hence E,
    # is smaller): either sign is possible, bounded by the lead (measured: t_l later than the
    # rigid one by 1.1 us, bound ~1e-5 s)
    assert abs(dt) <= bound, (dt, bound)


def test_exit_speed_within_axial_elasticity(standard):
    case, result, motion, _ = standard
    t, s = result.series["t"], result.series["s"]
    t_l, t_g = result.events["t_l"], result.events["t_g"]
    k_l = int(np.argmin(np.abs(t - t_l)))
    mean_speed = (s[-1] - s[k_l]) / (t_g - t_l)
    e_max = float(case.bow.force(case.bow.draw_length))
    lead = 2 * e_max * case.arrow.length / case.arrow.axial_stiffness + _max_shortening(result)
    # the mean nock speed after t_l is the centre of mass speed plus the change of the lead
    # over (t_g - t_l); the centre of mass cannot be faster than the rigid arrow (energy)
    tol = lead / (t_g - t_l)
    assert mean_speed == pytest.approx(motion.exit_speed, abs=tol)
    # kinetic energy of the forward motion at t_g against the rigid one: vibration energy is a
    # small part; 1 % covers it (measured 0.1 %)
    rigid = 0.5 * case.arrow.mass * motion.exit_speed**2
    assert result.energy["forward_kinetic"][-1] == pytest.approx(rigid, rel=1e-2)
    assert result.energy["work_E"][-1] == pytest.approx(rigid, rel=1e-2)


def test_unsupported_contact_is_refused():
    from bowarrow.errors import CaseError

    case = load_case("kooi1998-linear", ["grip.contact=rigid"])
    with pytest.raises(CaseError, match="not supported by the Exudyn model"):
        multibody.arrow.solve(case)


def test_unknown_option_is_refused():
    from bowarrow.errors import OptionError

    with pytest.raises(OptionError, match="unknown option 'n_elem'"):
        multibody.arrow.solve(load_case("kooi1998-linear"), n_elem=4)


@pytest.mark.parametrize("name, value", [("n_elements", 0), ("n_elements", 2.5), ("step", 0.0),
                                         ("step", -1e-5), ("step", float("nan")),
                                         ("spectral_radius", 1.5), ("newton_rtol", 0.0),
                                         ("axial_damping", -1.0), ("event_tol", 0.0),
                                         ("max_growth", 0.0), ("button", "plunger"),
                                         ("circle_radius", 0.0), ("circle_segments", 13),
                                         ("modified_newton", 1), ("newton_atol", 0.0),
                                         ("newton_max_iterations", 0)])
def test_option_out_of_range_is_refused(name, value):
    from bowarrow.errors import OptionError

    # refused before anything is built (no Exudyn run: each case takes milliseconds)
    with pytest.raises(OptionError, match=f"option {name} = "):
        multibody.arrow.solve(load_case("kooi1998-linear"), **{name: value})


def test_newton_failure_is_loud():
    from bowarrow.errors import SolverError

    # tolerances below round-off (an absolute one 1e-30 x the rounding bound) cannot be met:
    # the first step fails, with no adaptive cut
    with pytest.raises(SolverError, match=r"t = .* s .*Newton did not converge"):
        multibody.arrow.solve(load_case("kooi1998-linear"), newton_rtol=1e-20, newton_atol=1e-30)


def _relative_residual(result):
    """max |energy residual| over the peak lateral energy (the report's check)."""
    return float(np.max(np.abs(result.energy_residual())) / peak_lateral_energy(result))


def test_energy_balance_closes_with_the_axial_terms(standard):
    case, result, motion, axial = standard
    # supplied (work of E, fingers, slide) = stored (kinetic, bending, springs) + axial strain
    # energy + loss to the axial damping, against the peak lateral energy (0.056 J), the
    # quantity the balance tests. Measured: 1.8e-3 (1.0e-4 J), reached within the first steps
    # (the trapezoidal loss to the axial damping under-resolves the axial waves the sudden bow
    # force excites: 0 with axial_damping = 0) and then flat. The bound 3.5e-3 (2e-4 J) is
    # below each term it checks: the slide work 2.4e-3 J, the damping loss 3.0e-3 J, the peak
    # axial strain energy 4.4e-3 J, the finger work 0.011 J; leaving any out (or a wrong sign)
    # fails.
    assert _relative_residual(result) < EXUDYN_ENERGY_TOLERANCE == 3.5e-3
    assert result.energy["work_slide"][-1] == pytest.approx(2.4e-3, rel=0.1)
    assert axial["axial_damping_loss"][-1] == pytest.approx(3.0e-3, rel=0.1)
    assert result.energy["work_fingers"][-1] == pytest.approx(0.0109, rel=0.1)
    # after t_l the axial strain energy is gone (no bow force): measured 2e-8 J
    assert axial["axial_strain"][-1] < 1e-5 < 1e-3 < axial["axial_strain"].max()


def test_finger_work_stops_at_the_release(standard):
    """The fingers' work is split at t_r: the step after it adds nothing (the trapezoidal rule
    across the release carried half the force at t_r into that step, 1.2e-4 J, most of the
    residual's size and of the opposite sign to the rest)."""
    _, result, _, _ = standard
    work = result.energy["work_fingers"]
    k = int(np.flatnonzero(result.t == result.events["t_r"])[0])
    assert np.all(work[k:] == work[k]) and work[k] > work[k - 1]


def test_energy_balance_of_the_soft_arrow():
    # the soft arrow slides along the button under a larger force: work_slide 0.11 J (measured
    # 0.1107), fifty times the standard case's; the balance still closes to 1.2e-3 of its peak
    # lateral energy 0.19 J (measured 5.9e-4, 1.1e-4 J), so the slide term is computed right to
    # better than 0.2 %
    result = multibody.arrow.solve(load_case("easton-1514-soft"))
    assert result.energy["work_slide"][-1] == pytest.approx(0.11, rel=0.05)
    assert _relative_residual(result) < 1.2e-3


def test_finger_force_at_release_is_the_fingers_last():
    from multibody.arrow.integrate import DEFAULTS, run

    # the record at t_r ends the finger segment and starts the free one; the finger force
    # there is the left limit (fingers still on), the next record's is 0 (released)
    case = load_case("kooi1998-linear")
    _, runner, events, _ = run(case, dict(DEFAULTS))
    t, f = np.array(runner.times), np.array(runner.probed["finger"])
    k = int(np.flatnonzero(t == events["t_r"])[0])
    # measured -5.79, -5.83 N at the last two records; smooth: within 5 % of the one before
    assert f[k] == pytest.approx(f[k - 1], rel=0.05) and f[k] < -1
    assert np.all(f[k + 1:] == 0)


def test_buckling_arrow_is_refused():
    from bowarrow.errors import SolverError

    # Table 1's misprinted EI = 0.209 N m^2: Euler load 4.6 N against a 107 N launch force. The
    # arrow buckles: the nodal |Y| passes max_growth = 30 times y_r = 2.29 mm at the nock at
    # 4.797 ms (measured; FD: 3.726 ms, the large-deflection cable grows more slowly there, see
    # the lax run below); the message is the FD solver's (bowarrow.validity)
    case = load_case("table1-as-printed")
    with pytest.raises(SolverError, match=r"t = 4\.\d+ ms: Exudyn deflection \|y\| = .* times "
                                          r"the excitation amplitude 0.00229 m, above "
                                          r"max_growth = 30; it grows under the axial "
                                          r"compression .*Euler load pi\^2 EI/l\^2 = 4.59.* "
                                          r"buckles"):
        multibody.arrow.solve(case)
    # the guard is the option max_growth: with a lax one the run completes (so the test above
    # fails if the guard is gone), with max|y|/y_r above 30 (measured 65.8, 0.151 m = 22 % of l
    # by t_g: the geometrically nonlinear cable's post-buckling, where the linear FD model
    # reaches 8600)
    lax = multibody.arrow.solve(case, max_growth=100.0)
    assert np.abs(lax.field_y).max() > 30 * case.release.finger_offset


def test_a_run_ending_during_the_finger_release_keeps_the_fingers_and_reports_no_t_r():
    """model.end_time before t_r: the run ends on the fingers (no zero-length segment after it,
    which Exudyn could not solve), t_r/t_l/t_g are None as in the FD solver."""
    import fd_model.arrow
    import multibody.arrow
    from bowarrow.case_file import load_case

    case = load_case("kooi1998-linear", ["model.end_time=0.5 ms"])
    exu, fd = multibody.arrow.solve(case), fd_model.arrow.solve(case)
    for result in (exu, fd):
        assert [result.events[k] for k in ("t_r", "t_l", "t_g")] == [None, None, None]
        assert abs(result.t[-1] - 5e-4) < 1e-15
    # the nock is on the prescribed path until the end in both: the same y_nock there
    assert abs(exu.series["y_nock"][-1] - fd.series["y_nock"][-1]) < 1e-12


def test_centre_of_mass_speed_is_the_forward_impulse_over_the_mass(standard):
    """Forward momentum: the only forward external force is E on the nock (the point button
    pushes in Y only), so m v_cm(t) = int_0^t E dt with m = rho A l + m_g + m_s'. The trapezoidal
    impulse on the output times, with t_l a located step end, is exact up to O(dt^2 E''):
    measured 2e-8 of the final impulse, bound 1e-6; a wrong mass matrix, a missing rear mass or
    the nock's speed in its place miss it by > 1e-3. After t_l v_cm is constant (to rounding)."""
    case, result, _, _ = standard
    a = case.arrow
    mass = a.mass_per_length * a.length + a.head_mass + a.rear_mass
    t, e, v_cm = result.t, result.series["E"], result.series["v_cm"]
    impulse = np.concatenate(([0.0], np.cumsum(0.5 * (e[1:] + e[:-1]) * np.diff(t))))
    assert np.max(np.abs(mass * v_cm - impulse)) < 1e-6 * impulse[-1]
    assert np.max(np.abs(mass * result.series["v"] - impulse)) > 1e-3 * impulse[-1]
    after = t > result.events["t_l"]
    assert np.ptp(v_cm[after]) < 1e-9 * v_cm[-1]
