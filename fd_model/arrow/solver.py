r"""The time loop of the finite-difference solver: events, grip contact, energy terms, the Result.

Events
------
t_r, t_l and t_g come from :class:`bowarrow.forward.ForwardMotion` (exact; an event after the
run's end, ``model.end_time``, is reported as None, as Exudyn does); the run is cut into
segments at them and each segment into equal steps no longer than ``dt``, so steps land on the
events. At a segment start the loads jump (fingers let go of the nock at t_r, the string spring
and the bow force go at t_l, the button at t_g), and the accelerations are restarted from the
equation of motion with the new loads (Newmark's rule would otherwise average the loads across
the jump and lose an order).

Grip contact at :math:`x_\gamma(t) = l_n - s(t)`, :math:`\sigma` = ``case.grip.side``, with
:math:`y_\gamma = y(x_\gamma, t) = w^T y` (:mod:`fd_model.arrow.discretization`), until t_g:

- ``unilateral``: the pressure button of :class:`bowarrow.case.Grip`, with preload
  :math:`F_p`, protrusion :math:`y_p` and stop stiffness :math:`k_{stop}`. The arrow depresses
  the plunger by :math:`\delta = \sigma y_\gamma + y_p`; the force on the arrow is
  :math:`R = -\sigma f(\delta)`, :math:`f = 0` for :math:`\delta \le 0`,
  :math:`f = \min(k_{stop}\delta, F_p + k_g\delta)` for :math:`\delta > 0`. Three states, each
  affine in y (:func:`contact_branches`, :class:`Branch`): off (:math:`\delta \le 0`,
  R = 0); on the stop (:math:`0 \le \delta \le \delta^* = F_p/(k_{stop} - k_g)`,
  :math:`R = -k_{stop} y_\gamma - \sigma k_{stop} y_p`, only with :math:`F_p > 0`); on the
  spring (:math:`\delta \ge \delta^*`, :math:`R = -k_g y_\gamma - \sigma (F_p + k_g y_p)`). A
  state's stiffness goes into the banded step matrix (:math:`k\,w w^T`), its force at
  :math:`y_\gamma = 0`, :math:`R_0`, onto the right-hand side (:mod:`fd_model.arrow.newmark`): each step
  is linear. With :math:`F_p = y_p = 0` the states are off and the spring,
  :math:`R = -k_g y_\gamma`: the seed's button (eq 17), and the step's arithmetic is that of
  the spring alone (:math:`R_0 = 0` is skipped, not added). The initial state comes from
  :meth:`bowarrow.case.Case.initial_deflection`: with a protrusion the line from the nock to the
  plunger tip, touching it with zero force. A stiff stop (:math:`k_{stop} \gg k_g`) raises the
  frequency of the contact oscillation (below); its switches are located all the same;
- ``bilateral``: the spring :math:`R = -k_g y_\gamma` acts always. A very stiff spring approaches
  ``rigid`` (at the rate tests/test_fd_contact_stiff.py pins) if the step resolves the
  button's contact oscillation, :math:`\omega_c \approx (k / (2\sqrt2\,
  EI^{1/4} (\rho A)^{3/4}))^{2/3}` [rad/s]: the trapezoidal rule is stable at any step but
  does not resolve what it steps over;
- ``rigid``: the constraint :math:`y(x_\gamma, t) = 0` with R its Lagrange multiplier, held from
  t = 0 to t_g (bilateral: the dynamic counterpart of Pękalski's kinematic eq 9, which holds
  the arrow on the grip as well). Decision: it is not released when R would pull. A unilateral
  rigid button must re-engage by an impact, and a point impulse on an Euler–Bernoulli beam has a
  singular velocity response (:math:`\dot y \sim t^{-1/2}` at the point): the discrete impact
  then depends on the grid, and where the arrow brushes the button many times at tiny amplitude
  right after release (kooi1998-linear), it destroys the solution. The times when R has
  the pulling sign are visible in the R series; the unilateral spring is the button that lets go.
  The arrow must start on the grip: Pękalski's offset start does not, his eq 9 turns it onto the
  grip (:func:`fd_model.arrow.initial_states.grip_line_start`, for his beam with a true contact);
- ``none``: R = 0.

A switch of the unilateral button (at :math:`\delta = 0` or :math:`\delta = \delta^*`) is located
inside the step: the trial step with the present state's loads ends beyond its range
:math:`[\delta_{lo}, \delta_{hi}]` (closed: both neighbours are consistent at a bound), and the
Illinois (modified regula falsi) method finds the root of the switching function
:math:`\pm(\delta - \delta_{bound})` of the bound crossed, each evaluation a trapezoidal step from
the step start to the trial time; the step then ends at the switch, the state becomes the
neighbour beyond the bound, and the next step starts from there (a step that crosses both bounds
switches twice). Besides ``contact_intervals`` (the button not off), the events carry
``contact_peak_force``, the peak |R| of each interval [N]: right after release the arrow may
brush the button with tiny forces (the dispersive Euler–Bernoulli response to the nock's start
reaches the button as tiny oscillations), which are contact intervals of the model but not of any
measurement. No chatter: after a switch the new state is kept
for at least one step (a grazing contact that would switch straight back across the same bound
switches at the end of that step instead, and is counted in ``counters['deferred_switches']``);
more than MAX_SWITCHES_PER_STEP switches in one step fail as chatter.

Energy terms (:data:`bowarrow.result.ENERGY_COLUMNS`), discrete versions
--------------------------------------------------------------------------
:math:`T = \tfrac12 \dot y^T M \dot y`, :math:`U_b` of :mod:`fd_model.arrow.discretization`,
string :math:`\tfrac12 k_n y_0^2` (frozen at t_l), button: the energy of the state applied at
each level, :math:`R^2/(2k) + U_0` (:class:`Branch`; the integral of f, equal to
:meth:`bowarrow.case.Grip.button_energy` inside the state's range, and continued across its
bounds as the state is, so that the discrete balance holds on a level whose state is kept one
step beyond its range), 0 while off or rigid, frozen at t_g (the button keeps what it holds as
the nock leaves it, as the string carries its energy off at t_l); works accumulated with the
trapezoidal rule of the scheme itself, over step n → n+1,

- fingers: :math:`\tfrac12 M_0 (\dot y_{0,n+1}^2 - \dot y_{0,n}^2)
  + \tfrac12 (Q_n + Q_{n+1}) (y_{0,n+1} - y_{0,n})`: the kinetic energy they give the held
  nock node, whose velocity is the path's (exact), and the scheme's trapezoidal work of the force
  :math:`Q = P - M_0 \ddot y_0 = (K y)_0 - f_0` they pass on to the shaft (P the reaction of
  row 0, :meth:`fd_model.arrow.newmark.Newmark.nock_internal`);
- axial: :math:`-\tfrac12 (E_n K_{H1} y_n + E_{n+1} K_{H1} y_{n+1})^T (y_{n+1} - y_n)`;
- slide: :math:`\int R\,y'(x_\gamma)\,\dot s\,dt` by the trapezoidal rule (a rigid button's
  step-mean force by the midpoint rule), with
  :math:`y'(x_\gamma)` the slope of the contact interpolant (an independent quadrature);
- work of E: :math:`\int_{l_n - s}^{l_n} E(D)\,dD`, exact; forward kinetic
  :math:`\tfrac12 m_s \dot s^2`.

The forward motion is rigid, so work_E = forward_kinetic identically (both exact), and the balance
is the lateral one: work_fingers + work_axial + work_slide = the change of lateral_kinetic +
bending + string_spring + button_spring. With these terms the scheme's discrete balance is exact
except for the slide quadrature (with a rigid button, of its step-mean force); the residual shrinks
with the step. The terms are built from the scheme's
own matrices, so a closing balance shows that the integrator and the bookkeeping agree, not that
the matrices are the model's (a wrong EI or H in :class:`~fd_model.arrow.discretization.BeamGrid`
closes it too): the tests check the bending energy and the axial work against quadratures of the
output field with the case's EI and H.

Failure
-------
:class:`bowarrow.errors.SolverError`, naming the time and what was exceeded, if

- the step matrix loses positive definiteness (:mod:`fd_model.arrow.newmark`);
- a deflection is not finite;
- the deflection outgrows its excitation (the criterion of :mod:`bowarrow.validity`, shared with
  the Exudyn model): the model is linear in the excitation, so the bound is
  relative to it, :math:`\max_x |y| > G\,a` with the excitation amplitude
  :math:`a = \max(|y_r|, |b|, \max|y(x, 0)|, \max|\dot y(x, 0)|\,t_{end})` (finger offset,
  Pękalski's offset: :func:`bowarrow.validity.excitation_amplitude`; a given initial state, this
  solver's addition) and G = ``max_growth`` (default MAX_GROWTH,
  :data:`bowarrow.validity.MAX_GROWTH`); an arrow whose compression it cannot carry grows
  without bound, at any excitation. The message says "buckles" only under axial compression (E > 0 and the axial force on); without it
  the growth is a divergence. A run without an excitation amplitude (a = 0: no release, at rest,
  driven by a ``source`` only, whose response scale the solver does not know) has no growth bound;
- the slope leaves the small-slope range of the linear model, :math:`\max |y'| >`
  ``max_slope`` (default MAX_SLOPE = 1, 45 degrees): a validity bound on the excitation (the
  slope scales with it), not on stability,
  checked on the completed run (the error names the first time it is exceeded); the checks
  above run every step.
"""

from __future__ import annotations

import importlib.util
import math
import time
from typing import NamedTuple

import numpy as np

from bowarrow import models
from bowarrow.case import Case, Grip
from bowarrow.errors import OptionError, SolverError
from bowarrow.forward import ForwardMotion
from bowarrow.resources import check_memory
from bowarrow.result import Result, material_grid
from bowarrow.validity import (
    MAX_GROWTH,
    excitation_amplitude,
    growth_failure_message,
    relative_to_rigid_motion,
)
from fd_model.arrow.discretization import BeamGrid
from fd_model.arrow.newmark import Loads, Newmark, State, not_definite

#: Default grid intervals N, time step [s] and bound on max|y'| (beyond it the small-slope model
#: is meaningless): the registry's (:data:`bowarrow.models.FD`).
DEFAULT_INTERVALS = models.FD.options["n_intervals"].default
DEFAULT_DT = models.FD.options["dt"].default
MAX_SLOPE = models.FD.options["max_slope"].default

#: Contact switch location stops at a bracket shorter than this fraction of dt, or at a switching
#: function smaller than this fraction of its value at the end of the step that crossed it.
SWITCH_TIME_TOL = 1e-9
SWITCH_VALUE_TOL = 1e-9

#: Peak bytes per node and time level: the records (y and ydot, 16) and the temporaries of the
#: output's energy terms, with a margin.
RECORD_BYTES = 64

#: Switches allowed per time step before the contact is declared chattering.
MAX_SWITCHES_PER_STEP = 4

#: Time levels recorded between two growth checks (:meth:`_Run._check`, on the records).
CHECK_EVERY = 64

#: Time levels per block of the output's passes over the field (temporaries that stay small).
BLOCK_LEVELS = 1024

#: Steps from which a run takes the compiled march by default (``compiled`` of :func:`solve`).
COMPILED_MIN_STEPS = 4000


class Records:
    """The run's output at every time level, in preallocated arrays (grown by doubling):
    t [s], y and ydot [m, m/s] at the nodes, the contact force R [N], the nock's acceleration
    [m/s^2] and the fingers' reaction [N], the contact branch applied; per step (level i - 1 to
    i, row i - 1), E at its start and end [N] and the fingers' work over it [J]."""

    def __init__(self, nodes: int, capacity: int):
        self.size = 0
        self.t = np.empty(capacity)
        self.y = np.empty((capacity, nodes))
        self.v = np.empty((capacity, nodes))
        self.contact_force = np.empty(capacity)
        self.nock_acceleration = np.empty(capacity)
        self.finger_force = np.empty(capacity)
        self.steps = np.empty((capacity, 3))
        self.branches = []

    def add(self, st: State, branch: Branch, step=None) -> None:
        """Record state st with its branch, and the step that ended there, (E at its start, E
        at its end, the fingers' work)."""
        i = self.size
        if i == len(self.t):
            self._grow()
        self.t[i], self.contact_force[i] = st.t, st.contact_force
        self.y[i], self.v[i] = st.y, st.v
        self.nock_acceleration[i], self.finger_force[i] = st.a[0], st.finger_force
        if step is not None:
            self.steps[i - 1] = step
        self.branches.append(branch)
        self.size = i + 1

    def reserve(self, levels: int) -> None:
        """Room for ``levels`` more levels."""
        while self.size + levels > len(self.t):
            self._grow()

    def _grow(self):
        for name in ("t", "y", "v", "contact_force", "nock_acceleration", "finger_force",
                     "steps"):
            old = getattr(self, name)
            new = np.empty((2 * len(old), *old.shape[1:]))
            new[:len(old)] = old
            setattr(self, name, new)


class Branch(NamedTuple):
    r"""One affine piece of the grip contact: :math:`R = R_0 - k\,y(x_\gamma)` while the
    depression :math:`\delta = \sigma y(x_\gamma) + y_p` lies in the closed range
    [low, high] [m], with the stored energy :math:`R^2/(2k) + U_0` (0 if k = 0)."""

    name: str          #: 'off', 'stop', 'spring' (unilateral), 'bilateral', 'rigid'
    kind: str          #: :attr:`fd_model.arrow.newmark.Loads.contact`: 'off', 'spring' or 'rigid'
    stiffness: float   #: k [N/m]
    force0: float      #: R_0 [N], the force at y(x_gamma) = 0
    low: float         #: the depression range [m]
    high: float
    energy0: float     #: U_0 [J]


OFF = Branch("off", "off", 0.0, 0.0, -math.inf, 0.0, 0.0)


def contact_branches(grip: Grip) -> list[Branch]:
    r"""The branches of the grip contact, in the order of the depression: ``[off, ...]``.

    Unilateral (:class:`bowarrow.case.Grip`): :math:`R = -\sigma f(\delta)`, each branch
    :math:`f = a + b\,\delta` gives :math:`k = b`, :math:`R_0 = -\sigma (a + b\,y_p)`:
    off (:math:`\delta \le 0`), the stop (:math:`a = 0, b = k_{stop}`,
    :math:`0 \le \delta \le \delta^*`, only with a preload :math:`F_p > 0`), the spring
    (:math:`a = F_p, b = k_g`, :math:`\delta \ge \delta^*`). Stored energy, the integral of f:
    :math:`f^2/(2 k_{stop})` on the stop; on the spring
    :math:`U(\delta^*) + (f^2 - f^{*2})/(2 k_g)` with :math:`f^* = F_p + k_g\delta^*` and
    :math:`U(\delta^*)` from :meth:`bowarrow.case.Grip.button_energy`. With
    :math:`F_p = y_p = 0`: ``[off, spring]`` with :math:`R_0 = U_0 = 0`, the seed's button.
    Bilateral: ``[off, bilateral]`` (:math:`R = -k_g y` whatever its sign); rigid:
    ``[off, rigid]``; none: ``[off]``.
    """
    if grip.contact == "none":
        return [OFF]
    if grip.contact == "rigid":
        return [OFF, Branch("rigid", "rigid", 0.0, 0.0, -math.inf, math.inf, 0.0)]
    k_g = grip.button_stiffness
    if grip.contact == "bilateral":
        return [OFF, Branch("bilateral", "spring", k_g, 0.0, -math.inf, math.inf, 0.0)]
    sigma, y_p, f_p = grip.side, grip.button_protrusion, grip.button_preload
    star = grip.stop_depression
    chain = [OFF]
    if f_p > 0:
        k_stop = grip.button_stop_stiffness
        chain.append(Branch("stop", "spring", k_stop, -sigma * (k_stop * y_p), 0.0, star, 0.0))
    f_star = f_p + k_g * star
    u_star = grip.button_energy(sigma * (star - y_p))
    chain.append(Branch("spring", "spring", k_g, -sigma * (f_p + k_g * y_p), star, math.inf,
                        u_star - f_star**2 / (2 * k_g)))
    return chain


def solve(case: Case, n_intervals: int = DEFAULT_INTERVALS, dt: float = DEFAULT_DT, *,
          max_growth: float = MAX_GROWTH, max_slope: float = MAX_SLOPE, source=None,
          initial=None, compiled: bool | None = None) -> Result:
    """Solve the transverse motion of the arrow by finite differences.

    Parameters
    ----------
    case : Case
        The case (see :mod:`bowarrow.case`).
    n_intervals : int
        Grid intervals N (N + 1 nodes), default DEFAULT_INTERVALS.
    dt : float
        Largest time step [s], default DEFAULT_DT; steps are shortened to land on the events
        and on contact switches.
    max_growth : float
        Bound on max|y| over the excitation amplitude (see the module docstring); beyond it the
        run fails.
    max_slope : float
        Bound on max|y'| (small slopes); beyond it the run fails.
    source : callable, optional
        ``source(t, x) -> (q, point_loads)``: an external line load q [N/m] at the nodes x and a
        list of point forces ``(x_p, P)`` [m, N], added to the right-hand side (method of
        manufactured solutions).
    initial : callable, optional
        ``initial(x) -> (y, ydot)`` at the nodes, replacing the case's initial state
        (:meth:`bowarrow.case.Case.initial_deflection`, at rest); its ``description``, if it has
        one, is recorded in ``settings['initial']`` (e.g.
        :func:`fd_model.arrow.initial_states.grip_line_start`).
    compiled : bool or None
        Take the stretches of steps without a contact switch in the compiled march
        (:mod:`fd_model.arrow.compiled`, numba, the ``fast`` extra; the same results to
        rounding): True, False, or None (default): if numba is installed and the run has at
        least COMPILED_MIN_STEPS steps (importing numba and loading the compiled march cost
        about what it saves on a shorter run). Not with a ``source`` (the Python step takes
        the run) nor for a rigid contact's steps.

    Returns
    -------
    Result
        model 'fd', with every time step as an output row.

    Raises
    ------
    OptionError
        On an option out of range (n_intervals < 4 or not an integer, dt <= 0, a bound <= 0), or
        a ``source`` or ``initial`` that is not callable.
    SolverError
        On a failure (see the module docstring), naming the time and the cause.
    """
    if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0):
        raise OptionError(f"dt = {dt!r}: must be a positive number of seconds")
    for name, hook in (("source", source), ("initial", initial)):
        if hook is not None and not callable(hook):
            raise OptionError(f"{name} = {hook!r}: must be a function (see fd_model.arrow.solve), "
                              "a hook for tests, not a command-line value")
    for name, bound in (("max_growth", max_growth), ("max_slope", max_slope)):
        if not (isinstance(bound, (int, float)) and 0 < bound < math.inf):
            raise OptionError(f"{name} = {bound!r}: must be a positive number")
    start = time.perf_counter()
    grid = BeamGrid(case, n_intervals)
    run = _Run(case, grid, float(dt), (max_growth, max_slope), source, initial,
               compiled_march(compiled, case, float(dt), source))
    loop = time.perf_counter()
    run.march()
    run.counters["loop_seconds"] = time.perf_counter() - loop
    return run.result(time.perf_counter() - start)


def compiled_march(choice, case: Case, dt: float, source):
    """The module :mod:`fd_model.arrow.compiled` if the run takes it (``compiled`` of
    :func:`solve`), else None."""
    if choice not in (None, True, False):
        raise OptionError(f"compiled = {choice!r}: must be True, False or None (where it pays)")
    if choice is False or source is not None:
        return None
    if choice is None and not (ForwardMotion(case).end_time / dt >= COMPILED_MIN_STEPS
                               and importlib.util.find_spec("numba") is not None):
        return None
    try:
        from fd_model.arrow import compiled
    except ImportError as err:
        raise OptionError(f"compiled = True: {err}; install the fast extra "
                          "(pip install 'archers-paradox[fast]')") from None
    return compiled


class _Run:
    """One run: the time loop and its records."""

    def __init__(self, case, grid, dt, bounds, source, initial, compiled=None):
        self.case, self.grid, self.dt = case, grid, dt
        self.motion = ForwardMotion(case)
        self.events = self.motion.events
        self.t_end = self.motion.end_time
        check_memory(RECORD_BYTES * (grid.n + 1) * (self.t_end / dt + 1),
                     f"n_intervals = {grid.n} with dt = {dt:g} s to t = {self.t_end:.4g} s")
        self.max_growth, self.max_slope = bounds
        self.source, self.initial = source, initial
        self.sigma = case.grip.side
        self.protrusion = case.grip.button_protrusion
        self.model = case.grip.contact
        self.kn = case.bow.string_stiffness
        self.stepper = Newmark(grid)
        self.compiled = compiled
        nodes = grid.n + 1   # the records of one compiled trial step (_step), not kept
        self._scratch = (np.empty(2), np.empty((2, nodes)), np.empty((2, nodes)), np.empty(2),
                         np.empty(2), np.empty(2), np.empty((2, 3)))
        self.chain = contact_branches(case.grip)
        self.finger = case.release.kind == "finger"
        self.hinged = case.model.head == "hinged"
        if self.finger and self.model != "none" and grid.point(
                case.bow.draw_length - case.release.finger_travel)[0] == 0:
            raise SolverError("t = 0: the contact point reaches the nock's cells (x_gamma < 2h) "
                              "while the fingers hold the nock; not supported")
        self.counters = {"located_switches": 0, "switch_iterations": 0, "deferred_switches": 0}
        self.intervals = []
        # every time level (located switches add a few to the steps of dt)
        self.records = Records(grid.n + 1, math.ceil(1.05 * self.t_end / dt) + 64)
        self._checked = 0          # the levels checked by _check

    # -- loads -------------------------------------------------------------------------------
    def _segments(self):
        ev = self.events
        cuts = sorted({t for t in (ev.t_r if self.finger else 0.0, ev.t_l, ev.t_g)
                       if 0.0 < t < self.t_end} | {self.t_end})
        a = 0.0
        for b in cuts:
            n = max(1, math.ceil((b - a) / self.dt * (1 - 1e-12)))
            times = a + (b - a) * np.arange(1, n + 1) / n
            times[-1] = b
            yield a, b, times
            a = b

    def _bow_force(self, t, end_of: float):
        """E at times t; at t = t_l as the end of a step, its left limit."""
        t = np.asarray(t, dtype=float)
        t_l = self.events.t_l
        if end_of == t_l:
            t = np.where(t == t_l, np.nextafter(t_l, 0.0), t)
        return self.motion.force(t)

    def _held(self, b):
        """Whether the fingers hold the nock in the segment ending at b."""
        return self.finger and b <= self.events.t_r

    def _loads(self, t, e, point, nock, b, branch, speed):
        """Loads of a step ending at t inside the segment ending at b, from E [N], the
        interpolation ``point`` at x_gamma(t) (:meth:`BeamGrid.point`), the prescribed nock
        y [m] (None if free), the contact's :class:`Branch` and ds/dt [m/s] at t (E, y and
        ds/dt as Python floats)."""
        return Loads(bow_force=e, string=self.kn if b <= self.events.t_l else 0.0, nock=nock,
                     hinged=self.hinged, contact=branch.kind, point=point,
                     source=None if self.source is None else self._nodal_source(t), speed=speed,
                     stiffness=branch.stiffness, force0=branch.force0)

    def _loads_at(self, t, b, branch):
        """:meth:`_loads` at one time t (a segment start, a trial of a switch location)."""
        t = float(t)
        s, speed, _, e = self.motion.at(t)
        if b == self.events.t_l and t == b:   # E at t_l as the end of a step: its left limit
            e = self.motion.at(math.nextafter(t, 0.0))[3]
        nock = (self.motion.nock_at(t), *self._nock_rates(t)) if self._held(b) else None
        point = self.grid.point(self.case.bow.draw_length - s)  # x_gamma = l_n - s
        return self._loads(t, e, point, nock, b, branch, speed)

    def _nock_rates(self, t):
        """(ydot [m/s], yddot [m/s^2]) of the nock path at one time t <= t_r (at t_r the left
        limits: the nock leaves the fingers with the path's velocity), as floats; the formulas of
        :meth:`bowarrow.forward.ForwardMotion.nock_path` in scalar arithmetic."""
        rel = self.case.release
        s, v, a, _ = self.motion.at(min(t, self.events.t_r))
        s_r = rel.finger_travel
        xi = min(s / s_r, 1.0)
        if rel.finger_path == "smooth":
            dp, ddp = 30 * xi**2 - 60 * xi**3 + 30 * xi**4, 60 * xi - 180 * xi**2 + 120 * xi**3
        else:
            dp, ddp = 1.0, 0.0
        y_r = rel.finger_offset
        return -y_r * dp * v / s_r, -y_r * (ddp * v * v / (s_r * s_r) + dp * a / s_r)

    def _nodal_source(self, t):
        g = self.grid
        q, points = self.source(t, g.x)
        f = np.asarray(q, dtype=float) * g.cell_weight
        for xp, p in points:
            k0, w, _ = g.point(xp)
            f[k0:k0 + 4] += p * w
        return f

    # -- contact logic ---------------------------------------------------------------------
    def _depression(self, st):
        """delta = sigma y(x_gamma) + y_p [m] at st (:meth:`bowarrow.case.Grip.depression`)."""
        return self.sigma * st.contact_deflection + self.protrusion

    def _crossing(self, branch, st):
        """The end of ``branch``'s depression range that st lies beyond, as (direction, bound):
        (+1, high) above it, (-1, low) below it, None inside (the range is closed)."""
        delta = self._depression(st)
        if delta > branch.high:
            return 1, branch.high
        if delta < branch.low:
            return -1, branch.low
        return None

    def _violation(self, st, crossing):
        """The switching function of ``crossing`` = (direction, bound) at st, direction (delta -
        bound): > 0 beyond the bound."""
        direction, bound = crossing
        return direction * (self._depression(st) - bound)

    def _locate(self, st, f0, trial, loads, b, branch, crossing):
        """Switch time in (st.t, trial.t] by the Illinois method on the switching function of
        ``crossing``, which is f0 < 0 at st and > 0 at the trial step's end (both with the loads
        of ``branch``). Returns (tau, state at tau, loads) of the bracket end with the smaller
        |violation| (either side: the state flips there), or (st.t, None, None) if the bracket
        collapses onto the step start (a switch at st.t)."""
        lo, flo, lo_trial = st.t, f0, None
        hi, fhi = trial.t, self._violation(trial, crossing)
        hi_trial, fhi_exact, flo_exact = (trial, loads), fhi, f0
        f_tol = SWITCH_VALUE_TOL * fhi
        span = hi - lo
        side = 0
        for _ in range(100):
            self.counters["switch_iterations"] += 1
            tau = hi - fhi * (hi - lo) / (fhi - flo)
            tau = min(max(tau, lo + 1e-3 * (hi - lo)), hi)
            loads = self._loads_at(tau, b, branch)
            trial = self._step(st, tau, loads)
            f = self._violation(trial, crossing)
            if f > 0:
                hi, fhi, hi_trial, fhi_exact = tau, f, (trial, loads), f
                if side == 1:
                    flo /= 2
                side = 1
            else:
                lo, flo, lo_trial, flo_exact = tau, f, (trial, loads), f
                if side == -1:
                    fhi /= 2
                side = -1
            if hi - lo < SWITCH_TIME_TOL * span or abs(f) <= f_tol:
                break
        if lo_trial is None and hi - st.t < 1e-6 * span:
            return st.t, None, None
        if lo_trial is not None and abs(flo_exact) <= abs(fhi_exact):
            trial, loads = lo_trial
        else:
            trial, loads = hi_trial
        return trial.t, trial, loads

    # -- the loop ----------------------------------------------------------------------------
    def _initial_state(self):
        g = self.grid
        n = g.n + 1
        if self.initial is not None:
            y, v = (np.array(q, dtype=float) for q in self.initial(g.x))
        else:   # the case's straight start at rest, added to zeros: no negative zeros in y
            y, v = np.zeros(n), np.zeros(n)
            y += self.case.initial_deflection(g.x)
        a = np.zeros(n)
        if self.finger:
            y[0], v[0], a[0] = (float(q) for q in self.motion.nock_path(0.0))
        if self.hinged:
            y[-1] = v[-1] = 0.0
        return State(0.0, y, v, a)

    def _excitation(self, st):
        """The excitation amplitude a [m] of the module docstring, from the initial state st."""
        a = excitation_amplitude(self.case)
        if self.initial is not None:
            a = max(a, float(np.abs(st.y).max()), float(np.abs(st.v).max()) * self.t_end)
        return a

    def _compression(self, t):
        """(axial compression at the nock [N], the Euler load [N], a text naming both) at t."""
        compression = -float(self.grid.eta[0]) * self.motion.at(t)[3]
        euler = math.pi**2 * self.grid.ei / self.case.arrow.length**2
        return compression, euler, (f"axial compression {compression:.4g} N at the nock (Euler "
                                    f"load pi^2 EI/l^2 = {euler:.4g} N)")

    def _check(self):
        """Every CHECK_EVERY levels and at the end (or a failure), on the levels recorded since
        the last check: finite, and within the growth bound; the error names the first level
        that is not (a blow-up is stopped where it starts)."""
        rec, first = self.records, self._checked
        self._checked = rec.size
        peaks = np.abs(rec.y[first:rec.size]).max(axis=1)
        for i in first + np.flatnonzero(~(peaks <= self.limit)):
            self._check_level(rec.t[i], rec.y[i], peaks[i - first])

    def _check_level(self, t, y, peak):
        """:meth:`_check` at one level, whose max|y| is ``peak``."""
        if peak > self.limit and t > self.events.t_g:            # free: its own rigid motion
            peak = float(np.abs(relative_to_rigid_motion(self.grid.x, y)).max())
        if peak <= self.limit:
            return
        x, when = self.grid.x, f"t = {t * 1e3:.6f} ms"
        if not math.isfinite(peak):
            where = float(x[np.argmax(~np.isfinite(y))])
            raise SolverError(f"{when}: deflection not finite at x = {where:.4g} m: the run diverged")
        compression, euler, _ = self._compression(t)
        raise SolverError(growth_failure_message(
            "FD", t, peak / self.scale, self.scale, compression, euler,
            max_growth=self.max_growth, where=float(x[np.argmax(np.abs(y))])))

    def _check_slopes(self, t, y):
        """Once, on the completed run (rows of y: time levels): max|y'| within max_slope, or the
        first time it is exceeded (a validity bound, not a stability one: nothing is gained by
        checking it every step)."""
        slope = np.concatenate([np.abs(np.diff(y[a:a + BLOCK_LEVELS], axis=1)).max(axis=1)
                                for a in range(0, len(y), BLOCK_LEVELS)]) / self.grid.h
        over = np.flatnonzero(slope > self.max_slope)
        if len(over) == 0:
            return
        i = over[0]
        where = float(self.grid.x[np.argmax(np.abs(np.diff(y[i])))] + self.grid.h / 2)
        compression, _, load = self._compression(t[i])
        raise SolverError(
            f"t = {t[i] * 1e3:.6f} ms: slope |y'| = {slope[i]:.4g} at x = {where:.4g} m exceeds "
            f"max_slope = {self.max_slope:g}: the small-slope model is invalid at this excitation "
            f"(amplitude {self.scale:.4g} m" + (f", {load})" if compression > 0 else ")"))

    def march(self):
        """Step the run from t = 0 to its end, segment by segment (module docstring); a failure
        of a step is reported after the growth check of the levels before it (a blow-up's
        first sign)."""
        try:
            self._march()
        except SolverError:
            self._check()
            raise
        self._check()

    def _march(self):
        st = self._initial_state()
        self.scale = self._excitation(st)
        self.limit = self.max_growth * self.scale if self.scale > 0 else math.inf
        i = 0 if self.model in ("unilateral", "none") else 1   # the branch in chain; 0 is 'off'
        first = True
        for a_seg, b, times in self._segments():
            allowed = self.model != "none" and b <= self.events.t_g
            if not allowed and i > 0:
                self.intervals[-1][1] = a_seg
                i = 0
            inputs = self._step_inputs(times, b)
            if first:
                i = self._initial_branch(st, i, allowed)
                if i > 0:
                    self.intervals.append([0.0, None])
            st_loads = self._loads_at(st.t, b, self.chain[i])  # the loads at st.t
            st = self.stepper.acceleration(st, st_loads)
            if first:
                self.records.add(st, self.chain[i])
                first = False
            j = 0
            while j < len(times):
                if self.compiled is not None and self.chain[i].kind != "rigid":
                    j, st, st_loads = self._compiled_steps(st, st_loads, i, j, inputs, b,
                                                           allowed)
                    if j == len(times):
                        break
                st, st_loads, i = self._advance(st, st_loads, i, times[j], inputs[j], b,
                                                allowed)
                j += 1
        if i > 0:
            self.intervals[-1][1] = float(self.records.t[self.records.size - 1])

    def _step_inputs(self, times, b):
        """Per step of the segment ending at b, the step's end values as Python floats:
        (E, the interpolation at x_gamma, the prescribed nock (y, ydot, yddot) or None, ds/dt);
        for the compiled march, the same as arrays (``self.arrays``: times, E, k0, w, nock)."""
        e = self._bow_force(times, b)
        k0s, ws, dws = self.grid.points(self.motion.contact_point(times))
        points = list(zip(k0s.tolist(), ws, dws))
        speed = self.motion.v(times).tolist()
        if self._held(b):
            nock = [(y, *self._nock_rates(t)) for y, t in
                    zip(self.motion.nock_path(times)[0].tolist(), times.tolist())]
        else:
            nock = [None] * len(times)
        if self.compiled is not None:
            self.arrays = (times, e, k0s, ws,
                           np.array(nock, dtype=float) if nock[0] is not None
                           else np.zeros((len(times), 3)))
        return list(zip(e.tolist(), points, nock, speed))

    def _step(self, st, t1, loads):
        """One trapezoidal step from st to t1 with ``loads``: the compiled march's for one step
        where it is taken, else :meth:`fd_model.arrow.newmark.Newmark.step`."""
        if self.compiled is None or loads.contact == "rigid":
            return self.stepper.step(st, t1, loads)
        k0, w, _ = loads.point
        y, v, a = st.y.copy(), st.v.copy(), st.a.copy()
        held = loads.nock is not None
        nock = np.array([loads.nock if held else (0.0, 0.0, 0.0)])
        g, scratch = self.grid, self._scratch
        _, status, force, deflection, finger, info = self.compiled.march(
            st.t, y, v, a, st.finger_force, np.array([t1]), np.array([loads.bow_force]),
            np.array([k0]), w[None, :], nock, held, loads.string, loads.hinged, g.mass,
            g.bending_band, g.axial_band, loads.stiffness, loads.force0,
            loads.contact == "spring", False, 0.0, 0.0, -math.inf, math.inf, loads.bow_force,
            *scratch, 1)
        self.stepper.solves += 1
        if status == self.compiled.NOT_DEFINITE:
            raise not_definite(t1, info)
        return State(t1, y, v, a, force, deflection, finger)

    def _compiled_steps(self, st, st_loads, i, j, inputs, b, allowed):
        """Steps j, j + 1, ... of the segment ending at b in branch i by the compiled march
        (:func:`fd_model.arrow.compiled.march`), up to the segment's end or to the first step
        that leaves the branch (which :meth:`_advance` then takes). Returns (the index of the
        next step, the state reached, its loads)."""
        branch, rec, g = self.chain[i], self.records, self.grid
        times, e, k0s, ws, nock = self.arrays
        rec.reserve(len(times) - j)
        y, v, a = st.y.copy(), st.v.copy(), st.a.copy()
        done, status, force, deflection, finger, info = self.compiled.march(
            st.t, y, v, a, st.finger_force, times[j:], e[j:], k0s[j:], ws[j:], nock[j:],
            self._held(b), self.kn if b <= self.events.t_l else 0.0, self.hinged, g.mass,
            g.bending_band, g.axial_band, branch.stiffness, branch.force0,
            branch.kind == "spring", allowed and self.model == "unilateral", self.sigma,
            self.protrusion, branch.low, branch.high, st_loads.bow_force, rec.t, rec.y, rec.v,
            rec.contact_force, rec.nock_acceleration, rec.finger_force, rec.steps, rec.size)
        rec.size += done
        rec.branches.extend([branch] * done)
        self.stepper.solves += done
        if rec.size - self._checked >= CHECK_EVERY:
            self._check()
        if status == self.compiled.NOT_DEFINITE:
            raise not_definite(times[j + done], info)
        if done:
            last = j + done - 1
            e_last, point, nock_last, speed = inputs[last]
            st = State(float(times[last]), y, v, a, force, deflection, finger)
            st_loads = self._loads(st.t, e_last, point, nock_last, b, branch, speed)
        return j + done, st, st_loads

    def _initial_branch(self, st, i, allowed):
        """The contact branch at t = 0 from the initial state st (the unilateral button's by
        its depression, else ``i``); a rigid button needs the arrow on it."""
        k0, w, _ = self.grid.point(self.case.bow.draw_length)  # x_gamma(0) = l_n
        y_c = w @ st.y[k0:k0 + 4]
        if allowed and self.model == "unilateral":
            delta = self.sigma * y_c + self.protrusion
            i = next(j for j, br in enumerate(self.chain) if delta <= br.high)
        if self.model == "rigid" and abs(y_c) > 1e-12 * self.case.arrow.length:
            raise SolverError(
                f"t = 0: the arrow starts off the rigid button, y(x_gamma) = {y_c:.4g} m; "
                "the rigid contact holds y(x_gamma) = 0 from the start. Run it without "
                "the button (--set grip.contact=none) or with a spring button (--set "
                "grip.contact=unilateral --set grip.button_stiffness=622, k_g [N/m] of "
                "kooi1998-linear)" + (
                    "; or, for Pekalski's beam with a true contact, start from his line "
                    "turned onto the grip: model.head = 'mass' and fd_model.arrow.solve(case, "
                    "initial=fd_model.arrow.grip_line_start(case))"
                    if self.case.release.kind == "offset" else ""))
        return i

    def _advance(self, st, st_loads, i, t1, inputs, b, allowed):
        """One step from st to t1 with ``inputs`` of :meth:`_step_inputs`, in branch i of the
        chain; a switch of the unilateral button ends the step early at the located switch and
        the step goes on from there in the new branch. Returns (state, its loads, branch)."""
        e, point, nock, speed = inputs
        located = allowed and self.model == "unilateral"
        just_crossed = None   # the bound of the last switch in this step
        switches = 0
        while True:
            loads = self._loads(t1, e, point, nock, b, self.chain[i], speed)
            trial = self._step(st, t1, loads)
            crossing = self._crossing(self.chain[i], trial) if located else None
            if crossing is None or crossing[1] == just_crossed:
                if crossing is not None:   # straight back: no chatter
                    self.counters["deferred_switches"] += 1
                self._accept(st, st_loads, trial, loads, self.chain[i])
                return trial, loads, i
            switches += 1
            if switches > MAX_SWITCHES_PER_STEP:
                raise SolverError(f"t = {st.t * 1e3:.6f} ms: the contact switches more than "
                                  f"{MAX_SWITCHES_PER_STEP} times in one step (chatter)")
            just_crossed = crossing[1]
            f0 = self._violation(st, crossing)
            tau = st.t  # at the switch already: t = 0, or a deferred switch
            if f0 < 0.0:
                tau, trial, loads = self._locate(st, f0, trial, loads, b, self.chain[i],
                                                 crossing)
                self.counters["located_switches"] += 1
                if trial is not None:
                    self._accept(st, st_loads, trial, loads, self.chain[i])
                    st, st_loads = trial, loads
            i = self._switch(i, i + crossing[0], tau)
            if not tau < t1:
                return st, st_loads, i

    def _switch(self, old, new, at):
        """Branch ``new`` of the chain from time ``at`` on (a contact interval opens when the
        button leaves 'off', closes when it returns there); returns new."""
        if old == 0:
            self.intervals.append([at, None])
        elif new == 0:
            self.intervals[-1][1] = at
        return new

    def _accept(self, st, st_loads, new, loads, branch):
        """Record the step from st to new, with the loads at their times and the contact
        branch of the loads at new."""
        fingers = 0.0
        if loads.nock is not None:
            m0 = self.grid.mass[0]
            q0, q1 = st.finger_force - m0 * st.a[0], new.finger_force - m0 * new.a[0]
            fingers = (0.5 * m0 * (new.v[0] ** 2 - st.v[0] ** 2)
                       + 0.5 * (q0 + q1) * (new.y[0] - st.y[0]))
        self.records.add(new, branch, (st_loads.bow_force, loads.bow_force, fingers))
        if self.records.size - self._checked >= CHECK_EVERY:
            self._check()

    # -- output ------------------------------------------------------------------------------
    def result(self, wall):
        case, g, rec = self.case, self.grid, self.records
        m = rec.size
        t, y, v = rec.t[:m], rec.y[:m], rec.v[:m]
        self._check_slopes(t, y)
        s, speed, _ = self.motion.state(t)
        ev = self.events
        x_c = np.where(t <= ev.t_g, case.bow.draw_length - s, np.nan)
        r = rec.contact_force[:m]
        series = {"t": t, "s": s, "v": speed, "v_cm": speed, "E": self.motion.force(t),
                  "y_nock": y[:, 0],
                  "y_head": y[:, -1], "R": r, "x_contact": x_c}
        energy = self._energy(t, y, v, s, speed, r)
        intervals = [[float(a), float(b)] for a, b in self.intervals]
        peaks = [float(np.abs(r[(t >= a) & (t <= b)]).max()) for a, b in intervals]
        def reached(when):        # an event after the run's end (model.end_time) is None
            return when if math.isfinite(when) and when <= self.t_end else None

        events = {"t_r": reached(ev.t_r) if self.finger else None,
                  "t_l": reached(ev.t_l), "t_g": reached(ev.t_g),
                  "t_f": intervals[-1][1] if intervals else None,
                  "contact_intervals": intervals,
                  "contact_peak_force": peaks}
        counters = {"steps": m - 1, **self.counters, "solves": self.stepper.solves}
        peak = int(np.argmax(np.abs(r))) if len(r) else 0
        message = (f"reached t = {t[-1] * 1e3:.4f} ms in {counters['steps']} steps; "
                   f"{len(intervals)} contact interval(s); peak |R| = {abs(r[peak]):.4g} N")
        return Result(
            model="fd", case=case, series=series, field_t=t,
            field_y=g.resample(y, material_grid(case)), events=events,
            method={"name": "finite differences: central, self-adjoint with ghost points for "
                            "y'' = 0 at both ends; " + Newmark.method,
                    "order_space": models.FD.orders["space"],
                    "order_time": models.FD.orders["time"],
                    "contact": {"unilateral": "unilateral spring", "bilateral": "bilateral spring",
                                "rigid": "rigid bilateral (Lagrange multiplier, velocity level; "
                                         "R is the step mean)",
                                "none": "none"}[self.model],
                    "contact_point": "cubic Hermite (Catmull-Rom) interpolation, C1, ghost nodes "
                                     "from y'' = 0; the force is its transpose"},
            resolution={"n_intervals": g.n, "h": g.h, "dt": self.dt},
            settings={"max_growth": self.max_growth, "max_slope": self.max_slope,
                      "excitation_amplitude": self.scale,
                      "switch_time_tol": SWITCH_TIME_TOL, "source": self.source is not None,
                      "initial": (getattr(self.initial, "description", True)
                                  if self.initial is not None else False),
                      "energy_note": "rigid forward motion: no axial strain energy or axial "
                                     "damping, and work_E = forward_kinetic identically; the "
                                     "balance that can fail is the lateral one"},
            counters=counters, energy=energy, status=0, message=message, wall_time=wall)

    def _axial_work(self, y, e_pairs):
        """Per step, -1/2 (E_n K_H1 y_n + E_n+1 K_H1 y_n+1)^T (y_n+1 - y_n) [J] (module
        docstring), on the steps up to the last with a bow force (0 after), by blocks of
        levels (no temporaries of the whole field)."""
        work = np.zeros(len(e_pairs))
        forced = np.flatnonzero(e_pairs.any(axis=1))
        end = forced[-1] + 1 if len(forced) else 0
        for a in range(0, end, BLOCK_LEVELS):
            b = min(a + BLOCK_LEVELS, end)
            kh = self.grid.axial_force_per_e(y[a:b + 1])
            dy = np.diff(y[a:b + 1], axis=0)
            work[a:b] = -0.5 * (e_pairs[a:b, 0] * np.einsum("ij,ij->i", kh[:-1], dy)
                                + e_pairs[a:b, 1] * np.einsum("ij,ij->i", kh[1:], dy))
        return work

    def _energy(self, t, y, v, s, speed, r):
        case, g = self.case, self.grid
        ev = self.events
        ends = self.records.steps[:len(t) - 1]
        e_pairs, d_fingers = ends[:, :2], ends[:, 2]
        d_axial = self._axial_work(y, e_pairs)
        xg = case.bow.draw_length - s
        on_arrow = t <= ev.t_g
        k0, _, dw = g.points(xg)
        rows = np.arange(len(t))[:, None]
        slope = np.sum(dw * y[rows, k0[:, None] + np.arange(4)], axis=1)
        if self.model == "rigid":  # r is the mean force over the step ending at each level
            mean = 0.5 * (slope[1:] * on_arrow[1:] + slope[:-1]) * 0.5 * (speed[1:] + speed[:-1])
            d_slide = r[1:] * mean * np.diff(t)
        else:
            p_slide = np.where(on_arrow, r * slope * speed, 0.0)
            # a step starting at t_g starts without the button (the force left with it)
            starts = np.where(t[:-1] < ev.t_g, p_slide[:-1], 0.0)
            d_slide = 0.5 * (p_slide[1:] + starts) * np.diff(t)
        string = 0.5 * self.kn * np.where(t <= ev.t_l, y[:, 0], np.interp(ev.t_l, t, y[:, 0])) ** 2
        button = np.zeros_like(t)
        if self.model in ("unilateral", "bilateral"):
            stiffness = np.array([br.stiffness for br in self.records.branches])
            sprung = stiffness > 0
            button[sprung] = r[sprung] ** 2 / (2 * stiffness[sprung])
            button += np.array([br.energy0 for br in self.records.branches])
            at_g = np.flatnonzero(t == ev.t_g)   # frozen at t_g: the button keeps it
            button[t > ev.t_g] = button[at_g[0]] if len(at_g) else 0.0
        zero = np.zeros(1)
        return {"forward_kinetic": 0.5 * case.arrow.mass * speed**2,
                "lateral_kinetic": g.kinetic_energy(v),
                "bending": np.concatenate([g.bending_energy(y[a:a + BLOCK_LEVELS])
                                           for a in range(0, len(y), BLOCK_LEVELS)]),
                "string_spring": string,
                "button_spring": button,
                "work_E": self.motion.work(s),
                "work_fingers": np.concatenate([zero, np.cumsum(d_fingers)]),
                "work_axial": np.concatenate([zero, np.cumsum(d_axial)]),
                "work_slide": np.concatenate([zero, np.cumsum(d_slide)])}
