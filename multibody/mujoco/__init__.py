r"""The MuJoCo model of the arrow: a planar chain of rigid segments, a point-spring button.

:func:`solve` builds the chain of a case (:mod:`multibody.mujoco.chain`: N rigid segments of
mass :math:`\rho A h`, hinges of stiffness :math:`EI/h`, the head mass at the end, the nock on a
forward slide with the axial-only rear mass and a lateral slide with the string's spring),
steps it with MuJoCo's semi-implicit Euler (:mod:`multibody.mujoco.run`: the bow force
:math:`E(l_n - s)` on the forward slide, so that :math:`m_s \ddot s = E` holds for the chain's
own nock and not a prescribed s(t); the fingers' force that holds the nock on the release path;
the button as the exact point spring at the moving contact point, or, with
``button = 'mujoco-contact'``, MuJoCo's contact of a plunger on a spring slide with the
segments' capsules, :func:`multibody.mujoco.chain.plunger_body`) and returns the common
:class:`bowarrow.result.Result` (:mod:`multibody.mujoco.output`).

The integrator is explicit: stable for :math:`\Delta t\,\omega_{max} < 2`, with
:math:`\omega_{max}` the highest frequency of the chain linearised about the straight line with
the string and button springs (:func:`linear_frequencies`); it grows as :math:`N^2`, so the
step must fall as :math:`h^2`. A step above the limit is refused before any step.

Events: t_r is the shared forward motion's; t_l and t_g are this chain's nock's, located inside
the step; the contact intervals (from R) end at the zero of the depression interpolated between
records, ``contact_peak_force`` is the peak |R| of each, t_f the end of the last.
"""

from __future__ import annotations

import math
import time

import mujoco
import numpy as np
import scipy.linalg

from bowarrow import models
from bowarrow.case import Case
from bowarrow.errors import OptionError, SolverError
from bowarrow.intervals import contact_intervals
from bowarrow.result import Result
from multibody.mujoco import output
from multibody.mujoco.chain import FIRST_HINGE, SLIDE_Y, mjcf
from multibody.mujoco.run import Stepper

__all__ = ["linear_frequencies", "solve"]


def linear_frequencies(case: Case, n_segments: int, button: bool = True) -> np.ndarray:
    r"""Angular frequencies [rad/s] of the chain linearised about the straight line, ascending.

    :math:`K\phi = \omega^2 M\phi` with M MuJoCo's mass matrix at qpos = 0 and K the joint
    stiffnesses (hinges EI/h, string :math:`k_n` on the nock's Y slide) plus, if ``button``, the
    spring button's :math:`k_g` (or its finite stop's, if stiffer, with a preload) on the lateral
    displacement of the material point at x = l_n
    (:math:`k_g J^T J`, J = dY/dq there). The forward slide is left out (no stiffness; it does
    not couple to the lateral motion at the straight line), and so are rigid modes (omega = 0).
    """
    model = mujoco.MjModel.from_xml_string(mjcf(case, n_segments, 1e-6))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    mass = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, mass)
    stiffness = np.diag(model.jnt_stiffness.astype(float))
    grip = case.grip
    if button and grip.contact in ("unilateral", "bilateral"):
        h = case.arrow.length / n_segments
        k = min(int(case.bow.draw_length / h), n_segments - 1)
        jac = np.zeros(model.nv)
        jac[SLIDE_Y] = 1.0
        jac[FIRST_HINGE:FIRST_HINGE + k + 1] = case.bow.draw_length - np.arange(k + 1) * h
        spring = grip.button_stiffness
        if grip.button_preload > 0 and math.isfinite(grip.button_stop_stiffness):
            spring = max(spring, grip.button_stop_stiffness)
        stiffness += spring * np.outer(jac, jac)
    lateral = slice(SLIDE_Y, model.nv)
    values = scipy.linalg.eigh(stiffness[lateral, lateral], mass[lateral, lateral],
                               eigvals_only=True)
    return np.sqrt(np.clip(values, 0.0, None))


def solve(case: Case, **options) -> Result:
    """Solve a case with the MuJoCo model.

    Parameters
    ----------
    case : Case
    **options
        The options of :data:`bowarrow.models.MUJOCO`: ``n_segments`` (N), ``step`` [s],
        ``event_tol`` [s], ``max_growth``, ``button`` ('point' or 'mujoco-contact'; for the
        latter ``plunger_radius`` [m], ``plunger_mass`` [kg], ``contact_timeconst`` [s]).

    Returns
    -------
    Result
        With the energy terms of :data:`bowarrow.result.ENERGY_COLUMNS` but ``work_axial``,
        ``axial_strain`` and ``axial_damping_loss`` (an inextensible chain).

    Raises
    ------
    bowarrow.errors.OptionError
        An unknown option or a value out of range; a contact time constant below twice the
        step.
    bowarrow.errors.CaseError
        A case the model cannot represent (``bowarrow.models.MUJOCO.supports``).
    bowarrow.errors.SolverError
        A step above the explicit stability limit (before any step), a non-finite state, a
        deflection above max_growth times the excitation amplitude, or an event that cannot be
        located; names the time and the cause.
    """
    opts = models.MUJOCO.check_options(options)
    models.MUJOCO.check_case(case)
    if opts["button"] == "mujoco-contact" and opts["contact_timeconst"] < 2 * opts["step"]:
        raise OptionError(f"option contact_timeconst = {opts['contact_timeconst']:g} s: must be "
                          f"at least twice the step, {2 * opts['step']:g} s (MuJoCo would "
                          "raise it to that silently)")
    _check_stability(case, opts)
    start = time.perf_counter()
    stepper = Stepper(case, opts)
    stepper.run()
    columns = output.series(stepper)
    depression = case.grip.depression(stepper.chain.at_grip(np.asarray(stepper.q))[3])
    intervals = contact_intervals(columns["t"], columns["R"] != 0, depression)
    peaks = [float(np.abs(columns["R"][(columns["t"] >= on) & (columns["t"] <= off)])
                   .max(initial=0.0)) for on, off in intervals]
    events = dict(stepper.events, contact_intervals=intervals, contact_peak_force=peaks,
                  t_f=intervals[-1][1] if intervals else None)
    energy = output.energy(stepper, columns)
    wall = time.perf_counter() - start
    return Result(
        model="mujoco", case=case, series=columns, field_t=columns["t"],
        field_y=output.field(stepper), events=events,
        method={"name": "MuJoCo planar chain of rigid segments + semi-implicit Euler",
                "order_space": models.MUJOCO.orders["space"],
                "order_time": models.MUJOCO.orders["time"],
                "elements": f"{opts['n_segments']} rigid segments, hinges EI/h"},
        resolution={"n_segments": opts["n_segments"], "step": opts["step"]},
        settings=_settings(case, opts), counters=dict(stepper.counters), energy=energy,
        status=0, wall_time=wall,
        message=f"reached t = {columns['t'][-1]:.6g} s in {stepper.counters['steps']} steps")


def _check_stability(case: Case, opts: dict) -> None:
    """Refuse a step at or above the explicit integrator's limit 2/omega_max."""
    omega = float(linear_frequencies(case, opts["n_segments"])[-1])
    limit = 2.0 / omega
    if opts["step"] >= limit:
        raise SolverError(f"step = {opts['step']:g} s is above the explicit integrator's "
                          f"stability limit 2/omega_max = {limit:.3g} s of n_segments = "
                          f"{opts['n_segments']} (omega_max = {omega:.4g} rad/s, the chain "
                          "with its string and button springs); use a step below it (it falls "
                          "as 1/n_segments^2)")


def _button(case: Case, opts: dict) -> str:
    """The button as the Result's settings state it."""
    if case.grip.contact == "none":
        return "none"
    if opts["button"] == "point":
        return "exact point spring at X = X_g (mj_applyFT)"
    return (f"MuJoCo contact: plunger sphere r = {opts['plunger_radius']:g} m, m = "
            f"{opts['plunger_mass']:g} kg on a spring slide k_g, frictionless, solref "
            f"({opts['contact_timeconst']:g} s, 1) on it and the segments' capsules")


def _settings(case: Case, opts: dict) -> dict:
    """The solver settings stated in the Result."""
    return {"integrator": "MuJoCo semi-implicit Euler (mj_step1/mj_step2), fixed step",
            "step_s": opts["step"], "adaptive_step": False, "mujoco_version": mujoco.__version__,
            "n_segments": opts["n_segments"], "event_tolerance_s": opts["event_tol"],
            "max_growth": opts["max_growth"],
            "button": _button(case, opts),
            "forward_motion": "bow force E(l_n - s) on the forward slide (not a prescribed s(t))",
            "events": "t_r shared (prescribed nock path); t_l, t_g located on this chain's "
                      "nock inside the step; contact ends interpolated in the depression",
            "energy_note": "the axial force is carried by the chain's joint reactions: its work "
                           "on the lateral motion (work_axial) has no separate counterpart; the "
                           "chain is inextensible (no axial strain)"}
