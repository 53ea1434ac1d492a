"""The Exudyn model's case options and button alternatives (each a short launch, ~0.5 s)."""

import numpy as np
import pytest

import fd_model.arrow
import multibody.arrow
from bowarrow.case_file import load_case
from bowarrow.errors import CaseError


def test_offset_release_and_hinged_head():
    case = load_case("kooi1998-linear", ["release.kind=offset", "release.offset=-0.018",
                                         "model.head=hinged", "grip.contact=bilateral"])
    result = multibody.arrow.solve(case)
    x, b, l = result.field_x, -0.018, case.arrow.length
    # Pekalski's initial shape exactly at the material points (a rigid turn about the nock)
    assert np.allclose(result.field_y[0], b * (x - l) / l, atol=1e-12)
    assert np.all(result.series["y_head"] == 0)          # hinged: head Y held at 0
    assert result.events["t_r"] is None                  # no finger release
    # the turned arrow is unstrained: no axial force at t = 0, so the nock starts at X = 0
    assert result.series["s"][0] == 0


def test_no_contact_gives_no_force():
    result = multibody.arrow.solve(load_case("kooi1998-linear", ["grip.contact=none"]))
    assert np.all(result.series["R"] == 0)
    assert result.events["contact_intervals"] == [] and result.events["t_f"] is None


def test_button_side_sets_the_sign_of_the_force():
    minus = multibody.arrow.solve(load_case("kooi1998-linear", ["grip.side=-y"]))
    assert np.all(minus.series["R"] >= 0) and minus.series["R"].max() > 0
    bilateral = multibody.arrow.solve(load_case("kooi1998-linear", ["grip.contact=bilateral"]))
    assert bilateral.series["R"].min() < 0 < bilateral.series["R"].max()


def test_end_time_runs_past_the_grip():
    case = load_case("kooi1998-linear", ["model.end_time=0.02"])
    result = multibody.arrow.solve(case)
    t = result.series["t"]
    assert t[-1] == pytest.approx(0.02, abs=1e-12)
    after = t > result.events["t_g"] + 1e-9
    assert np.all(np.isnan(result.series["x_contact"][after]))
    assert np.all(result.series["R"][after] == 0)


def _y_at_button(result):
    """sigma*Y of the material point at X_g, from the result's own field and x_contact (linear
    interpolation on the 65-point grid: error ~ h^2 y''/8 < 1e-5 m, far below 0.1 r = 1 mm)."""
    x_c = result.series["x_contact"]
    y = np.array([np.interp(xc, result.field_x, fy) if np.isfinite(xc) else np.nan
                  for xc, fy in zip(x_c, result.field_y)])
    return result.case.grip.side * y


def test_circle_cable_button_pushes_whenever_the_arrow_is_on_its_side():
    case = load_case("kooi1998-linear")
    circle = multibody.arrow.solve(case, button="circle-cable")
    radius = circle.settings["circle_radius_m"]
    assert circle.settings["button"] == "ObjectContactFrictionCircleCable2D"
    assert radius == 0.01
    gap, r = _y_at_button(circle), circle.series["R"]
    # the arrow reaches the button's side by millimetres (measured 2.3 mm): a real contact
    assert np.nanmax(gap) > 1e-3
    # whenever the arrow is on the button's side by more than 0.1 r (where the circle, centred
    # at sigma*r, surely touches it), the force is not zero and pushes back (R <= 0, side +y);
    # with a radius below the penetration the arrow passed through and R was 0 here
    deep = gap > 0.1 * radius
    assert np.any(deep)
    assert np.all(r[deep] < 0)
    assert np.all(r <= 0)
    # the contact intervals contain every deep record
    t = circle.t
    inside = np.zeros_like(deep)
    for on, off in circle.events["contact_intervals"]:
        inside |= (t >= on) & (t <= off)
    assert np.all(inside[deep])
    # the contact switches converged (Exudyn's discontinuous iteration: one a step at least)
    assert circle.counters["discontinuous_iterations"] >= circle.counters["steps"]


def test_circle_smaller_than_the_penetration_is_refused():
    from bowarrow.errors import SolverError

    # r = 1 mm against a penetration of ~3 mm: the arrow passes through the circle
    with pytest.raises(SolverError, match=r"t = .* s: .*beyond the circle radius 1 mm"):
        multibody.arrow.solve(load_case("kooi1998-linear"), button="circle-cable", circle_radius=1e-3)


def test_circle_cable_button_only_unilateral():
    with pytest.raises(Exception, match="unilateral"):
        multibody.arrow.solve(load_case("kooi1998-linear", ["grip.contact=bilateral"]),
                        button="circle-cable")


def test_unsettled_contact_switch_is_an_error(monkeypatch):
    from bowarrow.errors import SolverError
    from multibody.arrow import integrate

    # one discontinuous iteration with a tolerance that cannot be met at once: Exudyn's default
    # (ignoreMaxIterations) would accept the step silently; here it must fail, naming the time
    monkeypatch.setitem(integrate.DISCONTINUOUS, "maxIterations", 1)
    with pytest.raises(SolverError, match=r"t = .* s .*contact switches did not settle"):
        multibody.arrow.solve(load_case("kooi1998-linear"), button="circle-cable")


def _no_bow_force(axial_force):
    return load_case("kooi1998-linear", {"bow.force_curve": "none", "release.kind": "offset",
                                         "release.offset": -1e-3, "grip.contact": "none",
                                         "model.end_time": 5e-3,
                                         "model.axial_force": axial_force})


def test_axial_force_off_is_refused_with_a_bow_force():
    with pytest.raises(CaseError, match=r"model.axial_force = False .*bow.force_curve = 'none'"):
        multibody.arrow.solve(load_case("kooi1998-linear", ["model.axial_force=false"]))


def test_axial_force_off_is_accepted_without_a_bow_force():
    """With E = 0 the axial force H = -(rho A (l - x) + m_g) E / m_s vanishes, so the switch
    makes no difference: the run equals the one with the switch on, and it follows the FD
    reference's free vibration with H = 0 (Pekalski's offset line, no button) to a small
    fraction of the offset b = -1 mm."""
    off = multibody.arrow.solve(_no_bow_force(False))
    on = multibody.arrow.solve(_no_bow_force(True))
    assert np.array_equal(off.series["y_nock"], on.series["y_nock"])
    fd = fd_model.arrow.solve(_no_bow_force(False))
    y_fd = np.interp(off.t, fd.t, fd.series["y_nock"])
    assert np.max(np.abs(off.series["y_nock"] - y_fd)) < 1e-2 * 1e-3
