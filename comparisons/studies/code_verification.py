r"""Code verification computed in the run: does each code solve its own equations right?

Each check is a computation of the suite's standalone tests, redone here (same case, same
resolution, same acceptance bound) so that the report shows it, with its expected value, its
acceptance interval, the measured value and pass/fail. Every check uses the standard case
``kooi1998-linear`` or one of the tests' variants of it, whatever case the report is about: it
verifies the code, not the case.

Checks (``quick``; ``full`` runs the standalone tests' own resolution sequences):

- **FD, manufactured solution, space** (``tests/test_fd_mms.py``): the source of
  :func:`manufactured_source` makes
  :math:`y_{ex}(x,t) = \sum_k A_k (1 - \cos\omega_k t)\varphi_k(x)` the exact solution of the FD
  model's equations with every term active (axial force, head mass, string spring, bilateral
  button); the observed order :math:`p = \log_2(e_h / e_{h/2})` of the max error
  :math:`e = \max |y_{FD} - y_{ex}|` [m] must lie in [1.9, 2.1] (second order). Quick: N = 16, 32
  at dt = 10 µs (the time error is below 1e-3 of the space error there); full: N = 16, 32, 64 at
  dt = 2 µs.
- **FD, manufactured solution, time**: the same in dt. Quick: dt = 300, 150 µs at N = 256; full:
  dt = 300, 150, 75, 37.5 µs at N = 1024.
- **FD, first eigenfrequency** (``tests/test_fd_free_vibration.py``): no bow force, no contact,
  no release; the exact frequencies of the beam with the string spring :math:`k_n` at the nock
  and the head mass :math:`m_g` are the roots :math:`\lambda = \beta l` of the 4x4
  boundary-condition determinant (:func:`fd_exact_modes`), :math:`\omega = \beta^2\sqrt{EI/\rho A}`;
  the FD run starts in the exact mode shape and its frequency is read from the zero crossings of
  the modal coordinate. Bound :math:`|f_{FD}/f - 1| < 10^{-3}`. Quick: the first mode over 2
  periods; full: the first three over 4.
- **Exudyn, first eigenfrequency** (``tests/test_multibody_modes.py``): the free–free beam with
  the head mass (:func:`exudyn_exact_frequencies`) against
  :func:`multibody.arrow.modes.bending_frequencies` with 16 elements; bound
  :math:`|f_{Ex}/f - 1| < 6\cdot10^{-6}` (full: the first three, bounds 6e-6, 6e-5, 2.5e-4).
- **FD against Pękalski's exact modal solution** (``tests/test_fd_solver.py``): the linear problem
  (no contact, hinged head, no axial force, offset release b = -18 mm) at N = 128, dt = 10 µs;
  :math:`\max|y_{FD}(0,t) - y_{modal}(0,t)| / \max|y_{modal}(0,t)| < 3\cdot10^{-3}` (full also: the
  errors fall by more than 2.5x per halving of h and dt from N = 32, dt = 40 µs).
- **Energy balance** (``tests/test_fd_solver.py``, ``tests/test_multibody_launch.py``): on the
  standard case at default resolution, FD's residual (work supplied minus change of stored
  energy) :math:`\max|r| / \max(E_{kin,lat}, E_{bend}) < 10^{-5}`; Exudyn's
  :math:`\max|r| < 2\cdot10^{-4}` J.
- **Mirror test** (``tests/test_fd_solver.py``): the case mirrored (``grip.side = -y``, the
  finger offset negated) gives exactly :math:`-y` and :math:`-R` on the same times: the max of
  :math:`|y_{mirror} + y|` [m] and :math:`|R_{mirror} + R|` [N] must be 0 (bitwise).

:func:`run` returns a :class:`CodeVerification`; the report renders it
(:mod:`comparisons.report.code_verification`).
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field

import numpy as np
from scipy.optimize import brentq

from bowarrow.case_file import load_case

MODES = ("quick", "full")
STANDARD = "kooi1998-linear"

#: The acceptance window of a second-order scheme's observed order (tests/test_fd_mms.py).
ORDER_WINDOW = (1.9, 2.1)
#: The manufactured solution's amplitudes [m] and frequencies [Hz] (tests/test_fd_mms.py).
AMPLITUDES = (0.4e-3, 1.0e-3, 1.5e-3, -0.8e-3)
FREQUENCIES = (70.0, 110.0, 150.0, 230.0)
MMS_END = 3e-3                         #: [s], before t_l: the string stays on
#: (N, dt [s]) of the space and time sequences, per mode.
MMS_SPACE = {"quick": ((16, 1e-5), (32, 1e-5)), "full": ((16, 2e-6), (32, 2e-6), (64, 2e-6))}
MMS_TIME = {"quick": ((256, 3e-4), (256, 1.5e-4)),
            "full": ((1024, 3e-4), (1024, 1.5e-4), (1024, 7.5e-5), (1024, 3.75e-5))}
#: Relative frequency bound of the FD free vibration (tests/test_fd_free_vibration.py).
FD_FREQUENCY_TOLERANCE = 1e-3
FD_FREQUENCY = {"quick": (1, 2), "full": (3, 4)}     #: (modes, periods)
#: Relative frequency bounds of the Exudyn beam with 16 elements (tests/test_multibody_modes.py).
EXUDYN_FREQUENCY_TOLERANCE = (6e-6, 6e-5, 2.5e-4)
EXUDYN_ELEMENTS = 16
#: The linear problem of the FD-against-Pękalski check and its bounds (tests/test_fd_solver.py).
PEKALSKI_OVERRIDES = {"grip.contact": "none", "model.head": "hinged", "model.axial_force": False,
                      "release.kind": "offset", "release.offset": -0.018}
PEKALSKI_LEVELS = {"quick": ((128, 1e-5),), "full": ((32, 4e-5), (64, 2e-5), (128, 1e-5))}
PEKALSKI_TOLERANCE = 3e-3
PEKALSKI_MIN_RATIO = 2.5
#: Energy-balance bounds, relative to the peak lateral energy (FD: of its kinetic and bending
#: terms; Exudyn: :func:`peak_lateral_energy`).
FD_ENERGY_TOLERANCE = 1e-5
EXUDYN_ENERGY_TOLERANCE = 3.5e-3
#: The energy of the lateral motion [J], the scale of the Exudyn balance.
LATERAL_ENERGY = ("lateral_kinetic", "bending", "string_spring", "button_spring")


def peak_lateral_energy(result) -> float:
    """max_t of the sum of :data:`LATERAL_ENERGY` [J] (the forward kinetic energy, orders of
    magnitude larger, would hide a residual in the lateral motion)."""
    return float(np.max(np.abs(sum(result.energy[k] for k in LATERAL_ENERGY))))


@dataclass(frozen=True)
class Check:
    """One check: ``measured`` must lie in [``lower``, ``upper``]; ``expected`` is the ideal value
    (the formal order, the exact frequency, zero), all in ``unit``."""

    name: str
    model: str
    what: str
    unit: str
    expected: float
    lower: float
    upper: float
    measured: float
    source: str
    detail: str = ""

    @property
    def passed(self) -> bool:
        return bool(np.isfinite(self.measured) and self.lower <= self.measured <= self.upper)

    def as_dict(self) -> dict:
        return asdict(self) | {"passed": self.passed}


@dataclass
class CodeVerification:
    """The checks of one :func:`run`, its mode and wall time [s]."""

    mode: str
    checks: list = field(default_factory=list)
    wall_time_s: float = 0.0

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    @property
    def failed(self) -> list:
        return [c for c in self.checks if not c.passed]

    def as_dict(self) -> dict:
        return {"mode": self.mode, "passed": self.passed, "wall_time_s": self.wall_time_s,
                "checks": [c.as_dict() for c in self.checks]}


# -- the manufactured solution -----------------------------------------------------------------
def mms_case():
    """The standard arrow, linear bow, no release, bilateral button, ending at :data:`MMS_END`."""
    return load_case(STANDARD, {"release.kind": "none", "grip.contact": "bilateral",
                                "model.end_time": MMS_END})


def _shapes(x, l):
    """phi_k and their x-derivatives of order 0..4, shape (5, 4, len(x))."""
    x = np.asarray(x, dtype=float)
    one, zero = np.ones_like(x), np.zeros_like(x)
    out = np.zeros((5, 4) + x.shape)
    out[0, 0], out[0, 1], out[1, 1] = one, x / l, one / l
    for k, m in ((2, 1), (3, 2)):
        b = m * math.pi / l
        out[0, k], out[1, k] = np.sin(b * x), b * np.cos(b * x)
        out[2, k], out[3, k] = -b**2 * np.sin(b * x), -b**3 * np.cos(b * x)
        out[4, k] = b**4 * np.sin(b * x)
    return out + zero


def _time(t):
    a, w = np.array(AMPLITUDES), 2 * math.pi * np.array(FREQUENCIES)
    return a * (1 - np.cos(w * t)), a * w * np.sin(w * t), a * w**2 * np.cos(w * t)


def manufactured(t, x, l):
    """y_ex(x, t) [m]."""
    return _time(t)[0] @ _shapes(x, l)[0]


def manufactured_source(case):
    r"""The ``source`` hook of :func:`fd_model.arrow.solve` that makes :func:`manufactured` exact:
    the line load :math:`q = \rho A\ddot y + EI y'''' - (H y')'` [N/m] and point forces [N]
    :math:`EI y''' - H y' + k_n y` at the nock, :math:`m_g\ddot y - EI y''' + H y'` at the head and
    :math:`k_g y_{ex}(x_\gamma)` at the button, with
    :math:`H = -(\rho A (l - x) + m_g) E(t) / m_s`."""
    from bowarrow.forward import ForwardMotion

    arrow, motion = case.arrow, ForwardMotion(case)
    l, ei, rho_a, m_g, m_s = (arrow.length, arrow.bending_stiffness, arrow.mass_per_length,
                              arrow.head_mass, arrow.mass)
    k_n, k_g = case.bow.string_stiffness, case.grip.button_stiffness

    def source(t, x):
        c, _, cdd = _time(t)
        e = float(motion.force(t))
        d = _shapes(x, l)
        y, y1, y2, y3, y4 = (c @ d[k] for k in range(5))
        ydd = cdd @ d[0]
        h = -(rho_a * (l - x) + m_g) * e / m_s
        dh = rho_a * e / m_s
        q = rho_a * ydd + ei * y4 - (dh * y1 + h * y2)
        nock = ei * y3[0] - h[0] * y1[0] + k_n * y[0]
        head = m_g * ydd[-1] - ei * y3[-1] + h[-1] * y1[-1]
        xg = float(motion.contact_point(t))
        button = k_g * float(c @ _shapes(np.array([xg]), l)[0, :, 0])
        return q, [(0.0, nock), (l, head), (xg, button)]

    return source


def mms_error(case, n: int, dt: float) -> float:
    """Max over the stored times and the material grid of |y_FD - y_ex| [m]."""
    import fd_model.arrow

    result = fd_model.arrow.solve(case, n, dt, source=manufactured_source(case))
    ex = np.array([manufactured(t, result.field_x, case.arrow.length) for t in result.field_t])
    return float(np.abs(result.field_y - ex).max())


def _order_check(name, what, levels, case) -> Check:
    errors = [mms_error(case, n, dt) for n, dt in levels]
    orders = [math.log2(a / b) if b > 0 else math.nan for a, b in zip(errors, errors[1:])]
    worst = max(orders, key=lambda p: abs(p - 2.0) if np.isfinite(p) else math.inf)
    detail = ("levels (N, dt [µs]): " + ", ".join(f"({n}, {dt * 1e6:g})" for n, dt in levels)
              + "; max errors [m]: " + ", ".join(f"{e:.3g}" for e in errors)
              + "; orders: " + ", ".join(f"{p:.3f}" for p in orders))
    return Check(name, "fd", what, "", 2.0, *ORDER_WINDOW, worst, "tests/test_fd_mms.py", detail)


# -- eigenfrequencies ----------------------------------------------------------------------------
def free_case(end_time: float):
    """The standard arrow without bow force, contact or release (free vibration)."""
    return load_case(STANDARD, {"bow.force_curve": "none", "grip.contact": "none",
                                "release.kind": "none", "model.end_time": end_time})


def fd_frequency_matrix(lam, kappa, mu):
    """The 4x4 system of the FD beam's modes in (cos, sin, cosh, sinh) of beta x (module
    docstring); its determinant vanishes at the roots lambda = beta l."""
    c, s, ch, sh = math.cos(lam), math.sin(lam), math.cosh(lam), math.sinh(lam)
    return np.array([
        [-1.0, 0.0, 1.0, 0.0],                                  # y''(0) = 0
        [2 * kappa / lam**3, -1.0, 0.0, 1.0],                   # EI y''' + k_n y = 0 at 0
        [-c, -s, ch, sh],                                       # y''(l) = 0
        [s + mu * lam * c, -c + mu * lam * s, sh + mu * lam * ch, ch + mu * lam * sh],
    ])                                                          # EI y''' + m_g w^2 y = 0 at l


def fd_exact_modes(case, count: int):
    r"""The first ``count`` nonzero modes (λ, ω [rad/s], coefficients of cos, sin, cosh, sinh) of
    the FD model's free beam: spring :math:`k_n` at the nock, head mass :math:`m_g`;
    :math:`\kappa = k_n l^3/EI`, :math:`\mu = m_g/(\rho A l)`."""
    a = case.arrow
    kappa = case.bow.string_stiffness * a.length**3 / a.bending_stiffness
    mu = a.head_mass / (a.mass_per_length * a.length)

    def det(lam):
        return np.linalg.det(fd_frequency_matrix(lam, kappa, mu)) / math.cosh(lam)

    grid = np.linspace(0.05, 30.0, 6000)
    values = [det(x) for x in grid]
    modes = []
    for x0, x1, f0, f1 in zip(grid, grid[1:], values, values[1:]):
        if f0 * f1 < 0:
            lam = brentq(det, x0, x1, xtol=1e-14)
            _, _, vt = np.linalg.svd(fd_frequency_matrix(lam, kappa, mu))
            omega = (lam / a.length) ** 2 * math.sqrt(a.bending_stiffness / a.mass_per_length)
            modes.append((lam, omega, vt[-1]))
            if len(modes) == count:
                return modes
    raise ValueError("fewer roots of the frequency equation than asked for")


def _mode_shape(x, lam, coef, length):
    b = lam / length
    return coef @ np.array([np.cos(b * x), np.sin(b * x), np.cosh(b * x), np.sinh(b * x)])


def fd_frequency(lam: float, coef, omega: float, periods: int) -> float:
    """Angular frequency [rad/s] of the FD run (default resolution) started at rest in the exact
    mode, from the zero crossings of its modal coordinate over ``periods`` exact periods."""
    import fd_model.arrow
    from fd_model.arrow.discretization import BeamGrid

    case = free_case(periods * 2 * math.pi / omega)
    grid = BeamGrid(case, fd_model.arrow.DEFAULT_INTERVALS)
    phi = _mode_shape(grid.x, lam, coef, case.arrow.length)
    phi /= np.abs(phi).max()
    result = fd_model.arrow.solve(case, initial=lambda x: (1e-3 * phi, np.zeros_like(x)))
    xf = result.field_x
    weight = np.interp(xf, grid.x, grid.mass / grid.h)
    p = result.field_y @ (weight * _mode_shape(xf, lam, coef, case.arrow.length))
    t = result.field_t
    i = np.nonzero(np.sign(p[:-1]) * np.sign(p[1:]) < 0)[0]
    if len(i) < 2:
        return math.nan
    tc = t[i] - p[i] * (t[i + 1] - t[i]) / (p[i + 1] - p[i])
    return math.pi / ((tc[-1] - tc[0]) / (len(tc) - 1))


def exudyn_exact_frequencies(case, count: int = 3) -> np.ndarray:
    """The first ``count`` angular frequencies [rad/s] of the free–free beam with the head mass
    (the Exudyn arrow's bending modes: y'' = y''' = 0 at the nock, y'' = 0 and
    EI y''' = -m_g ω² y at the head)."""
    ei, rho_a = case.arrow.bending_stiffness, case.arrow.mass_per_length
    l, m_g = case.arrow.length, case.arrow.head_mass

    def det(beta):
        b = beta / l
        c, s, ch, sh = math.cos(beta), math.sin(beta), math.cosh(beta), math.sinh(beta)
        mass = m_g * ei * b**4 / rho_a
        rows = [[-b**2, 0, b**2, 0], [0, -b**3, 0, b**3],
                [-b**2 * c, -b**2 * s, b**2 * ch, b**2 * sh],
                [ei * b**3 * s + mass * c, -ei * b**3 * c + mass * s,
                 ei * b**3 * sh + mass * ch, ei * b**3 * ch + mass * sh]]
        return np.linalg.det(np.array(rows)) / ch**2

    grid = np.linspace(0.5, 4 * math.pi + 2, 4000)
    vals = [det(g) for g in grid]
    roots = [brentq(det, a, b, xtol=1e-14) for a, b, fa, fb in
             zip(grid[:-1], grid[1:], vals[:-1], vals[1:]) if fa * fb < 0]
    return np.sqrt(ei / rho_a) * (np.array(roots[:count]) / l) ** 2


def _frequency_check(name, model, what, exact_rad_s, measured_rad_s, tolerance, source, detail):
    f = exact_rad_s / (2 * math.pi)
    return Check(name, model, what, "Hz", f, f * (1 - tolerance), f * (1 + tolerance),
                 measured_rad_s / (2 * math.pi), source,
                 f"relative error {measured_rad_s / exact_rad_s - 1:+.3g} (bound ±{tolerance:g}); "
                 + detail)


def fd_frequency_checks(mode: str) -> list[Check]:
    count, periods = FD_FREQUENCY[mode]
    checks = []
    for k, (lam, omega, coef) in enumerate(fd_exact_modes(free_case(1e-3), count), start=1):
        checks.append(_frequency_check(
            f"fd_frequency_{k}", "fd", f"FD bending frequency {k} against the exact frequency "
            "equation (spring at the nock, head mass)", omega, fd_frequency(lam, coef, omega,
                                                                            periods),
            FD_FREQUENCY_TOLERANCE, "tests/test_fd_free_vibration.py",
            f"λ = {lam:.6f}; default resolution, {periods} periods from the exact mode shape"))
    return checks


def exudyn_frequency_checks(mode: str) -> list[Check]:
    from multibody.arrow.modes import bending_frequencies

    case = load_case(STANDARD)
    count = 1 if mode == "quick" else 3
    exact = exudyn_exact_frequencies(case, count)
    measured = bending_frequencies(case, EXUDYN_ELEMENTS)[:count]
    return [_frequency_check(
        f"exudyn_frequency_{k}", "exudyn", f"Exudyn bending frequency {k} against the exact "
        "frequency equation (free nock, head mass)", e, m, tol,
        "tests/test_multibody_modes.py", f"{EXUDYN_ELEMENTS} ANCF elements")
        for k, (e, m, tol) in enumerate(zip(exact, measured, EXUDYN_FREQUENCY_TOLERANCE), start=1)]


# -- Pękalski's exact solution -------------------------------------------------------------------
def pekalski_errors(levels) -> tuple[list, float]:
    """[(max |nock error|, max |mid-arrow error|) [m] per (N, dt)] of FD against Pękalski's modal
    solution of the linear problem, and the peak |y_modal(0, t)| [m]."""
    import fd_model.arrow
    from fd_model.pekalski import ModalSolution

    case = load_case(STANDARD, PEKALSKI_OVERRIDES)
    modal = ModalSolution(case)
    errors, peak = [], math.nan
    for n, dt in levels:
        result = fd_model.arrow.solve(case, n, dt)
        nock = np.asarray(modal.y1(0.0, result.t)).ravel()
        mid = np.asarray(modal.y1(case.arrow.length / 2, result.t)).ravel()
        fd_mid = result.field_y[:, result.field_y.shape[1] // 2]
        errors.append((float(np.abs(result.series["y_nock"] - nock).max()),
                       float(np.abs(fd_mid - mid).max())))
        peak = float(np.abs(nock).max())
    return errors, peak


def pekalski_checks(mode: str) -> list[Check]:
    levels = PEKALSKI_LEVELS[mode]
    errors, peak = pekalski_errors(levels)
    n, dt = levels[-1]
    checks = [Check("fd_vs_pekalski", "fd", "FD nock path against Pękalski's exact modal "
                    "solution (no contact, hinged head, no axial force, offset release), max "
                    "error over the peak", "", 0.0, 0.0, PEKALSKI_TOLERANCE, errors[-1][0] / peak,
                    "tests/test_fd_solver.py",
                    f"N = {n}, dt = {dt * 1e6:g} µs; max |error| {errors[-1][0]:.3g} m of the "
                    f"peak {peak:.3g} m")]
    if len(levels) > 1:
        e = np.array(errors)
        ratios = e[:-1] / e[1:]
        checks.append(Check("fd_vs_pekalski_refinement", "fd", "FD against Pękalski: error ratio "
                            "per halving of h and dt (nock and mid-arrow, smallest)", "",
                            4.0, PEKALSKI_MIN_RATIO, math.inf, float(ratios.min()),
                            "tests/test_fd_solver.py",
                            "ratios: " + ", ".join(f"{r:.3g}" for r in ratios.ravel())))
    return checks


# -- energy and mirror -------------------------------------------------------------------------
def energy_checks(fd_result, exudyn_result) -> list[Check]:
    """The energy-balance residuals of the standard case at default resolution."""
    checks = []
    if fd_result is not None:
        residual = float(np.abs(fd_result.energy_residual()).max())
        scale = max(float(np.abs(fd_result.energy[k]).max())
                    for k in ("lateral_kinetic", "bending"))
        checks.append(Check("fd_energy", "fd", "FD energy-balance residual over the peak "
                            "lateral energy, standard case", "", 0.0, 0.0, FD_ENERGY_TOLERANCE,
                            residual / scale, "tests/test_fd_solver.py",
                            f"max |residual| {residual:.3g} J, peak lateral energy {scale:.3g} J"))
    if exudyn_result is not None:
        residual = float(np.abs(exudyn_result.energy_residual()).max())
        scale = peak_lateral_energy(exudyn_result)
        checks.append(Check("exudyn_energy", "exudyn", "Exudyn energy-balance residual over the "
                            "peak lateral energy, standard case", "", 0.0, 0.0,
                            EXUDYN_ENERGY_TOLERANCE, residual / scale,
                            "tests/test_multibody_launch.py", "supplied minus stored, with the "
                            f"axial strain energy and the axial damping's loss: max |residual| "
                            f"{residual:.3g} J, peak lateral energy {scale:.3g} J"))
    return checks


def mirror_check(fd_result) -> Check:
    """The mirrored standard case gives exactly -y and -R on the same times."""
    import fd_model.arrow

    y_r = fd_result.case.release.finger_offset
    mirror = fd_model.arrow.solve(load_case(STANDARD, {"release.finger_offset": -y_r,
                                                       "grip.side": "-y"}))
    same = (np.array_equal(mirror.t, fd_result.t) and mirror.field_y.shape == fd_result.field_y.shape
            and mirror.events["contact_intervals"] == fd_result.events["contact_intervals"])
    measured = (max(float(np.abs(mirror.field_y + fd_result.field_y).max()),
                    float(np.abs(mirror.series["R"] + fd_result.series["R"]).max()))
                if same else math.inf)
    return Check("fd_mirror", "fd", "FD mirror test: grip.side = -y and the finger offset negated "
                 "give exactly -y and -R (max of |y_mirror + y| [m] and |R_mirror + R| [N])",
                 "", 0.0, 0.0, 0.0, measured, "tests/test_fd_solver.py",
                 "same times and contact intervals" if same else
                 "the times or the contact intervals differ")


# -- the study ---------------------------------------------------------------------------------
def run(mode: str = "quick", standard: dict | None = None, progress=None) -> CodeVerification:
    """Every check of the module docstring in ``mode`` (quick or full).

    ``standard`` may hold {"fd": Result, "exudyn": Result} of the standard case at default
    resolution (the report's own runs when its case is the standard one), reused for the energy
    and mirror checks; what it lacks is solved here. A check that raises is a failed check
    (measured NaN) whose detail names the error, so the report is still written."""
    if mode not in MODES:
        raise ValueError(f"code verification {mode!r}: one of {', '.join(MODES)}")
    start = time.perf_counter()
    standard = dict(standard or {})
    out = CodeVerification(mode)

    def attempt(name, model, what, source, make):
        if progress:
            progress(f"code verification ({mode}): {name} ...")
        try:
            found = make()
        except Exception as err:          # a failing code is a failed check, not a crash
            found = [Check(name, model, what, "", math.nan, math.nan, math.nan, math.nan, source,
                           f"raised {type(err).__name__}: {err}")]
        out.checks.extend(found if isinstance(found, list) else [found])

    def standard_run(model):
        if standard.get(model) is None:
            from bowarrow import models

            standard[model] = models.get(model).solve_function()(load_case(STANDARD))
        return standard[model]

    case = mms_case()
    attempt("fd_mms_space", "fd", "FD manufactured solution: observed order in space",
            "tests/test_fd_mms.py",
            lambda: _order_check("fd_mms_space", "FD manufactured solution: observed order in "
                                 "space (h halved at fixed dt)", MMS_SPACE[mode], case))
    attempt("fd_mms_time", "fd", "FD manufactured solution: observed order in time",
            "tests/test_fd_mms.py",
            lambda: _order_check("fd_mms_time", "FD manufactured solution: observed order in "
                                 "time (dt halved at fixed N)", MMS_TIME[mode], case))
    attempt("fd_frequency_1", "fd", "FD bending frequency", "tests/test_fd_free_vibration.py",
            lambda: fd_frequency_checks(mode))
    attempt("exudyn_frequency_1", "exudyn", "Exudyn bending frequency",
            "tests/test_multibody_modes.py", lambda: exudyn_frequency_checks(mode))
    attempt("fd_vs_pekalski", "fd", "FD against Pękalski's exact modal solution",
            "tests/test_fd_solver.py", lambda: pekalski_checks(mode))
    attempt("fd_energy", "fd", "FD energy-balance residual", "tests/test_fd_solver.py",
            lambda: energy_checks(standard_run("fd"), None))
    attempt("exudyn_energy", "exudyn", "Exudyn energy-balance residual",
            "tests/test_multibody_launch.py", lambda: energy_checks(None, standard_run("exudyn")))
    attempt("fd_mirror", "fd", "FD mirror test", "tests/test_fd_solver.py",
            lambda: mirror_check(standard_run("fd")))
    out.wall_time_s = time.perf_counter() - start
    return out
