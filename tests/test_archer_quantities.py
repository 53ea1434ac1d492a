"""The archer's quantities of bowarrow.quantities (clearance, gap and nock velocity at t_g, the
nock-force jump at t_l, the peak bending strain) on made-up results with answers by hand, and
the peak strain of an FD run against its own refinement."""

import math

import numpy as np
import pytest
from synthetic import synthetic_result

import fd_model.arrow
from bowarrow.case_file import load_case
from bowarrow.forward import ForwardMotion
from bowarrow.quantities import QUANTITIES, clearance, curvature, values

ARCHER = ("clearance", "gap_t_g", "v_nock_lateral_t_g", "nock_force_jump_t_l", "peak_strain")
W = 500.0                 #: the made-up field's angular frequency [rad/s]
A = 1e-3                  #: its amplitude [m]


def sine_result(n=2001):
    """y(x, t) = A sin(pi x / l) sin(W t) + A (1 - x/l) sin(W t)/2 on n times, with t_l and t_g."""
    case = load_case("kooi1998-linear")
    motion = ForwardMotion(case)
    base = synthetic_result(case)
    t = np.linspace(0.0, motion.end_time, n)
    t = np.sort(np.append(t, math.pi / (2 * W)))            # the peak of sin(W t) sampled
    x, l = base.field_x, case.arrow.length
    shape = np.sin(np.pi * x / l) + 0.5 * (1 - x / l)       # linear part: no curvature
    field = A * shape[None, :] * np.sin(W * t)[:, None]
    series = {k: np.interp(t, base.t, v) for k, v in base.series.items()}
    series.update(t=t, y_nock=field[:, 0], y_head=field[:, -1],
                  x_contact=motion.contact_point(t), R=np.zeros_like(t))
    events = {"t_l": motion.events.t_l, "t_g": motion.events.t_g, "contact_intervals": []}
    return synthetic_result(case, series=series, field_t=t, field_y=field, events=events)


def test_every_archer_quantity_is_registered_with_its_unit():
    units = {name: QUANTITIES[name].unit for name in ARCHER}
    assert units == {"clearance": "m", "gap_t_g": "m", "v_nock_lateral_t_g": "m/s",
                     "nock_force_jump_t_l": "N", "peak_strain": "1"}
    assert set(ARCHER) <= set(values(sine_result()))


def test_values_by_hand():
    res = sine_result()
    case, t_l, t_g = res.case, res.events["t_l"], res.events["t_g"]
    got = values(res)
    y_nock = lambda t: 0.5 * A * math.sin(W * t)             # shape(0) = 1/2
    # k_n y(0, t_l), linear interpolation on 9 us steps: error <= dt^2 W^2 A / 16 = 1.3e-9 m
    assert got["nock_force_jump_t_l"] == pytest.approx(
        case.bow.lateral_efficiency * case.bow.lateral_stiffness * y_nock(t_l), abs=1e-6)
    # -(sigma y(0, t_g) + y_p)
    assert got["gap_t_g"] == pytest.approx(
        -(case.grip.side * y_nock(t_g) + case.grip.button_protrusion), abs=2e-9)
    # dy(0, t)/dt = A W cos(W t) / 2; second-order differences: ~ dt^2 W^3 A / 12 = 7e-7 m/s
    assert got["v_nock_lateral_t_g"] == pytest.approx(0.5 * A * W * math.cos(W * t_g), abs=1e-5)
    # max |y''| d/2 = A (pi/l)^2 d/2 at x = l/2, t = pi/(2W); the spline's O(h^2) at 65 points:
    # relative (pi h / l)^2 / 12 = 2e-4
    exact = A * (math.pi / case.arrow.length) ** 2 * case.arrow.outer_diameter / 2
    assert got["peak_strain"] == pytest.approx(exact, rel=5e-4)
    assert got["clearance"] == clearance(res)["clearance"]


def test_without_the_events_the_quantities_do_not_exist():
    res = sine_result()
    gone = synthetic_result(res.case, series=res.series, field_t=res.field_t, field_y=res.field_y,
                            events={"contact_intervals": []})
    got = values(gone)
    for name in ("gap_t_g", "v_nock_lateral_t_g", "nock_force_jump_t_l"):
        assert math.isnan(got[name]), name
    assert math.isfinite(got["peak_strain"])      # over the run: needs no event


def test_curvature_of_a_straight_arrow_is_zero_and_stride_must_end_on_the_grid():
    res = sine_result(n=41)
    straight = synthetic_result(res.case, series=res.series, field_t=res.field_t,
                                field_y=np.outer(np.ones_like(res.field_t), 1e-3 * res.field_x),
                                events=res.events)
    assert np.max(np.abs(curvature(straight))) < 1e-12
    with pytest.raises(ValueError, match="stride 3"):
        curvature(res, stride=3)


def test_fd_peak_strain_against_its_refinement():
    """The standard case's peak strain at FD's defaults (N = 128, 10 us) against N = 256 and
    5 us: the solver's discretization error of the number, and the spline's (stride 2)."""
    case = load_case("kooi1998-linear")
    coarse = fd_model.arrow.solve(case)
    fine = fd_model.arrow.solve(case, n_intervals=256, dt=5e-6)
    a, b = values(coarse)["peak_strain"], values(fine)["peak_strain"]
    assert 1e-3 < a < 2e-3                                     # 1.28e-3 at the defaults
    assert a == pytest.approx(b, rel=0.01)
    spline = abs(np.max(np.abs(curvature(coarse))) - np.max(np.abs(curvature(coarse, 2)))) / 3
    assert spline < 0.003 * np.max(np.abs(curvature(coarse)))


def test_median_crossing_nearest_t_l_and_the_clearance_of_a_contact_held_to_t_g():
    from bowarrow.quantities import archer_clearance, median_crossing

    res = sine_result()
    t_l = res.events["t_l"]
    # y(0, t) = A sin(W t)/2 crosses zero at t = k pi / W; the one nearest t_l
    nearest = round(t_l * W / math.pi) * math.pi / W
    assert median_crossing(res) == pytest.approx(nearest, abs=1e-8)
    held = synthetic_result(res.case, series=res.series, field_t=res.field_t,
                            field_y=res.field_y, events=dict(res.events, t_f=res.events["t_g"]))
    assert archer_clearance(held) == 0.0
