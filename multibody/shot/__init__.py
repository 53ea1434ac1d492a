r"""The whole shot in one Exudyn system: the bow's limb and string and the flexible arrow.

:func:`solve` builds :mod:`multibody.shot.build`'s system (the Exudyn bow's limb and string at
full draw, the string in 3D, the arrow's ANCF cable on its nock, the fingers, the button),
integrates it (:mod:`multibody.shot.run`) and returns the common
:class:`bowarrow.result.Result` of the arrow (model ``'exudyn-shot'``) with the whole shot's own
columns in :attr:`Shot.columns`. The string pushes the nock axially (E is its measured force,
not a table) and holds it laterally through its tension and geometry (no k_ys): the lateral
force on the nock F_lat and the effective stiffness -F_lat / y_nock come out of the run, beside
k_T = 2 T / L, the stiffness of a straight massless string of tension T whose halves have the
chord L from the limb tip to the nock.

Energy (whole system, J): the limbs' kinetic and strain energy, the string's kinetic (in-plane
and lateral) and strain energy (3D segments and the string-limb contact), the arrow's terms as
:func:`multibody.arrow.output.energy` and :func:`~multibody.arrow.output.axial_energy` give them;
supplied from outside only the fingers' work and the point-spring button's sliding work, lost
only the arrow's axial damping. The balance residual is
``Shot.columns['energy_residual']``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from bowarrow.bow_design import load_bow_design
from bowarrow.case import Case
from bowarrow.errors import OptionError
from bowarrow.intervals import contact_intervals
from bowarrow.result import Result
from multibody.arrow import output
from multibody.bow.statics import contact_stiffness, string_grading
from multibody.shot.build import ShotModel, build
from multibody.shot.run import ShotRunner

#: Options of :func:`solve` and their defaults.
DEFAULTS = {"bow": "generic-recurve-66", "n_limb": 16, "n_string": 32, "n_elements": 16,
            "step": 1e-5, "spectral_radius": 0.8, "axial_damping": 20.0, "newton_rtol": 1e-8,
            "newton_atol": 1e-7, "event_tol": 1e-9, "static_rtol": 1e-7,
            "string_grading": "auto", "string_contact": "auto", "contact_stiffness": 1e6,
            "string_lateral": "3d"}

#: The nock holds the string both ways (a snap-on nock) until the last HOLD_UNTIL of the power
#: stroke l_n - l_0: before, the string's and the arrow's axial waves make E change sign
#: momentarily (undamped), and a first E <= 0 there is not the arrow leaving the string.
HOLD_UNTIL = 0.1

METHOD = ("reduced first step of the whole shot: the Exudyn bow (one limb, ANCFCable2D, and "
          "the half string, all doubled) in its plane, the string in 3D (a lateral coordinate "
          "per string node), the arrow's ANCFCable2D bending normal to the bow's plane on the "
          "string's centre; the limb rigid out of its plane")


@dataclass
class Shot:
    """A whole-shot run: the arrow's Result and the shot's own columns (SI, one value per
    record of ``result.t``): ``E`` [N] the string's axial push, ``tension`` [N] the whole
    string's tension at the nock T, ``chord`` [m] L, ``lateral_force`` [N] F_lat on the nock,
    ``k_eff`` [N/m] -F_lat / y_nock (NaN after t_l and where |y_nock| is below a tenth of
    its largest value while on the string: near a zero crossing the quotient is noise), ``k_tension``
    [N/m] 2 T / L, ``limb_energy``, ``string_energy``, ``arrow_energy``, ``energy_residual``
    [J]."""

    result: Result
    columns: dict


def check_options(options: dict) -> dict:
    """Options merged with :data:`DEFAULTS`; OptionError naming an unknown or bad one."""
    unknown = sorted(set(options) - set(DEFAULTS))
    if unknown:
        raise OptionError(f"unknown option {unknown[0]!r} of the whole shot; options are "
                          f"{', '.join(DEFAULTS)}")
    opts = dict(DEFAULTS, **options)
    for name, default in DEFAULTS.items():
        value = opts[name]
        if isinstance(default, int):
            if not (isinstance(value, int) and not isinstance(value, bool) and value >= 1):
                raise OptionError(f"option {name} = {value!r}: must be an integer >= 1")
        elif isinstance(default, float):
            least = 0.0 if name == "axial_damping" else None
            if not (isinstance(value, (int, float)) and not isinstance(value, bool)
                    and math.isfinite(value) and (value > 0 or value == least)):
                raise OptionError(f"option {name} = {value!r}: must be a number "
                                  f"{'>= 0' if least is not None else '> 0'}")
    if opts["string_lateral"] not in ("3d", "spring", "tension"):
        raise OptionError(f"option string_lateral = {opts['string_lateral']!r}: '3d' (the "
                          "string's tension and lateral inertia), 'spring' (k_n = eta_b k_ys) "
                          "or 'tension' (2T/L of the current tension, no lateral inertia)")
    if opts["spectral_radius"] > 1:
        raise OptionError(f"option spectral_radius = {opts['spectral_radius']!r}: in (0, 1]")
    return opts


def solve(case: Case, **options) -> Result:
    """The whole shot's Result (:func:`shot`)."""
    return shot(case, **options).result


def shot(case: Case, **options) -> Shot:
    """Solve the whole shot of a case with the bow design ``bow``.

    Parameters
    ----------
    case : Case
        The arrow, grip and release; its draw length and brace height must be the bow
        design's (CaseError otherwise). Its bow force E(D) is not used (the bow is modelled),
        except by the shared rigid forward motion on which the fingers' path is prescribed.
    **options
        :data:`DEFAULTS`: ``bow`` (a bow design name or file), ``n_limb``, ``n_string``,
        ``string_grading``, ``string_contact``, ``contact_stiffness`` [N/m], ``static_rtol``
        (the Exudyn bow's), ``n_elements`` (arrow), ``axial_damping`` [N s] (arrow),
        ``step`` [s], ``spectral_radius``, ``newton_rtol``, ``newton_atol`` [N],
        ``event_tol`` (E at the separation over max E; X_nock at t_g over l_n),
        ``string_lateral`` ('3d': the string holds the nock laterally; 'spring': the constant
        k_n = eta_b k_ys of the case instead, the decoupled chain's lateral cut; 'tension': a
        spring of the string's current 2T/L, without its lateral inertia).

    Raises
    ------
    OptionError, CaseError, SolverError
    """
    opts = check_options(options)
    start = time.perf_counter()
    design = load_bow_design(opts["bow"])
    contact = contact_stiffness(design, opts)
    model = build(case, design, dict(opts, contact=contact,
                                     string_grading=string_grading(opts, contact)))
    runner = ShotRunner(model, opts)
    events = _integrate(model, runner, case)
    result, columns = _outputs(model, runner, events, opts)
    result.wall_time = time.perf_counter() - start
    return Shot(result, columns)


def _integrate(model: ShotModel, runner: ShotRunner, case: Case) -> dict:
    """The three segments of :mod:`multibody.shot.run`; the events."""
    mbs = model.bow.mbs
    t_max = 1.5 * model.arrow.motion.events.t_g
    t_r = model.arrow.motion.events.t_r
    runner.advance(t_r)
    mbs.SetObjectParameter(model.arrow.finger, "activeConnector", False)
    nock = mbs.GetNodeODE2Index(model.arrow.nodes[0])

    def x_nock():
        return float(mbs.systemData.GetODE2Coordinates()[nock])

    stroke = case.bow.draw_length - case.bow.brace_height
    runner.advance_to(x_nock, (1 - HOLD_UNTIL) * stroke, stroke, t_max)
    t_l = runner.advance_to(lambda: -runner.axial_force(), 0.0, max(runner.force), t_max)
    runner.force[-1] = 0.0
    for item in (model.axial, model.lateral):
        mbs.SetObjectParameter(item, "activeConnector", False)

    t_g = runner.advance_to(x_nock, case.grip_position, case.grip_position, t_max)
    return {"t_r": t_r, "t_l": t_l, "t_g": t_g}


def _outputs(model: ShotModel, runner: ShotRunner, events: dict, opts: dict):
    """The Result and the shot's columns from the record."""
    arrow, case = model.arrow, model.arrow.case
    times, q, q_t = np.array(runner.times), np.array(runner.q), np.array(runner.q_t)
    series, depression, points = output.series(arrow, times, q, q_t, events)
    series["E"] = np.array(runner.force)
    on = arrow.button is not None
    intervals = contact_intervals(times, series["R"] != 0, depression) if on else []
    peaks = [float(np.abs(series["R"][(times >= a) & (times <= b)]).max(initial=0.0))
             for a, b in intervals]
    events = dict(events, contact_intervals=intervals, contact_peak_force=peaks,
                  t_f=intervals[-1][1] if intervals else None)
    energy = output.energy(arrow, times, q, q_t, series, events, points, runner.finger)
    strain, loss = output.axial_energy(arrow, times, q, q_t, opts["axial_damping"])
    lateral = np.array(runner.lateral)
    idx = arrow.ode2_indices()
    energy["string_spring"] = -output.finger_work(times, lateral * q_t[:, idx[1]], None)
    energy = dict(energy, axial_strain=strain, axial_damping_loss=loss)
    columns = _shot_columns(model, times, q, q_t, series, lateral, energy)
    result = Result(
        model="exudyn-shot", case=case, series=series, field_t=times,
        field_y=output.field(arrow, q), events=events,
        method={"name": METHOD, "order_space": 2, "order_time": 2},
        resolution={k: opts[k] for k in ("n_limb", "n_string", "n_elements", "step")},
        settings={"integrator": "generalized-alpha (Exudyn SolveDynamic, index 3), full Newton",
                  "bow": opts["bow"], "spectral_radius": opts["spectral_radius"],
                  "adaptive_step": False, "axial_damping_Ns": opts["axial_damping"],
                  "newton_relative_tolerance": opts["newton_rtol"],
                  "newton_absolute_tolerance_N": opts["newton_atol"],
                  "events": "t_r shared (prescribed nock path); t_l the located separation "
                            "E = 0; t_g the nock at X_g",
                  "energy_note": "work_E is the string's axial work on the arrow; "
                                 "string_spring the work of the arrow's nock against the "
                                 "string's lateral force"},
        counters=dict(runner.counters, steps=len(times) - 1), energy=energy, status=0,
        message=f"reached t_g = {times[-1]:.6g} s in {len(times) - 1} steps",
        wall_time=0.0, log=list(runner.log))
    return result, columns


def _shot_columns(model: ShotModel, times, q, q_t, series, lateral, energy) -> dict:
    """The shot's own columns (:class:`Shot`)."""
    bow, string = model.bow, model.string
    qs, vs = q[:, model.string_coordinates()], q_t[:, model.string_coordinates()]
    tension = string.tension(qs)[:, -1] / 2
    pts = string.points(qs)
    chord = np.hypot(*(pts[:, -1, :2] - pts[:, 0, :2]).T)
    y = series["y_nock"]
    attached = times < times[-1] if not np.any(series["E"] == 0) else \
        times < times[np.argmax(series["E"] == 0)]
    big = np.abs(y) > 0.1 * np.abs(y[attached]).max(initial=0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        k_eff = np.where(attached & big, -lateral / y, np.nan)
    limb = bow.limb_kinetic_energy(q_t) + bow.limb_strain_energy(q)
    contact = 0.0
    if bow.string_contact is not None:
        contact = np.array([bow.string_contact.energy(row[bow.contact_indices()]) for row in q])
    strings = (bow.string_kinetic_energy(q_t) + string.kinetic_lateral(vs) + string.energy(qs)
               + contact)
    arrow = sum(energy[k] for k in ("forward_kinetic", "lateral_kinetic", "bending",
                                    "button_spring", "axial_strain", "axial_damping_loss"))
    total = limb + strings + arrow - energy["work_fingers"] - energy["work_slide"]
    if model.lateral_spring is not None:     # exact for 'spring'; 'tension' does not close
        total = total + energy["string_spring"]
    return {"t": times, "E": series["E"], "tension": tension, "chord": chord,
            "lateral_force": lateral, "k_eff": k_eff, "k_tension": 2 * tension / chord,
            "limb_energy": limb, "string_energy": strings, "arrow_energy": arrow,
            "energy_residual": total - total[0]}
