r"""Pękalski's (1990) linear model as an exact modal (Krylov-function) solution (seed eqs 3–11).

Units SI; x is the material coordinate from the nock, t the time since release.

The vibration y1 (seed eqs 4, 6–8; model spec "Pękalski's model")
------------------------------------------------------------------
.. math::

    EI\,y_1'''' + \rho A\,\ddot y_1 = 0, \qquad
    y_1''(0) = 0,\ EI\,y_1'''(0) + k_n y_1(0) = 0, \qquad y_1(l) = 0,\ y_1''(l) = 0,

    y_1(x, 0) = \frac{b}{l}(x - l), \qquad \dot y_1(x, 0) = 0,

with :math:`k_n = \eta_b k_{ys}` (``case.bow.string_stiffness``) and b = ``case.release.offset``; the
nock condition is the spec's :math:`EI y''' - H y' + k_n y = 0` with H = 0, eq 6 with the same sign.
The initial shape puts the nock at :math:`y_1(0, 0) = -b`.

Solution: :math:`y_1 = \sum_n q_n(t)\,\varphi_n(x)` over the mass-normalised modes of
:mod:`fd_model.pekalski.modes`, :math:`q_n = q_n(0)\cos\omega_n t` with the projections
:math:`q_n(0) = \int\rho A\,y_1(x, 0)\,\varphi_n\,dx` in closed form. Exact in time; the only
approximation is the truncation to ``n_modes`` modes. The initial shape violates only the shear
condition at the nock, so :math:`q_n(0) = O(\lambda_n^{-4})` and the truncation error of y1 falls
as :math:`N^{-3.5}` (L2) and :math:`N^{-3}` (max); :math:`\dot y_1` and :math:`y_1'` converge more
slowly (:math:`O(\lambda^{-2})`, :math:`O(\lambda^{-3})` coefficients).

The string leaves at t_l (decision)
-----------------------------------
The spec's string spring acts only while the string is on (t < t_l). By default
(``string_leaves=True``) the state :math:`(y_1, \dot y_1)` at t_l is projected, in closed form, on
the modes of the same beam with :math:`k_n = 0` (``n_modes + 1`` of them: the rigid rotation about the
head hinge, :math:`\omega = 0`, and the pinned–free modes), and the modal sum continues from there:
:math:`Q_m(t) = Q_m\cos\omega_m\tau + \dot Q_m\sin(\omega_m\tau)/\omega_m`, :math:`\tau = t - t_l`
(:math:`Q_0 + \dot Q_0\tau` for the rotation). This is the problem the finite-difference solver
solves with ``grip.contact = 'none'``, a hinged head, no axial force and ``release.kind = 'offset'``,
so the two can be compared over the whole run (:class:`ModalSolution`). ``string_leaves=False``
keeps Pękalski's spring on for the whole run, as his eq 6 reads.

Pękalski's rigid rotation (eqs 3, 9–11)
---------------------------------------
With the button's material point :math:`x_\gamma(t) = l_n - s(t)` of the shared forward motion
(:class:`bowarrow.forward.ForwardMotion`), for :math:`0 \le t \le t_f` (``grip.contact = 'rigid'``)

.. math::

    y(x, t) = y_1(x, t) - \frac{x}{x_\gamma(t)}\,y_1(x_\gamma(t), t) \qquad \text{(eq 9)},

so :math:`y(x_\gamma, t) = 0`, and for :math:`t > t_f`

.. math::

    y(x, t) = y_1(x, t) + \frac{x}{l}\left(y(l, t_f) + (t - t_f)\,V_{y,\max}\right) \qquad \text{(eq 11)}.

The head velocity during eq 9, with :math:`\dot x_\gamma = -v`:

.. math::

    V_y(t) = \frac{\partial y}{\partial t}(l, t) = -\frac{l}{x_\gamma}\left(\dot y_1(x_\gamma, t)
        - v\,y_1'(x_\gamma, t)\right) - \frac{l\,v}{x_\gamma^2}\,y_1(x_\gamma, t).

t_f (decision): the seed defines it as the instant of maximum transverse head velocity. Here it is
the instant of maximum :math:`|V_y|` on :math:`(0, t_l]`: the absolute value makes t_f independent of
the sign (and size) of b, as the linear model is odd in b; the search ends at t_l because
:math:`V_y` grows without bound as :math:`x_\gamma \to 0` (eq 9 divides by :math:`x_\gamma`) and
Pękalski's internal ballistics end when the string leaves. The maximum is located on a uniform grid
of ``n_search`` points and refined by a bounded Brent search between the grid neighbours.
``grip.contact = 'none'`` gives y = y1 (no rotation, no t_f). There is no contact force in this
kinematic model: R is NaN.

Outputs: the series on a uniform grid of step ``output_step`` up to the end time (t_g unless the
case sets ``model.end_time``), the field on :func:`bowarrow.result.material_grid`.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
from scipy.optimize import minimize_scalar

from bowarrow import models
from bowarrow.case import Case
from bowarrow.errors import CaseError, OptionError, SolverError
from bowarrow.forward import ForwardMotion
from bowarrow.resources import check_memory
from bowarrow.result import Result, material_grid

from fd_model.pekalski.modes import BeamModes

#: Defaults of the modes, the output step [s] and the t_f search grid: the registry's
#: (:data:`bowarrow.models.PEKALSKI`). The output step only samples the modal sum, exact at every
#: output time.
N_MODES = models.PEKALSKI.options["n_modes"].default
OUTPUT_STEP = models.PEKALSKI.options["output_step"].default
N_SEARCH = models.PEKALSKI.options["n_search"].default
#: Arrays of (times x modes) floats that a modal evaluation holds at once (the phases, their
#: cosines and sines, the coordinates and their rates), for the memory check of :func:`solve`.
MODAL_ARRAYS = 6


class ModalSolution:
    r"""The vibration y1(x, t) of Pękalski's beam as a modal sum (module docstring).

    Parameters
    ----------
    case : Case
        Uses l, EI, ρA, k_n, b and, for ``string_leaves``, t_l of the forward motion.
    n_modes : int
        Modes kept with the string spring (and ``n_modes + 1`` without it after t_l).
    string_leaves : bool
        Re-project on the free-nock modes at t_l (default) or keep the spring for the whole run.

    Attributes
    ----------
    spring_modes, free_modes : BeamModes
        Modes with k_n and (if ``string_leaves``) with k_n = 0.
    q0 : ndarray
        Modal coordinates of the initial shape [m kg^1/2] (the modes are mass-normalised).
    t_switch : float
        t_l, or inf without ``string_leaves``.
    """

    def __init__(self, case: Case, n_modes: int = N_MODES, string_leaves: bool = True):
        check_modes(n_modes)
        arrow = case.arrow
        beam = (arrow.length, arrow.bending_stiffness, arrow.mass_per_length)
        self.spring_modes = BeamModes(*beam, case.bow.string_stiffness, n_modes)
        self.q0 = self.spring_modes.project_line(-case.release.offset)
        self.t_switch = ForwardMotion(case).events.t_l if string_leaves else math.inf
        self.free_modes = None
        if math.isfinite(self.t_switch):
            self.free_modes = BeamModes(*beam, 0.0, n_modes + 1)
            overlap = self.free_modes.overlap(self.spring_modes)
            q, qdot = self._spring_coordinates(np.array([self.t_switch]))
            self._q_switch, self._qdot_switch = overlap @ q[0], overlap @ qdot[0]

    def _spring_coordinates(self, t):
        wt = np.outer(t, self.spring_modes.omega)
        return self.q0 * np.cos(wt), -self.q0 * self.spring_modes.omega * np.sin(wt)

    def _free_coordinates(self, t):
        omega = self.free_modes.omega
        tau = (t - self.t_switch)[:, None]
        wt = tau * omega
        safe = np.where(omega > 0, omega, 1.0)
        q = self._q_switch * np.cos(wt) + self._qdot_switch * np.where(omega > 0, np.sin(wt) / safe,
                                                                       tau)
        qdot = -self._q_switch * omega * np.sin(wt) + self._qdot_switch * np.cos(wt)
        return q, qdot

    def _evaluate(self, x, t, order, rate, pointwise):
        t = np.atleast_1d(np.asarray(t, dtype=float))
        x = np.atleast_1d(np.asarray(x, dtype=float))
        if pointwise and x.shape != t.shape:
            raise ValueError("ModalSolution.at: x and t must have the same shape")
        out = np.empty(t.shape if pointwise else (len(t), len(x)))
        for phase, modes, coordinates in ((t < self.t_switch, self.spring_modes,
                                           self._spring_coordinates),
                                          (t >= self.t_switch, self.free_modes,
                                           self._free_coordinates if self.free_modes else None)):
            if not np.any(phase):
                continue
            q = coordinates(t[phase])[1 if rate else 0]
            if pointwise:
                out[phase] = np.sum(q * modes.shapes(x[phase], order), axis=1)
            else:
                out[phase] = q @ modes.shapes(x, order).T
        return out

    def y1(self, x, t, order: int = 0) -> np.ndarray:
        """The ``order``-th x-derivative of y1 on the grid x [m] at times t [s]: shape (nt, nx)."""
        return self._evaluate(x, t, order, rate=False, pointwise=False)

    def y1_rate(self, x, t, order: int = 0) -> np.ndarray:
        """∂y1/∂t (its ``order``-th x-derivative) on the grid x at times t: shape (nt, nx) [m/s]."""
        return self._evaluate(x, t, order, rate=True, pointwise=False)

    def at(self, x, t, order: int = 0, rate: bool = False) -> np.ndarray:
        """y1 (or ∂y1/∂t with ``rate``), ``order``-th x-derivative, at the pairs (x[i], t[i])."""
        return self._evaluate(x, t, order, rate=rate, pointwise=True)


def check_modes(n_modes) -> None:
    """Raise OptionError unless ``n_modes`` is an integer >= 1."""
    if not isinstance(n_modes, int) or isinstance(n_modes, bool) or n_modes < 1:
        raise OptionError(f"n_modes = {n_modes!r}: must be an integer >= 1")


def y1(case: Case, x, t, n_modes: int = N_MODES, string_leaves: bool = True) -> np.ndarray:
    """Pękalski's vibration y1(x, t) [m] on the grid x [m] at times t [s], shape (nt, nx)."""
    return ModalSolution(case, n_modes, string_leaves).y1(x, t)


class PekalskiMotion:
    r"""The total motion y = y1 + y2 of eqs 9 and 11 (module docstring).

    Parameters
    ----------
    case : Case
        A Pękalski case (see :func:`check_case`).
    modal : ModalSolution
        Its vibration y1.
    n_search : int
        Grid points of the t_f search on (0, t_l].

    Attributes
    ----------
    t_f : float or None
        Instant of the maximum |V_y| on (0, t_l] [s] (None with ``grip.contact = 'none'``).
    head_velocity_max : float or None
        V_y(t_f) [m/s].
    head_at_t_f : float or None
        y(l, t_f) [m].
    """

    def __init__(self, case: Case, modal: ModalSolution, n_search: int = N_SEARCH):
        self.case, self.modal = case, modal
        self.forward = ForwardMotion(case)
        self.rotates = case.grip.contact == "rigid"
        self.t_f = self.head_velocity_max = self.head_at_t_f = None
        if self.rotates:
            t_l = self.forward.events.t_l
            if not math.isfinite(t_l):
                raise CaseError("Pekalski's model needs the string to leave (t_l finite) to bound "
                                "the t_f search; bow.force_curve = 'none' has no t_l")
            grid = np.linspace(0.0, t_l, n_search)
            speed = np.abs(self.head_velocity(grid))
            j = int(np.argmax(speed))
            lo, hi = grid[max(j - 1, 0)], grid[min(j + 1, n_search - 1)]
            found = minimize_scalar(lambda t: -abs(self.head_velocity(t)[0]), bounds=(lo, hi),
                                    method="bounded", options={"xatol": 1e-12})
            self.t_f = float(found.x) if -found.fun >= speed[j] else float(grid[j])
            self.head_velocity_max = float(self.head_velocity(self.t_f)[0])
            self.head_at_t_f = float(self._rotation_eq9(np.array([self.t_f]))[0]
                                     * case.arrow.length)

    def _rotation_eq9(self, t):
        """Slope of the rotation of eq 9, -y1(x_gamma, t)/x_gamma [-]."""
        x_gamma = self.forward.contact_point(t)
        return -self.modal.at(x_gamma, t) / x_gamma

    def head_velocity(self, t) -> np.ndarray:
        """V_y(t) = ∂y/∂t(l, t) under eq 9 [m/s] at times t < t_g."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        x_gamma = self.forward.contact_point(t)
        v = self.forward.v(t)
        y1 = self.modal.at(x_gamma, t)
        rate = self.modal.at(x_gamma, t, rate=True) - v * self.modal.at(x_gamma, t, order=1)
        length = self.case.arrow.length
        return -length * rate / x_gamma - length * v * y1 / x_gamma**2

    def rotation_slope(self, t) -> np.ndarray:
        """Slope y2/x of the rigid rotation about the nock at times t [-] (eqs 9, 11)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        slope = np.zeros_like(t)
        if not self.rotates:
            return slope
        before = t <= self.t_f
        slope[before] = self._rotation_eq9(t[before])
        slope[~before] = (self.head_at_t_f + (t[~before] - self.t_f) * self.head_velocity_max
                          ) / self.case.arrow.length
        return slope

    def y(self, x, t) -> np.ndarray:
        """Total deflection y(x, t) [m] on the grid x at times t, shape (nt, nx)."""
        x = np.atleast_1d(np.asarray(x, dtype=float))
        return self.modal.y1(x, t) + np.outer(self.rotation_slope(t), x)


def check_case(case: Case) -> None:
    """Refuse a case outside Pękalski's linear model (:data:`bowarrow.models.PEKALSKI`'s
    ``supports``: offset release, no axial force, hinged head, rigid or no grip contact).

    Raises
    ------
    CaseError
        Naming the key, its value and what is needed.
    """
    models.PEKALSKI.check_case(case)


class PekalskiResult(Result):
    """A :class:`Result` whose directory also holds ``pekalski.png`` (shapes as the seed's Fig 1,
    the vibration y1 and the head velocity with t_f). ``motion`` is the :class:`PekalskiMotion`
    it was computed from."""

    motion: PekalskiMotion | None = None

    def extra_figures(self, directory: Path) -> None:
        if self.motion is not None:
            from fd_model.pekalski.figure import pekalski_figure

            pekalski_figure(self, self.motion, directory / "pekalski.png")


def solve(case: Case, n_modes: int = N_MODES, output_step: float = OUTPUT_STEP,
          string_leaves: bool = True, n_search: int = N_SEARCH) -> Result:
    """Pękalski's model on a case: the modal y1, then eqs 9 and 11 (module docstring).

    Parameters
    ----------
    case : Case
        A Pękalski case (``release.kind = 'offset'``, hinged head, no axial force, grip contact
        'rigid' for eqs 9 and 11 or 'none' for y = y1).
    n_modes : int
        Modes of the truncated sum (default :data:`N_MODES`).
    output_step : float
        Step of the uniform output grid [s].
    string_leaves : bool
        Switch the string spring off at t_l by re-projection (default), or keep it on.
    n_search : int
        Grid points of the t_f search.

    Returns
    -------
    PekalskiResult
    """
    start = time.perf_counter()
    check_case(case)
    if not output_step > 0:
        raise OptionError(f"output_step = {output_step!r}: must be > 0 s")
    if not isinstance(n_search, int) or n_search < 3:
        raise OptionError(f"n_search = {n_search!r}: must be an integer >= 3")
    check_modes(n_modes)
    times = max(ForwardMotion(case).end_time / output_step, n_search)
    check_memory(8.0 * n_modes * (MODAL_ARRAYS * times + n_modes),
                 f"n_modes = {n_modes} with output_step = {output_step:g} s and "
                 f"n_search = {n_search}")
    modal = ModalSolution(case, n_modes, string_leaves)
    motion = PekalskiMotion(case, modal, n_search)
    forward = motion.forward
    ev = forward.events
    end = forward.end_time
    t = np.linspace(0.0, end, max(int(math.ceil(end / output_step)) + 1, 2))
    s, v, _ = forward.state(t)
    length = case.arrow.length
    ends = motion.y([0.0, length], t)
    x_contact = np.where(t <= ev.t_g, forward.contact_point(t), np.nan)
    field_y = motion.y(material_grid(case), t)
    if not np.all(np.isfinite(field_y)):
        bad = t[~np.all(np.isfinite(field_y), axis=1)][0]
        raise SolverError(f"pekalski: non-finite deflection at t = {bad:.6g} s")
    series = {"t": t, "s": s, "v": v, "v_cm": v, "E": forward.force(t), "y_nock": ends[:, 0],
              "y_head": ends[:, 1], "R": np.full_like(t, np.nan), "x_contact": x_contact}
    if motion.rotates:
        message = (f"t_f = {motion.t_f * 1e3:.4f} ms (max |V_y| on (0, t_l]), "
                   f"V_y,max = {motion.head_velocity_max:.4g} m/s, "
                   f"y(l, t_f) = {motion.head_at_t_f * 1e3:.4g} mm")
    else:
        message = "y = y1 (grip.contact = 'none': no rigid rotation)"
    result = PekalskiResult(
        model="pekalski", case=case, series=series, field_t=t, field_y=field_y,
        events={"t_r": ev.t_r, "t_l": ev.t_l, "t_f": motion.t_f, "t_g": ev.t_g,
                "contact_intervals": [[0.0, motion.t_f]] if motion.rotates else []},
        method={"name": "modal sum (Krylov functions), exact in time",
                "order_space": "modal truncation: L2 error of y1 ~ n_modes^-3.5",
                "order_time": "exact",
                "string": "re-projected on free-nock modes at t_l" if string_leaves
                else "spring on for the whole run",
                "t_f_rule": "max |V_y| on (0, t_l]" if motion.rotates else None},
        resolution={"n_modes": n_modes, "output_step": float(t[1] - t[0]), "n_output": len(t),
                    "n_search": n_search},
        settings={"string_leaves": string_leaves},
        counters={"n_spring_modes": modal.spring_modes.n_modes,
                  "n_free_modes": modal.free_modes.n_modes if modal.free_modes else 0,
                  "highest_frequency_hz": float(modal.spring_modes.omega[-1] / (2 * math.pi))},
        status=0, message=message)
    result.motion = motion
    result.wall_time = time.perf_counter() - start
    return result
