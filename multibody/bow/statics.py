r"""Statics of the Exudyn bow: stringing, bracing and the static draw.

Method (each step one Exudyn ``SolveStatic``, Newton from the previous equilibrium, no adaptive
load step: a failed Newton raises :class:`bowarrow.errors.SolverError` naming the step):

Exudyn's own console output during the solves goes into the draw curve's ``log``
(:func:`multibody.engine.exudyn_console`), not to the console.

1. Stringing (:func:`string_bow`): the nock held at full draw u = l_n, the string strung
   straight and stress free from the unstrung tip; its rest length is shortened in
   ``string_steps`` equal steps to the design's (string length)/2. Pulling toward the archer
   first selects the branch a straight limb buckles into (toward +u) without a perturbation.
2. Bracing (:func:`brace`): the nock's u is lowered from l_n in ``n_points`` steps of
   (l_n - l_0)/n_points until the draw force changes sign, and the zero
   F(D_b) = 0 is found by the Illinois (regula falsi) method on D to
   ``brace_tol`` (a fraction of F(l_n)). D_b is the brace height: there the string is parallel
   to w (its u-force at the nock vanishes) and the nock is at the tip's u.
3. The draw (:func:`draw`): D from D_b to l_n in ``n_points`` equal steps; at every point the
   draw force of the whole bow F = 2 x the reaction of the draw constraint, the string tension
   at the nock, and the stored energy since brace as the strain energy,
   :math:`W(D) = 2\,[U(D) - U(D_b)]` (limb, hinge spring and string; the half model's energy
   doubled). The work :math:`\int_{D_b}^{D} F\,dD` (cubic spline through the points) must agree
   with it: their largest difference is reported as ``settings['work_minus_energy_J']``.
   With the string-limb contact of a recurve (:mod:`multibody.bow.contact`),
   ``settings['string_on_limb']`` lists [D, s_min, s_max]: the limb arc the string lies on.
   ``settings['string_points']``: [D, [(u, w) of the tip and the string nodes]] at the stored
   limb shapes.

Frames and signs: :mod:`multibody.bow.model`; D is the nock's u (pivot to string middle).
"""

from __future__ import annotations

import math
import time

import exudyn as exu
import numpy as np
from scipy.interpolate import CubicSpline

from bowarrow.bow_design import BowDesign
from bowarrow.bow_result import DrawCurve
from bowarrow.errors import OptionError, SolverError
from bowarrow.resources import check_memory

from multibody.bow.model import BowModel, build_bow
from multibody.engine import exudyn_console, silent_settings

#: Default resolution and solver options of :func:`draw`.
DEFAULTS = {"n_limb": 16, "n_string": 32, "n_points": 40, "string_steps": 20,
            "newton_rtol": 1e-7, "brace_tol": 1e-9, "n_shapes": 5, "string_grading": "auto",
            "string_contact": "auto", "contact_stiffness": 1e6}


def contact_stiffness(design: BowDesign, opts: dict) -> float | None:
    """k_c of the string-limb contact, or None: ``string_contact`` 'auto' (on where the
    unstrung limb curves toward the target somewhere, a recurve), 'on' or 'off'."""
    mode = opts["string_contact"]
    if mode not in ("auto", "on", "off"):
        raise OptionError(f"option string_contact = {mode!r}: 'auto', 'on' or 'off'")
    on = mode == "on" or (mode == "auto" and min(design.curvature) < 0)
    return float(opts["contact_stiffness"]) if on else None


def string_grading(opts: dict, contact: float | None) -> float:
    """The grading exponent p: ``string_grading`` 'auto' is 2 with the string-limb contact
    (segments finer toward the tip, where the string wraps a recurve) and 1 (uniform) without
    it, or the number given (>= 1)."""
    grading = opts["string_grading"]
    if grading == "auto":
        return 2.0 if contact is not None else 1.0
    if isinstance(grading, bool) or not isinstance(grading, (int, float)) or not grading >= 1:
        raise OptionError(f"option string_grading = {grading!r}: 'auto' or a number >= 1")
    return float(grading)


#: A string node deeper in the limb than this [m] (at an equilibrium, or at an accepted step of
#: the release) is going through it. The bound is well above the depths the contact leaves at
#: the default k_c = 1e6 N/m (``multibody/README.md``); there a node is pushed with
#: k_c x 1 mm = 1000 N, more than a string tension (the most a string folded back on itself can
#: press), and it is about a fifth of a real limb's thickness (the model's limb has none). The
#: contact's reach ``max_depth`` (20 mm) is far looser: it only keeps nodes on the limb's other
#: side from being pulled through.
PENETRATION_BOUND = 1e-3


def check_penetration(model: BowModel, q, what: str) -> None:
    """SolverError if a string node is deeper in the limb than :data:`PENETRATION_BOUND` (at the
    coordinates q), within the contact's reach or beyond it (the contact let it through)."""
    contact = model.string_contact
    if contact is None:
        return
    contact.deepest = 0.0
    contact.contacts(np.asarray(q)[model.contact_indices()])
    if contact.deepest > PENETRATION_BOUND:
        raise SolverError(f"{what}: a string node is {contact.deepest * 1e3:.3g} mm inside the "
                          f"limb (more than {PENETRATION_BOUND * 1e3:g} mm; the contact "
                          f"reaches {contact.max_depth * 1e3:.3g} mm): the string went through "
                          "it; raise contact_stiffness or string_grading")


def check_options(options: dict, defaults: dict) -> dict:
    """Options merged with defaults; OptionError for an unknown one, a bad value, or limb and
    string resolutions whose dense Jacobian would not fit in memory."""
    unknown = sorted(set(options) - set(defaults))
    if unknown:
        raise OptionError(f"unknown option {unknown[0]!r} of the Exudyn bow; options are "
                          f"{', '.join(defaults)}")
    for name, value in options.items():
        want = type(defaults[name])
        if name == "string_grading":
            ok, allowed = (value == "auto" or (isinstance(value, (int, float))
                                               and not isinstance(value, bool) and value >= 1),
                           "'auto' or a number >= 1")
        elif name == "string_contact":
            ok, allowed = value in ("auto", "on", "off"), "'auto', 'on' or 'off'"
        elif want is int:
            ok = isinstance(value, int) and not isinstance(value, bool) and value >= 1
            allowed = "an integer >= 1"
        elif want is float:
            ok = (isinstance(value, (int, float)) and not isinstance(value, bool)
                  and math.isfinite(value) and value > 0)
            allowed = "a number > 0"
        else:
            raise TypeError(f"option {name}: no check for a default of type {want.__name__}")
        if not ok:
            raise OptionError(f"option {name} = {value!r}: must be {allowed}")
    merged = dict(defaults, **options)
    if "n_limb" in merged and "n_string" in merged:
        # Exudyn's dense Jacobian over the limb's 4 (n_limb + 1) and the string's 2 n_string
        # coordinates
        coordinates = 4 * (merged["n_limb"] + 1) + 2 * merged["n_string"]
        check_memory(8.0 * coordinates ** 2, f"n_limb = {merged['n_limb']} with n_string = "
                                             f"{merged['n_string']}")
    return merged


class Statics:
    """Exudyn static solves of a :class:`BowModel`, each from the previous equilibrium."""

    def __init__(self, model: BowModel, newton_rtol: float = 1e-7):
        self.model = model
        ss = silent_settings()
        st = ss.staticSolver
        st.verboseMode = 0
        st.numberOfLoadSteps = 1
        st.adaptiveStep = False
        st.newton.relativeTolerance = newton_rtol
        st.newton.absoluteTolerance = 1e-10
        st.newton.maxIterations = 30
        self.settings = ss
        self.solves = 0
        self.newton_iterations = 0
        self.log = []   # Exudyn's console output of the solves (multibody.engine.exudyn_console)

    def solve(self, what: str) -> np.ndarray:
        """One static equilibrium from the current state; the ODE2 coordinates."""
        mbs = self.model.mbs
        sd = mbs.systemData
        sd.SetSystemState(sd.GetSystemState(), configuration=exu.ConfigurationType.Initial)
        try:
            with exudyn_console(self.log):
                ok = exu.SolveStatic(mbs, self.settings)
        except Exception as err:   # Exudyn's own errors
            raise SolverError(f"static solve failed at {what}: {err}") from err
        self.solves += 1
        # SolveStatic leaves its solver in the dict mbs.sys (Exudyn 1.13)
        self.newton_iterations += int(mbs.sys["staticSolver"].it.newtonStepsCount)
        q = np.array(sd.GetODE2Coordinates())
        if not ok or not np.all(np.isfinite(q)):
            raise SolverError(f"static solve failed at {what}: Newton did not converge "
                              f"(no adaptive load step)")
        check_penetration(self.model, q, what)
        return q

    def half_force(self) -> float:
        """Reaction of the draw constraint [N]: the half model's draw force, > 0 toward +u
        (the archer pulls)."""
        return float(self.model.mbs.GetObjectOutput(self.model.draw,
                                                    exu.OutputVariableType.Force))


def string_bow(statics: Statics, steps: int) -> np.ndarray:
    """Shorten the string from stress free to its design rest length at D = l_n."""
    model = statics.model
    mbs = model.mbs
    model.set_draw(model.design.draw_length)
    start = np.array([mbs.GetObjectParameter(s, "referenceLength") for s in model.springs])
    q = None
    for k in range(1, steps + 1):
        lam = k / steps
        rest = (1 - lam) * start + lam * model.segment_length
        for spring, length in zip(model.springs, rest):
            mbs.SetObjectParameter(spring, "referenceLength", float(length))
        q = statics.solve(f"stringing step {k}/{steps} (string length {2 * rest.sum():.6g} m)")
    return q


def brace(statics: Statics, n_points: int, tol: float) -> tuple[float, np.ndarray]:
    """Lower the nock from l_n to the brace height (zero draw force); (D_b, coordinates)."""
    model, design = statics.model, statics.model.design
    full = statics.half_force()
    if full <= 0:
        raise SolverError(f"the strung bow pushes the nock at full draw (F = {2 * full:.4g} N): "
                          "the string is too long to brace it")
    step = (design.draw_length - design.brace_height) / n_points
    d_hi, f_hi = design.draw_length, full
    d = d_hi
    while True:
        d -= step
        if d <= 0:
            raise SolverError("bracing: no zero draw force for D > 0 (the string does not "
                              "brace the bow)")
        model.set_draw(d)
        statics.solve(f"bracing, D = {d:.6g} m")
        f = statics.half_force()
        if f <= 0:
            break
        d_hi, f_hi = d, f
    d_lo, f_lo = d, f
    side = 0
    for _ in range(60):
        d = d_hi - f_hi * (d_hi - d_lo) / (f_hi - f_lo)
        model.set_draw(d)
        q = statics.solve(f"bracing (zero force search), D = {d:.9g} m")
        f = statics.half_force()
        if abs(f) <= tol * full:
            return d, q
        if f > 0:
            d_hi, f_hi = d, f
            if side == +1:
                f_lo *= 0.5
            side = +1
        else:
            d_lo, f_lo = d, f
            if side == -1:
                f_hi *= 0.5
            side = -1
    raise SolverError(f"bracing: the zero draw force was not found to {tol:g} x F(l_n) in 60 "
                      f"steps (last D = {d:.9g} m, F = {2 * f:.3g} N)")


def static_energy(model: BowModel, q) -> float:
    """Strain energy of the half model (limb, hinge spring, string) [J]."""
    return float(model.limb_strain_energy(q) + model.string_strain_energy(q))


def full_draw_state(design: BowDesign, n_limb: int, n_string: int, string_steps: int = 20,
                    newton_rtol: float = 1e-7, with_arrow: bool = False,
                    string_grading: float = 1.0, contact: float | None = None):
    """A model strung and held at full draw: (model, statics, coordinates)."""
    model = build_bow(design, n_limb, n_string, with_arrow=with_arrow,
                      string_grading=string_grading, contact_stiffness=contact)
    statics = Statics(model, newton_rtol)
    q = string_bow(statics, string_steps)
    return model, statics, q


def draw(design: BowDesign, **options) -> DrawCurve:
    """The static draw curve of the Exudyn bow, from brace to full draw.

    Parameters
    ----------
    design : BowDesign
    **options
        ``n_limb`` (16) limb elements, ``n_string`` (32) string segments, ``n_points`` (40)
        draw steps from brace to full draw (and bracing steps), ``string_steps`` (20),
        ``newton_rtol`` (1e-7: Exudyn's relative Newton tolerance), ``brace_tol``
        (1e-9: |F(D_b)| / F(l_n)), ``n_shapes`` (5: limb
        shapes stored at equally spaced D from brace to full draw, plus the unstrung shape),
        ``string_grading`` ('auto': 2 with the string-limb contact, else 1; a number p >= 1:
        string nodes at (i/n)^p of the half string from the tip),
        ``string_contact`` ('auto': on for a limb with negative unstrung curvature somewhere;
        'on', 'off'), ``contact_stiffness`` [N/m] (1e6, per string node).

    Returns
    -------
    DrawCurve
        model 'exudyn-bow'; columns of :data:`bowarrow.bow_result.DRAW_COLUMNS` (energy: the
        strain energy since brace, whole bow); ``settings['work_minus_energy_J']`` the largest
        |int F dD - energy| over the points.

    Raises
    ------
    SolverError
        A static Newton failure (names the step), a string that cannot brace the bow.
    """
    opts = check_options(options, DEFAULTS)
    start = time.perf_counter()
    contact = contact_stiffness(design, opts)
    grading = string_grading(opts, contact)
    model, statics, _ = full_draw_state(design, opts["n_limb"], opts["n_string"],
                                        opts["string_steps"], opts["newton_rtol"],
                                        string_grading=grading, contact=contact)
    d_brace, q = brace(statics, opts["n_points"], opts["brace_tol"])
    ds = np.linspace(d_brace, design.draw_length, opts["n_points"] + 1)
    points = _draw_points(statics, ds, q, opts["n_points"], opts["n_shapes"])
    forces, energy = points["force"], points["energy"]
    spline = CubicSpline(ds, forces)
    work = np.array([spline.integrate(ds[0], d) for d in ds])
    wall = time.perf_counter() - start
    settings = {"solver": "Exudyn SolveStatic, Newton, one load step per point, no adaptive "
                          "step", "newton_relative_tolerance": opts["newton_rtol"],
                "brace_tolerance": opts["brace_tol"], "string_steps": opts["string_steps"],
                "work_minus_energy_J": float(np.max(np.abs(work - energy))),
                "reaction_minus_string_force_N": float(np.max(np.abs(
                    forces - points["reaction_string"]))),
                "string_contact": "off" if contact is None else
                                  f"penalty {contact:g} N/m per string node (outer half limb)",
                "string_grading": grading,
                "contact_stiffness": contact,
                "string_on_limb": points["on_limb"],
                "string_points": points["strings"],
                "root": "clamped" if design.root_hinge_stiffness is None else
                        f"hinge spring {design.root_hinge_stiffness:g} N m/rad"}
    return DrawCurve(
        model="exudyn-bow", design=design,
        columns={"draw_length": ds, "force": forces, "string_force": points["tension"],
                 "energy": energy},
        brace_height=float(d_brace), limb_shapes=points["shapes"],
        method={"name": "Exudyn ANCFCable2D limb + spring-chain string, static Newton",
                "order_space": 2, "elements": "ObjectANCFCable2D (cubic Hermite), EI and rhoA "
                "per element (element averages)"},
        resolution={"n_limb": opts["n_limb"], "n_string": opts["n_string"],
                    "n_points": opts["n_points"]},
        settings=settings,
        counters={"static_solves": statics.solves, "newton_iterations": statics.newton_iterations},
        message=f"braced at {d_brace:.6g} m, F(l_n) = {forces[-1]:.6g} N, stored "
                f"{energy[-1]:.6g} J", wall_time=wall, log=list(statics.log))


def _draw_points(statics: Statics, ds: np.ndarray, q: np.ndarray, n_points: int,
                 n_shapes: int) -> dict:
    """The equilibria at the draw lengths ds [m] (the first, the brace, is q already): the
    whole bow's draw force ``force``, the string's pull along u ``reaction_string`` and tension
    ``tension`` at the nock, the strain energy since brace ``energy`` (arrays); the limb
    ``shapes`` (unstrung, and at n_shapes equally spaced points), the ``strings`` points there
    and the arc ``on_limb`` the string lies on (lists)."""
    model = statics.model
    shape_at = set(np.linspace(0, n_points, n_shapes).round().astype(int))
    forces, tension, energy, reaction_string, on_limb, strings = [], [], [], [], [], []
    shapes = {"unstrung": model.limb_shape(np.zeros_like(q))}
    for i, d in enumerate(ds):
        if i > 0:
            model.set_draw(d)
            q = statics.solve(f"draw, D = {d:.6g} m")
        f_half = statics.half_force()
        t = model.string_tension(q)
        pts = model.string_points(q)
        chord = pts[-1] - pts[-2]
        forces.append(2 * f_half)
        reaction_string.append(2 * t[-1] * chord[0] / np.linalg.norm(chord))
        tension.append(t[-1])
        energy.append(static_energy(model, q))
        if model.string_contact is not None:
            extent = model.string_contact.contact_extent(q[model.contact_indices()])
            if extent is not None:
                on_limb.append([float(d), *extent])
        if i in shape_at:
            shapes[float(d)] = model.limb_shape(q)
            strings.append([float(d), pts.tolist()])
    return {"force": np.array(forces), "energy": 2 * (np.array(energy) - energy[0]),
            "reaction_string": np.array(reaction_string), "tension": np.array(tension),
            "shapes": shapes, "strings": strings, "on_limb": on_limb}
