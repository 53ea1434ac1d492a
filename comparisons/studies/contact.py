r"""Contact-model comparisons at the grip: ``paradox contact CASE --out DIR`` (issue 7).

The case is solved with each way of modelling the pressure button, in groups of runs:

- ``fd-contact``: the FD reference with the unilateral point spring (the Kooi–Sparenberg button,
  seed eqs 16-17), a bilateral spring of the same k_g, the rigid constraint y(x_gamma) = 0 and
  no contact (``grip.contact`` = unilateral, bilateral, rigid, none);
- ``pekalski``: Pękalski's system (his case, the ``pekalski1990`` preset unless CASE is one):
  his kinematic rigid contact (eq 9, :func:`fd_model.pekalski.solve`), and beside it the FD
  solver on the same beam: without contact (his vibration y1, started on his line
  b (x - l)/l with the head hinged), and with a true contact, the unilateral spring and the
  rigid constraint, started on eq 9's line at t = 0, b (x - l_n)/l_n, with a free
  head (:data:`FD_PEKALSKI_CONTACT`, :mod:`fd_model.arrow.initial_states`);
- ``exudyn-button``: the Exudyn model with the exact point spring and with Exudyn's
  ``ObjectContactFrictionCircleCable2D`` (``button = 'circle-cable'``) over circle radii and
  segment counts (:data:`PLANS`); for each circle-cable run, the RMS and the largest difference
  of its nock path from the point spring's (:func:`nock_against_point`);
- ``mujoco-button``: the MuJoCo model with the exact point spring and with MuJoCo's own contact
  (``button = 'mujoco-contact'``: a plunger sphere on a spring slide of stiffness k_g touching
  the segments' capsules), its nock path against MuJoCo's point spring likewise: beside
  ``exudyn-button``, a cross-engine comparison of contact models (the same point spring in both
  engines, and each engine's own contact);
- ``stiffness``: the unilateral button at several k_g, with both solvers;
- ``preload``: the unilateral button with a preload F_p and a protrusion y_p (both zero: the
  seed's button; that row is the seed's run, the case values being the same);
- ``bilateral-rigid``: FD bilateral springs of growing k_g against the rigid constraint; the
  table gives the RMS of the nock path's difference and its fitted power of k_g.

Every spring-button run (the unilateral and bilateral springs of ``fd-contact``, the unilateral
spring on Pękalski's beam, and every run of ``exudyn-button``, ``stiffness`` and ``preload``, which
are all unilateral, and of ``mujoco-button``) takes the case's k_g, or the seed's 622 N/m (the ``kooi1998-linear`` preset,
:data:`SEED_BUTTON_PRESET`) when the case has no spring button (:func:`spring_button`).

Per run (:func:`contact_record`, :mod:`comparisons.studies.metrics`): the contact intervals (all, and
how many are appreciable: peak |R| >= 1 % of the run's), t_f, t_l, t_g, peak |R|, the impulse
:math:`\int |R|\,dt` in total and per interval, the nock's lateral position y(0, t_g) and velocity
(second-order finite differences of the y_nock series at t_g, :func:`bowarrow.quantities.rate_at`),
and the clearance of :func:`bowarrow.quantities.clearance`: with the gap
:math:`g(t) = -(\sigma y(x_\gamma(t), t) + y_p)` between the arrow and the plunger tip on the field's
times, the minimum of g over [t*, t_g], t* the time of g's first local maximum after t_f (t_g if g
grows all the way: then the clearance is g(t_g)), i.e. how close the arrow swings back to the
button; without contact the minimum over [0, t_g] (negative: into the button's place); none for
a contact held to t_g. Also its time, t*, the gap at t_g, and the estimated spline error of g;
``note`` says why a value is missing (a contact held to t_g, a run ended by ``model.end_time``).

Runs go through :func:`comparisons.studies.runner.run_tasks` (a concurrent.futures executor, progress on
stderr). A run that fails (any exception of its solve: a SolverError, a case the model cannot
represent, or a model's bug while it is being changed) is a row with status ``failed`` and the
message; so is a run whose metrics raise (message "metrics: ..."). The study goes on.
Identical runs (same solver, case values and options) of several groups are solved once.

:func:`run_study` returns a :class:`ContactStudy`; :func:`comparisons.report.contact.write_study`
writes its directory (atomically): ``contact.csv`` (one row per run, units in the headers),
``contact.json`` (every number of every run), ``contact.md`` (the tables), ``series.csv`` and
``gap.csv`` (R, y_nock and the gap over time of the runs on ``models.png``; left out, and
``contact.md`` says so, when no such run solved), and the figures of
:mod:`comparisons.report.contact_figures`: ``models.png`` (R(t) and the nock path of every contact model
on one page), ``circle.png``, ``sweep.png`` (t_f and the clearance against k_g, both solvers),
``preload.png``, ``gap.png`` and ``bilateral_rigid.png``.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, field

import numpy as np

from bowarrow import models as registry
from bowarrow.case import build_case
from bowarrow.errors import CaseError
from bowarrow.quantities import button_gap, clearance, rate_at, value_at
from comparisons.studies.metrics import (
    appreciable_contacts,
    contact_impulse,
    fitted_power,
    quantity,
)
from comparisons.studies.runner import Task, print_progress, run_tasks

#: The models of the study (:mod:`bowarrow.models`).
MODELS = ("fd", "exudyn", "mujoco", "pekalski")

#: The FD solve with a true contact on Pękalski's beam ("module:function", called with his case,
#: a ``grip.contact``, ``model.head = 'mass'`` and the FD options): started on eq 9's line.
FD_PEKALSKI_CONTACT = "fd_model.arrow.initial_states:solve_from_grip_line"

GROUPS = ("fd-contact", "pekalski", "exudyn-button", "mujoco-button", "stiffness", "preload",
          "bilateral-rigid")

#: The models whose runs take a ``button`` option, and the groups comparing their buttons with
#: their own point spring (:func:`nock_against_point`).
BUTTON_GROUPS = {"exudyn": "exudyn-button", "mujoco": "mujoco-button"}

#: The variations of the quick and the full study.
PLANS = {
    "quick": {"circle_radius": (5e-3, 10e-3, 20e-3), "circle_segments": (4, 8, 12),
              "stiffness": (200.0, 400.0, 622.0, 1000.0, 2000.0),
              "preload": (0.0, 0.5, 1.0), "protrusion": (0.0, 0.5e-3),
              "bilateral": (1e3, 1e4, 1e5, 1e6)},
    "full": {"circle_radius": (2.5e-3, 5e-3, 10e-3, 20e-3, 40e-3),
             "circle_segments": (4, 6, 8, 10, 12),
             "stiffness": (100.0, 200.0, 300.0, 400.0, 622.0, 800.0, 1000.0, 1400.0, 2000.0,
                           3000.0, 5000.0),
             "preload": (0.0, 0.25, 0.5, 1.0, 2.0), "protrusion": (0.0, 0.25e-3, 0.5e-3, 1e-3),
             "bilateral": (1e3, 1e4, 1e5, 1e6, 1e7)},
}

#: Exceptions of a solve recorded as a failed run: all of them. A comparison of many models must
#: show the others when one breaks (e.g. a solver being extended for the new button law); the row
#: names the exception's class, so a bug is not mistaken for a solver's refusal.
FAILURES = (Exception,)


@dataclass
class Run:
    """One run of the study: a model on a variant of a case, and the groups it belongs to."""

    label: str
    model: str
    solver: str
    system: str                  #: 'case' or 'pekalski' (which base case)
    values: dict
    provenance: dict
    options: dict
    groups: list = field(default_factory=list)
    describe: dict = field(default_factory=dict)
    error: str = ""              #: why the variant case could not be built (a CaseError)


# -- the plan ----------------------------------------------------------------------------------
def variant(case, overrides: dict, source: str):
    """The case with ``overrides`` (dotted key -> SI value); keys of the case that no longer
    apply (e.g. the stiffness with ``grip.contact = 'none'``) are dropped, as for a base case."""
    values = dict(case.values) | dict(overrides)
    provenance = dict(case.provenance) | {k: source for k in overrides}
    return build_case(values, provenance, frozenset(set(case.values) - set(overrides)))


#: The preset whose button stiffness (the seed's k_g = 622 N/m, Table 1) a run with a spring
#: button takes when its case has none (grip.contact 'none' or 'rigid').
SEED_BUTTON_PRESET = "kooi1998-linear"


def spring_button(case, contact: str = "unilateral") -> dict:
    """Overrides giving ``case`` a spring button (``grip.contact`` = ``contact``): the case's
    own k_g if it has a spring button, else the seed's (:data:`SEED_BUTTON_PRESET`)."""
    k_g = case.grip.button_stiffness
    if case.grip.contact not in ("unilateral", "bilateral") or not (
            math.isfinite(k_g) and k_g > 0):
        from bowarrow.case_file import load_case

        k_g = load_case(SEED_BUTTON_PRESET).grip.button_stiffness
    return {"grip.contact": contact, "grip.button_stiffness": k_g}


def pekalski_system(case):
    """The case if it is within Pękalski's model, else the ``pekalski1990`` preset."""
    from bowarrow.case_file import load_case
    return case if registry.PEKALSKI.represents(case) else load_case("pekalski1990")


def _describe(model: str, case, options: dict) -> dict:
    g = case.grip
    spring = g.contact in ("unilateral", "bilateral")
    out = {"contact": g.contact, "button": options.get("button", "point")
           if model in BUTTON_GROUPS else ("eq 9" if model == "pekalski" else "point"),
           "k_g": g.button_stiffness if spring else None,
           "F_p": g.button_preload if g.contact == "unilateral" else None,
           "y_p": g.button_protrusion if g.contact == "unilateral" else None,
           "circle_radius": None, "circle_segments": None}
    if out["button"] == "circle-cable":
        from multibody.arrow.integrate import DEFAULTS

        out["circle_radius"] = options.get("circle_radius", DEFAULTS["circle_radius"])
        out["circle_segments"] = options.get("circle_segments", DEFAULTS["circle_segments"])
    return out


def _label(model: str, system: str, d: dict) -> str:
    parts = [model]
    if model == "pekalski":
        parts.append("eq 9 kinematic rigid contact")
    elif d["button"] == "circle-cable":
        parts.append(f"circle-cable r={d['circle_radius'] * 1e3:g}mm n={d['circle_segments']}")
    else:
        parts.append(d["contact"] if model == "fd" else f"{d['button']} {d['contact']}")
    if d["k_g"] is not None:
        parts.append(f"k_g={d['k_g']:g}")
    if d["F_p"] or d["y_p"]:
        parts.append(f"F_p={d['F_p']:g} y_p={d['y_p'] * 1e3:g}mm")
    if system == "pekalski":
        parts.append("[Pekalski's beam]")
    return " ".join(parts)


def plan(case, quick: bool = True, models=MODELS, groups=GROUPS,
         options: dict | None = None, variations: dict | None = None) -> list[Run]:
    """The runs of a study, identical runs merged (their groups joined); a CaseError for
    unknown groups or a selection without runs.

    ``options`` {model: {key: value}} are added to every run of that model (e.g. a coarse FD
    for a test); ``variations`` replaces entries of :data:`PLANS` (same keys)."""
    options = options or {}
    vary = dict(PLANS["quick" if quick else "full"]) | dict(variations or {})
    unknown = sorted(set(groups) - set(GROUPS))
    if unknown:
        raise CaseError(f"--groups: unknown group(s) {', '.join(unknown)}; use some of "
                        f"{', '.join(GROUPS)}")
    wanted = _wanted(case, groups, vary)
    systems = {"case": case}
    if any(w[2] == "pekalski" for w in wanted):
        systems["pekalski"] = pekalski_system(case)
    runs = _merge(wanted, systems, models, options)
    if not runs:
        raise CaseError(f"--models {','.join(models)} --groups {','.join(groups)}: no runs (the "
                        "pekalski model is only in the pekalski group; stiffness and preload "
                        "need fd or exudyn, exudyn-button exudyn, mujoco-button mujoco, "
                        "fd-contact and "
                        "bilateral-rigid fd)")
    return _unique_labels(runs.values())


def _wanted(case, groups, vary: dict) -> list[tuple]:
    """The runs the groups ask for, before merging: (group, model, system, overrides,
    options); the model ``fd-contact-on-pekalski`` is :data:`FD_PEKALSKI_CONTACT`."""
    wanted = []
    add = wanted.append
    button = spring_button(case)       # the case's unilateral button, or the seed's k_g
    if "fd-contact" in groups:
        for contact in ("unilateral", "bilateral", "rigid", "none"):
            over = (spring_button(case, contact) if contact in ("unilateral", "bilateral")
                    else {"grip.contact": contact})
            add(("fd-contact", "fd", "case", over, {}))
    if "pekalski" in groups:
        add(("pekalski", "pekalski", "pekalski", {}, {}))
        add(("pekalski", "fd", "pekalski", {"grip.contact": "none"}, {}))
        add(("pekalski", "fd-contact-on-pekalski", "pekalski", button | {"model.head": "mass"},
             {}))
        add(("pekalski", "fd-contact-on-pekalski", "pekalski",
             {"grip.contact": "rigid", "model.head": "mass"}, {}))
    if "exudyn-button" in groups:
        add(("exudyn-button", "exudyn", "case", button, {"button": "point"}))
        for r in vary["circle_radius"]:
            for n in vary["circle_segments"]:
                add(("exudyn-button", "exudyn", "case", button,
                     {"button": "circle-cable", "circle_radius": r, "circle_segments": n}))
    if "mujoco-button" in groups:
        for kind in ("point", "mujoco-contact"):
            add(("mujoco-button", "mujoco", "case", button, {"button": kind}))
    for model in ("fd", "exudyn"):
        if "stiffness" in groups:
            for k in vary["stiffness"]:
                add(("stiffness", model, "case", button | {"grip.button_stiffness": k}, {}))
        if "preload" in groups:
            for f in vary["preload"]:
                for y in vary["protrusion"]:
                    add(("preload", model, "case", button | {"grip.button_preload": f,
                                                             "grip.button_protrusion": y}, {}))
    if "bilateral-rigid" in groups:
        add(("bilateral-rigid", "fd", "case", {"grip.contact": "rigid"}, {}))
        for k in vary["bilateral"]:
            add(("bilateral-rigid", "fd", "case", {"grip.contact": "bilateral",
                                                   "grip.button_stiffness": k}, {}))
    return wanted


def _merge(wanted, systems: dict, models, options: dict) -> dict:
    """The runs of ``wanted`` for ``models``, keyed by what makes a run (solver, case values,
    options; the label of a case that could not be built), their groups joined."""
    runs: dict[str, Run] = {}
    for group, model, system, over, opts in wanted:
        base_model = "fd" if model == "fd-contact-on-pekalski" else model
        if base_model not in models:
            continue
        opts = dict(options.get(base_model, {})) | opts
        if base_model in BUTTON_GROUPS:
            opts.setdefault("button", "point")      # explicit, so equal runs are merged
        else:
            opts.pop("button", None)
        base = systems[system]
        solver = (FD_PEKALSKI_CONTACT if model == "fd-contact-on-pekalski"
                  else registry.get(model).solver)
        try:
            c = variant(base, over, f"paradox contact, group {group}")
            values, prov, describe, error = dict(c.values), dict(c.provenance), \
                _describe(base_model, c, opts), ""
            label = _label(base_model, system, describe) + (
                " (eq 9's start, free head)" if model == "fd-contact-on-pekalski" else "")
        except CaseError as err:
            values, prov, describe, error = {}, {}, {}, str(err)
            label = f"{model} {' '.join(f'{k}={v}' for k, v in over.items())}" + \
                (" [Pekalski's beam]" if system == "pekalski" else "")
        key = json.dumps([solver, values, opts, label if error else ""], sort_keys=True,
                         default=str)
        if key not in runs:
            runs[key] = Run(label, base_model, solver, system, values, prov, opts, [], describe,
                            error)
        if group not in runs[key].groups:
            runs[key].groups.append(group)
    return runs


def _unique_labels(runs) -> list[Run]:
    """The runs, each label unique (a ' added to a later equal one: the first wins)."""
    out, seen = [], set()
    for run in runs:
        while run.label in seen:
            run.label += "'"
        seen.add(run.label)
        out.append(run)
    return out


# -- one run (in a worker) ---------------------------------------------------------------------
def contact_record(result) -> dict:
    """The metrics of one Result and the series behind the figures (picklable, no Result)."""
    ev = result.events
    impulse = contact_impulse(result)
    clear = clearance(result)
    t_g = ev.get("t_g")
    gap_t, gap = button_gap(result)
    peak = quantity(result, "peak_R")
    notes = [clear["note"]] if clear["note"] else []
    y_nock, v_nock = value_at(result, "y_nock", t_g), rate_at(result, "y_nock", t_g)
    if t_g is None and "model.end_time" not in clear["note"]:
        notes.append(f"no t_g: the run ends at {result.t[-1] * 1e3:.4g} ms (model.end_time)")
    elif y_nock is None:
        notes.append(f"t_g = {t_g * 1e3:.4g} ms outside the series "
                     f"[{result.t[0] * 1e3:.4g}, {result.t[-1] * 1e3:.4g}] ms")
    return {
        "contact_intervals": [list(map(float, i)) for i in ev.get("contact_intervals") or []],
        # without a contact force (R NaN: Pekalski's kinematic contact) nothing is appreciable
        "appreciable_contacts": appreciable_contacts(result) if peak is not None else None,
        "t_f": ev.get("t_f"), "t_l": ev.get("t_l"), "t_g": t_g,
        "peak_R": peak,
        "impulse_total": impulse["total"] if impulse else None,
        "impulse_intervals": impulse["intervals"] if impulse else None,
        "y_nock_t_g": y_nock, "v_nock_t_g": v_nock,
        "clearance": clear, "note": "; ".join(dict.fromkeys(notes)),
        "series": {"t": np.array(result.t), "R": np.array(result.series["R"]),
                   "y_nock": np.array(result.series["y_nock"]),
                   "gap_t": np.array(gap_t), "gap": np.array(gap)},
    }


# -- the study ---------------------------------------------------------------------------------
@dataclass
class ContactStudy:
    """A contact study's result.

    Attributes
    ----------
    case : str
        The case's name; ``pekalski_case`` the name of Pękalski's system (None without that
        group).
    quick : bool
    models : list of str
    options : dict
        {model: {key: value}} added to every run of that model.
    runs : list of dict
        One per run: its description (:class:`Run`), groups and record (:func:`contact_record`,
        or a failed record), with the series behind the figures.
    workers : int
    wall_time : float
        [s] of the runs.
    bilateral_rigid : dict or None
        :func:`bilateral_rigid`.
    """

    case: str
    pekalski_case: str | None
    quick: bool
    models: list
    options: dict
    runs: list
    workers: int
    wall_time: float
    bilateral_rigid: dict | None = None

    def to_dict(self, figures=None) -> dict:
        """The study as plain data (``contact.json``): every number of every run, the series
        left out; ``figures`` the names of the figures written beside it."""
        out = {k: getattr(self, k) for k in ("case", "pekalski_case", "quick", "models",
                                             "options", "workers", "wall_time",
                                             "bilateral_rigid")}
        out["figures"] = figures
        out["runs"] = [{k: v for k, v in r.items() if k != "series"} for r in self.runs]
        return out


def run_study(case, *, quick: bool = True, models=MODELS, groups=GROUPS,
              options: dict | None = None, variations: dict | None = None, executor=None,
              workers: int | None = None, progress=None, known: dict | None = None
              ) -> ContactStudy:
    """Plan and run the contact study of ``case`` (:mod:`comparisons.report.contact` writes
    it); the arguments are :func:`plan`'s and :func:`comparisons.studies.runner.run_tasks`',
    and ``known`` {model: Result of ``case`` at the model's default options}: a run of the
    case itself at those options (explicit or not) takes its record from it, not solved
    again."""
    from comparisons.studies.convergence import check_workers

    progress = progress or print_progress
    n_workers = check_workers(workers)
    runs = plan(case, quick, models, groups, options, variations)
    done = {r.label: known_record(r.label, known[r.model]) for r in runs
            if not r.error and r.model in (known or {}) and r.values == dict(case.values)
            and registry.get(r.model).check_options(r.options) == registry.get(
                r.model).defaults()}
    tasks = [Task(r.label, r.solver, r.values, r.provenance, r.options,
                  registry.get(r.model).relative_cost)
             for r in runs if not r.error and r.label not in done]
    progress(f"contact study of {case.name}: {len(runs)} runs ({len(tasks)} to solve) on "
             f"{n_workers if executor is None else 'the given'} workers")
    start = time.perf_counter()
    records = run_tasks(tasks, contact_record, executor, n_workers, progress, FAILURES) | done
    rows = []
    for r in runs:
        record = records.get(r.label) or {"status": "failed", "error": "CaseError",
                                          "message": r.error, "wall_time": 0.0}
        rows.append({"label": r.label, "model": r.model, "system": r.system, "groups": r.groups,
                     "solver": r.solver, "options": r.options, **r.describe, **record})
    study = ContactStudy(
        case.name, next((r.values.get("case.name") for r in runs
                         if r.system == "pekalski" and r.values), None),
        quick, list(models), {m: dict((options or {}).get(m, {})) for m in models}, rows,
        n_workers, time.perf_counter() - start)
    study.bilateral_rigid = bilateral_rigid(rows)
    nock_against_point(rows)
    return study


def known_record(label: str, result) -> dict:
    """The record of the run ``label`` (:func:`contact_record`, as a solved task's) from its
    Result."""
    return {"label": label, "status": "ok", "error": "", "message": result.message,
            "wall_time": result.wall_time, **contact_record(result)}


def nock_against_point(rows: list[dict]) -> None:
    """Each engine's own-contact runs (Exudyn's circle-cable, MuJoCo's mujoco-contact):
    ``nock_rms_vs_point`` and ``nock_max_vs_point`` [m], the RMS and the largest
    |y_nock - y_nock(point spring)| on the point run's times inside both spans (the same
    solver's point-spring run of its group, :data:`BUTTON_GROUPS`; None without it)."""
    for name in BUTTON_GROUPS.values():
        group = [r for r in rows if name in r["groups"] and r["status"] == "ok"]
        point = next((r for r in group if r["button"] == "point"), None)
        for r in group:
            if r["button"] != "point" and point is not None:
                _against_point(r, point)


def _against_point(r: dict, point: dict) -> None:
    """:func:`nock_against_point` of one run ``r`` against its ``point`` run."""
    from comparisons.studies.convergence import path_rms

    ref, s = point["series"], r["series"]
    inside = (ref["t"] >= s["t"][0]) & (ref["t"] <= s["t"][-1])
    diff = np.interp(ref["t"][inside], s["t"], s["y_nock"]) - ref["y_nock"][inside]
    r["nock_rms_vs_point"] = path_rms(ref["t"], ref["y_nock"], s["t"], s["y_nock"])
    r["nock_max_vs_point"] = float(np.max(np.abs(diff))) if diff.size else None


def bilateral_rigid(rows: list[dict]) -> dict | None:
    """RMS of y_nock(bilateral, k_g) - y_nock(rigid) [m] per k_g and its fitted power of k_g."""
    from comparisons.studies.convergence import path_rms

    group = [r for r in rows if "bilateral-rigid" in r["groups"] and r["status"] == "ok"]
    rigid = next((r for r in group if r["contact"] == "rigid"), None)
    springs = sorted((r for r in group if r["contact"] == "bilateral"), key=lambda r: r["k_g"])
    if rigid is None or not springs:
        return None
    ref = rigid["series"]
    points = []
    for r in springs:
        s = r["series"]
        points.append({"k_g": r["k_g"], "nock_rms": path_rms(ref["t"], ref["y_nock"], s["t"],
                                                             s["y_nock"]),
                       "peak_R": r["peak_R"], "peak_R_rigid": rigid["peak_R"]})
    return {"points": points,
            "power_nock_rms": fitted_power([p["k_g"] for p in points[-3:]],
                                           [p["nock_rms"] for p in points[-3:]])}
