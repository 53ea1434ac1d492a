r"""Integrating the whole shot: Exudyn's generalized-alpha in segments ending at the events.

Segments (:class:`multibody.engine.SegmentSolver`, fixed step, no adaptive step, full Newton):

1. 0 to t_r (the shared rigid forward motion's end of the finger release, a time event): the
   fingers hold the nock's lateral path; then the finger constraint is off;
2. to the separation t_l: after the nock has held the string both ways to the last tenth of the
   power stroke (``multibody.shot.HOLD_UNTIL``), the first accepted step whose axial coupling force E <= 0 (the string
   would pull the arrow back) stops the segment, and the final step's length from the last
   record with E > 0 is found by the secant method until |E| <= ``event_tol`` x max E; then the
   axial and lateral couplings are off (the arrow has left the string);
3. to t_g: the arrow's nock reaches X_g = l_n (located the same way in X_nock - X_g, to
   ``event_tol`` x l_n); the run ends there. The bow and the string go on vibrating with the
   arrow gone, in the same system, to t_g.
"""

from __future__ import annotations

import exudyn as exu
import numpy as np

from bowarrow.errors import SolverError
from multibody.engine import TIME_EPS, SegmentSolver, full_newton_settings, step_count


def settings(opts: dict) -> exu.SimulationSettings:
    """Generalized-alpha with the options' spectral radius, full Newton to ``newton_rtol`` and
    ``newton_atol`` [N] (25 iterations), no adaptive step."""
    return full_newton_settings(opts["spectral_radius"], opts["newton_rtol"], opts["newton_atol"],
                                max_iterations=25)


class ShotRunner(SegmentSolver):
    """Records (t, q, q_t, E, F_lat, F_finger) at every accepted step and stops a segment when
    the watched function ``level() - target`` turns non-negative."""

    def __init__(self, shot, opts: dict):
        super().__init__(shot.bow.mbs, settings(opts), what="the whole shot")
        self.shot = shot
        self.step = opts["step"]
        self.event_tol = opts["event_tol"]
        self.q, self.q_t, self.force, self.lateral, self.finger = [], [], [], [], []
        self._states = []
        self.watch = None     #: (function of the current state, target): stop at >= 0

    def _output(self, item) -> float:
        mbs = self.mbs
        if not mbs.GetObjectParameter(item, "activeConnector"):
            return 0.0
        return float(mbs.GetObjectOutput(item, exu.OutputVariableType.Force))

    def axial_force(self) -> float:
        """E [N]: the string's push on the arrow's nock toward +X (0 once it has left)."""
        return self._output(self.shot.axial)

    def lateral_force(self) -> float:
        """F_lat [N]: the string's lateral force on the arrow's nock (+Y; 0 once it has left)."""
        shot = self.shot
        if shot.lateral_spring is None:
            return -self._output(shot.lateral)
        if not self.mbs.GetObjectParameter(shot.lateral, "activeConnector"):
            return 0.0
        y = self.mbs.systemData.GetODE2Coordinates()[
            self.mbs.GetNodeODE2Index(shot.arrow.nodes[0]) + 1]
        return -shot.lateral_spring() * float(y)

    def record(self, t: float) -> None:
        sd = self.mbs.systemData
        if self.times and abs(self.times[-1] - t) <= TIME_EPS:
            return
        self.times.append(float(t))
        self.q.append(np.array(sd.GetODE2Coordinates()))
        self.q_t.append(np.array(sd.GetODE2Coordinates_t()))
        self.force.append(self.axial_force())
        self.lateral.append(self.lateral_force())
        self.finger.append(-self._output(self.shot.arrow.finger))
        self._states = (self._states + [sd.GetSystemState()])[-2:]

    def stop_before_step(self, h: float) -> bool:
        if self.watch is None or len(self.times) < 2:
            return False
        fun, target = self.watch
        return fun() - target >= 0

    def advance(self, t_end: float) -> None:
        """Integrate to t_end (no watch)."""
        self.watch = None
        self.segment(self.time, t_end, step_count(t_end - self.time, self.step))

    def advance_to(self, fun, target: float, scale: float, t_max: float) -> float:
        """Integrate until fun() - target >= 0 (located to event_tol x scale); the time."""
        self.watch = (fun, target)
        self.segment(self.time, t_max, step_count(t_max - self.time, self.step))
        self.watch = None
        if not self.stopped:
            raise SolverError(f"t = {self.time:.6e} s: {self.what}: the event was not reached "
                              f"by t = {t_max:g} s")
        return self._locate(fun, target, scale)

    def _pop(self) -> None:
        for record in (self.times, self.q, self.q_t, self.force, self.lateral, self.finger):
            record.pop()

    def _locate(self, fun, target: float, scale: float) -> float:
        """Secant search for the final step tau from the last record before the crossing."""
        sd = self.mbs.systemData
        self._pop()
        self._states = self._states[:1]
        state, t0 = self._states[0], self.times[-1]
        first = self._value(fun, target, state)
        tries = [(0.0, first)]
        tau = 0.5 * self.step
        for _ in range(40):
            self.counters["event_refinements"] += 1
            sd.SetSystemState(state, configuration=exu.ConfigurationType.Current)
            self.segment(t0, t0 + tau, 1, watch=False)
            g = fun() - target
            if abs(g) <= self.event_tol * scale:
                return t0 + tau
            self._pop()
            tries.append((tau, g))
            (ta, ga), (tb, gb) = tries[-2], tries[-1]
            tau = tb - gb * (tb - ta) / (gb - ga)
            if not 0 < tau < 2 * self.step:
                tau = 0.5 * (tb + tries[0][0]) if gb > 0 else 1.5 * tb
        raise SolverError(f"t = {t0:.6e} s: {self.what}: the event was not located to "
                          f"{self.event_tol:g} (from {first:.3g}) in 40 secant steps")

    def _value(self, fun, target, state) -> float:
        self.mbs.systemData.SetSystemState(state, configuration=exu.ConfigurationType.Current)
        return fun() - target
