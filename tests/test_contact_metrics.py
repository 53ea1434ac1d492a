"""The grip metrics of comparisons.studies.metrics and bowarrow.quantities on made-up results with hand-computed answers."""

import math

import numpy as np
import pytest
from synthetic import synthetic_result

from bowarrow.case_file import load_case
from bowarrow.forward import ForwardMotion
from bowarrow.quantities import button_gap, clearance, rate_at, value_at
from comparisons.studies.metrics import contact_impulse, fitted_power

T1, T2, T3 = 0.002, 0.005, 0.009        #: a half-sine pulse of R on [T1, T2], a second on [T2', T3]


def pulse_result(n=4001):
    """R = -A sin(pi (t - T1)/(T2 - T1)) on [T1, T2] and -B sin(...) on [0.006, T3], else 0."""
    case = load_case("kooi1998-linear")
    base = synthetic_result(case)
    t = np.linspace(0.0, 0.012, n)
    force = np.zeros_like(t)
    for (a, b), amp in (((T1, T2), 2.0), ((0.006, T3), 0.5)):
        inside = (t >= a) & (t <= b)
        force[inside] = -amp * np.sin(np.pi * (t[inside] - a) / (b - a))
    series = {k: np.interp(t, base.t, v) for k, v in base.series.items()}
    series["t"], series["R"] = t, force
    return synthetic_result(case, series=series,
                            events={"contact_intervals": [[T1, T2], [0.006, T3]]})


def test_impulse_of_half_sine_pulses():
    imp = contact_impulse(pulse_result())
    # int_0^D A sin(pi t/D) dt = 2 A D / pi
    exact = [2 * 2.0 * (T2 - T1) / math.pi, 2 * 0.5 * (T3 - 0.006) / math.pi]
    # trapezoid on a 3 us grid (1000 and 1000 samples a pulse): relative error ~ (pi/1000)^2/12
    # = 8e-7, plus the kinks at the pulse ends falling between samples (< 1e-5 relative)
    assert imp["intervals"] == pytest.approx(exact, rel=2e-5)
    assert imp["total"] == pytest.approx(sum(exact), rel=2e-5)


def test_impulse_none_without_a_contact_force():
    res = synthetic_result()
    series = dict(res.series, R=np.full_like(res.t, np.nan))
    assert contact_impulse(synthetic_result(series=series)) is None


def test_value_and_rate_at_an_instant():
    res = synthetic_result()
    t = np.sort(np.concatenate((np.linspace(0, 0.0179, 900), [0.01, 0.0100001])))  # uneven steps
    w = 700.0
    series = {k: np.interp(t, res.t, v) for k, v in res.series.items()}
    series["t"], series["y_nock"] = t, 1e-3 * np.sin(w * t)
    res = synthetic_result(series=series)
    # linear interpolation: error <= dt^2/8 w^2 1e-3 = 2.5e-8 m at dt = 2e-5 s
    assert value_at(res, "y_nock", 0.0123) == pytest.approx(1e-3 * math.sin(w * 0.0123), abs=3e-8)
    # at the last sample (one-sided second-order differences, dt = 2e-5 s): error
    # ~ dt^2 w^3 1e-3 / 3 = 4.6e-5 m/s of 0.7 m/s
    end = t[-1]
    assert rate_at(res, "y_nock", end) == pytest.approx(1e-3 * w * math.cos(w * end), abs=1e-4)
    # an interior instant: central differences, error ~ dt^2 w^3 1e-3 / 6
    assert rate_at(res, "y_nock", 0.007) == pytest.approx(1e-3 * w * math.cos(w * 0.007), abs=5e-5)
    assert value_at(res, "y_nock", None) is None and rate_at(res, "y_nock", None) is None
    # outside the series: no extrapolation, no clamping to the end values
    for when in (-1e-6, end + 1e-6):
        assert value_at(res, "y_nock", when) is None and rate_at(res, "y_nock", when) is None


def field_result(protrusion=0.0, t_f=0.011):
    """y(x, t) = a(t) sin(pi x / l) + c(t): y'' = 0 at both ends, so the natural spline is
    consistent; the gap at the button is known in closed form."""
    case = load_case("kooi1998-linear", {"grip.button_protrusion": protrusion})
    motion = ForwardMotion(case)
    t_g = motion.events.t_g
    t = np.linspace(0.0, t_g, 600)
    s, v, _ = motion.state(t)
    x = np.linspace(0, case.arrow.length, 65)
    a = 4e-3 * np.sin(2 * np.pi * t / t_g)            # a moves the button point back and forth
    c = -1e-3 * np.ones_like(t)
    field = a[:, None] * np.sin(np.pi * x / case.arrow.length)[None, :] + c[:, None]
    x_gamma = motion.contact_point(t)
    series = {"t": t, "s": s, "v": v, "v_cm": v, "E": motion.force(t), "y_nock": field[:, 0],
              "y_head": field[:, -1], "R": np.zeros_like(t), "x_contact": x_gamma}
    res = synthetic_result(case, series=series, field_t=t, field_y=field,
                           events={"t_f": t_f, "t_g": t_g, "contact_intervals": [[0.0, t_f]]})
    exact = -(a * np.sin(np.pi * x_gamma / case.arrow.length) + c + protrusion)   # side +y
    return res, t, exact


def test_gap_of_a_known_field():
    res, t, exact = field_result()
    tg, gap = button_gap(res)
    assert np.array_equal(tg, t)
    # natural spline of a*sin + c on h = l/64: error <= 5/384 h^4 max|y''''| = 5/384 (pi/64)^4
    # x 4 mm = 3e-10 m (plus the end correction of the natural spline, same order)
    assert np.max(np.abs(gap - exact)) < 1e-9


def test_gap_at_t_g_and_the_spline_error_estimate():
    res, t, exact = field_result(protrusion=0.4e-3)
    out = clearance(res)
    assert out["window"] == [0.011, res.events["t_g"]]
    # gap at t_g: x_gamma = 0, y = c = -1 mm, so g = -(-1 mm + 0.4 mm) = 0.6 mm
    assert out["gap_t_g"] == pytest.approx(0.6e-3, abs=1e-12)
    # the error estimate is of the order of the true spline error (3e-10 m), not far above it
    assert 0 < out["interpolation_error"] < 1e-9


def translated_result(gap_of_u, t_f=0.005, n=600, events=None):
    """The arrow translated sideways, y(x, t) = -G(u) with u = (t - t_f)/(t_g - t_f): y'' = 0,
    so the spline is exact and the gap at the button is G(u) (side +y, no protrusion)."""
    case = load_case("kooi1998-linear")
    motion = ForwardMotion(case)
    t_g = motion.events.t_g
    t = np.linspace(0.0, t_g, n)
    s, v, _ = motion.state(t)
    gap = gap_of_u((t - t_f) / (t_g - t_f))
    field = -gap[:, None] * np.ones(65)[None, :]
    series = {"t": t, "s": s, "v": v, "v_cm": v, "E": motion.force(t), "y_nock": field[:, 0],
              "y_head": field[:, -1], "R": np.zeros_like(t), "x_contact": motion.contact_point(t)}
    events = {"t_f": t_f, "t_g": t_g, "contact_intervals": [[0.0, t_f]]} | (events or {})
    return synthetic_result(case, series=series, field_t=t, field_y=field, events=events), t_g


def test_clearance_is_the_dip_after_the_first_maximum():
    # G(u) = 1 mm (u + 0.2 sin(3 pi u)) rises from t_f, has its first maximum where
    # cos(3 pi u) = -1/(0.6 pi), u1 = (pi - acos(1/(0.6 pi)))/(3 pi), dips to its minimum at
    # u2 = (pi + acos(1/(0.6 pi)))/(3 pi), rises to a second maximum and ends at G(1) = 1 mm,
    # above the dip: the clearance is G(u2)
    res, t_g = translated_result(lambda u: 1e-3 * (u + 0.2 * np.sin(3 * np.pi * u)))
    c = math.acos(1 / (0.6 * math.pi))
    u1, u2 = (math.pi - c) / (3 * math.pi), (math.pi + c) / (3 * math.pi)
    dip = 1e-3 * (u2 + 0.2 * math.sin(3 * math.pi * u2))                     # 0.2712 mm
    out = clearance(res)
    span, du = t_g - 0.005, 1 / 429          # ~429 samples in (t_f, t_g]
    # the sampled minimum: at most G''/2 (du/2)^2 = 1 mm x 0.2 (3 pi)^2 / 8 du^2 = 1.2e-8 m low
    assert out["clearance"] == pytest.approx(dip, abs=2e-8)
    assert out["t_clearance"] == pytest.approx(0.005 + u2 * span, abs=du * span)
    assert out["t_star"] == pytest.approx(0.005 + u1 * span, abs=du * span)
    assert out["clearance"] > 0.25e-3        # far above the first samples after t_f (~2 um)


def test_clearance_of_a_gap_that_only_rises_is_the_gap_at_t_g():
    res, t_g = translated_result(lambda u: 2e-3 * u ** 2)
    out = clearance(res)
    # g(t_g) = 2 mm x 1^2; the old sampled minimum gave g at the first sample, 2 mm (du)^2 = 1e-8
    assert out["clearance"] == pytest.approx(2e-3, abs=1e-12) == out["gap_t_g"]
    assert out["t_clearance"] == out["t_star"] == pytest.approx(t_g, abs=1e-15)


def test_clearance_without_contact_starts_at_zero():
    # no t_f: the minimum over [0, t_g] of G(u) = 1 mm (u^2 - 0.25), u from -t_f/(t_g - t_f):
    # at u = 0 (t = 5 ms), -0.25 mm: the arrow passes 0.25 mm into the button's place
    res, t_g = translated_result(lambda u: 1e-3 * (u ** 2 - 0.25),
                                 events={"t_f": None, "contact_intervals": []})
    out = clearance(res)
    assert out["window"][0] == 0.0 and out["t_star"] == 0.0
    assert out["clearance"] == pytest.approx(-0.25e-3, abs=1e-8)    # (du/2)^2 x 1 mm off at most
    assert "no contact" in out["note"]


def test_no_window_when_the_contact_holds_to_t_g():
    res, _, _ = field_result()
    res.events["t_f"] = res.events["t_g"]
    out = clearance(res)
    assert out["clearance"] is None and out["t_star"] is None
    assert "holds until t_g" in out["note"] and out["gap_t_g"] is not None


def test_a_run_ended_in_contact_before_t_g():
    # model.end_time before t_g: no t_g, the contact lasts to the last sample (t_f = t[-1])
    res, _, _ = field_result()
    res.events.update(t_f=float(res.t[-1]), t_g=None)
    out = clearance(res)
    assert out["clearance"] is None and out["gap_t_g"] is None
    assert "model.end_time" in out["note"] and "holds until t_g" not in out["note"]


def test_fitted_power():
    k = np.array([1e3, 1e4, 1e5])
    assert fitted_power(k, 3 * k ** -1.5) == pytest.approx(-1.5, abs=1e-12)
    assert math.isnan(fitted_power([1.0], [2.0]))
