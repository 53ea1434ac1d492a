r"""Solver settings, the run in event-bounded segments, and the failure checks.

Method: Exudyn's implicit generalized-alpha integrator (``SolveDynamic``, index-3 constraints)
with spectral radius ``spectral_radius`` (0.8), a fixed nominal step ``step`` [s], shortened only
where a segment must end at an event (:mod:`multibody.arrow.events`), Newton modified (Jacobian
kept between iterations while each shrinks the residual at least by
:data:`NEWTON_CONTRACTIVITY`, the default) or full, at most ``newton_max_iterations`` iterations
a step. Convergence (:mod:`multibody.arrow.tolerance`): Exudyn's test r / r_0 <= ``newton_rtol``
or r <= atol, with the absolute tolerance atol = ``newton_atol`` x B(q) set before every step
from the accepted state, B the rounding bound of the residual, so that the test scales with the
problem (elements, stiffness, position) instead of a fixed number below the residual's rounding.

Axial waves: the bow force, applied suddenly at t = 0, excites the arrow's axial modes.
Undamped they modulate the axial force, which the reference model takes as quasi-static (seed
eq 13). The ANCF ``axialDamping`` ``axial_damping`` [N s] (strain-rate damping, axial force
EA eps + d eps_t, eps_t = d eps/dt; first axial mode damping ratio d omega_1 / (2 EA)) removes them; the lateral
results are converged in that parameter (``tests/test_multibody_damping.py``; the figures, and
those of the spectral radius and the step, are in ``multibody/README.md``).

Circle-cable button (``button = 'circle-cable'``): the circle of radius ``circle_radius``
touches Y = 0 at X_g from the button's side, so it holds the arrow only while the penetration
sigma*Y(X_g) stays below the radius; deeper, the arrow passes through the circle and the force
vanishes. A run whose penetration reaches the radius raises
:class:`bowarrow.errors.SolverError`. Every touching segment pushes with k_g times its own
penetration, so a larger radius or more segments (more of them touching at once) give a larger
force: a property of that contact model, which is why the point spring is the reference button
(the table in ``multibody/README.md``, ``benchmarks/bench_exudyn_contact.py``). With a
protrusion y_p the circle moves to the plunger tip (centre sigma (r - y_p)); a preload is
refused.

Exudyn's adaptive step control is off: a Newton failure stops the segment and raises
:class:`bowarrow.errors.SolverError` naming the time and the step, never a silent step cut
(reported as ``newton_step_cuts = 0``); a non-finite state raises too, and so does a nodal
deflection |Y| above ``max_growth`` (30, :data:`bowarrow.validity.MAX_GROWTH`) times the
excitation amplitude (:func:`bowarrow.validity.excitation_amplitude`: |y_r| or |b|), the FD
solver's criterion with the same message (:class:`multibody.arrow.events.SegmentRunner`), so both
solvers refuse the same cases. A run whose recorded states (:func:`record_bytes` per step) would
not fit in memory is refused before its first step (:func:`bowarrow.resources.check_memory`).
"""

from __future__ import annotations

import math
import time

import exudyn as exu
import numpy as np

from bowarrow import models
from bowarrow.case import Case
from bowarrow.errors import SolverError
from bowarrow.resources import check_memory
from bowarrow.result import FIELD_POINTS

from multibody.arrow.build import Model, build
from multibody.arrow.events import SegmentRunner
from multibody.arrow.tolerance import RoundingFloor
from multibody.engine import silent_settings, step_count

#: Default resolution and solver options of :func:`multibody.arrow.solve` (the registry's,
#: :data:`bowarrow.models.EXUDYN`).
DEFAULTS = models.EXUDYN.defaults()

#: Modified Newton keeps its Jacobian while every iteration shrinks the residual at least by this
#: factor and refreshes it when one does not (Exudyn's ``modifiedNewtonContractivity``, default
#: 0.5). A Jacobian costs about eight iterations here; kept until the rate is as slow as 0.5 it
#: makes each step take more iterations (each with a call of the button's Python force) than the
#: refreshes cost. Only the iterates change: every step still ends at the same tolerances (the
#: run with 0.1 and with 0.5 differ by Newton's tolerance; ``benchmarks/bench_exudyn.py``).
NEWTON_CONTRACTIVITY = 0.1

#: Exudyn's iteration on the contact switches of the 'circle-cable' button (its PostNewton step):
#: a switch that has not settled after ``maxIterations`` fails the step (Exudyn's default,
#: ignoreMaxIterations = 1 with 5 iterations and tolerance 1, accepts it silently).
DISCONTINUOUS = {"ignoreMaxIterations": False, "maxIterations": 20, "iterationTolerance": 1e-8}


def check_options(options: dict) -> dict:
    """The options merged with :data:`DEFAULTS`
    (:meth:`bowarrow.models.ModelSpec.check_options`).

    Raises
    ------
    OptionError
        An unknown option or a value out of range."""
    return models.EXUDYN.check_options(options)


def simulation_settings(opts: dict, end_time: float) -> exu.SimulationSettings:
    """Exudyn settings for a run to end_time [s] with the options of :data:`DEFAULTS`."""
    ss = silent_settings()
    ti = ss.timeIntegration
    ti.verboseMode = 0
    steps = step_count(end_time, opts["step"])
    ti.endTime = steps * opts["step"]
    ti.numberOfSteps = steps
    ti.adaptiveStep = False
    ti.generalizedAlpha.spectralRadius = opts["spectral_radius"]
    ti.newton.useModifiedNewton = opts["modified_newton"]
    ti.newton.modifiedNewtonContractivity = NEWTON_CONTRACTIVITY
    ti.newton.relativeTolerance = opts["newton_rtol"]
    ti.newton.maxIterations = opts["newton_max_iterations"]
    # the absolute tolerance is set before every step by the runner (newton_atol x B(q))
    for name, value in DISCONTINUOUS.items():
        setattr(ti.discontinuous, name, value)
    return ss


def circle_cable_force(model) -> float:
    """R [N] of the circle-cable button: the normal components of every contact segment's
    ``ForceLocal`` ([tangential, normal] per segment, negative in compression), summed and
    turned to +Y with the button side (the segment normals are ~Y for the nearly straight arrow).
    """
    out = exu.OutputVariableType.ForceLocal
    total = sum(float(np.sum(np.asarray(model.mbs.GetObjectOutput(c, out))[1::2]))
                for c in model.contacts)
    return model.case.grip.side * total


def finger_force(model) -> float:
    """Lateral force of the fingers on the nock [N]: minus the finger constraint's Lagrange
    multiplier (Exudyn's ``Force`` output), 0 once released."""
    if not model.mbs.GetObjectParameter(model.finger, "activeConnector"):
        return 0.0
    return -float(model.mbs.GetObjectOutput(model.finger, exu.OutputVariableType.Force))


#: Bytes of a numpy array's header (``sys.getsizeof`` of an empty one).
ARRAY_HEADER = 112


def record_bytes(coordinates: int) -> int:
    """Bytes the run keeps per recorded step: the state q and its rate (two arrays of
    ``coordinates`` floats) and the step's row of the output field (FIELD_POINTS floats)."""
    return 2 * (8 * coordinates + ARRAY_HEADER) + 8 * FIELD_POINTS


def run(case: Case, opts: dict) -> tuple[Model, SegmentRunner, dict, dict]:
    """Build and integrate; returns the model, the runner (its record), the events, counters."""
    model = build(case, n_elements=opts["n_elements"], axial_damping=opts["axial_damping"],
                  button=opts["button"], circle_radius=opts["circle_radius"],
                  circle_segments=opts["circle_segments"])
    given_end = case.model.end_time
    t_g_rigid = model.motion.events.t_g
    t_max = given_end if given_end is not None else 1.5 * t_g_rigid
    if not math.isfinite(t_max):
        raise SolverError("t = 0 s: the run has no end (the nock never reaches the grip and "
                          "model.end_time is not given)")
    check_memory(record_bytes(len(model.ode2_indices())) * (t_max / opts["step"] + 1),
                 f"n_elements = {opts['n_elements']} with step = {opts['step']:g} s to "
                 f"t = {t_max:.4g} s")
    runner = SegmentRunner(model, simulation_settings(opts, t_max), opts["step"],
                           opts["event_tol"], opts["max_growth"],
                           floor=RoundingFloor.of(model), atol_factor=opts["newton_atol"])
    if model.contacts:
        runner.probes["R"] = lambda: circle_cable_force(model)
    if model.finger is not None:
        runner.probes["finger"] = lambda: finger_force(model)
    start = time.perf_counter()
    events = {"t_r": None, "t_l": None, "t_g": None}
    if model.finger is not None:
        t_r = model.motion.events.t_r
        runner.advance(min(t_r, t_max))
        if t_r <= t_max:                # a run ending before t_r keeps the fingers on
            model.mbs.SetObjectParameter(model.finger, "activeConnector", False)
            events["t_r"] = t_r
    t_l = runner.advance_to_level(case.bow.draw_length - case.bow.brace_height, t_max)
    if t_l is not None:
        events["t_l"] = t_l
        model.nock.release()
        t_g = runner.advance_to_level(case.grip_position, t_max)
        events["t_g"] = t_g
        if t_g is None and given_end is None:
            raise SolverError(f"t = {runner.time:.6e} s: the nock did not reach the grip by "
                              f"1.5 x the rigid t_g")
    if given_end is not None:
        runner.advance(given_end)
    model.settings["newton_absolute_tolerance_range_N"] = list(runner.atol_range)
    counters = dict(runner.counters, steps=len(runner.times) - 1, newton_step_cuts=0,
                    wall_time_integration_s=time.perf_counter() - start)
    return model, runner, events, counters
