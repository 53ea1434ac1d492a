r"""The Exudyn model of the arrow: ANCF cable elements, a point-spring button, generalized-alpha.

:func:`solve` builds the planar Exudyn model of a case (:mod:`multibody.arrow.build`), integrates it in
segments that end exactly at the events (:mod:`multibody.arrow.events`, :mod:`multibody.arrow.integrate`) and
returns the common :class:`bowarrow.result.Result` (:mod:`multibody.arrow.output`), so comparisons need
no Exudyn knowledge. Modules:

- :mod:`multibody.arrow.shape`: the Hermite centre line of the ANCF elements;
- :mod:`multibody.arrow.button`: the exact point-spring button (user element), unilateral with the
  case's pressure-button law (``Grip.button_force``: preload, protrusion, stop) or bilateral;
- :mod:`multibody.arrow.nock`: rear mass, bow force and string spring at the nock (native items);
- :mod:`multibody.arrow.build`: the system; :mod:`multibody.arrow.modes`: free-free eigenfrequencies.

Events: t_r is the shared forward motion's (the nock path is prescribed in time on the shared
rigid s(t)); t_l and t_g are measured on this model's nock; the contact intervals and t_f are
measured from this model's button force, and ``contact_peak_force`` is the peak |R| [N] of each
interval (as the FD solver gives it).
"""

from __future__ import annotations

import time

import numpy as np

from bowarrow import models
from bowarrow.case import Case
from bowarrow.errors import SolverError
from bowarrow.intervals import contact_intervals
from bowarrow.resources import check_memory
from bowarrow.result import Result
from bowarrow.validity import excitation_amplitude

from multibody.arrow import output
from multibody.arrow.integrate import (DEFAULTS, DISCONTINUOUS, NEWTON_CONTRACTIVITY,
                                       check_options, run)

__all__ = ["DEFAULTS", "solve"]


def solve(case: Case, **options) -> Result:
    """Solve a case with the Exudyn model.

    Parameters
    ----------
    case : Case
    **options
        Resolution and solver options, defaults in :data:`multibody.arrow.integrate.DEFAULTS`:
        ``n_elements`` (16), ``step`` [s] (1e-5), ``spectral_radius`` (0.8),
        ``modified_newton`` (True), ``newton_rtol`` (1e-8: Exudyn's relative tolerance),
        ``newton_atol`` (1: the absolute tolerance as a multiple of the residual's rounding
        bound B(q), :mod:`multibody.arrow.tolerance`), ``newton_max_iterations`` (25),
        ``axial_damping`` [N s] (20), ``event_tol`` [s] (1e-10), ``max_growth`` (30: the bound on
        the nodal |Y| over the excitation amplitude, :mod:`bowarrow.validity`), ``button``
        ('point' or 'circle-cable'), ``circle_radius`` [m] (0.01) and ``circle_segments`` (8, at
        most 12) (circle-cable only).

    Returns
    -------
    Result
        With the energy terms of :data:`bowarrow.result.ENERGY_COLUMNS` but ``work_axial``
        (the axial force is internal to the cable), ``axial_strain`` (1/2 int EA eps^2 dx) and
        ``axial_damping_loss`` (energy lost to the axial damping since t = 0) included.

    Raises
    ------
    bowarrow.errors.OptionError
        On an unknown option or a value out of range (n_elements < 1, step <= 0, ...).
    bowarrow.errors.CaseError
        For what this model cannot represent (grip.contact = 'rigid', model.axial_force = false
        with a bow force;
        with button = 'circle-cable': a bilateral contact or grip.button_preload > 0).
    bowarrow.errors.SolverError
        Newton failure, an unsettled contact switch, a non-finite state, a nodal |Y| above
        max_growth times the excitation amplitude (buckling or divergence, the FD solver's
        criterion and message), or an event that cannot be located; names the time.
    """
    opts = check_options(options)
    coordinates = 4 * (opts["n_elements"] + 1)
    # Exudyn's Jacobian of the ODE2 coordinates is a dense square matrix
    check_memory(8.0 * coordinates ** 2, f"n_elements = {opts['n_elements']}")
    start = time.perf_counter()
    model, runner, events, counters = run(case, opts)
    times, q, q_t = np.asarray(runner.times), np.asarray(runner.q), np.asarray(runner.q_t)
    force = np.asarray(runner.probed["R"]) if model.contacts else None
    columns, depression, points = output.series(model, times, q, q_t, events, force)
    if model.contacts:
        _check_circle_penetration(times, depression, opts["circle_radius"])
    events = _with_contact_events(model, events, times, columns["R"], depression)
    energy = output.energy(model, times, q, q_t, columns, events, points,
                           runner.probed.get("finger"))
    strain, loss = output.axial_energy(model, times, q, q_t, opts["axial_damping"])
    energy = dict(energy, axial_strain=strain, axial_damping_loss=loss)
    field_y = output.field(model, q)
    settings = _settings(case, opts, model)
    wall = time.perf_counter() - start
    result = Result(
        model="exudyn", case=case, series=columns, field_t=times, field_y=field_y, events=events,
        method={"name": "Exudyn ANCFCable2D + generalized-alpha",
                "order_space": models.EXUDYN.orders["space"],
                "order_time": models.EXUDYN.orders["time"],
                "elements": "ObjectANCFCable2D (cubic Hermite)"},
        resolution={"n_elements": opts["n_elements"], "step": opts["step"]},
        settings=settings, counters=counters, energy=energy, status=0,
        message=f"reached t = {times[-1]:.6g} s in {counters['steps']} steps", wall_time=wall,
        log=list(runner.log))
    return result


def _with_contact_events(model, events: dict, times, force, depression) -> dict:
    """The events with the contact intervals (from the button force R [N] and the
    depression), the peak |R| of each and t_f, the end of the last."""
    if model.button is not None or model.contacts:
        intervals = contact_intervals(times, force != 0, depression)
    else:
        intervals = []
    peaks = [float(np.abs(force[(times >= on) & (times <= off)]).max(initial=0.0))
             for on, off in intervals]
    return dict(events, contact_intervals=intervals, contact_peak_force=peaks,
                t_f=intervals[-1][1] if intervals else None)


def _settings(case: Case, opts: dict, model) -> dict:
    """The solver settings stated in the Result."""
    button = {"point": "exact point spring (user element)",
              "circle-cable": "ObjectContactFrictionCircleCable2D"}[opts["button"]]
    return {"integrator": "generalized-alpha (Exudyn SolveDynamic, index 3)",
            "spectral_radius": opts["spectral_radius"], "step_s": opts["step"],
            "adaptive_step": False, "newton": "modified" if opts["modified_newton"] else "full",
            "newton_relative_tolerance": opts["newton_rtol"],
            "modified_newton_contractivity": NEWTON_CONTRACTIVITY,
            "newton_absolute_tolerance": f"{opts['newton_atol']:g} x B(q), the residual's "
                                         "rounding bound eps |||K| |q|||_2 at each step's start "
                                         "(multibody.arrow.tolerance)",
            "newton_max_iterations": opts["newton_max_iterations"],
            "discontinuous_iteration": dict(DISCONTINUOUS),
            "axial_damping_Ns": opts["axial_damping"], "event_tolerance_s": opts["event_tol"],
            "max_growth": opts["max_growth"],
            "excitation_amplitude": excitation_amplitude(case),
            "axial_stiffness_N": case.arrow.axial_stiffness,
            "button": button if case.grip.contact != "none" else "none",
            "events": "t_r shared (prescribed nock path); t_l, t_g measured on the nock; "
                      "contact intervals and t_f measured from R",
            "energy_note": "the axial force is internal to the cable: its work on the "
                           "lateral motion (work_axial) has no separate counterpart",
            } | model.settings


def _check_circle_penetration(times, depression, radius: float) -> None:
    """The circle-cable button only works while the arrow's penetration, the depression
    sigma*Y(X_g) + y_p, stays below the circle radius (the circle centre is at sigma (r - y_p)):
    deeper, the arrow passes through the circle and the contact force vanishes although the
    arrow is far on the button's side."""
    deepest = np.nanmax(depression) if np.any(np.isfinite(depression)) else -np.inf
    if deepest >= radius:
        k = int(np.nanargmax(depression))
        raise SolverError(f"t = {times[k]:.6e} s: the arrow penetrates the button by "
                          f"{deepest * 1e3:.3g} mm at X_g, beyond the circle radius "
                          f"{radius * 1e3:.3g} mm "
                          "of the 'circle-cable' button: it passes through the circle; use a "
                          "larger circle_radius")
