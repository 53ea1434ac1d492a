"""Pękalski's modal model: the modes (frequency equation, shapes, orthogonality, projections) and the
modal solution (energy, continuity, the rigid rotation of eqs 9 and 11, the result directory).

References are computed here independently of fd_model.pekalski.modes: roots of tan z = tanh z and
n*pi, the 4x4 boundary-condition determinant of the general solution in cos/sin/cosh/sinh, and
Gauss-Legendre quadrature (scipy.special.roots_legendre) for every integral.
"""

import functools
import math

import numpy as np
import pytest
from scipy.interpolate import CubicSpline
from scipy.optimize import brentq
from scipy.special import roots_legendre

import fd_model.arrow
from bowarrow.case_file import load_case
from fd_model.pekalski.modes import BeamModes, eigenvalues

CASE = load_case("pekalski1990")
L = CASE.arrow.length
EI = CASE.arrow.bending_stiffness
RHO_A = CASE.arrow.mass_per_length
K_N = CASE.bow.string_stiffness
B = CASE.release.offset


@functools.cache
def quadrature(n):
    """Gauss-Legendre nodes and weights on [0, l]."""
    z, w = roots_legendre(n)
    return (z + 1) * L / 2, w * L / 2


def bc_determinant(lam, spring):
    """det of the boundary conditions for y = C1 cos bx + C2 sin bx + C3 cosh bx + C4 sinh bx,
    scaled by 1/(cosh(lam)^2 beta^4) to keep it bounded: nock y''(0) = 0, EI y'''(0) + k y(0) = 0;
    head y(l) = 0, y''(l) = 0."""
    b = lam / L
    c, s, ch, sh = math.cos(lam), math.sin(lam), math.cosh(lam), math.sinh(lam)
    rows = [
        [-b**2, 0, b**2, 0],                                  # y''(0)
        [spring, -EI * b**3, spring, EI * b**3],              # EI y'''(0) + k y(0)
        [c, s, ch, sh],                                       # y(l)
        [-c * b**2, -s * b**2, ch * b**2, sh * b**2],         # y''(l)
    ]
    return np.linalg.det(np.array(rows)) / ch**2 / b**4


# -- frequency equation ----------------------------------------------------------------------

def test_soft_spring_limit_is_pinned_free():
    # Reference: roots of tan z = tanh z, z in (n pi, n pi + pi/2), by Brent on tan - tanh.
    ref = [brentq(lambda z: math.tan(z) - math.tanh(z), n * math.pi + 1e-9,
                  n * math.pi + math.pi / 2 - 1e-9, xtol=1e-15) for n in range(1, 6)]
    assert ref[0] == pytest.approx(3.926602312, abs=1e-9)
    lam = eigenvalues(1e-12, 6)
    # kappa = 1e-12 moves each root by O(kappa / lam^3) < 1e-13; the tolerance adds root accuracy.
    np.testing.assert_allclose(lam[1:], ref, rtol=0, atol=1e-9)
    # the first mode tends to the rigid rotation: lam_1 ~ (3 kappa)^(1/4) = 1.3e-3
    assert lam[0] == pytest.approx((3e-12) ** 0.25, rel=1e-3)
    # exactly zero spring: the rigid rotation is listed first, at lam = 0
    lam0 = eigenvalues(0.0, 6)
    assert lam0[0] == 0.0
    np.testing.assert_allclose(lam0[1:], ref, rtol=0, atol=1e-12)


def test_stiff_spring_limit_is_pinned_pinned():
    lam = eigenvalues(1e12, 8)
    # near n pi the root moves by -lam^3 / (2 kappa) <= (8 pi)^3 / 2e12 = 8e-9
    np.testing.assert_allclose(lam, np.pi * np.arange(1, 9), rtol=0, atol=2e-8)
    assert np.all(lam < np.pi * np.arange(1, 9))


def test_case_roots_are_zeros_of_the_boundary_determinant():
    # six roots (lam <= 16.5): beyond, cosh(lam) ~ 1e7 makes the determinant's rounding comparable
    # to its slope
    lam = eigenvalues(K_N * L**3 / EI, 6)
    for z in lam:
        left, right, mid = (bc_determinant(z + d, K_N) for d in (-1e-4, 1e-4, 0.0))
        assert left * right < 0, f"no sign change of the determinant at lam = {z}"
        # |det| is linear near a simple root: at the root it must be << its value 1e-4 away
        assert abs(mid) < 1e-6 * max(abs(left), abs(right))
    # no root missed: sign changes of the determinant on a fine scan of (0.05, lam_6 + 0.1)
    z = np.linspace(0.05, lam[-1] + 0.1, 4001)
    det = np.array([bc_determinant(v, K_N) for v in z])
    assert np.count_nonzero(np.diff(np.sign(det))) == len(lam)


def test_pekalski_case_first_eigenvalues():
    modes = BeamModes(L, EI, RHO_A, K_N, 5)
    # recorded from this implementation and checked by the determinant test above; a change
    # beyond rounding means the case or the frequency equation changed
    np.testing.assert_allclose(modes.lam[:3], [2.5767440, 4.2964248, 7.1334831], atol=1e-6)
    np.testing.assert_allclose(modes.omega, modes.lam**2 / L**2 * math.sqrt(EI / RHO_A))


# -- shapes ----------------------------------------------------------------------------------

@pytest.mark.parametrize("spring", [K_N, 0.0, 1e6])
def test_modes_are_mass_orthonormal(spring):
    modes = BeamModes(L, EI, RHO_A, spring, 80)
    x, w = quadrature(3000)   # lam <= 250: 80 half-waves, resolved to rounding by 3000 nodes
    phi = modes.shapes(x)
    gram = RHO_A * (phi * w[:, None]).T @ phi
    # closed-form norms and quadrature both at rounding level (~1e-13); 1e-10 leaves margin
    np.testing.assert_allclose(gram, np.eye(80), rtol=0, atol=1e-10)
    # stiffness orthogonality, from the same energy that makes eq 6 the natural condition
    curv = modes.shapes(x, order=2)
    nock = modes.shapes([0.0])[0]
    stiff = EI * (curv * w[:, None]).T @ curv + spring * np.outer(nock, nock)
    np.testing.assert_allclose(stiff / np.outer(modes.omega + 1, modes.omega + 1),
                               np.diag(modes.omega**2 / (modes.omega + 1) ** 2), rtol=0, atol=1e-9)


@pytest.mark.parametrize("spring", [K_N, 0.0])
def test_modes_satisfy_the_beam_equation_and_boundary_conditions(spring):
    modes = BeamModes(L, EI, RHO_A, spring, 12)
    beta = modes.beta
    start = 1 if spring == 0 else 0
    # boundary conditions, relative to the scale beta^k |phi|_max of each derivative
    scale = modes.shapes(np.linspace(0, L, 401)).__abs__().max(axis=0)
    nock = [modes.shapes([0.0], k)[0] for k in range(4)]
    head = [modes.shapes([L], k)[0] for k in range(4)]
    b = np.where(beta > 0, beta, 1.0)
    assert np.all(np.abs(nock[2]) < 1e-12 * b**2 * scale)
    assert np.all(np.abs(EI * nock[3] + spring * nock[0]) < 1e-12 * EI * b**3 * scale)
    assert np.all(np.abs(head[0]) < 1e-14 * scale)
    assert np.all(np.abs(head[2]) < 1e-12 * b**2 * scale)
    assert np.all(nock[0] > 0)
    # derivatives: central differences of order k match order k+1; and phi'''' = beta^4 phi
    x = np.linspace(0.05, L - 0.05, 7)
    h = 1e-5
    for k in range(3):
        fd = (modes.shapes(x + h, k) - modes.shapes(x - h, k)) / (2 * h)
        exact = modes.shapes(x, k + 1)
        # central-difference error h^2 beta^(k+3)/6 relative to beta^(k+1): < 1e-5 for beta <= 60
        assert np.all(np.abs(fd - exact)[:, start:] < 1e-5 * b[start:] ** (k + 1) * scale[start:])
    h = 1e-4
    d4 = (modes.shapes(x + h, 2) - 2 * modes.shapes(x, 2) + modes.shapes(x - h, 2)) / h**2
    assert np.all(np.abs(d4 - beta**4 * modes.shapes(x))[:, start:]
                  < 1e-4 * b[start:] ** 4 * scale[start:])


def test_high_modes_stay_finite_and_normalised():
    # lam up to ~6300: cosh(lam) would overflow; the exp-scaled form must not
    modes = BeamModes(L, EI, RHO_A, K_N, 2000)
    x = np.linspace(0, L, 65)
    phi = modes.shapes(x, 3)
    assert np.all(np.isfinite(phi))
    # a normalised mode is O(1/sqrt(rho A l)) pointwise: |phi| <= 2 sqrt(2/(rho A l))
    assert np.abs(modes.shapes(x)).max() < 2 * math.sqrt(2 / (RHO_A * L)) * 1.01


# -- projections -----------------------------------------------------------------------------

def test_projection_of_the_initial_shape_and_its_convergence():
    modes = BeamModes(L, EI, RHO_A, K_N, 160)
    x, w = quadrature(3000)
    phi = modes.shapes(x)
    y0 = B / L * (x - L)                                 # seed eq 8
    coeff_quad = RHO_A * (phi * w[:, None]).T @ y0
    coeff = modes.project_line(-B)                       # y0(0) = -b
    np.testing.assert_allclose(coeff, coeff_quad, rtol=0, atol=1e-12 * np.abs(coeff).max())
    ns = np.array([10, 20, 40, 80, 160])
    err = [math.sqrt(np.sum(w * (y0 - phi[:, :n] @ coeff[:n]) ** 2)) for n in ns]
    slope = -np.polyfit(np.log(ns), np.log(err), 1)[0]
    # y0 meets every condition but the shear one (y0''' = 0 while k_n y0(0) != 0), so the
    # coefficients fall as lam^-4 and the L2 tail as N^-3.5
    assert 3.3 <= slope <= 3.7, f"observed L2 order {slope:.3f}"
    # observed 2.7e-9 |b| at N = 160 (5e-11 m); a bound 4x above it
    assert err[-1] < 1e-8 * abs(B)


def test_overlap_matrix_matches_quadrature():
    spring = BeamModes(L, EI, RHO_A, K_N, 60)
    free = BeamModes(L, EI, RHO_A, 0.0, 61)
    x, w = quadrature(3000)
    quad = RHO_A * (free.shapes(x) * w[:, None]).T @ spring.shapes(x)
    # rounding in beta^4 differences: eps lam^4 / kappa <= 2e-16 * 190^4 / 22 = 1.2e-8
    np.testing.assert_allclose(free.overlap(spring), quad, rtol=0, atol=2e-8)
    np.testing.assert_allclose(spring.overlap(free), quad.T, rtol=0, atol=2e-8)


# -- the modal solution y1 -------------------------------------------------------------------

from bowarrow.errors import CaseError  # noqa: E402
from bowarrow.forward import ForwardMotion  # noqa: E402
from bowarrow.result import FIELD_POINTS, Result, TIMESERIES_COLUMNS  # noqa: E402
from fd_model.pekalski import ModalSolution, PekalskiMotion, solve  # noqa: E402

T_L = ForwardMotion(CASE).events.t_l
T_G = ForwardMotion(CASE).events.t_g


def energy(modal, t, spring):
    """Kinetic + bending + nock spring energy of y1 [J], by quadrature of the field."""
    x, w = quadrature(3000)
    rate, curv = modal.y1_rate(x, t), modal.y1(x, t, order=2)
    nock = modal.y1([0.0], t)[:, 0]
    return (0.5 * RHO_A * rate**2 @ w + 0.5 * EI * curv**2 @ w + 0.5 * spring * nock**2)


def test_initial_state_is_pekalskis_line_at_rest():
    modal = ModalSolution(CASE, 200)
    x = np.linspace(0, L, 65)
    # max error of the truncated sum falls as N^-3: 1.4e-9 m at 160 modes (see above)
    np.testing.assert_allclose(modal.y1(x, [0.0])[0], B / L * (x - L), rtol=0, atol=2e-9)
    np.testing.assert_array_equal(modal.y1_rate(x, [0.0]), 0.0)


def test_energy_of_y1_is_conserved_while_the_spring_is_on_and_after():
    e0 = 0.5 * K_N * B**2                    # the line has no bending energy, only the spring's
    deficit = []
    for n in (50, 100, 200):
        modal = ModalSolution(CASE, n)
        e = energy(modal, np.array([0.0, 0.3, 0.7, 0.999999]) * T_L, K_N)
        # the truncated sum conserves its energy exactly; quadrature rounding ~1e-13
        assert np.ptp(e) < 1e-10 * e0
        deficit.append((e0 - e[0]) / e0)
        # after t_l the free-nock sum conserves its own energy, and starts from the energy at t_l
        # minus what the string's spring held then (it leaves with the string)
        after = energy(modal, np.array([1.000001, 1.1, 1.3]) * T_L, 0.0)
        assert np.ptp(after) < 1e-10 * e0
        held = 0.5 * K_N * modal.y1([0.0], [T_L * (1 - 1e-12)])[0, 0] ** 2
        # re-projection loses the tail beyond n modes: observed 1.2e-8 e0 at 50 modes, ~N^-3
        assert abs(after[0] - (e[-1] - held)) < 1e-7 * e0
    # the missing energy is the tail of the initial shape's series: sum over n > N of
    # omega^2 q^2 ~ lam^-4, i.e. N^-3
    order = -np.polyfit(np.log([50, 100, 200]), np.log(deficit), 1)[0]
    assert 2.8 <= order <= 3.2, f"observed energy-deficit order {order:.3f}"


def test_state_is_continuous_across_the_string_leaving():
    modal = ModalSolution(CASE, 200)
    x = np.linspace(0, L, 65)
    before, after = [T_L * (1 - 1e-13)], [T_L]
    # truncation of the re-projection: observed 4.8e-11 m and 5e-9 m/s at 200 modes
    np.testing.assert_allclose(modal.y1(x, after), modal.y1(x, before), rtol=0, atol=5e-10)
    np.testing.assert_allclose(modal.y1_rate(x, after), modal.y1_rate(x, before), rtol=0,
                               atol=5e-8)
    # after t_l the nock is free: y1''' = 0 there
    np.testing.assert_allclose(modal.y1([0.0], [1.2 * T_L], order=3), 0.0, atol=1e-9)
    # keeping the string on: no switch, one energy for the whole run
    on = ModalSolution(CASE, 100, string_leaves=False)
    e = energy(on, np.array([0.0, 0.9, 1.3]) * T_L, K_N)
    assert np.ptp(e) < 1e-10 * e[0]


# -- Pekalski's rotation, eqs 9 and 11 --------------------------------------------------------

@pytest.fixture(scope="module")
def motion():
    return PekalskiMotion(CASE, ModalSolution(CASE, 100))


def test_the_arrow_stays_on_the_grip_until_t_f(motion):
    fwd = ForwardMotion(CASE)
    t = np.linspace(0, motion.t_f, 50)
    x_gamma = fwd.contact_point(t)
    on_grip = np.array([motion.y([xg], [tt])[0, 0] for xg, tt in zip(x_gamma, t)])
    np.testing.assert_allclose(on_grip, 0.0, atol=1e-15)   # eq 9 makes it zero up to rounding
    # the rotation is about the nock: y(0) = y1(0)
    np.testing.assert_array_equal(motion.y([0.0], t)[:, 0], motion.modal.y1([0.0], t)[:, 0])


def test_t_f_is_the_maximum_head_speed_before_the_string_leaves(motion):
    assert 0 < motion.t_f <= T_L
    t = np.linspace(0, T_L, 20001)       # a grid five times finer than the solver's search
    speed = np.abs(motion.head_velocity(t))
    # the refined maximum must not be beaten by the fine grid (beyond rounding)
    assert abs(motion.head_velocity_max) >= speed.max() * (1 - 1e-9)
    # V_y is the time derivative of y(l, t): central differences of the eq 9 head path
    h = 1e-9
    for tt in (0.2 * T_L, 0.6 * T_L, motion.t_f * 0.999):
        fd = (motion.y([L], [tt + h])[0, 0] - motion.y([L], [tt - h])[0, 0]) / (2 * h)
        # difference error ~h^2 y''' plus rounding 1e-17/h: < 1e-6 m/s at these times
        assert fd == pytest.approx(motion.head_velocity(tt)[0], abs=1e-6)


def test_eq_11_continues_eq_9_with_constant_head_speed(motion):
    t_f = motion.t_f
    x = np.linspace(0, L, 65)
    np.testing.assert_allclose(motion.y(x, [t_f * (1 + 1e-12)]), motion.y(x, [t_f]), atol=1e-12)
    t = np.linspace(t_f * 1.001, T_G, 20)
    head = motion.y([L], t)[:, 0]                           # y1(l) = 0: the head is the rotation
    np.testing.assert_allclose(head, motion.head_at_t_f + (t - t_f) * motion.head_velocity_max,
                               rtol=1e-12, atol=1e-15)


# -- solve() and the result directory --------------------------------------------------------

def check_eqs_9_and_11(result):
    """The columns and the field of a result of CASE against what eqs 9 and 11 say, each
    through another path than the sums that make them.

    - Eq 9 keeps the arrow on the grip point up to t_f: the stored field, a cubic spline in x
      (65 points), is 0 at x_contact to its interpolation error (measured 6.5e-9 m of a 63 mm
      peak; bound 1e-6 of the peak).
    - Neither rotation moves the nock (y(0) = y1(0)): the nock path is the FD solver's of the
      same linear problem without the rotation (``grip.contact = 'none'``), to FD's error at
      N = 128 (3.1e-5 m of a 19 mm peak; bound 3e-3 of the peak, as the FD test's).
    - Eq 11 moves the head (y1(l) = 0) on a straight line after t_f (rounding: 3e-17 m) at the
      head's largest speed before t_f (from the head column's differences: the 10 us output
      step's error, bound 1 %).
    """
    t, ev, y_head = result.t, result.events, result.series["y_head"]
    before = t <= ev["t_f"]
    peak = np.abs(result.field_y).max()
    on_grip = [CubicSpline(result.field_x, result.field_y[i])(result.series["x_contact"][i])
               for i in np.flatnonzero(before)]
    assert np.abs(on_grip).max() < 1e-6 * peak
    fd = fd_model.arrow.solve(load_case("pekalski1990", {"grip.contact": "none"}), 128, 1e-5)
    common = np.linspace(0, min(t[-1], fd.t[-1]), 3000)
    nock = np.interp(common, t, result.series["y_nock"])
    assert np.abs(nock - np.interp(common, fd.t, fd.series["y_nock"])).max() < 3e-3 * np.abs(
        nock).max()
    slope, offset = np.polyfit(t[~before], y_head[~before], 1)
    assert np.abs(slope * t[~before] + offset - y_head[~before]).max() < 1e-12 * peak
    speed = np.abs(np.diff(y_head[before]) / np.diff(t[before])).max()
    assert abs(slope) == pytest.approx(speed, rel=1e-2)


def test_solve_returns_a_complete_result(tmp_path):
    result = solve(CASE, n_modes=100)
    assert result.model == "pekalski"
    assert list(result.series) == list(TIMESERIES_COLUMNS)
    ev = result.events
    assert ev["t_r"] is None and ev["t_l"] == pytest.approx(T_L) and ev["t_g"] == pytest.approx(T_G)
    assert 0 < ev["t_f"] <= ev["t_l"] and ev["contact_intervals"] == [[0.0, ev["t_f"]]]
    assert result.t[-1] == pytest.approx(T_G) and np.all(np.diff(result.t) > 0)
    assert result.field_y.shape == (len(result.t), FIELD_POINTS)
    assert np.all(np.isnan(result.series["R"]))
    np.testing.assert_allclose(result.series["x_contact"],
                               CASE.bow.draw_length - result.series["s"])
    # the nock starts at y1(0, 0) = -b
    assert result.series["y_nock"][0] == pytest.approx(-B, abs=2e-8)
    check_eqs_9_and_11(result)
    out = result.write(tmp_path / "pek")
    for name in ("summary.json", "timeseries.csv", "field.nc", "overview.png", "pekalski.png"):
        assert (out / name).is_file(), name
    back = Result.read(out)
    np.testing.assert_array_equal(back.field_y, result.field_y)
    assert back.events["t_f"] == ev["t_f"]


def test_without_grip_contact_the_result_is_y1():
    case = load_case("pekalski1990", {"grip.contact": "none"})
    result = solve(case, n_modes=50, output_step=1e-4)
    modal = ModalSolution(case, 50)
    np.testing.assert_array_equal(result.field_y, modal.y1(np.linspace(0, L, 65), result.t))
    assert result.events["t_f"] is None and result.events["contact_intervals"] == []


@pytest.mark.parametrize("override, key", [({}, "release.kind"),
                                           ({"release.kind": "offset", "release.offset": -0.018,
                                             "model.axial_force": False}, "model.head"),
                                           ({"release.kind": "offset", "release.offset": -0.018,
                                             "model.axial_force": False, "model.head": "hinged"},
                                            "grip.contact")])
def test_a_case_outside_pekalskis_model_is_refused(override, key):
    case = load_case("kooi1998-linear", override)
    with pytest.raises(CaseError, match=key):
        solve(case)
