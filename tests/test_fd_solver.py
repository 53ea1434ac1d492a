"""The FD solver on the standard case and its variants: energy balance, events, contact, mirror
symmetry, boundary conditions, the comparison with Pękalski's modal solution, and failures."""

import dataclasses
import math
import re
from types import SimpleNamespace

import numpy as np
import pytest

import fd_model.arrow
from bowarrow.case_file import load_case
from bowarrow.errors import OptionError, SolverError
from bowarrow.forward import ForwardMotion
from fd_model.arrow.discretization import BeamGrid
from fd_model.arrow.solver import MAX_GROWTH, MAX_SLOPE, _Run


@pytest.fixture(scope="module")
def standard():
    return fd_model.arrow.solve(load_case("kooi1998-linear"))


def _lateral_scale(result):
    return max(np.abs(result.energy[k]).max() for k in ("lateral_kinetic", "bending"))


# -- energy ---------------------------------------------------------------------------------
@pytest.mark.parametrize("overrides", [
    {"grip.contact": "none"},
    {"grip.contact": "none", "model.head": "hinged", "model.axial_force": False,
     "release.kind": "offset", "release.offset": -0.018},
])
def test_energy_balance_exact_without_contact(overrides):
    # Without the button every work term is the scheme's own trapezoidal work, and the
    # trapezoidal rule conserves the discrete energy exactly: only rounding is left. 1e-9 J is
    # 3e-8 of the lateral energy (~0.03 J) and 4e-11 of the forward energy (~23 J).
    result = fd_model.arrow.solve(load_case("kooi1998-linear", overrides))
    assert np.abs(result.energy_residual()).max() < 1e-9


def test_energy_balance_standard_case_shrinks(standard):
    # With the unilateral button the slide work is an independent trapezoidal quadrature of
    # R y'(x_gamma) ds/dt, so the residual is its O(dt^2) error: below 1e-5 of the lateral
    # energy at the default resolution, and ~4x smaller at half h and dt (window [3, 5]).
    case = load_case("kooi1998-linear")
    coarse = fd_model.arrow.solve(case, 64, 2e-5)
    fine = fd_model.arrow.solve(case, 256, 5e-6)
    r0, r1, r2 = (np.abs(r.energy_residual()).max() for r in (coarse, standard, fine))
    assert r1 < 1e-5 * _lateral_scale(standard)
    assert 3 < r0 / r1 < 5 and 3 < r1 / r2 < 5, (r0, r1, r2)


def independent_terms(result):
    """The bending energy 1/2 int EI y''^2 dx and the axial work -int int H y' ydot' dx dt [J]
    from the output field (65 points, h_out = l/64) and the case's EI, rho A, m_g, m_s, E(t),
    without the solver's matrices: y'' by the three-point stencil of the output grid with y'' = 0
    at the ends, the trapezoidal rule in x; H = -(rho A (l - x) + m_g) E/m_s at the cell midpoints
    of the output grid and at mid-step times, y' by cell differences, the time integral of
    H d(y'^2/2) by the midpoint rule."""
    case, arrow = result.case, result.case.arrow
    x = result.field_x
    dx = x[1] - x[0]
    y, t = result.field_y, result.t
    kappa = np.zeros_like(y)
    kappa[:, 1:-1] = (y[:, :-2] - 2 * y[:, 1:-1] + y[:, 2:]) / dx**2
    weight = np.full(len(x), dx)
    weight[[0, -1]] = dx / 2
    bending = 0.5 * arrow.bending_stiffness * np.sum(weight * kappa**2, axis=1)
    mid = (x[1:] + x[:-1]) / 2
    eta = -(arrow.mass_per_length * (arrow.length - mid) + arrow.head_mass) / arrow.mass
    h_force = ForwardMotion(case).force((t[1:] + t[:-1]) / 2)[:, None] * eta
    if not case.model.axial_force:
        h_force = 0 * h_force
    slope = np.diff(y, axis=1) / dx
    d_work = -np.sum(h_force * (slope[1:] + slope[:-1]) / 2 * np.diff(slope, axis=0), axis=1) * dx
    return bending, np.concatenate([[0.0], np.cumsum(d_work)])


def test_energy_balance_with_independent_terms(standard):
    # The balance with the bending energy and the axial work from the output field (see
    # independent_terms): it detects an operator error the scheme's own balance cannot (EI
    # halved or H times -3 inside BeamGrid close that balance to 1e-8). The independent terms
    # carry the output grid's error (h_out = 2h at N = 128, O(h_out^2)): measured 9e-4 of the peak
    # bending energy and 1.4e-4 of the peak axial work; bounds 3e-3 and 1e-3, and 3e-3 of the
    # lateral energy for the residual (a halved EI gives ~0.5, H times -3 ~4 of the axial work).
    e = standard.energy
    bending, axial = independent_terms(standard)
    assert np.abs(bending - e["bending"]).max() < 3e-3 * e["bending"].max()
    assert np.abs(axial - e["work_axial"]).max() < 1e-3 * np.abs(e["work_axial"]).max()
    mixed = dataclasses.replace(standard, energy={**e, "bending": bending, "work_axial": axial})
    assert np.abs(mixed.energy_residual()).max() < 3e-3 * _lateral_scale(standard)


def test_button_energy_frozen_at_t_g():
    # easton-1514-soft leaves the button pressed at t_g (R = -8.1 N, 0.053 J in the spring):
    # the button keeps that energy, so a run past t_g keeps the balance it had before (dropping
    # it made the residual jump from 1e-6 J to 0.053 J).
    result = fd_model.arrow.solve(load_case("easton-1514-soft", {"model.end_time": 0.02}))
    t, t_g = result.t, result.events["t_g"]
    button = result.energy["button_spring"]
    at_g = button[t == t_g][0]
    assert at_g > 0.04 and np.all(button[t > t_g] == at_g)
    residual = np.abs(result.energy_residual())
    before = residual[t <= t_g].max()
    assert before < 1e-5 and residual[t > t_g].max() < 2 * before + 1e-9, (before, residual.max())


def test_energy_terms_are_physical(standard):
    e = standard.energy
    assert np.all(e["lateral_kinetic"] >= 0) and np.all(e["bending"] >= 0)
    assert np.all(e["button_spring"] >= 0)
    # string energy frozen after t_l (the string carries it off)
    after = standard.t >= standard.events["t_l"]
    assert np.ptp(e["string_spring"][after]) == 0.0
    # forward kinetic = work of E: both exact (closed-form motion, integral of the bow curve)
    assert np.allclose(e["forward_kinetic"], e["work_E"], rtol=1e-12, atol=1e-12)


# -- events and contact ------------------------------------------------------------------------
def test_steps_land_on_events(standard):
    ev = ForwardMotion(standard.case).events
    for t_event in (ev.t_r, ev.t_l, ev.t_g):
        assert np.min(np.abs(standard.t - t_event)) == 0.0
    assert standard.t[-1] == ev.t_g
    assert standard.events["t_f"] == standard.events["contact_intervals"][-1][1]
    # and independently of the intervals: t_f is an output time (the switch is located), the
    # button's force has fallen to zero there (to 1e-9 of its peak) from a pull just before,
    # and stays zero to t_g (no contact after the last one)
    t, r = standard.t, standard.series["R"]
    k = int(np.flatnonzero(t == standard.events["t_f"])[0])
    peak = np.abs(r).max()
    assert abs(r[k]) < 1e-9 * peak and abs(r[k - 1]) > 1e-3 * peak
    assert np.all(r[k + 1:] == 0.0)


def _nodal(result, grid, i):
    """Nodal y at output row i; N = 64 so the nodes are the 65 points of the common grid."""
    assert grid.n + 1 == result.field_y.shape[1]
    return result.field_y[i]


def test_contact_switches_located_where_the_gap_vanishes():
    # At every located switch the button's penetration sigma*y(x_gamma) is zero to 1e-9 of the
    # nock excursion (the location stops at 1e-9 of the switching function's value).
    result = fd_model.arrow.solve(load_case("kooi1998-linear"), 64, 2e-5)
    grid = BeamGrid(result.case, 64)
    scale = np.abs(result.series["y_nock"]).max()
    t = result.t
    for on, off in result.events["contact_intervals"]:
        for t_switch in (on, off):
            if t_switch in (0.0, t[-1]):
                continue
            i = int(np.argmin(np.abs(t - t_switch)))
            assert t[i] == t_switch
            k0, w, _ = grid.point(result.series["x_contact"][i])
            assert abs(w @ _nodal(result, grid, i)[k0:k0 + 4]) < 1e-9 * scale


def test_contact_intervals_ordered_without_chatter(standard):
    intervals = np.array(standard.events["contact_intervals"])
    assert np.all(intervals[:, 1] > intervals[:, 0])            # no zero-length interval
    assert np.all(intervals[1:, 0] > intervals[:-1, 1])         # separated
    assert standard.counters["deferred_switches"] == 0
    # unilateral: the button only pushes, toward -Y for the button on the +Y side (at a located
    # release R may have the pulling sign by the location tolerance, 1e-9 of the force scale)
    r = standard.series["R"]
    assert np.all(r <= 1e-9 * np.abs(r).max())


def test_switch_times_converge_with_the_step():
    # Located switches: the main contact's on/off times move by O(dt^2), here < 1 us from
    # dt = 10 us to 5 us (a switch rounded to the step would move by up to 5 us).
    case = load_case("kooi1998-linear")
    a = fd_model.arrow.solve(case, 128, 1e-5).events["contact_intervals"]
    b = fd_model.arrow.solve(case, 128, 5e-6).events["contact_intervals"]
    main_a = max(a, key=lambda iv: iv[1] - iv[0])
    main_b = max(b, key=lambda iv: iv[1] - iv[0])
    assert abs(main_a[0] - main_b[0]) < 1e-6 and abs(main_a[1] - main_b[1]) < 1e-6
    assert abs(a[-1][1] - b[-1][1]) < 1e-6


# -- boundary conditions -----------------------------------------------------------------------
@pytest.mark.parametrize("path", ["linear", "smooth"])
def test_prescribed_nock_path(path):
    # The spec's finger release, written out here (not through ForwardMotion.nock_path or
    # Release.path, which the solver uses): y(0, t) = -y_r p(s/s_r) with p = xi on the straight
    # path and 10 xi^3 - 15 xi^4 + 6 xi^5 on the smooth one, from the run's own s column, to
    # rounding; the fingers let go at s = s_r with the nock at -y_r.
    case = load_case("kooi1998-linear", {"release.finger_path": path})
    result = fd_model.arrow.solve(case, 64, 2e-5)
    y_r, s_r = case.release.finger_offset, case.release.finger_travel
    during = result.t <= result.events["t_r"]
    xi = result.series["s"][during] / s_r
    p = xi if path == "linear" else 10 * xi**3 - 15 * xi**4 + 6 * xi**5
    assert np.abs(result.series["y_nock"][during] + y_r * p).max() < 1e-14 * y_r
    assert xi[-1] == pytest.approx(1.0, abs=1e-12)
    assert result.series["y_nock"][during][-1] == pytest.approx(-y_r, abs=1e-14 * y_r)


def _held_run(path, n=fd_model.arrow.DEFAULT_INTERVALS, dt=fd_model.arrow.DEFAULT_DT):
    """A run of the standard case with the given finger path and its levels up to t_r: t, the
    nock's velocity and acceleration, the fingers' reaction."""
    case = load_case("kooi1998-linear", {"release.finger_path": path})
    run = _Run(case, BeamGrid(case, n), dt, (MAX_GROWTH, MAX_SLOPE), None, None)
    run.march()
    rec = run.records
    held = rec.t[:rec.size] <= run.events.t_r
    return case, run, SimpleNamespace(t=rec.t[:rec.size][held], v0=rec.v[:rec.size, 0][held],
                                      a0=rec.nock_acceleration[:rec.size][held],
                                      force=rec.finger_force[:rec.size][held])


def _alternation(t, p):
    """|P_n+1 - 2 P_n + P_n-1| over the triples of equal steps (a switch shortens a step)."""
    h = np.diff(t)
    equal = np.abs(h[1:] - h[:-1]) < 1e-9 * h[1:]
    return np.abs(np.diff(p, 2))[equal]


@pytest.mark.parametrize("path", ["smooth", "linear"])
def test_held_nock_moves_with_the_path(path):
    # While held, the nock's velocity and acceleration are the path's (not the trapezoidal
    # recurrence's, whose acceleration error alternated with 2x the path's peak, 63389 against
    # 32930 m/s^2, and left the nock at t_r with 3.3 mm/s instead of 0 on the smooth path).
    case, _, held = _held_run(path)
    motion = ForwardMotion(case)
    t = held.t
    _, ydot, yddot = motion.nock_path(t[:-1])
    v0, a0 = held.v0, held.a0
    assert np.allclose(v0[:-1], ydot, rtol=1e-12, atol=1e-12 * np.abs(ydot).max())
    assert np.allclose(a0[:-1], yddot, rtol=1e-12, atol=1e-12 * np.abs(yddot).max())
    # at t_r the left limit: 0 on the smooth path, -y_r v(t_r)/s_r on the linear one
    rel = case.release
    left = 0.0 if path == "smooth" else -rel.finger_offset * motion.v(t[-1]) / rel.finger_travel
    assert abs(v0[-1] - left) <= 1e-12 * abs(ydot).max()


def test_finger_force_is_smooth():
    # Smooth path, default resolution: the reaction from the exact nock acceleration alternates
    # by < 1 % of its peak from step to step (measured 0.79 N of 14.2 N at the worst step, median
    # 0.03 N; with the recurrence's acceleration it alternated by 13.7 N of 17.2 N)
    _, _, held = _held_run("smooth")
    t, force = held.t, held.force
    assert np.all(np.isfinite(force))
    assert _alternation(t, force).max() < 0.01 * np.abs(force).max() * 4
    assert np.median(_alternation(t, force)) < 1e-3 * np.abs(force).max() * 4


def test_work_of_the_fingers_against_its_quadrature():
    # The fingers' work of the scheme (kinetic energy of the held node plus the trapezoidal work
    # of the force passed on) against int P ydot_path dt by the trapezoidal rule on the output:
    # both second order, so they agree to O(dt^2): < 1e-3 of the work at the default (6.3e-4)
    # resolution, and 3x-5x closer at half the step.
    gaps = []
    for dt in (1e-5, 5e-6):
        _, run, held = _held_run("smooth", dt=dt)
        t = held.t
        power = held.force * held.v0
        quadrature = np.sum(0.5 * (power[1:] + power[:-1]) * np.diff(t))
        work = run.result(0.0).energy["work_fingers"][len(t) - 1]
        gaps.append(abs(work - quadrature))
    assert gaps[0] < 1e-3 * abs(work), (gaps, work)
    assert 3 < gaps[0] / gaps[1] < 5, gaps


def test_point_and_points_agree_bitwise():
    # The scalar interpolation of the inner loop and the vectorized one of the output and the
    # energy terms: the same operations, so the same bits, in every cell (the end cells fold the
    # ghost nodes in), at the nodes and at the ends.
    grid = BeamGrid(load_case("kooi1998-linear"), 32)
    xs = np.concatenate([np.random.default_rng(1).uniform(0, grid.length, 2000), grid.x,
                         [grid.h * (1 - 1e-12), grid.length * (1 - 1e-15)]])
    k0s, ws, dws = grid.points(xs)
    for x, k0, w, dw in zip(xs, k0s, ws, dws):
        one = grid.point(x)
        assert one[0] == k0 and np.array_equal(one[1], w) and np.array_equal(one[2], dw), x
    assert set(k0s) == set(range(grid.n - 2))   # every first node, both end cells included


def test_hinged_head_against_the_exudyn_model():
    # The hinge (y(l) = 0, no moment) against another code's: the Exudyn cable with its head
    # node's Y constrained (no button: with it Exudyn's Newton fails near t_g on this case).
    # The nock paths agree to 2 % of their peak (measured 0.9 %: the models' known difference
    # and FD's N = 64), where the head's condition itself moves the nock by 83 % (the mass
    # head): a wrong hinge cannot pass.
    from multibody.arrow import solve as exudyn_solve

    overrides = {"grip.contact": "none"}
    case = load_case("kooi1998-linear", overrides | {"model.head": "hinged"})
    hinged, exudyn = fd_model.arrow.solve(case, 64, 2e-5), exudyn_solve(case)
    mass_head = fd_model.arrow.solve(load_case("kooi1998-linear", overrides), 64, 2e-5)
    assert np.all(hinged.series["y_head"] == 0.0)
    peak = np.abs(hinged.series["y_nock"]).max()
    t = np.linspace(0, min(hinged.t[-1], exudyn.t[-1]), 4000)

    def gap(other):
        return np.abs(np.interp(t, hinged.t, hinged.series["y_nock"])
                      - np.interp(t, other.t, other.series["y_nock"])).max()

    assert gap(exudyn) < 0.02 * peak and gap(mass_head) > 0.5 * peak, (gap(exudyn), peak)


def test_rigid_button_holds_the_contact_point():
    # Bilateral rigid button: y(x_gamma) = 0 imposed at the velocity level, so it drifts by
    # O(dt^2) only: below 1e-3 of the nock excursion.
    case = load_case("kooi1998-linear", {"grip.contact": "rigid"})
    result = fd_model.arrow.solve(case, 64, 2e-5)
    grid = BeamGrid(case, 64)
    t, xc = result.t, result.series["x_contact"]
    gaps = []
    for i in range(0, len(t), 5):
        k0, w, _ = grid.point(xc[i])
        gaps.append(w @ _nodal(result, grid, i)[k0:k0 + 4])
    assert np.abs(gaps).max() < 1e-3 * np.abs(result.series["y_nock"]).max()
    assert result.events["contact_intervals"] == [[0.0, result.events["t_g"]]]


# -- symmetry ------------------------------------------------------------------------------------
def test_mirror_release_gives_exactly_minus_y(standard):
    y_r = standard.case.release.finger_offset
    mirror = fd_model.arrow.solve(load_case("kooi1998-linear", {"release.finger_offset": -y_r,
                                                          "grip.side": "-y"}))
    assert np.array_equal(mirror.t, standard.t)
    assert np.array_equal(mirror.field_y, -standard.field_y)
    assert np.array_equal(mirror.series["R"], -standard.series["R"])
    assert mirror.events["contact_intervals"] == standard.events["contact_intervals"]


# -- against Pękalski's modal solution ---------------------------------------------------------
def test_against_pekalski_modal_solution():
    # The linear problem (no contact, hinged head, no axial force, offset b) of both: the
    # errors of the nock and mid-arrow paths fall with the grid (h and dt halved together) by
    # at least 2.5x per halving (the initial shape violates the nock's shear condition, so the
    # start is not smooth and the order is below 2: ~1.65 observed), and at the default
    # resolution the nock path is within 0.3 % of its peak.
    pekalski = pytest.importorskip("fd_model.pekalski")
    case = load_case("kooi1998-linear", {"grip.contact": "none", "model.head": "hinged",
                                         "model.axial_force": False, "release.kind": "offset",
                                         "release.offset": -0.018})
    modal = pekalski.ModalSolution(case)
    errors = []
    for n, dt in ((32, 4e-5), (64, 2e-5), (128, 1e-5)):
        result = fd_model.arrow.solve(case, n, dt)
        t = result.t
        nock = np.array([modal.y1(0.0, tt) for tt in t]).ravel()
        mid = np.array([modal.y1(case.arrow.length / 2, tt) for tt in t]).ravel()
        fd_mid = result.field_y[:, result.field_y.shape[1] // 2]
        errors.append((np.abs(result.series["y_nock"] - nock).max(), np.abs(fd_mid - mid).max()))
    errors = np.array(errors)
    assert np.all(errors[:-1] / errors[1:] > 2.5), errors
    assert errors[-1, 0] < 3e-3 * np.abs(nock).max()


# -- failures ------------------------------------------------------------------------------------
@pytest.mark.parametrize("name, overrides", [
    ("table1-as-printed", {}),                               # EI = 0.209: Euler load 4.6 N
    ("kooi1998-linear", {"arrow.bending_stiffness": 0.5}),   # Euler load 11 N << 100 N
])
def test_compression_beyond_the_arrow_fails_loudly(name, overrides):
    # The model is linear in the excitation: a buckling arrow must fail at any finger offset
    # (max|y|/y_r reaches 165 and 8600 by t_g, bound 30), a tiny one (1 nm) by the growth bound
    # and at the same time as at 1 um; the preset's offset (2.29 mm) no later (there the slope
    # bound may come first).
    times = []
    for y_r in (1e-9, 1e-6, 2.29e-3):
        with pytest.raises(SolverError, match=r"t = .* ms: ") as err:
            fd_model.arrow.solve(load_case(name, {**overrides, "release.finger_offset": y_r}))
        message = err.value.args[0]
        times.append(float(message.split(" ms")[0].split("= ")[1]))
        if y_r < 1e-3:
            assert re.search(r"deflection .* times the excitation amplitude .* above max_growth "
                             r"= 30; it grows under the axial compression .* buckles", message)
    assert times[0] == times[1] and times[2] <= times[0], times


@pytest.mark.parametrize("name, ratio", [("kooi1998-linear", 6.52), ("kooi1998-modern", 4.23),
                                         ("easton-2114-stiff", 4.90), ("easton-1514-soft", 9.86)])
def test_the_stable_presets_stay_well_inside_the_growth_bound(name, ratio):
    # MAX_GROWTH = 30 is the decision of bowarrow.validity: at least 3x the growth max|y|/a a
    # stable preset reaches (these, on the stored field), and well below a buckling arrow's
    # (165 and 8600 by t_g in the test above); a preset nearer the bound would make it arbitrary.
    result = fd_model.arrow.solve(load_case(name))
    growth = np.abs(result.field_y).max() / result.settings["excitation_amplitude"]
    assert growth == pytest.approx(ratio, abs=0.01) and growth < MAX_GROWTH / 3


@pytest.mark.parametrize("overrides", [
    {"release.finger_offset": 0.012},                        # max|y| = 0.078 m, 0.11 l
    {"release.kind": "offset", "release.offset": -0.08, "model.axial_force": False},
])
def test_large_excitation_of_a_stable_arrow_passes(standard, overrides):
    # An absolute bound (0.1 l) failed both: a large but linear response is no failure.
    result = fd_model.arrow.solve(load_case("kooi1998-linear", overrides))
    assert result.t[-1] == standard.t[-1]
    if "release.finger_offset" in overrides:  # linear (and positively homogeneous contact)
        scale = 0.012 / standard.case.release.finger_offset
        assert np.allclose(result.field_y, scale * standard.field_y, rtol=0,
                           atol=1e-9 * np.abs(result.field_y).max())


def test_divergence_without_compression_does_not_say_buckles():
    # A source driving the arrow at rest has no growth bound (no excitation amplitude); with an
    # initial state it has: an exploding source after t_l (E = 0) is reported as a divergence.
    case = load_case("kooi1998-linear", {"grip.contact": "none", "release.kind": "none"})
    t_l = ForwardMotion(case).events.t_l

    def source(t, x):
        return np.full_like(x, 1e3 * math.exp(2e3 * t) if t > t_l else 0.0), []

    def initial(x):
        return 1e-4 * np.ones_like(x), np.zeros_like(x)

    with pytest.raises(SolverError, match=r"times the excitation amplitude 0.0001 m, above "
                                          r"max_growth = 30; no axial compression") as err:
        fd_model.arrow.solve(case, 32, 1e-4, source=source, initial=initial)
    assert "buckles" not in str(err.value)


def test_slope_beyond_the_small_slope_range_fails():
    # max|y'| = 0.081 at y_r = 2.29 mm, so 1.8 at y_r = 50 mm, over max_slope = 1
    with pytest.raises(SolverError, match=r"slope \|y'\| = .* exceeds max_slope = 1"):
        fd_model.arrow.solve(load_case("kooi1998-linear", {"release.finger_offset": 0.05}))


def test_rigid_button_off_the_start_suggests_what_runs():
    with pytest.raises(SolverError, match=r"t = 0: the arrow starts off the rigid button") as err:
        fd_model.arrow.solve(load_case("pekalski1990"), 32, 1e-4)
    message = str(err.value)
    assert "--set grip.contact=none" in message and "--set grip.contact=unilateral" in message
    for overrides in ({"grip.contact": "none"},
                      {"grip.contact": "unilateral", "grip.button_stiffness": 622.0}):
        fd_model.arrow.solve(load_case("pekalski1990", overrides), 32, 1e-4)  # the suggestions run


def test_no_step_size_limit():
    # Implicit and A-stable: 11 steps to t_g stay bounded and conserve the discrete energy
    # (an explicit scheme would need dt < ~h^2/sqrt(EI/rhoA) ~ 2e-7 s here).
    result = fd_model.arrow.solve(load_case("kooi1998-linear", {"grip.contact": "none"}), 128, 2e-3)
    assert result.counters["steps"] < 15
    assert np.abs(result.field_y).max() < 0.05
    assert np.abs(result.energy_residual()).max() < 1e-9


def test_non_finite_source_fails_loudly():
    case = load_case("kooi1998-linear", {"grip.contact": "none"})

    def source(t, x):
        return np.full_like(x, math.nan if t > 1e-3 else 0.0), []

    with pytest.raises(SolverError, match=r"t = 1\.0.* ms: deflection"):
        fd_model.arrow.solve(case, 32, 1e-4, source=source)


@pytest.mark.parametrize("options", [{"dt": 0.0}, {"dt": -1e-5}, {"dt": math.nan},
                                     {"n_intervals": 3}, {"n_intervals": 64.5},
                                     {"n_intervals": "64"}, {"max_growth": 0.0},
                                     {"max_slope": math.inf}])
def test_bad_resolution_is_refused(options):
    with pytest.raises(OptionError):
        fd_model.arrow.solve(load_case("kooi1998-linear"), **options)


@pytest.mark.parametrize("hook", ["source", "initial"])
def test_a_hook_that_is_not_a_function_is_refused(hook, tmp_path, capsys):
    with pytest.raises(OptionError, match=f"{hook} = 1: must be a function"):
        fd_model.arrow.solve(load_case("kooi1998-linear"), 16, 1e-4, **{hook: 1})
    from comparisons.cli import main  # one line on stderr, exit 2, no traceback

    # a hook is not an option of the registry (bowarrow.models): the CLI refuses it by name
    assert main(["run", "kooi1998-linear", "--model", "fd", "--out", str(tmp_path / "f"),
                 "--opt", f"{hook}=1"]) == 2
    err = capsys.readouterr().err
    assert f"unknown option '{hook}' of model 'fd'" in err and "n_intervals" in err
    assert not (tmp_path / "f").exists()


def test_rigid_button_energy_balance_first_order():
    # The rigid button's force is a step mean (velocity-level multiplier), so its slide work by
    # the midpoint rule is first order: the residual halves with h and dt (window [1.6, 2.5]).
    # It is large: ~2 % of the lateral energy at the default resolution (bound 5 %), against
    # 3e-7 for the spring button.
    case = load_case("kooi1998-linear", {"grip.contact": "rigid"})
    coarse, fine = (fd_model.arrow.solve(case, n, dt) for n, dt in ((64, 2e-5), (128, 1e-5)))
    r0, r1 = (np.abs(r.energy_residual()).max() for r in (coarse, fine))
    assert 1.6 < r0 / r1 < 2.5, (r0, r1)
    assert r1 < 0.05 * _lateral_scale(fine)


def test_result_round_trip(tmp_path, standard):
    out = standard.write(tmp_path / "fd", figure=False)
    back = type(standard).read(out)
    assert back.model == "fd" and back.method["order_space"] == 2
    assert np.array_equal(back.series["y_nock"], standard.series["y_nock"])
    assert back.events["contact_intervals"] == standard.events["contact_intervals"]
    assert np.array_equal(standard.field_y[:, 0], standard.series["y_nock"])
    assert np.array_equal(standard.field_y[:, -1], standard.series["y_head"])


def test_events_after_the_run_end_are_none():
    # model.end_time = 10 ms: t_r = 1.10 ms is reached, t_l = 13.3 ms and t_g = 17.9 ms (exact,
    # ForwardMotion) are not, so they are None as in Exudyn's events (multibody.arrow.integrate.run);
    # a release after the end (0.5 ms < t_r) leaves t_r None too
    result = fd_model.arrow.solve(load_case("kooi1998-linear", {"model.end_time": 0.01}),
                            n_intervals=32, dt=4e-5)
    exact = ForwardMotion(result.case).events
    assert result.t[-1] == pytest.approx(0.01, abs=1e-15)
    assert result.events["t_r"] == exact.t_r < 0.01 < exact.t_l
    assert result.events["t_l"] is None and result.events["t_g"] is None
    early = fd_model.arrow.solve(load_case("kooi1998-linear", {"model.end_time": 5e-4}),
                           n_intervals=32, dt=4e-5)
    assert early.events["t_r"] is None and early.t[-1] == pytest.approx(5e-4, abs=1e-15)
