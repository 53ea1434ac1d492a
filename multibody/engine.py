r"""Exudyn helpers that the arrow (:mod:`multibody.arrow`) and the bow (:mod:`multibody.bow`) share:
silent settings, Exudyn's console output captured into a run's log, step counting and the
segment solver.

A run is integrated in segments, each one call of Exudyn's ``SolveDynamic`` (generalized-alpha,
fixed step, no adaptive step) from the state where the previous segment stopped, with
accelerations consistent with the forces at its start. :class:`SegmentSolver` runs one segment;
its subclass records the accepted states and says before every step whether the segment stops
there (an event ahead). Failures raise :class:`bowarrow.errors.SolverError` naming the time, the
step and the cause, never a silent step cut.
"""

from __future__ import annotations

import io
import math
from contextlib import contextmanager, redirect_stdout

import exudyn as exu
import numpy as np

from bowarrow import interrupt
from bowarrow.errors import SolverError

#: Two times closer than this [s] are the same instant (a segment's start recorded already as the
#: previous segment's end, an end time already reached).
TIME_EPS = 1e-15

#: A span within this fraction of a step of a whole number n of steps takes n steps (the
#: round-off of t1 - t0 does not add a step).
STEP_ROUNDING = 1e-9

#: Exudyn's iteration counts that :class:`SegmentSolver` can sum over the segments: counter name
#: -> attribute of the dynamic solver's ``it``.
ITERATION_COUNTS = {"newton_iterations": "newtonStepsCount",
                    "jacobian_updates": "newtonJacobiCount",
                    "discontinuous_iterations": "discontinuousIterationsCount"}


def silent_settings() -> exu.SimulationSettings:
    """Exudyn settings that write no solution file and print no statistics or timings (every
    solve of this package, arrow and bow, starts from them)."""
    ss = exu.SimulationSettings()
    ss.solution.file.write = False
    ss.show.statistics = False
    ss.show.computationTime = False
    return ss


def full_newton_settings(spectral_radius: float, newton_rtol: float, newton_atol: float,
                         max_iterations: int | None = None) -> exu.SimulationSettings:
    """:func:`silent_settings` for generalized-alpha with ``spectral_radius``, full Newton to the
    relative and absolute [N] tolerances (``max_iterations`` if given, else Exudyn's) and no
    adaptive step (the bow's release and the whole shot)."""
    ss = silent_settings()
    ti = ss.timeIntegration
    ti.verboseMode = 0
    ti.adaptiveStep = False
    ti.generalizedAlpha.spectralRadius = spectral_radius
    ti.newton.useModifiedNewton = False
    ti.newton.relativeTolerance = newton_rtol
    ti.newton.absoluteTolerance = newton_atol
    if max_iterations is not None:
        ti.newton.maxIterations = max_iterations
    return ss


@contextmanager
def exudyn_console(log: list):
    """Exudyn's console output appended to ``log`` (one string per non-blank line) instead of
    printed.

    Exudyn prints (``exudyn.Print``: its warnings, such as SolveDynamic's "detected large amount
    (n) of memory allocations" after a long segment whose Python user functions allocate, and its
    "SOLVER FAILED" banners) through Python's ``sys.stdout`` while
    ``exudyn.config.printToConsole`` is true. In the block that setting is true and
    ``sys.stdout`` is a buffer, whose lines go to ``log`` when the block ends, also on an error
    (a failure itself is reported by our SolverError, which carries Exudyn's message). The
    setting and ``sys.stdout`` are restored.
    """
    before = exu.config.printToConsole
    exu.config.printToConsole = True
    buffer = io.StringIO()
    try:
        with redirect_stdout(buffer):
            yield
    finally:
        exu.config.printToConsole = before
        log.extend(line for line in buffer.getvalue().splitlines() if line.strip())


def step_count(span: float, step: float) -> int:
    """The number n >= 1 of equal steps of at most ``step`` [s] that cover ``span`` [s]:
    ceil(span / step - :data:`STEP_ROUNDING`)."""
    return max(1, math.ceil(span / step - STEP_ROUNDING))


class SegmentSolver:
    """Integrate an Exudyn system segment by segment, from the state where the last one stopped.

    A subclass defines :meth:`record` and may define :meth:`stop_before_step`. Before every step
    of a segment the accepted state at the step's start t is recorded (``record(t)``); then the
    segment stops if :attr:`abort` has been set (:meth:`segment` raises it as a SolverError) or
    if ``stop_before_step(h)`` is true (the state is put back to that accepted one,
    :attr:`stopped` is true). A segment that runs to its end time records its end state.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        The assembled system; its pre-step user function is set here.
    settings : exudyn.SimulationSettings
        Settings of every segment (start, end and number of steps are set by :meth:`segment`).
    counted : tuple of str
        Exudyn's iteration counts summed in :attr:`counters`, names of
        :data:`ITERATION_COUNTS`.
    what : str, optional
        What is integrated, for the failure messages (e.g. "the bow's release").

    Attributes
    ----------
    times : list of float
        The recorded times [s]; the subclass's :meth:`record` appends to it.
    log : list of str
        Exudyn's console output during the segments, line by line (:func:`exudyn_console`).
    counters : dict
        ``segments`` (SolveDynamic calls), the ``counted`` iteration counts and
        ``event_refinements`` (the subclass's event search tries), summed over the segments.
    """

    def __init__(self, mbs, settings, counted: tuple = ("newton_iterations",),
                 what: str | None = None):
        self.mbs = mbs
        self.settings = settings
        self.what = what
        self.times = []
        self.log = []
        self.counters = {"segments": 0, **{name: 0 for name in counted}, "event_refinements": 0}
        self._counted = {name: ITERATION_COUNTS[name] for name in counted}
        self.abort = None       #: a message that stops the run (set by record)
        self.stopped = False    #: the last segment was stopped by stop_before_step
        self._watching = True   # the pre-step function records and asks stop_before_step
        mbs.SetPreStepUserFunction(self._pre_step)

    @property
    def time(self) -> float:
        """The last recorded time [s] (0 before the first record)."""
        return self.times[-1] if self.times else 0.0

    def record(self, t: float) -> None:
        """Record the current (accepted) state as the state at t [s]."""
        raise NotImplementedError

    def stop_before_step(self, h: float) -> bool:
        """True stops the segment before the coming step of size h [s] (default: never)."""
        return False

    def _pre_step(self, mbs, t_next):
        if not self._watching:
            return True
        h = mbs.sys["dynamicSolver"].it.currentStepSize
        self.record(t_next - h)
        if self.abort is not None:
            return False
        self.stopped = self.stop_before_step(h)
        return not self.stopped

    def segment(self, t0: float, t1: float, n_steps: int, watch: bool = True) -> None:
        """One SolveDynamic call from the current state at t0 to t1 [s] in n_steps equal steps.

        With ``watch`` false the steps are neither recorded nor asked to stop (only the end
        state is recorded). Raises SolverError on an Exudyn failure (:meth:`failure`), on
        :attr:`abort`, and on a non-finite state.
        """
        sd = self.mbs.systemData
        sd.SetSystemState(sd.GetSystemState(), configuration=exu.ConfigurationType.Initial)
        ti = self.settings.timeIntegration
        ti.startTime, ti.endTime, ti.numberOfSteps = t0, t1, n_steps
        self.stopped = False
        self._watching = watch
        try:
            with exudyn_console(self.log):
                ok = exu.SolveDynamic(self.mbs, self.settings,
                                      solverType=exu.DynamicSolverType.GeneralizedAlpha)
        except Exception as err:  # Exudyn's own errors (exudyn.SolverError, RuntimeError)
            interrupt.raise_if_requested()           # Exudyn reports an interrupt as a failure
            raise SolverError(self.failure(err)) from err
        interrupt.raise_if_requested()
        if self.abort is not None:
            raise SolverError(self.abort)
        it = self.mbs.sys["dynamicSolver"].it
        self.counters["segments"] += 1
        for name, attribute in self._counted.items():
            self.counters[name] += int(getattr(it, attribute))
        if self.stopped:
            # Exudyn has already predicted the coming step in the current configuration: go
            # back to the accepted state at which the pre-step function stopped the segment
            start = sd.GetSystemState(configuration=exu.ConfigurationType.StartOfStep)
            sd.SetSystemState(start, configuration=exu.ConfigurationType.Current)
        t_now = self.time if self.stopped else float(sd.GetTime())
        if not ok and not self.stopped:
            raise SolverError(self.failure("SolveDynamic returned False"))
        if not np.all(np.isfinite(sd.GetODE2Coordinates())):
            raise SolverError(f"t = {t_now:.6e} s: non-finite coordinates")
        if not self.stopped:   # else the pre-step function recorded the last accepted state
            self.record(t_now)

    def failure(self, err) -> str:
        """The message of a failed segment: the time, the step, the cause (contact switches that
        did not settle, Newton not converged) and what Newton did."""
        solver = self.mbs.sys.get("dynamicSolver") if hasattr(self.mbs.sys, "get") else None
        if solver is None:
            return f"t = {self.time:.6e} s: Exudyn's dynamic solver failed ({err})"
        it, conv = solver.it, solver.conv
        ti_max = self.settings.timeIntegration.discontinuous.maxIterations
        if not conv.discontinuousIterationSuccessful:
            cause = (f"the contact switches did not settle in {ti_max} discontinuous iterations "
                     f"(error {conv.discontinuousIterationError:.3g})")
        elif not conv.newtonConverged:
            cause = "Newton did not converge"
        else:
            cause = str(err)
        if self.what:
            cause = f"{self.what}: {cause}"
        details = [f"{it.newtonSteps} iterations", f"residual {conv.residual:.3g}",
                   f"contractivity {conv.contractivity:.3g}"]
        if conv.newtonSolutionDiverged:
            details.append("solution diverged")
        if conv.linearSolverFailed:
            details.append(f"singular system (row {conv.linearSolverCausingRow})")
        return (f"t = {it.currentTime:.6e} s (step from t = {self.time:.6e} s, fixed step "
                f"{it.currentStepSize:.3e} s, no adaptive cut): {cause} ({', '.join(details)}); "
                f"Exudyn: {solver.GetErrorString() or err}")
