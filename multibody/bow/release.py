r"""The release of the Exudyn bow from full draw, with the arrow on the string.

The half model (:mod:`multibody.bow.model`, ``with_arrow=True``) is strung and held at full
draw u = l_n (:func:`multibody.bow.statics.full_draw_state`), at rest. At t = 0 the draw
constraint is switched off and the system moves, undamped: Exudyn's ``SolveDynamic``,
generalized-alpha (index 3) with spectral radius ``spectral_radius`` (1: no numerical
dissipation, the energy-conserving trapezoidal limit), fixed step ``step``, no adaptive step
(a Newton failure raises :class:`bowarrow.errors.SolverError` naming the time; Exudyn's own
console output is off). With the string-limb contact every accepted step is checked for a
string node deeper in the limb than :data:`multibody.bow.statics.PENETRATION_BOUND`
(SolverError naming the time).

The arrow's half mass m_s/2 is tied to the nock's u by a constraint whose multiplier is the
contact force; E(t) = 2 x that force (= m_s x the arrow's acceleration), > 0 toward the target.
The contact is unilateral: the arrow leaves when the string starts to pull it back, E = 0. The
separation is located inside the step: the run stops at the first accepted step with E <= 0,
and the length tau of a final step from the last state with E > 0 is found by the secant method
(state restored before each try, consistent accelerations) until |E| <= ``event_tol`` x max E.
The run ends there (t_separation); the exit speed is the arrow's then.

Energies (whole bow, 2 x the half model; :meth:`multibody.bow.model.BowModel`): kinetic and
strain energy of the limbs (tip masses, hinge spring included), of the string, kinetic energy of
the arrow. Undamped, their sum stays the strain energy at full draw; the largest departure is
``BowRelease.energy_residual()`` (reported in the summary). Efficiency = arrow kinetic energy at
separation / energy stored from brace to full draw (the static draw's, :func:`draw`).
"""

from __future__ import annotations

import time

import exudyn as exu
import numpy as np

from bowarrow.bow_design import BowDesign
from bowarrow.bow_result import BowRelease, DrawCurve
from bowarrow.errors import OptionError, SolverError

from multibody.bow.statics import DEFAULTS as STATIC_DEFAULTS
from multibody.bow.statics import (check_options, check_penetration, contact_stiffness, draw,
                                   full_draw_state, string_grading)
from multibody.engine import TIME_EPS, SegmentSolver, full_newton_settings, step_count

#: Default resolution and solver options of :func:`release`.
DEFAULTS = {"n_limb": STATIC_DEFAULTS["n_limb"], "n_string": STATIC_DEFAULTS["n_string"],
            "step": 1e-5, "spectral_radius": 1.0, "newton_rtol": 1e-8,
            "static_rtol": STATIC_DEFAULTS["newton_rtol"], "event_tol": 1e-9,
            "t_max": 0.1, "string_grading": STATIC_DEFAULTS["string_grading"],
            "string_contact": STATIC_DEFAULTS["string_contact"],
            "contact_stiffness": STATIC_DEFAULTS["contact_stiffness"]}
#: Options the release passes to its static draw.
_TO_STATICS = ("n_limb", "n_string", "string_grading", "string_contact", "contact_stiffness")


def release_settings(opts: dict) -> exu.SimulationSettings:
    """Exudyn settings of the release: generalized-alpha with the spectral radius of the
    options, full Newton to ``newton_rtol`` (absolute 1e-10), no adaptive step."""
    return full_newton_settings(opts["spectral_radius"], opts["newton_rtol"], 1e-10)


class ReleaseRunner(SegmentSolver):
    """Integrates a strung model from rest, recording every accepted step, until separation
    (the first accepted step with E <= 0 stops the run; :meth:`run` then locates E = 0)."""

    def __init__(self, model, opts: dict):
        super().__init__(model.mbs, release_settings(opts), counted=("newton_iterations",),
                         what="the bow's release")
        self.model = model
        self.step = opts["step"]
        self.event_tol = opts["event_tol"]
        self.q, self.v, self.force = [], [], []
        self._states = []           # the Exudyn system state of the last two records

    def contact_force(self) -> float:
        """E [N] of the whole bow now: 2 x the nock's push on the half arrow mass."""
        lam = float(self.mbs.GetObjectOutput(self.model.contact, exu.OutputVariableType.Force))
        return 2.0 * lam

    def record(self, t: float) -> None:
        """Record (t, q, v, E) and the system state (a time recorded already is skipped)."""
        sd = self.mbs.systemData
        if self.times and abs(self.times[-1] - t) <= TIME_EPS:
            return
        self.times.append(float(t))
        self.q.append(np.array(sd.GetODE2Coordinates()))
        self.v.append(np.array(sd.GetODE2Coordinates_t()))
        self.force.append(self.contact_force())
        self._states = (self._states + [sd.GetSystemState()])[-2:]

    def stop_before_step(self, h: float) -> bool:
        """The arrow has left: E <= 0 at the last record (after the first)."""
        return self.force[-1] <= 0.0 and len(self.force) > 1

    def run(self, t_max: float) -> float:
        """Integrate to the separation; its time (located)."""
        self.segment(0.0, t_max, step_count(t_max, self.step))
        if not self.stopped:
            raise SolverError(f"t = {self.time:.6e} s: the arrow has not left the string by "
                              f"t_max = {t_max:g} s")
        return self._locate()

    def _pop(self) -> None:
        for record in (self.times, self.q, self.v, self.force):
            record.pop()

    def _locate(self) -> float:
        """Secant search for the final step tau from the last record with E > 0."""
        sd = self.mbs.systemData
        self._pop()
        state, t0, e0 = self._states[0], self.times[-1], self.force[-1]
        peak = max(self.force)
        tries = [(0.0, e0)]
        tau = self.step * 0.5
        for _ in range(40):
            self.counters["event_refinements"] += 1
            sd.SetSystemState(state, configuration=exu.ConfigurationType.Current)
            self.segment(t0, t0 + tau, 1, watch=False)
            e = self.contact_force()
            if abs(e) <= self.event_tol * peak:
                self.times[-1] = t0 + tau
                return t0 + tau
            self._pop()
            tries.append((tau, e))
            (ta, ea), (tb, eb) = tries[-2], tries[-1]
            tau = tb - eb * (tb - ta) / (eb - ea)
            if not 0 < tau < 2 * self.step:
                tau = 0.5 * (tries[-1][0] + tries[0][0]) if eb < 0 else 1.5 * tb
        raise SolverError(f"t = {t0:.6e} s: the separation (E = 0) was not located to "
                          f"{self.event_tol:g} x max E in 40 secant steps")


def release(design: BowDesign, draw_curve: DrawCurve | None = None, **options) -> BowRelease:
    """The undamped release from full draw until the arrow leaves the string.

    Parameters
    ----------
    design : BowDesign
    draw_curve : DrawCurve, optional
        The static draw of the same model (n_limb, n_string, string grading and contact
        stiffness; OptionError otherwise), for the stored energy (computed if not given).
    **options
        ``n_limb`` (16), ``n_string`` (32), ``step`` [s] (1e-5), ``spectral_radius`` (1.0),
        ``newton_rtol`` (1e-8), ``static_rtol`` (1e-7: of the statics), ``event_tol`` (1e-9:
        |E| at the located separation over max E),
        ``t_max`` [s] (0.1: no separation by then raises SolverError), ``string_grading``,
        ``string_contact``, ``contact_stiffness`` (as :func:`multibody.bow.statics.draw`).

    Returns
    -------
    BowRelease
        Columns of :data:`bowarrow.bow_result.RELEASE_COLUMNS`, whole bow, every accepted step
        to the separation (its last row, E set to 0 there; the located E before that,
        |E| <= event_tol x max E, is ``settings['located_separation_force_N']``).

    Raises
    ------
    SolverError
        A Newton failure (names the time), no separation by t_max, or a string node deeper in
        the limb than :data:`multibody.bow.statics.PENETRATION_BOUND` at an accepted step.
    """
    opts = _release_options(design, options)
    start = time.perf_counter()
    contact = contact_stiffness(design, opts)
    grading = string_grading(opts, contact)
    if draw_curve is None:
        draw_curve = draw(design, newton_rtol=opts["static_rtol"],
                          **{k: opts[k] for k in _TO_STATICS})
    else:
        _check_draw_curve(draw_curve, opts, grading, contact)
    stored = draw_curve.energy_at(design.draw_length)
    model, _, _ = full_draw_state(design, opts["n_limb"], opts["n_string"],
                                  newton_rtol=opts["static_rtol"], with_arrow=True,
                                  string_grading=grading, contact=contact)
    model.mbs.SetObjectParameter(model.draw, "activeConnector", False)
    runner = ReleaseRunner(model, opts)
    t_sep = runner.run(opts["t_max"])
    columns, located = _columns(model, runner)
    u, exit_speed = columns["draw_length"], float(columns["velocity"][-1])
    wall = time.perf_counter() - start
    result = BowRelease(
        model="exudyn-bow", design=design, columns=columns, t_separation=float(t_sep),
        exit_speed=exit_speed, efficiency=float(columns["arrow_kinetic"][-1] / stored),
        stored_energy=float(stored),
        method={"name": "Exudyn ANCFCable2D limb + spring-chain string, generalized-alpha",
                "order_space": 2, "order_time": 2},
        resolution={"n_limb": opts["n_limb"], "n_string": opts["n_string"], "step": opts["step"]},
        settings={"integrator": "generalized-alpha (Exudyn SolveDynamic, index 3), full Newton",
                  "spectral_radius": opts["spectral_radius"], "adaptive_step": False,
                  "newton_relative_tolerance": opts["newton_rtol"],
                  "event_tolerance": opts["event_tol"], "damping": "none",
                  "located_separation_force_N": located,
                  "separation": "located: E = 0 (secant on the final step)",
                  "string_contact": draw_curve.settings.get("string_contact", "off"),
                  "string_grading": grading},
        counters=dict(runner.counters, steps=len(columns["t"]) - 1),
        message=f"arrow left at t = {t_sep * 1e3:.5g} ms, D = {u[-1]:.5g} m, "
                f"{exit_speed:.5g} m/s, efficiency {columns['arrow_kinetic'][-1] / stored:.4f}",
        wall_time=wall, log=list(runner.log))
    return result


def check_release_options(options: dict) -> dict:
    """The options merged with :data:`DEFAULTS`; OptionError for an unknown option or a value
    out of range (a spectral radius above 1 among them), before any work."""
    opts = check_options(options, DEFAULTS)
    if opts["spectral_radius"] > 1:
        raise OptionError(f"option spectral_radius = {opts['spectral_radius']!r}: in (0, 1]")
    return opts


def _release_options(design: BowDesign, options: dict) -> dict:
    """:func:`check_release_options`, and an OptionError for interior string nodes of a
    massless string."""
    opts = check_release_options(options)
    if design.string_mass == 0 and opts["n_string"] > 1:
        raise OptionError(f"n_string = {opts['n_string']} with a massless string: its interior "
                          "nodes would have no mass (no consistent initial accelerations); use "
                          "n_string = 1")
    return opts


def _check_draw_curve(draw_curve: DrawCurve, opts: dict, grading: float,
                      contact: float | None) -> None:
    """OptionError if the draw curve given is not of the release's model (its stored energy
    would not be this model's)."""
    want = {"n_limb": opts["n_limb"], "n_string": opts["n_string"],
            "string_grading": grading, "contact_stiffness": contact}
    given = {"n_limb": draw_curve.resolution.get("n_limb"),
             "n_string": draw_curve.resolution.get("n_string"),
             "string_grading": draw_curve.settings.get("string_grading"),
             "contact_stiffness": draw_curve.settings.get("contact_stiffness")}
    if given != want:
        differ = ", ".join(f"{k} {given[k]!r} (release: {want[k]!r})"
                           for k in want if given[k] != want[k])
        raise OptionError(f"the draw curve given differs from the release in {differ}: "
                          "its stored energy would not be this model's")


def _columns(model, runner: ReleaseRunner) -> tuple[dict, float]:
    """The release's columns (whole bow) from the runner's record, checked for a string
    through the limb at every accepted step, E set to 0 at the separation; and the located E
    there before that."""
    t, q, v = np.array(runner.times), np.array(runner.q), np.array(runner.v)
    for time_k, q_k in zip(t, q):
        check_penetration(model, q_k, f"release, t = {time_k:.6e} s")
    force = np.array(runner.force)
    located = float(force[-1])   # |E| <= event_tol x max E
    force[-1] = 0.0
    ia = model.arrow_u_index()
    columns = {"t": t, "draw_length": q[:, ia] + model.nock_reference_u, "velocity": -v[:, ia],
               "force": force, "string_force": model.string_tension(q)[:, -1],
               "limb_kinetic": 2 * model.limb_kinetic_energy(v),
               "limb_strain": 2 * model.limb_strain_energy(q),
               "string_kinetic": 2 * model.string_kinetic_energy(v),
               "string_strain": 2 * model.string_strain_energy(q),
               "arrow_kinetic": 2 * model.arrow_kinetic_energy(v)}
    return columns, located
