r"""Design-space sweeps: a spec of varied case keys, its points, their runs and the sensitivity.

A sweep spec is a TOML file::

    [sweep]
    case = "kooi1998-linear"        # preset or case file (relative to the spec)
    models = ["fd"]                 # registered models
    design = "grid"                 # grid | lhs | morris | sobol
    samples = 64                    # N of the sampling designs
    seed = 1                        # their random seed
    levels = 4                      # Morris's grid levels (default 4)
    [vary]
    "arrow.bending_stiffness" = [2.0, 2.6, 3.2]              # a list: grid values
    "grip.button_stiffness" = { min = 300, max = 1500 }       # a range: sampled
    "arrow.head_mass" = { min = "80 gr", max = "150 gr" }     # units as in a case file
    [set]                           # fixed overrides of every point (optional)
    "arrow.rear_mass" = "0.0011 kg"
    [options.fd]                    # a model's options for every point (optional)
    n_intervals = 64

``agreement = true`` in ``[sweep]`` (two models) runs each model once refined as well and
compares the codes point by point within their uncertainty (:mod:`comparisons.studies.agreement`).

The points: ``grid`` is the Cartesian product of the lists in the order of ``[vary]`` (the last
varies fastest; a range there needs ``n``, its ``n`` equally spaced values from ``min`` to
``max``); the sampling designs take ranges only, uniform on [min, max], through SALib: ``lhs``
Latin hypercube, N points; ``morris`` N trajectories of Morris's one-at-a-time design on
``levels`` levels, N (D + 1) points; ``sobol`` Saltelli's scheme on a scrambled Sobol' sequence
for first- and total-order indices, N (D + 2) points (N a power of 2). Their sensitivity
(:func:`sensitivity`): ``lhs`` RBD-FAST first-order indices S1; ``morris`` the elementary
effects' mean μ, mean of absolute values μ* and standard deviation σ (Campolongo et al. 2007);
``sobol`` S1 and the total order ST (Saltelli 2010, Jansen's estimator), each with its
bootstrap confidence interval at 95 %.

Every point is built as a case (:func:`bowarrow.case_file.case_loader`) and checked against each
model (:meth:`bowarrow.models.ModelSpec.check_case`) before anything runs. A run is identified by
the hash of its resolved case values, its model's solver and its options (:func:`run_key`); the
runs done are appended to :data:`CACHE` in the output directory as they finish, so a sweep that
is stopped continues where it stopped when it is run again.
"""

from __future__ import annotations

import contextlib
import hashlib
import itertools
import json
import math
import os
import re
import sys
import time
import tomllib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from bowarrow import models as registry
from bowarrow.case import PARAMETERS
from bowarrow.case_file import case_loader, resolve_case_path
from bowarrow.errors import CaseError, OptionError
from bowarrow.quantities import QUANTITIES
from bowarrow.quantities import values as quantity_values
from bowarrow.result import MANIFEST, SUITE, check_output_directory, jsonable
from comparisons.studies.agreement import SUFFIX, agreement, with_refined
from comparisons.studies.runner import Task, run_tasks

DESIGNS = ("grid", "lhs", "morris", "sobol")

#: The executors of :func:`executor`.
EXECUTORS = ("processes", "threads", "dask")

#: The file a sweep's output directory is known by, and the runs' cache in it (JSON lines).
MARKER = "sweep.csv"
CACHE = "runs.jsonl"

#: The harmonics of RBD-FAST's first-order indices (SALib's M) on a Latin hypercube.
RBD_HARMONICS = 10

_SWEEP_KEYS = {"case", "models", "design", "samples", "seed", "levels", "agreement"}


@dataclass(frozen=True)
class Axis:
    """One varied case key: its grid ``values`` (SI, or a choice) or its range ``bounds`` (SI)."""

    key: str
    unit: str
    values: tuple | None = None
    bounds: tuple[float, float] | None = None


@dataclass(frozen=True)
class Spec:
    """A sweep spec (module docstring); ``fixed`` the overrides of every point, ``options``
    each model's options."""

    case: str
    models: tuple[str, ...]
    design: str
    axes: tuple[Axis, ...]
    samples: int = 64
    seed: int = 1
    levels: int = 4
    fixed: Mapping[str, object] = field(default_factory=dict)
    options: Mapping[str, dict] = field(default_factory=dict)
    agreement: bool = False

    @property
    def problem(self) -> dict:
        """SALib's problem: the varied keys and their bounds."""
        return {"num_vars": len(self.axes), "names": [a.key for a in self.axes],
                "bounds": [list(a.bounds) for a in self.axes]}


@dataclass(frozen=True)
class Evaluation:
    """How a sweep evaluates one model: ``solver`` (``"module:function"`` or a picklable
    callable, called as ``solver(case, **options)``), ``reduce(result) -> {"quantities": {name:
    value}}`` (module level, picklable) and the quantities' ``units``."""

    solver: object
    options: dict
    reduce: Callable
    units: Mapping[str, str]


def quantity_record(result) -> dict:
    """Every quantity of :data:`bowarrow.quantities.QUANTITIES` of a result (the sweeps' reduce)."""
    return {"quantities": quantity_values(result)}


def model_evaluation(name: str, options: Mapping) -> Evaluation:
    """The :class:`Evaluation` of a registered model with ``options`` (checked, defaults merged).

    Raises
    ------
    OptionError
        An unknown model or option, or a value the option does not allow."""
    spec = registry.get(name)
    return Evaluation(spec.solver, spec.check_options(options), quantity_record,
                      {n: q.unit for n, q in QUANTITIES.items()})


# -- the spec ----------------------------------------------------------------------------------
def load_spec(path: str | Path) -> Spec:
    """Read and check a sweep spec (module docstring).

    Raises
    ------
    CaseError
        A spec error, naming the file, the line and the key; OptionError for a model or option.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
        document = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise CaseError(f"{path}: not valid TOML: {err}") from None
    except (OSError, UnicodeDecodeError) as err:
        raise CaseError(f"{path}: cannot be read as UTF-8 text: {err}") from None
    where = _Where(path, text)
    for name in document:
        if name not in ("sweep", "vary", "set", "options"):
            raise CaseError(f"{where(name)}: unknown table [{name}]; a spec has [sweep], [vary], "
                            "[set] and [options.MODEL]")
    head = _table(document, "sweep", where)
    for key in head:
        if key not in _SWEEP_KEYS:
            raise CaseError(f"{where(key)}: unknown key {key!r} in [sweep]; use "
                            f"{', '.join(sorted(_SWEEP_KEYS))}")
    spec = Spec(_case(head, path, where), _models(head, where), _design(head, where),
                tuple(_axis(key, value, where) for key, value in _table(document, "vary",
                                                                         where).items()),
                _integer(head, "samples", 64, 1, where), _integer(head, "seed", 1, 0, where),
                _integer(head, "levels", 4, 2, where), _fixed(document, where),
                _options(document, where), _flag(head, "agreement", where))
    _check_design(spec, where)
    return spec


class _Where:
    """'FILE line N' of a key in a spec's text (the first line that sets it)."""

    def __init__(self, path: Path, text: str):
        self.path, self.lines = path, text.splitlines()

    def __call__(self, key: str) -> str:
        pattern = re.compile(r'^\s*(\[\s*)?["\']?' + re.escape(key) + r'["\']?\s*(=|\])')
        for number, line in enumerate(self.lines, start=1):
            if pattern.match(line):
                return f"{self.path} line {number}"
        return str(self.path)


def _table(document: Mapping, name: str, where: _Where) -> dict:
    table = document.get(name, {})
    if not isinstance(table, Mapping) or (name in ("sweep", "vary") and not table):
        raise CaseError(f"{where(name)}: the spec needs a [{name}] table"
                        + (" of the varied case keys" if name == "vary" else ""))
    return dict(table)


def _case(head: Mapping, path: Path, where: _Where) -> str:
    case = head.get("case")
    if not isinstance(case, str):
        raise CaseError(f"{where('case')}: [sweep] case = {case!r}: name a preset or a case file")
    sibling = path.parent / case
    if sibling.suffix == ".toml" and sibling.is_file():
        return str(sibling)
    try:
        resolve_case_path(case)
    except CaseError as err:
        raise CaseError(f"{where('case')}: [sweep] {err}") from None
    return case


def _models(head: Mapping, where: _Where) -> tuple[str, ...]:
    models = head.get("models", ["fd"])
    if not isinstance(models, list) or not models or len(set(map(str, models))) != len(models):
        raise CaseError(f"{where('models')}: [sweep] models = {models!r}: a list of distinct "
                        f"model names, of {', '.join(registry.MODELS)}")
    for name in models:
        try:
            registry.get(name)
        except OptionError as err:
            raise OptionError(f"{where('models')}: [sweep] models: {err}") from None
    return tuple(models)


def _design(head: Mapping, where: _Where) -> str:
    design = head.get("design", "grid")
    if design not in DESIGNS:
        raise CaseError(f"{where('design')}: [sweep] design = {design!r}: use one of "
                        f"{', '.join(DESIGNS)}")
    return design


def _flag(head: Mapping, key: str, where: _Where) -> bool:
    value = head.get(key, False)
    if not isinstance(value, bool):
        raise CaseError(f"{where(key)}: [sweep] {key} = {value!r}: true or false")
    if value and len(head.get("models", ["fd"])) != 2:
        raise CaseError(f"{where(key)}: [sweep] agreement = true compares two models; models = "
                        f"{head.get('models', ['fd'])!r}")
    return value


def _integer(head: Mapping, key: str, default: int, low: int, where: _Where) -> int:
    value = head.get(key, default)
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise CaseError(f"{where(key)}: [sweep] {key} = {value!r}: an integer >= {low}")
    return value


def _known(key: str, where: _Where, table: str) -> None:
    if key not in PARAMETERS:
        import difflib

        close = difflib.get_close_matches(key, list(PARAMETERS), n=1, cutoff=0.6)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise CaseError(f"{where(key)}: [{table}] unknown key {key!r}{hint} (valid keys: "
                        "`paradox keys`)")


def _si(key: str, value: object, where: _Where, table: str) -> object:
    """A spec value in the key's unit (a number or "<number> <unit>"); a choice as it is."""
    from bowarrow.units import to_si

    unit = PARAMETERS[key].unit
    if unit is None:
        return value
    try:
        return to_si(key, value, unit)
    except ValueError as err:
        raise CaseError(f"{where(key)}: [{table}] {err}") from None


def _axis(key: str, value: object, where: _Where) -> Axis:
    _known(key, where, "vary")
    unit = PARAMETERS[key].unit or ""
    if isinstance(value, list):
        if not value:
            raise CaseError(f"{where(key)}: [vary] {key!r} = []: give at least one value")
        return Axis(key, unit, values=tuple(_si(key, v, where, "vary") for v in value))
    if not isinstance(value, Mapping) or not {"min", "max"} <= set(value) <= {"min", "max", "n"}:
        raise CaseError(f"{where(key)}: [vary] {key!r} = {value!r}: a list of values or a range "
                        "{ min = ..., max = ... } (with n = count in a grid)")
    if not unit:
        raise CaseError(f"{where(key)}: [vary] {key!r} is a choice, not a number: give a list "
                        "of its values")
    low, high = (_si(key, value[b], where, "vary") for b in ("min", "max"))
    if not low < high:
        raise CaseError(f"{where(key)}: [vary] {key!r}: min = {low!r} must be < max = {high!r} "
                        f"{unit}")
    count = value.get("n")
    if count is None:
        return Axis(key, unit, bounds=(low, high))
    if isinstance(count, bool) or not isinstance(count, int) or count < 2:
        raise CaseError(f"{where(key)}: [vary] {key!r}: n = {count!r}: an integer >= 2")
    return Axis(key, unit, values=tuple(float(v) for v in np.linspace(low, high, count)),
                bounds=(low, high))


def _fixed(document: Mapping, where: _Where) -> dict:
    fixed = document.get("set", {})
    if not isinstance(fixed, Mapping):
        raise CaseError(f"{where('set')}: [set] must be a table of \"key\" = value lines")
    for key in fixed:
        _known(key, where, "set")
        if key in document.get("vary", {}):
            raise CaseError(f"{where(key)}: [set] {key!r} is also in [vary]; give it once")
    return {key: _si(key, value, where, "set") for key, value in fixed.items()}


def _options(document: Mapping, where: _Where) -> dict:
    options = document.get("options", {})
    models = document.get("sweep", {}).get("models", ["fd"])
    if not isinstance(options, Mapping) or not all(isinstance(v, Mapping)
                                                   for v in options.values()):
        raise CaseError(f"{where('options')}: [options.MODEL] tables of a model's options")
    for name, table in options.items():
        if name not in models:
            raise CaseError(f"{where('options.' + name)}: [options.{name}]: {name!r} is not one "
                            f"of the sweep's models ({', '.join(models)})")
        for key, value in table.items():
            try:
                registry.get(name).check_options({key: value})
            except OptionError as err:
                raise OptionError(f"{where(key)}: [options.{name}] {err}") from None
    return {name: dict(table) for name, table in options.items()}


def _check_design(spec: Spec, where: _Where) -> None:
    if spec.design == "lhs" and spec.samples <= 2 * RBD_HARMONICS:
        raise CaseError(f"{where('samples')}: [sweep] samples = {spec.samples}: the Latin "
                        f"hypercube's RBD-FAST indices need more than {2 * RBD_HARMONICS} points "
                        f"(its {RBD_HARMONICS} harmonics)")
    if spec.design == "sobol" and spec.samples & (spec.samples - 1):
        raise CaseError(f"{where('samples')}: [sweep] samples = {spec.samples}: the Sobol' "
                        "design needs a power of 2 (e.g. 64, 128, 256)")
    for axis in spec.axes:
        if spec.design == "grid" and axis.values is None:
            raise CaseError(f"{where(axis.key)}: [vary] {axis.key!r}: a range in a grid design "
                            "needs n = (its number of values), or give a list")
        if spec.design != "grid" and (axis.bounds is None or axis.values is not None):
            raise CaseError(f"{where(axis.key)}: [vary] {axis.key!r}: design {spec.design!r} "
                            "samples ranges { min = ..., max = ... }; a list (or n) is for "
                            "design = 'grid'")
    if spec.design != "grid":
        salib()


def salib():
    """SALib (the ``tuning`` extra), or an OptionError saying how to install it."""
    try:
        import SALib
    except ImportError:
        raise OptionError("the sampling designs (lhs, morris, sobol) need SALib: pip install "
                          "'archers-paradox[tuning]'") from None
    return SALib


# -- the points --------------------------------------------------------------------------------
def design_matrix(spec: Spec) -> np.ndarray:
    """The sampling design's points, shape (n, D), SI (module docstring); the Cartesian product
    of the grid's values for a grid of numbers."""
    if spec.design == "grid":
        return np.array(list(itertools.product(*(a.values for a in spec.axes))), dtype=object)
    salib()
    from SALib.sample import latin, morris, sobol

    if spec.design == "lhs":
        return latin.sample(spec.problem, spec.samples, seed=spec.seed)
    if spec.design == "morris":
        return morris.sample(spec.problem, spec.samples, num_levels=spec.levels, seed=spec.seed)
    return sobol.sample(spec.problem, spec.samples, calc_second_order=False, seed=spec.seed)


def points(spec: Spec, matrix: np.ndarray) -> list[dict]:
    """Each point's varied values {key: value} (numbers as Python floats)."""
    return [{a.key: (float(v) if a.unit else v) for a, v in zip(spec.axes, row)}
            for row in matrix]


def describe(point: Mapping) -> str:
    """'key = value unit, ...' of a point."""
    return ", ".join(f"{k} = {v!r}{' ' + PARAMETERS[k].unit if PARAMETERS[k].unit else ''}"
                     for k, v in point.items())


def build_cases(spec: Spec, point_values: list[dict], evaluations: Mapping[str, Evaluation]):
    """Every point as a case, checked against each registered model.

    Raises
    ------
    CaseError
        For the first point that is not a valid case or that a model cannot represent, naming
        the point, its values, the key and what is allowed."""
    cases, load = [], case_loader(spec.case)
    for index, point in enumerate(point_values):
        try:
            case = load(dict(spec.fixed) | point)
            for name in spec.models:
                if name in registry.MODELS and name not in evaluations:
                    registry.get(name).check_case(case)
        except CaseError as err:
            raise CaseError(f"sweep point {index} ({describe(point)}): {err}") from None
        cases.append(case)
    return cases


def run_key(case, model: str, evaluation: Evaluation) -> str:
    """The hash of a run: its resolved case values, its model's solver and options (hex)."""
    solver = evaluation.solver
    if callable(solver):
        solver = f"{solver.__module__}:{solver.__qualname__}"
    text = json.dumps(jsonable({"case": dict(case.values), "model": model, "solver": solver,
                                "options": evaluation.options}), sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:20]


# -- the cache ---------------------------------------------------------------------------------
def read_cache(out: Path) -> dict:
    """{run key: record} of the runs in ``out``'s :data:`CACHE` (a line cut by a kill skipped)."""
    records = {}
    path = Path(out) / CACHE
    if not path.is_file():
        return records
    for line in path.read_text().splitlines():
        try:
            entry = json.loads(line)
            records[entry["key"]] = entry["record"]
        except (ValueError, KeyError, TypeError):
            continue
    return records


def cache_line(key: str, record: Mapping) -> str:
    """One line of :data:`CACHE` (floats exact, NaN kept)."""
    return json.dumps({"key": key, "record": record}, sort_keys=True) + "\n"


@contextlib.contextmanager
def open_cache(out: Path):
    """The cache file of ``out``, open for appending; ``out`` is made the suite's (its
    :data:`bowarrow.result.MANIFEST` listing the cache) if it does not exist or is empty."""
    out = check_output_directory(out, MARKER)
    if not out.is_dir() or not any(out.iterdir()):
        out.mkdir(parents=True, exist_ok=True)
        (out / MANIFEST).write_text(json.dumps({"suite": SUITE, "marker": MARKER,
                                                "files": [CACHE]}, indent=1) + "\n")
    path = out / CACHE
    with open(path, "a") as handle:
        if path.stat().st_size and not path.read_bytes().endswith(b"\n"):
            handle.write("\n")               # a line cut by a kill: the next starts afresh
        yield handle


# -- running -----------------------------------------------------------------------------------
def check_executor(kind: str, workers: int | None, scheduler: str | None) -> None:
    """Refuse an executor :func:`executor` cannot make, before any work.

    Raises
    ------
    OptionError
        An unknown kind, workers < 1, a scheduler without dask, or dask not installed."""
    if kind not in EXECUTORS:
        raise OptionError(f"--executor {kind!r}: use one of {', '.join(EXECUTORS)}")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or workers < 1):
        raise OptionError(f"--workers {workers!r}: an integer >= 1")
    if scheduler is not None and kind != "dask":
        raise OptionError("--scheduler ADDRESS is the dask scheduler: use it with --executor dask")
    if kind == "dask":
        try:
            import distributed  # noqa: F401
        except ImportError:
            raise OptionError("--executor dask needs dask.distributed: pip install "
                              "'archers-paradox[cluster]'") from None


@contextlib.contextmanager
def executor(kind: str = "processes", workers: int | None = None, scheduler: str | None = None):
    """The executor of a sweep: None for ``processes`` (the runner's own process pool, whose
    workers die with the command), a thread pool, or a ``dask.distributed`` client's executor on
    the cluster at ``scheduler`` (else on a LocalCluster of ``workers`` processes).

    Raises
    ------
    OptionError
        An unknown kind, a scheduler without dask, or dask not installed."""
    check_executor(kind, workers, scheduler)
    if kind == "processes":
        yield None
    elif kind == "threads":
        from concurrent.futures import ThreadPoolExecutor

        pool = ThreadPoolExecutor(max_workers=workers or os.cpu_count())
        try:
            yield pool
        finally:                             # an interrupt: what has not started never does
            pool.shutdown(wait=True, cancel_futures=True)
    else:
        import distributed

        with contextlib.ExitStack() as stack:
            if scheduler is None:
                scheduler = stack.enter_context(distributed.LocalCluster(
                    n_workers=workers or os.cpu_count(), threads_per_worker=1, processes=True,
                    dashboard_address=None))
            client = stack.enter_context(distributed.Client(scheduler))
            yield client.get_executor()


@dataclass
class Sweep:
    """A sweep's points and runs.

    Attributes
    ----------
    spec : Spec
    matrix : ndarray
        The design's points (:func:`design_matrix`), SI.
    points : list of dict
        Each point's varied values, SI.
    derived : list of dict
        Each point's derived case values {key: value} (:meth:`bowarrow.case.Case.derived`).
    derived_units : dict
        Their units.
    keys : dict
        (point, model) -> run key (:func:`run_key`).
    records : dict
        run key -> the run's record (:func:`comparisons.studies.runner.run_task`).
    units : dict
        The quantities' units by model: {model: {quantity: unit}}.
    cached : int
        How many runs were in the cache.
    sensitivity : list of dict
        :func:`sensitivity`'s rows (empty for a grid).
    agreement : list of dict
        :func:`comparisons.studies.agreement.agreement`'s rows (``agreement = true`` only).
    """

    spec: Spec
    matrix: np.ndarray
    points: list
    derived: list
    derived_units: dict
    keys: dict
    records: dict
    units: dict
    cached: int = 0
    sensitivity: list = field(default_factory=list)
    agreement: list = field(default_factory=list)

    def quantity(self, model: str, name: str) -> np.ndarray:
        """A quantity at every point for one model (NaN where the run failed)."""
        return np.array([self.records[self.keys[i, model]].get("quantities", {}).get(name, math.nan)
                         if self.records[self.keys[i, model]]["status"] == "ok" else math.nan
                         for i in range(len(self.points))], dtype=float)


def prepare(spec: Spec, evaluations: Mapping[str, Evaluation] | None = None):
    """The sweep's points, validated (:func:`build_cases`), and each model's evaluation:
    (matrix, points, cases, evaluations). Raises as :func:`build_cases` and
    :func:`model_evaluation`."""
    given = dict(evaluations or {})
    evaluations = {name: given.get(name) or model_evaluation(name, spec.options.get(name, {}))
                   for name in spec.models}
    matrix = design_matrix(spec)
    point_values = points(spec, matrix)
    return matrix, point_values, build_cases(spec, point_values, given), evaluations


def run(spec: Spec, out: str | Path, evaluations: Mapping[str, Evaluation] | None = None,
        executor_kind: str = "processes", workers: int | None = None,
        scheduler: str | None = None, progress=None) -> Sweep:
    """Run a sweep: validate every point, then solve the runs not in ``out``'s cache through
    the executor (:func:`executor`, :func:`comparisons.studies.runner.run_tasks`), appending each
    to the cache as it finishes; a failed run is a record that says why.

    ``evaluations`` replaces the registry's for some models (test functions); ``progress(text)``
    gets a line per finished run with the time left (default: stderr).

    Raises
    ------
    CaseError, OptionError
        A point that is not a valid case, a model or executor that cannot run, before any run;
        FileExistsError for an ``out`` that is not a sweep's (before anything is written)."""
    check_executor(executor_kind, workers, scheduler)
    if spec.agreement:
        spec, twins = with_refined(spec)
        evaluations = dict(evaluations or {}) | {
            twin: model_evaluation(twin.removesuffix(SUFFIX), options)
            for twin, options in twins.items()}
    matrix, point_values, cases, evaluations = prepare(spec, evaluations)
    check_output_directory(out, MARKER)
    keys = {(i, m): run_key(case, m, evaluations[m]) for i, case in enumerate(cases)
            for m in spec.models}
    cached = read_cache(Path(out))
    records = {k: cached[k] for k in set(keys.values()) if k in cached}
    todo = {}
    for (i, model), key in keys.items():
        if key not in records and key not in todo:
            todo[key] = (cases[i], model)
    derived = [{k: v for k, (v, _, _) in case.derived().items() if k not in point}
               for case, point in zip(cases, point_values)]
    derived_units = {k: u for k, (_, u, _) in cases[0].derived().items()} if cases else {}
    sweep = Sweep(spec, matrix, point_values, derived, derived_units, keys, records,
                  {m: dict(e.units) for m, e in evaluations.items()}, len(records))
    say = progress or (lambda text: print(text, file=sys.stderr, flush=True))
    say(f"sweep of {len(point_values)} points x {len(spec.models)} models: {len(keys)} runs, "
        f"{len(set(keys.values()))} distinct, {len(records)} in the cache, {len(todo)} to run")
    with open_cache(Path(out)) as cache, executor(executor_kind, workers, scheduler) as pool:
        _solve(todo, evaluations, pool, workers, cache, records, say)
    sweep.sensitivity = sensitivity(sweep) if spec.design != "grid" else []
    sweep.agreement = agreement(sweep) if spec.agreement else []
    return sweep


def _solve(todo: dict, evaluations: Mapping, pool, workers, cache, records: dict, say) -> None:
    """Run ``todo`` ({key: (case, model)}), one :func:`run_tasks` per reduce function, each run
    cached as it ends."""
    clock = _Clock(len(todo), say)

    def finished(key, record):
        records[key] = record
        cache.write(cache_line(key, record))
        cache.flush()
        clock.tick(record)

    groups = {}
    for key, (case, model) in todo.items():
        evaluation = evaluations[model]
        cost = registry.MODELS[model].relative_cost if model in registry.MODELS else 1.0
        groups.setdefault(evaluation.reduce, []).append(
            Task(key, evaluation.solver, dict(case.values), dict(case.provenance),
                 evaluation.options, cost))
    for reduce, tasks in groups.items():
        run_tasks(tasks, reduce, pool, workers, progress=lambda text: None, done=finished)


class _Clock:
    """Progress lines with the time left, from the mean rate so far (at most one a second)."""

    def __init__(self, total: int, say):
        self.total, self.say, self.done, self.failed = total, say, 0, 0
        self.start = self.last = time.perf_counter()

    def tick(self, record: Mapping) -> None:
        self.done += 1
        self.failed += record["status"] != "ok"
        now = time.perf_counter()
        if now - self.last < 1.0 and self.done < self.total:
            return
        self.last = now
        left = (now - self.start) / self.done * (self.total - self.done)
        self.say(f"[{self.done}/{self.total}] runs done ({self.failed} failed), "
                 f"{now - self.start:.1f} s, about {left:.0f} s left")


# -- sensitivity -------------------------------------------------------------------------------
#: The indices of each sampling design: (SALib's name, the column of its confidence or None).
MEASURES = {"lhs": (("S1", "S1_conf"),),
            "morris": (("mu_star", "mu_star_conf"), ("mu", None), ("sigma", None)),
            "sobol": (("S1", "S1_conf"), ("ST", "ST_conf"))}


def sensitivity(sweep: Sweep) -> list[dict]:
    """The sensitivity of every quantity of every model to each varied key (module docstring):
    rows of model, quantity, parameter, measure, value, confidence, rank (1 the largest of the
    design's first measure) and note (why a quantity has no indices: failed runs, no value, or
    constant)."""
    spec = sweep.spec
    rows = []
    for model in spec.models:
        for name in sweep.units[model]:
            y = sweep.quantity(model, name)
            note = ("" if np.isfinite(y).all() and np.ptp(y) > 0 else
                    f"{int((~np.isfinite(y)).sum())} of {len(y)} points without a value"
                    if not np.isfinite(y).all() else "constant over the design")
            found = _analyze(spec, sweep.matrix, y) if not note else {}
            first = found.get(MEASURES[spec.design][0][0])
            ranks = (np.argsort(np.argsort(-np.abs(first))) + 1 if first is not None
                     else [None] * len(spec.axes))
            for j, axis in enumerate(spec.axes):
                for measure, conf in MEASURES[spec.design]:
                    rows.append({"model": model, "quantity": name, "parameter": axis.key,
                                 "measure": measure,
                                 "value": float(found[measure][j]) if found else math.nan,
                                 "confidence": float(found[conf][j]) if found and conf
                                 else math.nan,
                                 "rank": int(ranks[j]) if ranks[j] is not None else None,
                                 "note": note})
    return rows


def _analyze(spec: Spec, matrix: np.ndarray, y: np.ndarray) -> dict:
    """SALib's analysis of the design for one output ``y`` (seeded by the spec's seed)."""
    from SALib.analyze import morris, rbd_fast, sobol

    x = np.asarray(matrix, dtype=float)
    if spec.design == "lhs":
        return rbd_fast.analyze(spec.problem, x, y, M=RBD_HARMONICS, seed=spec.seed)
    if spec.design == "morris":
        return morris.analyze(spec.problem, x, y, num_levels=spec.levels, seed=spec.seed)
    return sobol.analyze(spec.problem, y, calc_second_order=False, seed=spec.seed)
