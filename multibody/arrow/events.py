r"""Integration in segments that end exactly at the events, and the record of accepted steps.

Three events end a segment (the model switches there, and the next segment starts with
accelerations consistent with the new forces):

- t_r, end of the finger release: a time event at the shared forward motion's t_r (the nock path
  is prescribed on the shared rigid s(t)); the finger constraint is switched off there;
- t_l, the string leaves: the elastic model's own nock reaches D = l_n - u_x = l_0 (measured,
  not the rigid t_l); the bow force and the string's lateral spring are switched off;
- t_g, the nock passes the grip: u_x = X_g (measured); the run stops there unless the case gives
  ``model.end_time``.

A segment runs Exudyn's ``SolveDynamic`` with a fixed step and no adaptive step control, from the
state where the previous one stopped. For a position event its pre-step user function stops the
segment when the coming step would bring the nock (extrapolated with its velocity and
acceleration) within three steps of the level; the event is then found by the secant method on the
time tau of a short final segment (state restored before each try) until
|u_x(tau) - level| / u_x' < ``tol_t``. Every accepted state (t, q, q_t) is recorded.
"""

from __future__ import annotations

import math

import exudyn as exu
import numpy as np

from bowarrow.errors import SolverError
from bowarrow.validity import (MAX_GROWTH, excitation_amplitude, growth_failure_message,
                               relative_to_rigid_motion)

from multibody.engine import TIME_EPS, SegmentSolver, step_count


class SegmentRunner(SegmentSolver):
    """Run a :class:`multibody.arrow.build.Model` segment by segment, recording the accepted states.

    Parameters
    ----------
    model : Model
    settings : exudyn.SimulationSettings
        Settings of every segment (start, end and number of steps are set here).
    step : float
        Nominal step [s].
    tol_t : float
        Event time tolerance [s].
    max_growth : float
        The growth bound G of :mod:`bowarrow.validity`, the FD solver's criterion: a recorded
        state with a nodal |Y| (the lateral deflection of a node from the median plane) above
        G times the excitation amplitude a of
        :func:`bowarrow.validity.excitation_amplitude` stops the run with a SolverError naming
        the time, the growth, the axial compression at the nock (EA (1 - |r'(0)|), this
        model's own) and the Euler load pi^2 EI / l^2
        (:func:`bowarrow.validity.growth_failure_message`); no bound if a = 0. A state that is
        not finite stops it too.
    floor : multibody.arrow.tolerance.RoundingFloor, optional
        With it, every record of an accepted state sets Newton's absolute tolerance of the
        coming step to ``atol_factor`` x B(q) (:mod:`multibody.arrow.tolerance`); without it the
        settings' absolute tolerance stays as given.
    atol_factor : float
        The multiple of B(q).

    Attributes
    ----------
    counters : dict
        Exudyn's counts summed over the segments (tries of the event search included), as
        :class:`multibody.engine.SegmentSolver`; ``discontinuous_iterations``: Exudyn's
        iterations on the contact switches (one per step when nothing switches; a switch that
        does not settle is an error, see :data:`multibody.arrow.integrate.DISCONTINUOUS`).
    """

    def __init__(self, model, settings, step: float, tol_t: float = 1e-10,
                 max_growth: float = MAX_GROWTH, floor=None, atol_factor: float = 1.0):
        super().__init__(model.mbs, settings, counted=("newton_iterations", "jacobian_updates",
                                                       "discontinuous_iterations"))
        self.model = model
        self.step = step
        self.tol_t = tol_t
        self.nock_x = model.mbs.GetNodeODE2Index(model.nodes[0])
        self._y_index = model.ode2_indices()[1::4]
        self.max_growth = max_growth
        self.amplitude = excitation_amplitude(model.case)
        self.limit = max_growth * self.amplitude if self.amplitude > 0 else math.inf
        self.q, self.q_t = [], []
        #: name -> probe() -> float, evaluated with every record (forces Exudyn computes).
        self.probes = {}
        self.probed = {}
        self._watch = None     # level of the position event the pre-step function watches
        self.floor = floor
        self.atol_factor = atol_factor
        #: Newton's absolute tolerance of the coming step [N] (last set from the floor)
        self.atol = settings.timeIntegration.newton.absoluteTolerance
        self.atol_range = [math.inf, 0.0]   # smallest and largest absolute tolerance set [N]
        # the Newton settings of the segments and of the running segment's solver (references
        # into Exudyn's objects, written before every step)
        self._newton = settings.timeIntegration.newton
        self._solver = self._solver_newton = None

    # -- state ----------------------------------------------------------------------------------
    def nock(self):
        """(u_x, u_x') of the nock now."""
        sd = self.mbs.systemData
        return sd.GetODE2Coordinates()[self.nock_x], sd.GetODE2Coordinates_t()[self.nock_x]

    def record(self, t: float) -> None:
        """Record (t, q, q_t) and the probes; trip the growth guard (:attr:`abort`)."""
        q = np.array(self.mbs.systemData.GetODE2Coordinates())
        v = np.array(self.mbs.systemData.GetODE2Coordinates_t())
        self._guard(t, q)
        if self.floor is not None:
            self.atol = self.atol_factor * self.floor.bound(q)
            # Exudyn's solver copies the Newton settings when a segment starts: set its copy
            # (for the coming step) and the settings (for the next segment)
            self._newton.absoluteTolerance = self.atol
            solver = self.mbs.sys.get("dynamicSolver")
            if solver is not None:
                if solver is not self._solver:      # a new segment's solver: its copy
                    self._solver, self._solver_newton = solver, solver.newton
                self._solver_newton.absoluteTolerance = self.atol
            self.atol_range[0] = min(self.atol_range[0], self.atol)
            self.atol_range[1] = max(self.atol_range[1], self.atol)
        if self.times and abs(self.times[-1] - t) <= TIME_EPS:
            # a segment's start, recorded already as the previous one's end: the state is the
            # same, the probes keep the values from before the switch (the finger force at t_r
            # is the fingers' last, not the 0 after they let go)
            self.q[-1], self.q_t[-1] = q, v
            return
        values = {name: probe() for name, probe in self.probes.items()}
        self.times.append(float(t))
        self.q.append(q)
        self.q_t.append(v)
        for name, value in values.items():
            self.probed.setdefault(name, []).append(value)

    def _guard(self, t: float, q) -> None:
        """Trip the growth guard if a nodal |Y| exceeds the limit or is not finite (see the class
        docstring)."""
        y = np.abs(q[self._y_index])
        peak = float(y.max())
        if peak > self.limit and q[self.nock_x] >= self.model.case.grip_position:   # free
            peak = float(np.max(np.abs(relative_to_rigid_motion(self.model.line.x_nodes,
                                                                q[self._y_index]))))
        if peak <= self.limit or self.abort is not None:
            return
        x_nodes = self.model.line.x_nodes
        if not math.isfinite(peak):
            where = float(x_nodes[int(np.argmax(~np.isfinite(y)))])
            self.abort = (f"t = {t * 1e3:.6f} ms: deflection not finite at x = {where:.4g} m: "
                          "the run diverged")
            return
        arrow = self.model.case.arrow
        slope = q[self._y_index[0] + 1:self._y_index[0] + 3]       # x', y' displacements
        compression = arrow.axial_stiffness * (1.0 - float(np.hypot(1.0 + slope[0], slope[1])))
        self.abort = growth_failure_message(
            "Exudyn", t, peak / self.amplitude, self.amplitude, compression,
            math.pi**2 * arrow.bending_stiffness / arrow.length**2, max_growth=self.max_growth,
            where=float(x_nodes[int(np.argmax(y))]))

    def failure(self, err) -> str:
        """:meth:`multibody.engine.SegmentSolver.failure`'s message with the Newton tolerances of
        the failed step (the absolute one as its multiple of the rounding bound B)."""
        message = super().failure(err)
        newton = self.settings.timeIntegration.newton
        if self.floor is None:
            return (f"{message}; tolerances: relative {newton.relativeTolerance:.3g}, absolute "
                    f"{self.atol:.3g} N")
        return (f"{message}; tolerances: relative {newton.relativeTolerance:.3g}, absolute "
                f"{self.atol:.3g} N (newton_atol {self.atol_factor:.3g} x the residual's "
                f"rounding bound {self.atol / self.atol_factor:.3g} N), at most "
                f"{newton.maxIterations} iterations")

    def _truncate(self, n: int) -> None:
        del self.times[n:], self.q[n:], self.q_t[n:]
        for values in self.probed.values():
            del values[n:]

    def stop_before_step(self, h: float) -> bool:
        """While a position event is watched: stop when the coming step would bring the nock
        (extrapolated with its velocity and acceleration) within three steps of the level."""
        if self._watch is None:
            return False
        # the state at the step's start, which record() has just read
        u, v = self.q[-1][self.nock_x], self.q_t[-1][self.nock_x]
        a = self.mbs.systemData.GetODE2Coordinates_tt()[self.nock_x]
        span = 3 * h   # this step and two more
        return u + v * span + 0.5 * max(a, 0.0) * span**2 >= self._watch

    # -- segments -------------------------------------------------------------------------------
    def advance(self, t_end: float) -> None:
        """Integrate to t_end with steps of at most the nominal step."""
        t0 = self.time
        if t_end <= t0 + TIME_EPS:
            return
        self._watch = None
        self.segment(t0, t_end, step_count(t_end - t0, self.step))

    def advance_to_level(self, level: float, t_max: float) -> float | None:
        """Integrate until the nock's u_x reaches level [m] (located) or t_max; the event time."""
        u, _ = self.nock()
        if u < level and self.time < t_max - TIME_EPS:
            t0 = self.time
            self._watch = level
            self.segment(t0, t_max, step_count(t_max - t0, self.step))
            self._watch = None
        u, v = self.nock()
        if u >= level - 1e-15 and self.time < t_max - TIME_EPS:
            raise SolverError(f"t = {self.time:.6e} s: the nock passed u_x = {level:g} m within a "
                              "step before the event was located (step too large?)")
        if self.time >= t_max - TIME_EPS and u < level:
            return None
        return self._locate(level)

    def _locate(self, level: float) -> float:
        """Secant search for the final segment length tau that ends at u_x = level."""
        sd = self.mbs.systemData
        start_state, n_rec, t0 = sd.GetSystemState(), len(self.times), self.time
        u0, v0 = self.nock()
        tries = [(0.0, u0 - level)]
        tau = (level - u0) / v0
        for _ in range(30):
            self.counters["event_refinements"] += 1
            self._truncate(n_rec)
            sd.SetSystemState(start_state, configuration=exu.ConfigurationType.Current)
            self.segment(t0, t0 + tau, step_count(tau, self.step))
            u, v = self.nock()
            g = u - level
            if abs(g) / v < self.tol_t:
                return self.time
            tries.append((tau, g))
            (ta, ga), (tb, gb) = tries[-2], tries[-1]
            tau = tb - gb * (tb - ta) / (gb - ga)
        raise SolverError(f"t = {t0:.6e} s: the event u_x = {level:g} m was not located to "
                          f"{self.tol_t:g} s in 30 secant steps")
