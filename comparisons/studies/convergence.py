"""Model-convergence study: refinement sequences, observed orders, GCI and the cross-code verdict.

``paradox converge CASE --model {fd,exudyn,both} --out DIR [--full]`` solves a case on refinement
sequences with a constant ratio r (default 2, never below 1.3; at least four levels):

- ``grid``: the spatial resolution (FD ``n_intervals`` N, Exudyn ``n_elements``) refined with the
  time step fixed at the finest of the study; representative size h = 1/N;
- ``step``: the time step (FD ``dt``, Exudyn ``step``) refined at the finest spatial resolution;
  h = the step [s];
- ``both``: both refined together; h = the step (N grows in proportion).

All sequences end at the same finest level. From each level's :class:`bowarrow.result.Result`
(series and events only) it takes the quantities of :data:`QUANTITIES`: the event times t_f, t_l,
t_g, the exit speed v(t_l), the peak |R|, the nock deflection y(0, t) at t_l and at t_g, and the RMS
of the nock path against the finest level of the sequence,

.. math::  \\mathrm{rms}_k = \\Big(\\frac{1}{n}\\sum_i (y_k(t_i) - y_1(t_i))^2\\Big)^{1/2},

with y_k interpolated linearly onto the finest level's output times t_i inside both time spans.
:func:`comparisons.studies.gci.gci` (Celik et al. 2008) is applied to the three finest successful levels
of each sequence; its formal order is the Result's ``method['order_space']`` for ``grid``,
``order_time`` for ``step`` and the smaller of the two for ``both``. The RMS is zero at the finest
level by construction; there the absolute uncertainty U = F_s rms_2 / (r^p - 1) is the estimated
RMS error of the finest nock path (the relative errors are undefined).

The cross-code verdict for each quantity compares the finest solutions S of the two codes:
agree when |S_FD - S_Exudyn| <= sqrt(U_FD^2 + U_Exudyn^2), where U, the absolute numerical
uncertainty of a code's finest solution, is the larger of the ``both`` sequence's and the
root-sum-square of the ``grid`` and ``step`` sequences'. A sequence's U is Eça & Hoekstra's (2014)
least-squares estimate (:func:`comparisons.studies.uncertainty.lsq_uncertainty`) where it has at
least four successful levels: its fits use every level, and its data-range criterion and safety
factor see the scatter of a sequence that is not monotone, which the three finest levels of the
GCI cannot; with fewer levels it is the GCI (GCI x |S|). Both are reported for every sequence. For the nock path the difference is
the RMS of y_FD - y_Exudyn on common times. With more than two models (``model='all'``: FD,
Exudyn and MuJoCo) the same verdict is given for every pair (:func:`cross_codes`); the FD-Exudyn
one is also ``cross_code``.

The levels run through a :class:`concurrent.futures.Executor`: by default a
ProcessPoolExecutor with ``os.cpu_count()`` workers; any other executor works, e.g. a
``dask.distributed`` Client's ``client.get_executor()``. A level whose solver raises
:class:`bowarrow.errors.SolverError` is reported as failed and the study goes on with the others.

:func:`run_study` returns a :class:`ConvergenceStudy`; :func:`comparisons.report.convergence.write_study`
writes its directory (atomically): ``levels.csv`` (each level's options, status, wall time
and quantities), ``convergence.csv`` (one row per model, sequence and quantity: the triplet and
every GCI field), ``convergence.md`` (tables and the cross-code verdict), ``convergence.json``
(everything), ``errors.png`` (log-log error against h with the fitted slopes and the formal
order) and ``quantities_<model>.png`` (each quantity against h with the extrapolate and its GCI
band).
"""

from __future__ import annotations

import math
import os
import pickle
import time
from concurrent.futures import Executor, ProcessPoolExecutor
from dataclasses import dataclass, field

import numpy as np

from bowarrow import models
from bowarrow import quantities as quantities_of_interest
from bowarrow.errors import CaseError, OptionError, SolverError

from comparisons.studies.gci import DEFAULT_WINDOW, GCIResult, gci
from comparisons.studies.runner import Task, print_progress, run_tasks
from comparisons.studies.uncertainty import MIN_LEVELS, lsq_uncertainty

#: Quantities of interest: name -> (unit, meaning): :data:`bowarrow.quantities.QUANTITIES` and
#: the nock path's RMS against the finest level.
QUANTITIES = {name: (q.unit, q.meaning) for name, q in quantities_of_interest.QUANTITIES.items()}
QUANTITIES["nock_path_rms"] = ("m", "RMS of y(0, t) against the finest level of the sequence")
PATH_QUANTITY = "nock_path_rms"
SEQUENCES = ("grid", "step", "both")
MIN_RATIO = 1.3


#: The coarsest level of each model's quick and full study: (space, step [s], levels per
#: sequence); the models' options, orders and costs are :mod:`bowarrow.models`'. The full study
#: takes FD to 1024 intervals and Exudyn to 128 elements, both to 1.25e-6 s. MuJoCo's
#: integrator is explicit: every step of the ``step`` sequence, which runs at the finest grid,
#: must stay below that grid's 2/omega_max (proportional to 1/n_segments^2; the model refuses a
#: step above it), so its coarsest step is chosen stable at the finest grid (quick: 4e-6 s at 48
#: segments; full: 1e-6 s at 96) and the ``both`` sequence, refining the step by r and the grid by
#: r, stays stable at every level.
PLANS = {"fd": {"quick": (64, 2e-5, 4), "full": (32, 4e-5, 6)},
         "exudyn": {"quick": (4, 4e-5, 4), "full": (4, 4e-5, 6)},
         "mujoco": {"quick": (6, 4e-6, 4), "full": (6, 1e-6, 5)}}

#: The models of ``model='both'`` and of ``model='all'``.
SELECTIONS = {"both": ("fd", "exudyn"), "all": ("fd", "exudyn", "mujoco")}


@dataclass(frozen=True)
class Level:
    """One solve: a model at a spatial resolution and a time step."""

    model: str
    space: int
    step: float

    def options(self) -> dict:
        spec = models.get(self.model)
        return {spec.space: self.space, spec.time: self.step}

    def label(self) -> str:
        spec = models.get(self.model)
        return f"{self.model} {spec.space}={self.space} {spec.time}={self.step:.4g}"


def plan(model: str, quick: bool = True, ratio: float = 2.0, levels: int | None = None,
         coarse: tuple | None = None) -> dict:
    """The refinement sequences of a model: {sequence: [(h, Level), ...] coarse to fine}.

    ``levels`` None means the model's default (:data:`PLANS`).

    Raises
    ------
    OptionError
        A ratio below :data:`MIN_RATIO` or not finite, or ``levels`` not an integer >= 3.
    """
    if not (ratio >= MIN_RATIO and math.isfinite(ratio)):
        raise OptionError(f"refinement ratio {ratio!r}: must be a finite number >= {MIN_RATIO}")
    default = PLANS[model]
    space0, step0, n = coarse or default["quick" if quick else "full"]
    if levels is not None:
        if not _count(levels) or levels < 3:
            raise OptionError(f"--levels {levels!r}: must be an integer >= 3 (a convergence study "
                              "needs three levels per sequence); omit it for the default "
                              f"({model}: {default['quick'][2]} quick, {default['full'][2]} full)")
        n = levels
    elif n < 3:
        raise OptionError(f"{n} levels: a convergence study needs at least three")
    spaces = [int(round(space0 * ratio ** k)) for k in range(n)]
    steps = [step0 / ratio ** k for k in range(n)]
    return {
        "grid": [(1.0 / N, Level(model, N, steps[-1])) for N in spaces],
        "step": [(dt, Level(model, spaces[-1], dt)) for dt in steps],
        "both": [(dt, Level(model, N, dt)) for N, dt in zip(spaces, steps)],
    }


def _count(value) -> bool:
    """An int (numpy's too), not a bool."""
    return isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))


def check_workers(workers) -> int:
    """The number of worker processes: ``workers``, or os.cpu_count() for None.

    Raises
    ------
    OptionError
        ``workers`` not an integer >= 1.
    """
    if workers is None:
        return os.cpu_count() or 1
    if not _count(workers) or workers < 1:
        raise OptionError(f"--workers {workers!r}: must be an integer >= 1; omit it for one "
                          f"per core (os.cpu_count() = {os.cpu_count()})")
    return int(workers)


def check_picklable(solvers: dict) -> None:
    """Raise OptionError if a solver cannot travel to a worker process (pickle round trip).

    A process pool pickles each call; a callable that does not survive it (a lambda, a function
    defined inside another, an object holding a lock) would make the study hang or fail deep
    inside concurrent.futures.

    The round trip runs in this process, so it is necessary, not sufficient: a function pickles
    by reference to its module and name, and one defined in a ``__main__`` that a worker cannot
    import again (an interactive session, ``python -`` or ``-c``) passes here yet fails in a
    worker started by spawn or forkserver (the default on macOS and Windows, and from Python 3.14
    on Linux); under fork the worker inherits it. Define solvers in an importable module."""
    for model, solver in solvers.items():
        try:
            pickle.loads(pickle.dumps(solver))
        except Exception as err:                 # noqa: BLE001 - any failure means: cannot send
            raise OptionError(f"the solver for {model!r} ({solver!r}) cannot be sent to worker "
                              f"processes ({type(err).__name__}: {err}): pass a module-level "
                              "function, or run the study through a thread pool "
                              "(executor=concurrent.futures.ThreadPoolExecutor())") from err


def estimate_seconds(levels, case, workers: int) -> float:
    """Estimated wall time of the levels on ``workers`` workers [s] (from
    :attr:`bowarrow.models.ModelSpec.step_cost`)."""
    from bowarrow.forward import ForwardMotion

    end = ForwardMotion(case).end_time
    total = sum(models.get(lv.model).step_cost * lv.space * end / lv.step for lv in levels)
    longest = max((models.get(lv.model).step_cost * lv.space * end / lv.step for lv in levels),
                  default=0)
    return max(total / max(workers, 1), longest)


# -- one level (runs in a worker) --------------------------------------------------------------
def quantities(result) -> dict:
    """The scalar quantities of :data:`QUANTITIES` (all but the path RMS) from a Result
    (:func:`bowarrow.quantities.values`; NaN where an event does not occur or the model has no
    contact force)."""
    return quantities_of_interest.values(result)


def level_record(result) -> dict:
    """What a level keeps of its Result (in the worker; picklable): the quantities, the nock
    and head paths and the method."""
    return {"quantities": quantities(result), "t": np.array(result.t),
            "y_nock": np.array(result.series["y_nock"]),
            "y_head": np.array(result.series["y_head"]), "method": dict(result.method)}


def path_rms(t_ref, y_ref, t, y) -> float:
    """RMS of y (interpolated onto t_ref) - y_ref on the times of t_ref inside both spans [m]."""
    inside = (t_ref >= max(t_ref[0], t[0])) & (t_ref <= min(t_ref[-1], t[-1]))
    diff = np.interp(t_ref[inside], t, y) - y_ref[inside]
    return float(np.sqrt(np.mean(diff ** 2))) if diff.size else math.nan


# -- the study ---------------------------------------------------------------------------------
def run_levels(levels, case, executor: Executor | None = None, workers: int | None = None,
               progress=print_progress, solvers: dict | None = None,
               known: dict | None = None) -> dict:
    """Solve every level through ``executor`` (:func:`comparisons.studies.runner.run_tasks`, longest
    first); returns {Level: record}, failures included. A level whose solve raises
    :class:`SolverError` or :class:`CaseError` (a case the model cannot represent) is a failed
    record; ``solvers`` {model: callable} replaces a model's solve function; ``known``
    {model: Result of ``case`` at the model's default options} gives the record of the level
    with those options (not solved again)."""
    solvers = solvers or {}
    own = executor is None
    if own or isinstance(executor, ProcessPoolExecutor):
        check_picklable(solvers)
    values, provenance = dict(case.values), dict(case.provenance)
    tasks = {lv.label(): lv for lv in levels}
    done = {lv.label(): known_record(lv, known[lv.model]) for lv in levels
            if lv.model in (known or {}) and lv.options() == default_options(lv.model)}
    records = run_tasks(
        [Task(label, solvers.get(lv.model, models.get(lv.model).solver), values, provenance,
              lv.options(), lv.space / lv.step) for label, lv in tasks.items()
         if label not in done],
        level_record, executor, check_workers(workers) if own else None, progress,
        failures=(SolverError, CaseError))
    records |= done
    return {tasks[label]: {**records[label], "level": tasks[label]} for label in tasks}


def default_options(model: str) -> dict:
    """The space and time options a model solves with when given none (its registry
    defaults), as a :class:`Level` gives them."""
    spec = models.get(model)
    return {name: spec.options[name].default for name in (spec.space, spec.time)}


def known_record(level: Level, result) -> dict:
    """The record of ``level`` (:func:`level_record`, as a solved task's) from its Result."""
    return {"label": level.label(), "status": "ok", "error": "", "message": result.message,
            "wall_time": result.wall_time, **level_record(result)}


def formal_order(method: dict, sequence: str, default: float = 2.0) -> float:
    """Formal order of a sequence from a Result's method dict (non-numeric -> ``default``)."""
    def number(key):
        value = method.get(key)
        return float(value) if isinstance(value, (int, float)) and not isinstance(value, bool) else None

    space, step = number("order_space"), number("order_time")
    if sequence == "grid":
        return space or default
    if sequence == "step":
        return step or default
    known = [v for v in (space, step) if v]
    return min(known) if known else default


def analyse_sequence(sequence: str, members, records, window=DEFAULT_WINDOW) -> dict:
    """GCI of each quantity for one sequence ([(h, Level)] coarse to fine) from the records."""
    done = [(h, records[lv]) for h, lv in members if records[lv]["status"] == "ok"]
    failed = [lv for _, lv in members if records[lv]["status"] != "ok"]
    out = {"levels": [{"h": h, "level": lv, "status": records[lv]["status"]} for h, lv in members],
           "failed": failed, "values": {}, "gci": {}, "lsq": {}, "slopes": {}, "notes": {}}
    if not done:
        first = records[failed[0]]["message"] if failed else "no levels"
        note = (f"all {len(failed)} levels of the sequence failed, nothing to estimate "
                f"(finest: {records[failed[-1]]['message']}; coarsest: {first})"
                if failed else "the sequence has no levels")
        out["all_failed"] = note
        out["notes"] = {name: note for name in QUANTITIES}
        out["gci"] = {name: None for name in QUANTITIES}
        out["lsq"] = {name: None for name in QUANTITIES}
        return out
    finest = min(done, key=lambda d: d[0])[1]
    out["formal_order"] = formal_order(finest["method"], sequence)
    for h, rec in done:
        rec.setdefault("rms", {})[sequence] = path_rms(finest["t"], finest["y_nock"], rec["t"],
                                                       rec["y_nock"])
    for name in QUANTITIES:
        values = [(h, rec["rms"][sequence] if name == PATH_QUANTITY else rec["quantities"][name])
                  for h, rec in done]
        out["values"][name] = values
        usable = sorted((h, v) for h, v in values if math.isfinite(v))
        note = f"{len(failed)} level(s) failed, triplet from the finest successful ones" if failed else ""
        out["lsq"][name] = least_squares(usable, out["formal_order"])
        if len(usable) < 2:
            out["gci"][name] = None
            out["notes"][name] = "fewer than two levels with a value"
            continue
        res = gci([h for h, _ in usable], [v for _, v in usable], out["formal_order"], window)
        out["gci"][name] = res
        out["notes"][name] = "; ".join(x for x in (note, res.note) if x)
        out["slopes"][name] = fitted_slope(usable, res)
    return out


def least_squares(usable, formal_order: float):
    """Eça & Hoekstra's least-squares estimate (:func:`comparisons.studies.uncertainty.lsq_uncertainty`)
    over every usable level [(h, value)], or None with fewer than its minimum of levels."""
    if len(usable) < MIN_LEVELS:
        return None
    return lsq_uncertainty([h for h, _ in usable], [v for _, v in usable], formal_order)


def fitted_slope(usable, res: GCIResult) -> float:
    """Least-squares slope of log|phi_k - phi_ext| against log h over all levels (NaN if < 2)."""
    pts = [(math.log(h), math.log(abs(v - res.phi_ext))) for h, v in usable if v != res.phi_ext]
    if len(pts) < 2:
        return math.nan
    x, y = np.array(pts).T
    return float(np.polyfit(x, y, 1)[0])


#: How the verdict's uncertainty of a sequence is estimated.
LEAST_SQUARES = "least squares (Eca & Hoekstra 2014)"
THREE_LEVEL = "GCI (Celik et al. 2008)"


def sequence_uncertainty(analysis: dict, seq: str, name: str) -> tuple[float, str]:
    """(U, estimator) of one sequence's finest solution: Eça & Hoekstra's least-squares U where the
    sequence has at least their minimum of levels (the fits use every level, and their data-range
    criterion and safety factor see the scatter of a sequence that is not monotone, which the
    three finest levels of the GCI cannot), else Celik's GCI; NaN if neither exists."""
    lsq = analysis[seq].get("lsq", {}).get(name)
    if lsq is not None:
        return lsq.uncertainty, LEAST_SQUARES
    res = analysis[seq]["gci"].get(name)
    return (res.uncertainty, THREE_LEVEL) if res is not None else (math.nan, "")


def uncertainty(analysis: dict, name: str) -> tuple[float, float, str]:
    """(S, U, estimators) of a model's finest solution: U = max(U_both, sqrt(U_grid^2 + U_step^2))
    with each sequence's U from :func:`sequence_uncertainty`."""
    per_seq = {seq: sequence_uncertainty(analysis, seq, name) for seq in ("both", "grid", "step")}
    res = analysis["both"]["gci"].get(name)
    value = res.phi[0] if res is not None else math.nan
    u = {seq: v[0] for seq, v in per_seq.items()}
    combined = [x for x in (u["both"], math.hypot(u["grid"], u["step"])) if math.isfinite(x)]
    used = sorted({v[1] for v in per_seq.values() if v[1]})
    return value, (max(combined) if combined else math.nan), " and ".join(used)


def cross_code(analyses: dict, records: dict, pair: tuple = ("fd", "exudyn")) -> dict:
    """Per quantity, for the two models ``pair`` = (a, b): S and U of each (keys ``S_a``,
    ``U_a``, ``estimator_a``, the same for b), |S_a - S_b|, sqrt(U_a^2 + U_b^2), their ratio and
    the verdict (agree, disagree, undetermined)."""
    verdicts = {}
    a, b = pair
    for name in QUANTITIES:
        (s_a, u_a, est_a), (s_b, u_b, est_b) = (uncertainty(analyses[a], name),
                                                uncertainty(analyses[b], name))
        if name == PATH_QUANTITY:
            finest = [finest_record(analyses[m]["both"], records) for m in pair]
            diff = (path_rms(finest[0]["t"], finest[0]["y_nock"], finest[1]["t"], finest[1]["y_nock"])
                    if all(finest) else math.nan)
            s_a = s_b = math.nan                         # no value of its own: 0 by construction
        else:
            diff = abs(s_a - s_b)
        combined = math.hypot(u_a, u_b)
        if not (math.isfinite(diff) and math.isfinite(combined)):
            verdict = "undetermined"
        else:
            verdict = "agree" if diff <= combined else "disagree"
        verdicts[name] = {f"S_{a}": s_a, f"U_{a}": u_a, f"S_{b}": s_b, f"U_{b}": u_b,
                          "difference": diff, "combined_U": combined,
                          "ratio": diff / combined if combined > 0 else math.inf,
                          "verdict": verdict, f"estimator_{a}": est_a, f"estimator_{b}": est_b}
    return verdicts


def pair_name(pair: tuple) -> str:
    """'fd-exudyn' for ('fd', 'exudyn'): the key of a pair in ``cross_codes``."""
    return "-".join(pair)


def cross_codes(analyses: dict, records: dict) -> dict:
    """{pair name: :func:`cross_code` of the pair} for every pair of the studied models, in
    their order (FD-Exudyn, FD-MuJoCo, Exudyn-MuJoCo)."""
    names = list(analyses)
    return {pair_name((a, b)): cross_code(analyses, records, (a, b))
            for i, a in enumerate(names) for b in names[i + 1:]}


def finest_record(analysis: dict, records: dict):
    """The record of a sequence's finest successful level (None if none succeeded)."""
    ok = [(m["h"], m["level"]) for m in analysis["levels"] if m["status"] == "ok"]
    return records[min(ok, key=lambda x: x[0])[1]] if ok else None


GCI_FIELDS = ("classification", "R", "p_observed", "p", "formal_order", "fallback",
              "safety_factor", "phi_ext", "e_a21", "e_ext21", "gci21", "gci32", "uncertainty",
              "asymptotic_ratio", "r21", "r32")


@dataclass
class ConvergenceStudy:
    """A convergence study's result.

    Attributes
    ----------
    case : str
        The case's name; ``case_values`` its resolved values.
    models : list of str
    ratio : float
        The refinement ratio; ``quick`` whether the quick levels ran.
    plans : dict
        {model: {sequence: [(h, Level), ...]}} coarse to fine (:func:`plan`).
    records : dict
        {Level: record} of every level, failures included (:func:`run_levels`).
    analyses : dict
        {model: {sequence: analysis}} (:func:`analyse_sequence`).
    cross_code : dict or None
        {quantity: verdict} (:func:`cross_code`) of FD and Exudyn, where both were studied.
    cross_codes : dict
        {pair name: {quantity: verdict}} of every pair of the models (:func:`cross_codes`;
        empty with one model).
    wall_time : float
        [s] of the levels and their analysis.
    """

    case: str
    case_values: dict
    models: list
    ratio: float
    quick: bool
    plans: dict
    records: dict
    analyses: dict
    cross_code: dict | None
    wall_time: float
    cross_codes: dict = field(default_factory=dict)

    def convergence_rows(self) -> list[dict]:
        """One row per model, sequence and quantity: the triplet and every GCI field."""
        rows = []
        for model, per_seq in self.analyses.items():
            for seq, an in per_seq.items():
                rows += [_convergence_row(model, seq, name, an) for name in QUANTITIES]
        return rows

    def level_rows(self) -> list[dict]:
        """One row per solved level: its options, sequences, status, wall time, quantities."""
        membership = {}
        for p in self.plans.values():
            for seq, members in p.items():
                for _, lv in members:
                    membership.setdefault(lv, []).append(seq)
        rows = [_level_row(lv, rec, membership[lv]) for lv, rec in self.records.items()]
        return sorted(rows, key=lambda r: (r["model"], r["space"], -r["step"]))

    def to_dict(self) -> dict:
        """The study as plain data (``convergence.json``): the case, settings, verdict and the
        rows of :meth:`level_rows` and :meth:`convergence_rows`."""
        out = {k: getattr(self, k) for k in ("case", "case_values", "models", "ratio", "quick",
                                             "wall_time", "cross_code", "cross_codes")}
        out["levels"] = self.level_rows()
        out["convergence"] = self.convergence_rows()
        return out


#: The least-squares fields of a convergence row (prefixed ``lsq_``).
LSQ_FIELDS = ("classification", "fit", "p", "phi0", "sigma", "delta_phi", "error", "scatter",
              "safety_factor", "uncertainty", "relative_uncertainty")


def _convergence_row(model: str, seq: str, name: str, an: dict) -> dict:
    res = an["gci"].get(name)
    row = {"model": model, "sequence": seq, "quantity": name, "unit": QUANTITIES[name][0]}
    if res is None:
        row |= {f: "" for f in ("h1", "h2", "h3", "phi1", "phi2", "phi3") + GCI_FIELDS}
        row["fitted_slope"] = ""
    else:
        hs, ph = list(res.h) + [math.nan] * 3, list(res.phi) + [math.nan] * 3
        row |= {"h1": hs[0], "h2": hs[1], "h3": hs[2], "phi1": ph[0], "phi2": ph[1],
                "phi3": ph[2]}
        row |= {f: getattr(res, f) for f in GCI_FIELDS}
        row["fitted_slope"] = an["slopes"].get(name, math.nan)
    lsq = an.get("lsq", {}).get(name)
    row |= {f"lsq_{f}": "" if lsq is None else getattr(lsq, f) for f in LSQ_FIELDS}
    row["note"] = an["notes"].get(name, "")
    return row


def _level_row(lv: Level, rec: dict, sequences) -> dict:
    spec = models.get(lv.model)
    row = {"model": lv.model, "space_option": spec.space, "space": lv.space,
           "time_option": spec.time, "step": lv.step, "sequences": " ".join(sequences),
           "status": rec["status"], "wall_time_s": rec["wall_time"]}
    q = rec.get("quantities", {})
    for name in QUANTITIES:
        if name == PATH_QUANTITY:
            row |= {f"{PATH_QUANTITY}_{seq}": rec.get("rms", {}).get(seq, "") for seq in SEQUENCES}
        else:
            row[name] = q.get(name, "")
    row["message"] = rec["message"]
    return row


def run_study(case, model: str, *, quick: bool = True, executor: Executor | None = None,
              progress=print_progress, workers: int | None = None, ratio: float = 2.0,
              levels: int | None = None, window=DEFAULT_WINDOW, solvers: dict | None = None,
              coarse: dict | None = None, known: dict | None = None) -> ConvergenceStudy:
    """Run a convergence study (:mod:`comparisons.report.convergence` writes it).

    Parameters
    ----------
    case : Case
    model : {'fd', 'exudyn', 'mujoco', 'both', 'all'}
        One model, FD and Exudyn ('both') or the three ('all', :data:`SELECTIONS`).
    quick : bool
        The quick levels (4 per sequence) or the full ones (FD and Exudyn 6, MuJoCo 5), see
        :data:`PLANS`.
    executor : concurrent.futures.Executor, optional
        Runs the levels; default a ProcessPoolExecutor with ``workers`` (os.cpu_count()) workers.
    progress : callable
        ``progress(text)`` for each finished level and the estimate (default: stderr).
    ratio, levels, coarse
        Refinement ratio (>= 1.3), levels per sequence, and {model: (space, step, levels)}
        replacing the coarsest level.
    window : (float, float)
        Reasonable observed orders as multiples of the formal one (see :func:`gci`).
    solvers : dict, optional
        {model: solve callable} replacing the models' solve functions (tests, other codes); with
        a process pool (the default) they must survive pickling (module-level functions).
    known : dict, optional
        {model: Result of ``case`` solved at the model's default options}: the level with those
        options is taken from it (:func:`run_levels`), not solved again.

    Returns
    -------
    ConvergenceStudy

    Raises
    ------
    OptionError
        An unknown model, a ratio below 1.3, ``levels`` not an integer >= 3, ``workers`` not an
        integer >= 1, or a solver that cannot be pickled for a process pool; before any level runs.
    """
    names = list(SELECTIONS.get(model, [model]))
    unknown = [m for m in names if m not in PLANS]
    if unknown:
        raise OptionError(f"model {unknown[0]!r}: use {', '.join(PLANS)}, both (fd and exudyn) "
                          "or all")
    coarse = coarse or {}
    plans = {m: plan(m, quick, ratio, levels, coarse.get(m)) for m in names}
    unique = list(dict.fromkeys(lv for p in plans.values() for seq in p.values() for _, lv in seq))
    n_workers = check_workers(workers)
    if executor is None:
        try:
            progress(f"{len(unique)} levels; estimated {estimate_seconds(unique, case, n_workers):.1f} s "
                     f"on {n_workers} workers")
        except Exception:                                      # noqa: BLE001 - estimate only
            pass
    start = time.perf_counter()
    records = run_levels(unique, case, executor, n_workers, progress, solvers, known)
    analyses = {m: {seq: analyse_sequence(seq, members, records, window)
                    for seq, members in plans[m].items()} for m in names}
    for m, per_seq in analyses.items():
        for seq, an in per_seq.items():
            if an.get("all_failed"):
                progress(f"{m}, sequence {seq}: {an['all_failed']}")
    pairs = cross_codes(analyses, records)
    return ConvergenceStudy(case.name, dict(case.values), names, ratio, quick, plans, records,
                            analyses, pairs.get(pair_name(("fd", "exudyn"))),
                            time.perf_counter() - start, pairs)
