r"""Why the FD reference and the Exudyn model differ on a case: one cause at a time, measured.

``paradox difference [CASE] --out DIR`` (default ``kooi1998-linear``) runs
both codes at their default resolutions (FD ``n_intervals`` 128, ``dt`` 1e-5 s; Exudyn 16
elements, step 1e-5 s) on variants of the case that switch one difference between the models off,
prints a table, and writes ``model_difference.csv`` (the decomposition), ``runs.csv`` (every
run's quantities), ``model_difference.md`` (the table) and ``model_difference.png`` into DIR
(atomically; an existing DIR is replaced only if it is an earlier output of this study;
:mod:`comparisons.report.difference` writes them).

For each quantity Q of :data:`comparisons.studies.convergence.QUANTITIES` but the convergence RMS (t_f,
t_l, t_g, the exit speed v(t_l), peak |R|, y_nock at t_l and t_g) and for the nock and head paths
y(0, t), y(l, t) on the FD output times, the difference d = Q_Exudyn - Q_FD (paths: a series,
given as its RMS and largest magnitude over the FD path's peak |y|) is split as

.. math::  d = d_{nl} + d_{ax} + d_{h} + d_{rest}.

**Geometric nonlinearity** d_nl. The FD problem is linear in the unknown and its excitation is
the finger offset y_r (the prescribed nock path is y_r times a fixed shape), with the unilateral
button's switches at depressions proportional to its preload and protrusion, which the study
scales with y_r: it is positively homogeneous of degree one, so every lateral result scales with
y_r exactly and every time with 1 (:func:`fd_linearity` measures it; above
:data:`FD_LINEARITY_BOUND` the study stops before the Exudyn runs). Exudyn's ANCF cable is
geometrically exact (large rotation, bending shortening). Its equations are invariant under the
reflection y -> -y, so its lateral forces are odd in the lateral motion and its axial ones even:
the bending shortening moves the nock and the contact point by O(y_r^2), which acts back on the
lateral motion at O(y_r^3). With the switches of the unilateral button unchanged by a positive
scale, the lateral results divided by y_r carry no
term linear in y_r, and at small y_r

.. math::  d(s) = L + N s^2 + O(s^4), \qquad s = y_r / y_{r,case},

with lateral quantities divided by s. From runs at scales 1 > s_mid > s_min (default 1, 0.1,
0.01): N = (d(1) - d(s_min)) / (1 - s_min^2) is d_nl at the case's y_r, and the measured
d(s_mid) - d(s_min) over N (s_mid^2 - s_min^2) ("quadratic check", 1 if the law holds) tests the
law. Times and the exit speed are not divided by s.

**Axial elasticity** d_ax. FD's t_l, t_g, exit speed and contact point l_n - s(t) come from the
rigid forward motion s(t); Exudyn's from its elastic nock and material point (axial compression
of order E/EA). At s_mid, Exudyn runs with EA multiplied by k_1 < k_2 < k_3 in a constant ratio
r (default 4, 16, 64; EI kept: the case's ``arrow.bending_stiffness`` is set to its value). The
rigid-axial limit X_inf is the Richardson extrapolation in 1/EA from the three,

.. math::  X_\infty = X_{k_3} - (X_{k_2} - X_{k_3}) / (r^q - 1), \qquad
           q = \ln\frac{X_{k_1} - X_{k_2}}{X_{k_2} - X_{k_3}} / \ln r,

with the observed order q ("1/EA order", 1 where the effect is linear in 1/EA: a quasi-static
compression) for a scalar whose three differences are monotone with q in [0.5, 2], and q = 1
otherwise and for the paths (pointwise orders are ill-conditioned); d_ax = X_1 - X_inf. An
order below 1 is the axial waves' share: a bow force whose spectrum reaches the arrow's axial
frequencies (a recurve's E(D) carries the string's waves) makes the nock's lag fall slower than
1/EA until EA lifts those frequencies above the force's.
These runs, the damping and the fine ones are made at s_mid, not s_min: there the nonlinear part
is s_mid^2 (1 %) of d_nl and common to the runs subtracted, and Exudyn's Newton fails at
s = 0.01 with EA x 16 (it stalls near t_l).
The FD solver does not use EA: the study checks that its result with the stiffened case is
bitwise the same.

**Discretisation** d_h = (Q_Ex - Q_Ex,fine) - (Q_FD - Q_FD,fine): the part of the difference at
the default resolutions that the finer levels (FD 512 intervals and 2.5e-6 s; Exudyn 32 elements
and 5e-6 s; ``--no-fine`` skips them) remove (Exudyn at s_mid: its error is a property of the
linear part; FD's is scale-free). What the fine levels still carry is in the remainder.

**Axial damping** (Exudyn's ``axial_damping``, 20 N s by default: the FD model has quasi-static
axial force, i.e. no axial waves): the change of d when the damping is 10 or 40 N s instead, at
s_mid ("damping 10/40", labelled with the values given). It is reported, not subtracted: it
bounds what that setting contributes.

d_rest = d - d_nl - d_ax - d_h is what these causes leave unexplained. At the fine levels the
same question is asked without d_h: "fine-nl-ax" = d_fine - d_nl - d_ax; with ``--convergence
DIR`` (a ``paradox converge CASE --model both`` directory, whose quick finest levels are these
fine ones: checked before the runs, and its finest levels' quantities against the fine runs',
which catches other ``--set`` values) the table divides its magnitude (paths: the RMS) by that
study's combined numerical uncertainty sqrt(U_FD^2 + U_Exudyn^2) ("/U"): at most about 1 means
the model differences named here account for the whole disagreement of the cross-code verdict.

Both models run at their default options but the resolution (Exudyn's Newton ends a step at its
residual's rounding bound, so the small scales and the stiffened EA run at its defaults). Units
SI; differences are Exudyn minus FD, lateral ones at the case's y_r.
"""

from __future__ import annotations

import functools
import json
import math
import time
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from bowarrow import models
from bowarrow.quantities import QUANTITIES as QUANTITIES_OF_INTEREST
from bowarrow.case_file import load_case, split_override
from bowarrow.errors import CaseError, OptionError, SolverError
from bowarrow.result import jsonable

from comparisons.studies.convergence import QUANTITIES, plan, quantities
from comparisons.studies.runner import Task, print_progress, run_tasks

#: The scalar quantities: name -> True if lateral (scales with y_r).
SCALARS = {name: q.lateral for name, q in QUANTITIES_OF_INTEREST.items()}
#: Path columns compared as series.
PATHS = {"nock_path": "y_nock", "head_path": "y_head"}
#: Default experiment parameters.
SCALES = (1.0, 0.1, 0.01)
STIFFENING = (4.0, 16.0, 64.0)
#: Observed 1/EA orders taken as such (outside: the first-order law, q = 1).
EA_ORDERS = (0.5, 2.0)
DAMPING = (10.0, 40.0)
#: The models the study compares: the linear reference and the nonlinear model.
MODELS = ("fd", "exudyn")
#: The fine levels: the finest of the convergence study's quick ``both`` sequences (ratio 2).
FINE = {model: plan(model)["both"][-1][1].options() for model in MODELS}
#: The case keys, besides the excitation, that the lateral problem is affine in: scaled with it
#: so that the FD problem stays positively homogeneous (the button's preload and protrusion).
SCALED_WITH_EXCITATION = ("grip.button_preload", "grip.button_protrusion")
#: Largest FD linearity (see :func:`fd_linearity`) the study accepts: the FD problem is
#: homogeneous to rounding, but a grazing switch that one scale locates and another steps over
#: changes the steps there by the scheme's truncation error; a preload or protrusion left
#: unscaled breaks the homogeneity by orders of magnitude more than this bound.
FD_LINEARITY_BOUND = 1e-4
#: Relative agreement [1] of this study's fine runs with a --convergence study's finest levels:
#: both run the same levels with the same options (identical up to rounding).
CONVERGENCE_MATCH = {"fd": 1e-9, "exudyn": 1e-9}
PARTS = ("nonlinear", "axial", "discretisation", "remainder")


def excitation_key(case) -> tuple[str, float]:
    """The case key of the lateral excitation and its value: y_r or Pękalski's b.

    Raises
    ------
    OptionError
        A case without a lateral excitation (nothing to scale).
    """
    release = case.release
    if release.kind == "finger" and release.finger_offset:
        return "release.finger_offset", float(release.finger_offset)
    if release.kind == "offset" and release.offset:
        return "release.offset", float(release.offset)
    raise OptionError(f"case {case.name}: no lateral excitation (finger offset or release "
                      "offset) to scale; the study needs one")


def override_items(overrides) -> dict:
    """{key: value} of "KEY=VALUE" strings or of a mapping (the later of repeated keys wins)."""
    if isinstance(overrides, Mapping):
        return dict(overrides)
    if isinstance(overrides, str):
        raise OptionError(f"overrides {overrides!r}: give a list of KEY=VALUE strings or a mapping")
    return dict(map(split_override, overrides))


def variant(name, overrides, scale: float = 1.0, stiffening: float = 1.0):
    """The case with its excitation, button preload and protrusion times ``scale`` and EA times
    ``stiffening`` (EI kept); ``overrides`` as :func:`override_items` takes them."""
    changes = override_items(overrides)
    base = load_case(name, changes)
    key, value = excitation_key(base)
    changes[key] = value * scale
    grip = base.grip
    for key in SCALED_WITH_EXCITATION:
        value = getattr(grip, key.split(".")[1])
        if value:                      # nonzero only for a unilateral button, which has the keys
            changes[key] = value * scale
    if stiffening != 1.0:
        arrow = base.arrow
        changes["arrow.youngs_modulus"] = arrow.youngs_modulus * stiffening
        changes.pop("arrow.spine", None)           # EI kept as it is, however it was given
        changes["arrow.bending_stiffness"] = arrow.bending_stiffness
    return load_case(name, changes)


def run_record(model: str, case, scale: float, **options) -> dict:
    """Solve; keep the quantities (lateral ones divided by ``scale``) and the two paths."""
    return run_record_of(model, models.get(model).solve_function()(case, **options), scale,
                         **options)


def run_record_of(model: str, result, scale: float, **options) -> dict:
    """The record of :func:`run_record` from a solved ``result``."""
    values = quantities(result)
    values = {k: values[k] / scale if SCALARS[k] else values[k] for k in SCALARS}
    return {"model": model, "scale": scale, "options": options, "values": values,
            "t": np.array(result.t), "wall_time": result.wall_time,
            "paths": {p: np.array(result.series[c]) / scale for p, c in PATHS.items()}}


def level_run_record(model: str, level: dict, options: dict) -> dict:
    """The record of :func:`run_record` (scale 1) from a convergence study's record of the same
    run (:func:`comparisons.studies.convergence.level_record`: its quantities, times and paths)
    at the level ``options``."""
    return {"model": model, "scale": 1.0, "options": dict(options),
            "values": {k: level["quantities"][k] for k in SCALARS}, "t": level["t"],
            "wall_time": level["wall_time"],
            "paths": {p: level[c] for p, c in PATHS.items()}}


@dataclass(frozen=True)
class Solved:
    """A run's record as :func:`comparisons.studies.runner.run_task` takes a solve's return
    (the record and the result's message), made in the worker."""

    record: dict
    message: str


def solve_record(model: str, scale: float, case, **options) -> Solved:
    """:func:`run_record` of one variant (a task's solver: ``partial(solve_record, model,
    scale)``)."""
    result = models.get(model).solve_function()(case, **options)
    return Solved(run_record_of(model, result, scale, **options), result.message)


def record_of(solved: Solved) -> dict:
    """The record of a :class:`Solved` (the tasks' ``reduce``)."""
    return solved.record


#: A failed run's error class by name (a task's record names it).
ERRORS = {"SolverError": SolverError, "CaseError": CaseError, "OptionError": OptionError}


def _label(key) -> str:
    model, scale, stiffening, opts = key
    return f"{model} scale {scale:g} EA x {stiffening:g}" + (f" {dict(opts)}" if opts else "")


def fd_linearity(records) -> float:
    """Largest deviation of FD(s)/s from FD(1) over the FD runs at the scales (records[0] at 1).

    The paths are interpolated onto the first run's output times (a switch that one run locates
    and another steps over adds a time level) and, with y_nock at t_l and t_g, taken relative to
    its peak |y_nock|; peak |R|, the event times, the exit speed and the end time relative to
    their own magnitude. A value finite in one run and not in the other (or NaN anywhere in a
    path) counts as inf."""
    ref = records[0]
    peak = float(np.max(np.abs(ref["paths"]["nock_path"])))
    worst = 0.0
    for rec in records[1:]:
        devs = [_mismatch(rec["t"][-1], ref["t"][-1], abs(ref["t"][-1]))]
        for p in PATHS:
            moved = np.interp(ref["t"], rec["t"], rec["paths"][p]) - ref["paths"][p]
            devs.append(float(np.max(np.abs(moved))) / peak)
        for k in SCALARS:
            b = ref["values"][k]
            devs.append(_mismatch(rec["values"][k], b, peak if k.startswith("y_nock") else abs(b)))
        worst = max([worst] + [math.inf if math.isnan(x) else x for x in devs])
    return worst


def _mismatch(a, b, scale) -> float:
    """|a - b| / scale; 0 for two NaNs or the same infinity, inf if only one is finite."""
    if math.isnan(a) and math.isnan(b):
        return 0.0
    if not (math.isfinite(a) and math.isfinite(b)) or not scale > 0:
        return 0.0 if a == b else math.inf
    return abs(a - b) / scale


def check_arguments(scales, stiffening, damping, fine: bool, convergence) -> tuple:
    """(scales from the largest, damping values) of :class:`Study`'s arguments.

    Raises
    ------
    OptionError
        Not three scales 1 > s_mid > s_min > 0, not three factors 1 < k1 < k2 < k3 in a
        constant ratio, a damping value
        negative, not finite or Exudyn's default, or a convergence study without the fine runs.
    """
    scales = tuple(sorted(map(float, scales), reverse=True))
    if len(scales) != 3 or scales[0] != 1.0 or not 0 < scales[2] < scales[1] < 1:
        raise OptionError(f"scales {scales}: give three, 1 > s_mid > s_min > 0, with 1")
    if (len(stiffening) != 3 or not 1 < stiffening[0] < stiffening[1] < stiffening[2]
            or not math.isclose(stiffening[1] / stiffening[0], stiffening[2] / stiffening[1])):
        raise OptionError(f"stiffening {tuple(stiffening)}: give three factors 1 < k1 < k2 < k3 "
                          "in a constant ratio (k2/k1 = k3/k2)")
    default = models.EXUDYN.options["axial_damping"].default
    damping = tuple(map(float, damping))
    if not damping or not all(math.isfinite(c) and c >= 0 and c != default for c in damping):
        raise OptionError(f"damping {damping}: give one or more Exudyn axial damping values "
                          f">= 0 [N s] other than its default {default:g}")
    if convergence is not None and not fine:
        raise OptionError("--convergence compares the fine levels: drop --no-fine")
    return scales, damping


class Study:
    """The runs and the decomposition (see the module docstring).

    Parameters
    ----------
    executor : concurrent.futures.Executor, optional
        Runs the solves (:func:`comparisons.studies.runner.run_tasks`; default a process pool
        with a worker per core), in three rounds: the FD scales (then the linearity check), the
        fine runs (then the ``convergence`` check), the rest.
    reuse : dict, optional
        {(model, scale, stiffening, sorted options): record} of variants already solved
        (:func:`run_record_of` of the report's runs of the case at scale 1 and default
        resolution, :func:`level_run_record` of its convergence study's fine levels), taken
        instead of solving them again.
    """

    def __init__(self, case_name="kooi1998-linear", overrides=(), scales=SCALES,
                 stiffening=STIFFENING, damping=DAMPING, fine=True, progress=None,
                 convergence=None, executor=None, reuse=None):
        scales, damping = check_arguments(scales, stiffening, damping, fine, convergence)
        self.name, self.overrides = case_name, override_items(overrides)
        self.scales, self.stiffening, self.damping = scales, tuple(stiffening), damping
        self.progress = progress or print_progress
        self.fine = fine
        self.case = load_case(case_name, self.overrides)
        self.key, self.excitation = excitation_key(self.case)
        reference = convergence_reference(convergence, self.case) if convergence else None
        self.combined_u = reference["combined_u"] if reference else {}
        small = self.linear_scale = scales[1]
        self.runs = {}
        self.executor, self.reuse = executor, dict(reuse or {})
        start = time.perf_counter()
        self._run_all([("fd", scale, 1.0, {}) for scale in scales])
        self.fd_linearity = fd_linearity([self.run("fd", scale) for scale in scales])
        if not self.fd_linearity <= FD_LINEARITY_BOUND:
            raise OptionError(
                f"case {self.case.name}: FD(s)/s differs from FD(1) by {self.fd_linearity:.2g} "
                f"(FD linearity; bound {FD_LINEARITY_BOUND:g}) at s = {scales[1]:g}, "
                f"{scales[2]:g}: the case has a lateral value that does not scale with "
                f"{self.key} (the study scales it and {', '.join(SCALED_WITH_EXCITATION)}), so "
                "the nonlinear part cannot be measured by scaling")
        if fine:
            self._run_all([(m, 1.0, 1.0, FINE[m]) for m in FINE]
                          + [("exudyn", small, 1.0, FINE["exudyn"])])
            if reference:
                check_convergence_levels(reference, {m: self.run(m, 1.0, **FINE[m])
                                                     for m in FINE}, convergence)
        self._run_all([("exudyn", scale, 1.0, {}) for scale in scales]
                      + [("exudyn", small, k, {}) for k in self.stiffening]
                      + [("fd", small, self.stiffening[-1], {})]
                      + [("exudyn", small, 1.0, {"axial_damping": c}) for c in self.damping])
        self.wall_time = time.perf_counter() - start
        stiff_fd = self.run("fd", small, self.stiffening[-1])
        base_fd = self.run("fd", small)
        self.fd_ignores_ea = (np.array_equal(stiff_fd["t"], base_fd["t"]) and all(
            np.array_equal(stiff_fd["paths"][p], base_fd["paths"][p]) for p in PATHS))
        self.rows = [self.decompose(name) for name in list(SCALARS) + list(PATHS)]

    def _run_all(self, runs) -> None:
        """Solve the variants ``runs`` [(model, scale, stiffening, options)] through the
        executor (:func:`comparisons.studies.runner.run_tasks`; a run in ``reuse``, {the key of
        :meth:`run`: record}, is taken from there) and keep each record under its key, in the
        order given.

        Raises
        ------
        SolverError, CaseError, OptionError
            The first run's, in that order, that failed with one."""
        keys = [(model, scale, k, tuple(sorted(opts.items()))) for model, scale, k, opts in runs]
        tasks = [Task(_label(key), functools.partial(solve_record, key[0], key[1]),
                      dict(case.values), dict(case.provenance), dict(key[3]),
                      models.get(key[0]).relative_cost)
                 for key in keys if key not in self.reuse
                 for case in (variant(self.name, self.overrides, key[1], key[2]),)]
        done = run_tasks(tasks, record_of, self.executor, progress=self.progress) if tasks else {}
        for key in keys:
            if key in self.reuse:
                rec = dict(self.reuse[key])
                self.progress(f"{_label(key)}: solved already ({rec['wall_time']:.2f} s)")
            else:
                rec = done[_label(key)]
                if rec["status"] != "ok":
                    raise ERRORS.get(rec["error"], SolverError)(rec["message"])
                rec = {k: rec[k] for k in ("model", "scale", "options", "values", "t",
                                           "wall_time", "paths")}
            rec["stiffening"] = key[2]
            self.runs[key] = rec

    def run(self, model, scale, stiffening=1.0, **opts):
        """The record of one run."""
        return self.runs[(model, scale, stiffening, tuple(sorted(opts.items())))]

    # -- differences -----------------------------------------------------------------------
    def grid(self):
        """The FD default output times inside every run's span (paths are compared there)."""
        t = self.run("fd", 1.0)["t"]
        end = min(rec["t"][-1] for rec in self.runs.values())
        return t[t <= end]

    def value(self, rec, name):
        """A scalar quantity, or a path interpolated on the common grid."""
        if name in SCALARS:
            return rec["values"][name]
        return np.interp(self.grid(), rec["t"], rec["paths"][name])

    def diff(self, name, exudyn, fd=None):
        """Exudyn record minus FD record (default: FD at scale 1, default resolution)."""
        return self.value(exudyn, name) - self.value(fd or self.run("fd", 1.0), name)

    def decompose(self, name) -> dict:
        """The row of one quantity: total difference, the parts, checks, remainder."""
        s_mid, s_min, lin = self.scales[1], self.scales[2], self.linear_scale
        d = {s: self.diff(name, self.run("exudyn", s)) for s in self.scales}
        # lateral values are already divided by s; times and speed obey the same even law
        nonlinear = (d[1.0] - d[s_min]) / (1.0 - s_min ** 2)
        quad_check = _ratio(d[s_mid] - d[s_min], nonlinear * (s_mid ** 2 - s_min ** 2))
        x1 = self.value(self.run("exudyn", lin), name)
        x_inf, ea_order = self.rigid_axial_limit(name)
        axial = x1 - x_inf
        damp = [self.value(self.run("exudyn", lin, axial_damping=c), name) - x1
                for c in self.damping]
        damping = norm_max(damp)
        if self.fine:
            ex_h = x1 - self.value(self.run("exudyn", lin, **FINE["exudyn"]), name)
            fd_h = (self.value(self.run("fd", 1.0), name)
                    - self.value(self.run("fd", 1.0, **FINE["fd"]), name))
            discretisation = ex_h - fd_h
            fine_total = self.diff(name, self.run("exudyn", 1.0, **FINE["exudyn"]),
                                   self.run("fd", 1.0, **FINE["fd"]))
        else:
            # --no-fine: not measured
            discretisation = fine_total = (np.full_like(d[1.0], math.nan) if name in PATHS
                                           else math.nan)
        remainder = d[1.0] - nonlinear - axial - (discretisation if self.fine else 0.0)
        fd_value = self.value(self.run("fd", 1.0), name)
        scale = (float(np.max(np.abs(fd_value))) if name in PATHS else abs(fd_value))
        row = {"quantity": name, "unit": _unit(name), "fd": _summary(fd_value),
               "exudyn": _summary(self.value(self.run("exudyn", 1.0), name)),
               "scale": scale, "total": d[1.0], "nonlinear": nonlinear, "axial": axial,
               "discretisation": discretisation, "remainder": remainder,
               "damping": damping, "total_fine": fine_total,
               "fine_rest": fine_total - nonlinear - axial,
               "linear_part": d[s_min], "quadratic_check": quad_check, "ea_order": ea_order}
        return row

    def rigid_axial_limit(self, name):
        """(X_inf, q) of :func:`rigid_axial_limit` from the stiffened runs at s_mid."""
        k1, k2, k3 = self.stiffening
        x = [self.value(self.run("exudyn", self.linear_scale, k), name) for k in (k1, k2, k3)]
        return rigid_axial_limit(x, k2 / k1, observe=name not in PATHS)

    def table_rows(self) -> list[dict]:
        """Flat rows: every part as a number (paths: RMS and max |.| over the FD peak)."""
        out = []
        for row in self.rows:
            path = row["quantity"] in PATHS
            flat = {"quantity": row["quantity"], "unit": row["unit"], "fd": row["fd"],
                    "exudyn": row["exudyn"], "reference_magnitude": row["scale"]}
            for key in ("total", "nonlinear", "axial", "discretisation", "remainder",
                        "damping", "total_fine", "fine_rest", "linear_part"):
                value = row[key]
                if path:
                    flat[f"{key}_rms_rel"] = rms(value) / row["scale"]
                    flat[f"{key}_max_rel"] = norm_max([value]) / row["scale"]
                else:
                    flat[key] = value
                    flat[f"{key}_rel"] = value / row["scale"] if row["scale"] else math.nan
            flat["quadratic_check"] = row["quadratic_check"]
            flat["ea_order"] = row["ea_order"]
            flat["combined_U"], flat["fine_rest_over_U"] = self.against_uncertainty(row)
            out.append(flat)
        fields = list(dict.fromkeys(k for flat in out for k in flat))
        return [{k: flat.get(k, "") for k in fields} for flat in out]

    def against_uncertainty(self, row) -> tuple[float, float]:
        """(combined U of the convergence study, |fine_rest| / U); NaN without a study."""
        name = "nock_path_rms" if row["quantity"] == "nock_path" else row["quantity"]
        u = self.combined_u.get(name, math.nan)
        rest = rms(row["fine_rest"]) if self.fine else math.nan
        return u, (rest / u if u > 0 else math.nan)


def rigid_axial_limit(x, ratio: float, observe: bool = True):
    """(X_inf, q): three values at EA x k, k r, k r^2 extrapolated to EA -> infinity by
    Richardson in 1/EA (module docstring), with the observed order q where ``observe`` and the
    differences are monotone with q in :data:`EA_ORDERS`, else q = 1."""
    order = 1.0
    if observe:
        d1, d2 = x[0] - x[1], x[1] - x[2]
        observed = math.log(d1 / d2) / math.log(ratio) if d1 * d2 > 0 else math.nan
        if EA_ORDERS[0] <= observed <= EA_ORDERS[1]:
            order = observed
    return x[2] - (x[1] - x[2]) / (ratio ** order - 1.0), order


def convergence_reference(directory, case) -> dict:
    """What this study needs of a ``paradox converge CASE --model both`` directory: the
    cross-code verdict's ``combined_u`` {quantity: U} and each model's finest level's
    quantities (``levels`` {model: row of levels.csv}).

    Raises
    ------
    OptionError
        No convergence.json or no cross-code verdict there, or a study of another case name,
        other case values (``case_values``, recorded by studies since it was added; for an older
        study :func:`check_convergence_levels` compares results instead), not the quick levels
        at ratio 2, or with finest levels other than :data:`FINE`.
    """
    path = Path(directory) / "convergence.json"
    if not path.is_file():
        raise OptionError(f"--convergence {directory}: no convergence.json there (write one with "
                          "paradox converge CASE --model both --out DIR)")
    study = json.loads(path.read_text())
    cross = study.get("cross_code") or {}
    if not cross:
        raise OptionError(f"--convergence {directory}: the study has no cross-code verdict "
                          "(run it with --model both)")
    problems = []
    if study.get("case") != case.name:
        problems.append(f"case {study.get('case')!r}, not {case.name!r}")
    recorded, ours = study.get("case_values"), jsonable(dict(case.values))
    if recorded is not None and recorded != ours:
        keys = sorted(k for k in set(recorded) | set(ours) if recorded.get(k) != ours.get(k))
        problems.append("other case values (" + ", ".join(
            f"{k}: {recorded.get(k)!r} there, {ours.get(k)!r} here" for k in keys[:4]) + ")")
    if study.get("quick") is not True or study.get("ratio") != 2.0:
        problems.append(f"{'quick' if study.get('quick') else 'full'} levels at ratio "
                        f"{study.get('ratio')!r}, not the quick ones at 2")
    levels = {}
    for model, options in FINE.items():
        spec = models.get(model)
        rows = [r for r in study.get("levels", []) if r.get("model") == model]
        finest = (max((r["space"] for r in rows), default=None),
                  min((r["step"] for r in rows), default=None))
        want = (options[spec.space], options[spec.time])
        match = [r for r in rows if (r["space"], r["step"]) == want and r.get("status") == "ok"]
        if finest != want or not match:
            problems.append(f"{model}'s finest level {finest} (ok: {bool(match)}), not {want}")
        else:
            levels[model] = match[0]
    if problems:
        raise OptionError(f"--convergence {directory}: not the study this one compares with "
                          f"({'; '.join(problems)}); run paradox converge {case.name} --model "
                          "both (the quick levels) with the same --set values")
    return {"combined_u": {name: float(v["combined_U"]) for name, v in cross.items()
                           if isinstance(v.get("combined_U"), (int, float))},
            "levels": levels}


def check_convergence_levels(reference, fine_records, directory) -> None:
    """Refuse a convergence study whose finest levels give other quantities than this study's
    fine runs of the same levels at scale 1: another case (its --set values are not recorded).
    Agreement to :data:`CONVERGENCE_MATCH` relative is required (NaN only against NaN).

    Raises
    ------
    OptionError
        Naming the first quantity that differs.
    """
    for model, rec in fine_records.items():
        row = reference["levels"][model]
        for name, value in rec["values"].items():
            theirs = row.get(name)
            theirs = math.nan if theirs in (None, "") else float(theirs)
            if _mismatch(value, theirs, abs(theirs)) > CONVERGENCE_MATCH[model]:
                raise OptionError(
                    f"--convergence {directory}: its finest {model} level gives {name} = "
                    f"{theirs!r}, this case at that level {value!r} (more than "
                    f"{CONVERGENCE_MATCH[model]:g} apart): a study of another case; run "
                    "paradox converge with the same --set values")


def _ratio(a, b):
    """a / b for scalars; for series the least-squares ratio sum(a b) / sum(b b)."""
    if np.ndim(a):
        bb = float(np.dot(b, b))
        return float(np.dot(a, b)) / bb if bb > 0 else math.nan
    return a / b if b != 0 else math.nan


def rms(x) -> float:
    """The RMS of a series, |x| of a scalar."""
    return float(np.sqrt(np.mean(np.square(x)))) if np.ndim(x) else abs(x)


def norm_max(values) -> float:
    """The largest |value| over scalars and series."""
    return max(float(np.max(np.abs(v))) if np.ndim(v) else abs(v) for v in values)


def _summary(value):
    """A path's peak |y|, a scalar as is."""
    return float(np.max(np.abs(value))) if np.ndim(value) else value


def _unit(name) -> str:
    return "m" if name in PATHS else QUANTITIES[name][0]
