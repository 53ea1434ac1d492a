"""The shared rigid forward motion: closed form, tabulated bow, events and the finger path."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from bowarrow.case_file import load_case
from bowarrow.forward import ForwardMotion, table_motion


def integrate(case, t_end):
    """The same ODE, m_s s'' = E(l_n - s), integrated independently (Radau, tight tolerances)."""
    f, l_n, m = case.bow.force, case.bow.draw_length, case.arrow.mass

    def leaves(t, y):
        return y[0] - (l_n - case.bow.brace_height)

    leaves.terminal = True
    return solve_ivp(lambda t, y: [y[1], float(f(l_n - y[0])) / m], (0, t_end), [0, 0],
                     method="Radau", rtol=1e-11, atol=1e-14, events=leaves, dense_output=True)


def table_case(draw, force):
    return load_case("kooi1998-linear", {"bow.force_curve": "table",
                                         "bow.force_table": {"draw_length": list(draw),
                                                             "force": list(force)}})


def test_linear_bow_closed_form_matches_a_numerical_integration():
    case = load_case("kooi1998-linear")
    motion = ForwardMotion(case)
    sol = integrate(case, 0.05)
    t_l = sol.t_events[0][0]
    # Radau at rtol 1e-11 locates the event to ~1e-10 s; the closed form is exact.
    assert motion.events.t_l == pytest.approx(t_l, abs=1e-9)
    t = np.linspace(0, t_l, 50)
    s_num, v_num = sol.sol(t)
    s, v, _ = motion.state(t)
    assert np.max(np.abs(s - s_num)) < 1e-9   # m, of a 0.42 m stroke
    assert np.max(np.abs(v - v_num)) < 1e-7   # m/s, of a 49 m/s exit speed


def test_linear_bow_events_and_exit_speed_in_closed_form():
    case = load_case("kooi1998-linear")
    motion = ForwardMotion(case)
    w = math.sqrt(0.75 * 342 / 0.0185)            # omega = sqrt(eta_k k_xs / m_s)
    assert motion.events.t_l == pytest.approx(math.pi / (2 * w), rel=1e-14)
    assert motion.exit_speed == pytest.approx(w * 0.42, rel=1e-14)
    assert float(motion.s(motion.events.t_r)) == pytest.approx(0.0035, rel=1e-12)
    assert float(motion.s(motion.events.t_g)) == pytest.approx(0.645, rel=1e-12)
    assert float(motion.force(motion.events.t_l + 1e-6)) == 0.0
    assert motion.end_time == motion.events.t_g


@pytest.mark.parametrize("knots", [12, 1459])
def test_tabulated_linear_bow_reproduces_the_closed_form(knots):
    """PCHIP reproduces data on a straight line exactly, so a table of the linear bow on
    [l_0, l_n] is the harmonic motion s = (l_n - l_0)(1 - cos wt): the energy integral and its
    quadrature give it to rounding (on as many knots as kooi1998-modern's table too)."""
    case = load_case("kooi1998-linear")
    draw = np.linspace(case.bow.brace_height, case.bow.draw_length, knots)
    tab = ForwardMotion(table_case(draw, case.bow.force(draw)))
    exact = ForwardMotion(case)
    for name in ("t_r", "t_l", "t_g"):
        assert getattr(tab.events, name) == pytest.approx(getattr(exact.events, name),
                                                          rel=1e-14, abs=1e-17)
    t = np.concatenate([np.linspace(0, 1e-4, 501), np.linspace(0, exact.events.t_g, 5001)])
    s, v, a = tab.state(t)
    s0, v0, a0 = exact.state(t)
    assert np.max(np.abs(s - s0)) < 1e-14                     # m, of a 0.42 m stroke
    assert np.max(np.abs(v - v0)) < 1e-11                     # m/s, of 49.5 m/s (SPLIT_TOL)
    assert np.max(np.abs(a - a0)) < 1e-9                      # m/s^2, of 5800 m/s^2
    assert tab.exit_speed == pytest.approx(exact.exit_speed, rel=1e-14)
    s_work = np.linspace(0, 0.5, 101)
    assert np.max(np.abs(tab.work(s_work) - exact.work(s_work))) < 1e-12   # J, of 22.6 J


def test_tabulated_motion_against_a_tight_numerical_integration():
    """kooi1998-modern's 1459-knot PCHIP table: DOP853 at rtol 1e-13 (an independent
    integration of the ODE) agrees on t_l to 1e-11 s and on s(t), v(t) to its own accuracy."""
    case = load_case("kooi1998-modern")
    f, l_n, m = case.bow.force, case.bow.draw_length, case.arrow.mass

    def leaves(t, y):
        return y[0] - (l_n - case.bow.brace_height)

    leaves.terminal = True
    sol = solve_ivp(lambda t, y: [y[1], f(l_n - y[0]) / m], (0, 0.05), [0, 0],
                    method="DOP853", rtol=1e-13, atol=1e-16, events=leaves, dense_output=True)
    motion = ForwardMotion(case)
    t_l = sol.t_events[0][0]
    assert abs(motion.events.t_l - t_l) < 1e-11
    t = np.linspace(0, t_l, 2001)
    s_ref, v_ref = sol.sol(t)
    s, v, _ = motion.state(t)
    assert np.max(np.abs(s - s_ref)) < 2e-10                  # m
    assert np.max(np.abs(v - v_ref)) < 2e-7                   # m/s, of 50.5 m/s
    assert float(motion.s(motion.time_at(0.1))) == pytest.approx(0.1, abs=1e-15)


def test_tabulated_work_is_the_integral_of_the_pchip():
    """work(s) against scipy's own antiderivative of the same PCHIP, and the exit speed its
    energy: m v^2/2 = int_{l_0}^{l_n} E dD."""
    from scipy.interpolate import PchipInterpolator

    case = load_case("kooi1998-modern")
    bow = case.bow
    prim = PchipInterpolator(np.asarray(bow.force.draw_length),
                             np.asarray(bow.force.force)).antiderivative()
    motion = ForwardMotion(case)
    s = np.linspace(0, bow.draw_length - bow.brace_height, 997)
    exact = prim(bow.draw_length) - prim(bow.draw_length - s)
    assert np.max(np.abs(motion.work(s) - exact)) < 1e-12 * exact[-1]
    assert 0.5 * case.arrow.mass * motion.exit_speed**2 == pytest.approx(exact[-1], rel=1e-13)


def test_tabulated_motion_is_built_once_per_table():
    case = load_case("kooi1998-modern")
    bow = case.bow
    first = table_motion(bow.force, bow.draw_length, case.arrow.mass)
    assert table_motion(load_case("kooi1998-modern").bow.force, bow.draw_length,
                        case.arrow.mass) is first


def test_tabulated_nonlinear_bow_against_numerical_integration_and_energy():
    case = load_case("kooi1998-linear")
    l_0, l_n = case.bow.brace_height, case.bow.draw_length
    draw = np.linspace(l_0, l_n, 400)
    force = 250 * np.sqrt((draw - l_0) / (l_n - l_0))   # a curve with a steep start, PCHIP-smooth
    tcase = table_case(draw, force)
    motion = ForwardMotion(tcase)
    sol = integrate(tcase, 0.05)
    assert motion.events.t_l == pytest.approx(sol.t_events[0][0], rel=1e-7)
    # Energy: exit kinetic energy = area under E(D) (trapezoid of a fine table, ~1e-5 relative).
    work = np.trapezoid(tcase.bow.force(np.linspace(l_0, l_n, 200001)), np.linspace(l_0, l_n, 200001))
    assert 0.5 * tcase.arrow.mass * motion.exit_speed**2 == pytest.approx(work, rel=1e-5)


@pytest.mark.parametrize("shape", ["linear", "smooth"])
def test_finger_path_reaches_the_offset_and_its_rates_are_its_derivatives(shape):
    case = load_case("kooi1998-linear", {"release.finger_path": shape})
    motion = ForwardMotion(case)
    t_r = motion.events.t_r
    y, _, _ = motion.nock_path(t_r * (1 - 1e-12))
    assert float(y) == pytest.approx(-0.00229, rel=1e-9)
    t = np.linspace(0.05, 0.95, 7) * t_r
    dt = 1e-9
    _, yd, ydd = motion.nock_path(t)
    yp, ydp, _ = motion.nock_path(t + dt)
    ym, ydm, _ = motion.nock_path(t - dt)
    # central differences, error O(dt^2 y''') far below these tolerances
    assert np.allclose((yp - ym) / (2 * dt), yd, rtol=1e-6)
    assert np.allclose((ydp - ydm) / (2 * dt), ydd, rtol=1e-4, atol=1e-3)


def test_no_force_keeps_the_arrow_at_rest():
    case = load_case("kooi1998-linear", {"bow.force_curve": "none", "model.end_time": 0.01})
    motion = ForwardMotion(case)
    assert motion.events.t_l == math.inf and motion.events.t_g == math.inf
    assert np.all(motion.s([0.0, 0.005, 0.01]) == 0)
    assert motion.end_time == 0.01


@pytest.mark.parametrize("overrides", [{}, {"release.finger_path": "smooth"},
                                       {"bow.force_curve": "table", "bow.force_table": {
                                           "draw_length": [0.2, 0.4, 0.5, 0.65],
                                           "force": [0.0, 80.0, 110.0, 150.0]}}])
def test_scalar_fast_path_equals_the_vector_one(overrides):
    motion = ForwardMotion(load_case("kooi1998-linear", overrides))
    for t in (0.0, 0.3 * motion.events.t_r, motion.events.t_r, 0.007, motion.events.t_l, 0.016):
        s, v, a = (float(q) for q in motion.state(t))
        # same formulas, scalar libm against numpy: equal to a few ulps
        assert motion.at(t) == pytest.approx((s, v, a, float(motion.force(t))), rel=1e-13, abs=1e-13)
        if t <= motion.events.t_r:
            assert motion.nock_at(t) == pytest.approx(float(motion.nock_path(t)[0]), rel=1e-13)


def test_tabulated_bow_scalar_path_is_the_pchip_of_the_array_path():
    """The ODE's per-call float path evaluates the same PCHIP pieces (Horner in Python): equal
    to the array path to round-off (1e-13 of the peak) everywhere, knots, clipping and the
    zero below the brace height included."""
    bow = load_case("kooi1998-modern").bow.force
    d = np.concatenate([np.linspace(0.0, 1.0, 20001), np.asarray(bow.draw_length)])
    array = bow(d)
    scalar = np.array([bow(float(x)) for x in d])
    assert np.abs(scalar - array).max() <= 1e-13 * array.max()
    assert bow(0.1) == 0.0 and bow(float(bow.brace_height)) == 0.0
