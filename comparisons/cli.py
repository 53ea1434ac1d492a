"""The ``paradox`` command: every subcommand of the suite.

    paradox cases                          the shipped presets, one line each
    paradox keys                           every valid case key, with its unit
    paradox show CASE [--set K=V ...]      the resolved parameters, units and provenance
    paradox run CASE --model M --out DIR [--set K=V ...] [--opt K=V ...] [--no-figures]
                                           solve and write a result directory
    paradox report [CASE] [--out DIR] [--models fd,exudyn] [--set K=V ...] [--opt MODEL.K=V ...]
                   [--convergence quick|full|off] [--contact quick|full|off] [--bows both|off]
                   [--verification quick|full|off]
                                           the verification report (default: the standard
                                           case into report/)
    paradox converge CASE --out DIR [--model fd|exudyn|mujoco|both|all] [--full]
                                           model-convergence study (comparisons.studies.convergence)
    paradox contact CASE --out DIR [--quick|--full] [--models fd,exudyn,mujoco,pekalski]
                                           contact-model comparisons (comparisons.studies.contact)
    paradox difference [CASE] --out DIR [--convergence DIR]
                                           why FD and Exudyn differ, one cause at a time
                                           (comparisons.studies.model_difference)
    paradox bow DESIGN --out DIR [--opt K=V ...] [--calibrate KNOB,KNOB,...]
                                           the Exudyn bow: draw curve, release, E(D) table,
                                           figures and report (comparisons.studies.bow,
                                           comparisons.report.bow);
                                           --calibrate first fits string_length, bending_scale,
                                           root_angle or curvature_scale to brace height,
                                           draw force and stored energy (as many as knobs)
    paradox sweep SPEC.toml --out DIR [--executor processes|threads|dask] [--scheduler ADDRESS]
                  [--workers N]
                                           a design-space sweep: every point of the spec's
                                           design solved, the quantities, the sensitivity
                                           (comparisons.studies.sweep, comparisons.report.sweep);
                                           rerun, it continues where it stopped
    paradox tune CASE --out DIR [--spines S ...] [--head-masses M ...]
                 [--button-stiffness K ...] [--no-chart] [--arrows] [--workers N]
                                           the spine study: per spine the clearance, the gap
                                           and nock velocity at t_g, t_f against t_l, the
                                           nock-force jump at t_l, Kooi's criterion; the
                                           recommended spine range and a computed spine chart
                                           (comparisons.studies.tune, comparisons.report.tune)

CASE is a preset name or a TOML file. ``--opt`` passes resolution and solver options to the
model's ``solve`` (e.g. ``--opt n_intervals=80``; the options of each model are in
:mod:`bowarrow.models`). A user's mistake (:class:`bowarrow.errors.CaseError`,
:class:`bowarrow.errors.OptionError`, an output directory that is not the suite's) is reported on
stderr in one line with exit status 2, a solver failure (:class:`bowarrow.errors.SolverError`)
with exit status 1, both without a traceback.

Only this module's standard-library imports, :mod:`bowarrow.models` and :mod:`bowarrow.errors`
load with it; each command imports what it needs (``paradox --help`` loads no solver, no
plotting and no Exudyn).
"""

from __future__ import annotations

import argparse
import contextlib
import os
import shlex
import sys

from bowarrow import interrupt
from bowarrow import models as registry
from bowarrow.errors import CaseError, OptionError, SolverError

#: The case ``paradox report`` and ``paradox difference`` take when none is given.
DEFAULT_CASE = "kooi1998-linear"


def parse_options(items) -> dict:
    """``K=V`` strings -> dict, values read as TOML (numbers, booleans, strings)."""
    from bowarrow.case_file import split_override

    return dict(split_override(item, "--opt") for item in items or ())


def model_options(items, names) -> dict:
    """``MODEL.KEY=VALUE`` strings -> {model: {key: value}} for the models ``names``, each
    checked against the model's options (:meth:`bowarrow.models.ModelSpec.check_options`).

    Raises
    ------
    OptionError
        A string without a model of ``names``, an unknown option or a value out of range."""
    out = {name: {} for name in names}
    for key, value in parse_options(items).items():
        model, _, option = key.partition(".")
        if model not in out or not option:
            raise OptionError(f"--opt {key}: expected MODEL.KEY=VALUE with MODEL one of "
                              f"{', '.join(names)}")
        out[model][option] = value
    for name, options in out.items():
        registry.get(name).check_options(options)
    return out


def model_names(text: str, allowed) -> list[str]:
    """Comma-separated model names, each one of ``allowed``.

    Raises
    ------
    OptionError
        An empty list, a name not in ``allowed`` or a name given twice."""
    names = [m.strip() for m in text.split(",") if m.strip()]
    unknown = [m for m in names if m not in allowed]
    if unknown or not names:
        raise OptionError(f"--models {text!r}: name one or more of {', '.join(allowed)}")
    twice = sorted({m for m in names if names.count(m) > 1})
    if twice:
        raise OptionError(f"--models {text!r}: {', '.join(twice)} named twice; name each model "
                          "once")
    return names


def progress(text: str) -> None:
    """A progress line on stderr."""
    print(text, file=sys.stderr, flush=True)


# -- the case ----------------------------------------------------------------------------------
def cmd_cases(args) -> None:
    from bowarrow.case_file import load_case, preset_names

    for name in preset_names():
        print(f"{name:20s} {load_case(name).description}")


def cmd_keys(args) -> None:
    from bowarrow.case import PARAMETERS

    for key, p in PARAMETERS.items():
        extra = f" one of {', '.join(map(str, p.choices))}" if p.choices else ""
        print(f"{key:26s} {p.unit or '':7s} {p.symbol:6s} {p.description}{extra}")


def cmd_models(args) -> None:
    """``paradox models [MODEL]``: the registry (:mod:`bowarrow.models`): each model's method,
    formal orders, and every option with its default, unit, allowed values and meaning."""
    if args.model is not None and args.model not in registry.MODELS:
        raise OptionError(f"model {args.model!r}: use one of {', '.join(registry.MODELS)}")
    print("Options: paradox run CASE --model MODEL --opt KEY=VALUE; in report and contact "
          "--opt MODEL.KEY=VALUE.\n")
    for name in [args.model] if args.model else registry.MODELS:
        spec = registry.get(name)
        orders = ", ".join(f"{k} {v:g}" for k, v in spec.orders.items()) or "exact"
        print(f"{name}: {spec.description} (formal order: {orders})")
        for key, option in spec.options.items():
            unit = f" {option.unit}" if option.unit else ""
            print(f"  {key} = {option.default!r}{unit}  ({option.allowed}) {option.meaning}")
        print()


def cmd_show(args) -> None:
    from bowarrow.case import PARAMETERS
    from bowarrow.case_file import load_case
    from bowarrow.forward import ForwardMotion

    case = load_case(args.case, args.set)
    print(f"# {case.name}: {case.description}")
    print(f"{'key':26s} {'value':>14s} {'unit':7s} source")
    for key, value in case.values.items():
        if key.startswith("case."):
            continue
        unit = PARAMETERS[key].unit or ""
        if key == "bow.force_table":
            value = f"{len(value['draw_length'])} rows"
        print(f"{key:26s} {_fmt(value):>14s} {unit:7s} {case.provenance.get(key, 'case file')}")
    print("\n# derived")
    for key, (value, unit, how) in case.derived().items():
        if key not in case.values:
            print(f"{key:26s} {_fmt(value):>14s} {unit:7s} {how}")
    motion = ForwardMotion(case)
    ev = motion.events
    print(f"\n# forward motion ({motion.method})")
    for name, value in (("t_r", ev.t_r), ("t_l", ev.t_l), ("t_g", ev.t_g)):
        print(f"{name:26s} {_fmt(value):>14s} {'s':7s}")
    print(f"{'exit speed':26s} {_fmt(motion.exit_speed):>14s} {'m/s':7s}")


def _fmt(value) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


# -- one model, several models -----------------------------------------------------------------
def resolution_warnings(case, options: dict, force: bool) -> dict:
    """{model: [what its options do not resolve]} (:func:`bowarrow.resolution.problems`).

    Raises
    ------
    OptionError
        If anything is unresolved and not ``force``; with ``force`` the problems are printed as
        warnings (and the caller records them in the results)."""
    from bowarrow.resolution import problems, release_time

    t_r = release_time(case)                     # once for all models (a forward motion)
    found = {m: problems(registry.get(m), case, opts, t_r) for m, opts in options.items()}
    found = {m: p for m, p in found.items() if p}
    if found and not force:
        raise OptionError("; ".join(f"{m}: {'; '.join(p)}" for m, p in found.items())
                          + " (--force runs it anyway, with the warning in summary.json)")
    for model, items in found.items():
        for item in items:
            print(f"WARNING: {model}: {item}", file=sys.stderr)
    return found


def cmd_run(args) -> None:
    from bowarrow.case_file import load_case
    from bowarrow.result import check_output_directory

    case = load_case(args.case, args.set)
    spec = registry.get(args.model)
    options = parse_options(args.opt)
    spec.check_options(options)
    warnings = resolution_warnings(case, {args.model: options}, args.force)
    solve = spec.solve_function()
    check_output_directory(args.out, "summary.json")
    result = solve(case, **options)
    if warnings:
        result.settings["resolution_warnings"] = warnings[args.model]
    out = result.write(args.out, figure=not args.no_figures)
    ev = result.events
    print(f"{args.model} on {case.name}: {result.message} ({result.wall_time:.2f} s)")
    print("events [ms]: " + ", ".join(f"{k} = {ev[k] * 1e3:.4f}" for k in ("t_r", "t_f", "t_l", "t_g")
                                       if ev.get(k) is not None))
    print(f"wrote {out}/")
    if result.log:
        print(f"note: the solver's engine printed {len(result.log)} line(s), kept in "
              f"{out / 'summary.json'} (log)", file=sys.stderr)


def report_command(args) -> str:
    """The command that reproduces a ``paradox report`` run (written into the report)."""
    return shlex.join(["paradox", "report", args.case, "--out", args.out]
                      + [a for x in args.set for a in ("--set", x)]
                      + [a for x in args.opt for a in ("--opt", x)]
                      + (["--models", args.models] if args.models else [])
                      + (["--convergence", args.convergence]
                         if args.convergence != "quick" else [])
                      + (["--contact", args.contact] if args.contact != "quick" else [])
                      + (["--bows", args.bows] if args.bows != "both" else [])
                      + (["--verification", args.verification]
                         if args.verification != "quick" else [])
                      + (["--force"] if args.force else []))


def cmd_report(args) -> None:
    """``paradox report``: the models solved in this process, then the studies through one
    pool of worker processes (:func:`report_studies`), stopped on any exception."""
    from bowarrow.case_file import load_case
    from bowarrow.result import check_output_directory
    from comparisons.report.verification import (REPORT_MARKER, Failure, default_models,
                                                  solve_models)
    from comparisons.studies.runner import stop_workers, worker_pool

    case = load_case(args.case, args.set)
    models = (model_names(args.models, registry.MODELS) if args.models
              else default_models(case))
    options = model_options(args.opt, models)
    warnings = resolution_warnings(case, options, args.force)
    solvers = {model: registry.get(model).solve_function() for model in models}
    check_output_directory(args.out, REPORT_MARKER)
    results = solve_models(case, solvers, options, progress)
    for model, items in warnings.items():
        if not isinstance(results[model], Failure):
            results[model].settings["resolution_warnings"] = items
    pool = worker_pool()                 # forked now: the workers have the solvers imported
    try:
        with scratch_directory(args.out) as scratch:
            out = report_studies(args, case, models, options, results, pool, scratch)
    except BaseException:
        stop_workers(pool)
        raise
    pool.shutdown()
    print(f"wrote {out}/index.html and {out}/index.md")
    if all(isinstance(r, Failure) for r in results.values()):
        raise SolverError(f"every model failed on {case.name}; the report shows why: "
                          f"{out}/index.html")


@contextlib.contextmanager
def scratch_directory(out):
    """A scratch directory for the studies of a report into ``out``, removed at the end: the
    hidden sibling ``.NAME.new-PID-scratch-*`` of ``out``, which a later write of ``out``
    removes if this process was killed (:func:`bowarrow.result.write_directory`)."""
    import os
    import shutil
    import tempfile
    from pathlib import Path

    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    scratch = Path(tempfile.mkdtemp(prefix=f".{out.name}.new-{os.getpid()}-scratch-",
                                    dir=out.parent))
    try:
        yield scratch
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def report_studies(args, case, models, options, results, pool, scratch):
    """The studies of ``paradox report`` through ``pool`` and the report written; returns its
    directory. The contact study runs beside the others (a thread that waits on its pool
    tasks and has its figures drawn by a worker), the model-difference study reuses the
    report's runs and the convergence study's fine levels (:func:`difference_reuse`), the other
    figures are drawn in this thread while the pool solves."""
    import threading

    from comparisons.report.verification import Failure, write_report

    contact = {}
    default = {m: r for m, r in results.items() if m in ("fd", "exudyn", "mujoco")
               and not isinstance(r, Failure) and not options.get(m)}

    def contact_study() -> None:
        try:
            contact["done"] = report_contact(case, args.contact, scratch / "contact", progress,
                                             models if args.models else None, options, pool,
                                             default)
        except BaseException as err:  # noqa: BLE001 (an interrupt: raised in the main thread)
            contact["error"] = err

    thread = threading.Thread(target=contact_study, daemon=True)
    thread.start()
    verification = report_verification(args, results, options)
    bows = report_bows(case, args.bows, results, options.get("fd", {}))
    study, levels = report_convergence(case, args.convergence, results,
                                       scratch / "convergence", pool, default)
    verdict, difference = report_verdict(args, study, scratch / "difference", pool,
                                         difference_reuse(results, options, levels))
    thread.join()
    if "error" in contact:
        raise contact["error"]
    return write_report(results, args.out, report_command(args), study, case=case,
                        contact=contact["done"], bows=bows, difference=difference,
                        verdict=verdict, verification=verification)


def difference_reuse(results: dict, options: dict, convergence=None) -> dict:
    """The runs the model-difference study would repeat, as its ``reuse``
    (:class:`comparisons.studies.model_difference.Study`): FD's and Exudyn's of the case itself
    (scale 1, EA as given) at default resolution among the report's ``results`` (solved with
    ``options``), and its fine runs among the levels of the quick ``convergence`` study
    (:class:`comparisons.studies.convergence.ConvergenceStudy`, or None)."""
    from comparisons.report.verification import Failure
    from comparisons.studies import model_difference as md

    reuse = {(m, 1.0, 1.0, ()): md.run_record_of(m, r, 1.0) for m, r in results.items()
             if m in md.FINE and not isinstance(r, Failure) and not options.get(m)}
    if convergence is not None and convergence.quick and convergence.ratio == 2.0:
        for level, record in convergence.records.items():
            fine = md.FINE.get(level.model)
            if record["status"] == "ok" and level.options() == fine:
                reuse[(level.model, 1.0, 1.0, tuple(sorted(fine.items())))] = \
                    md.level_run_record(level.model, record, fine)
    return reuse


def report_verification(args, results: dict, options: dict):
    """The code verification of ``paradox report --verification MODE``
    (:func:`comparisons.studies.code_verification.run`): its result, or the
    :class:`comparisons.report.section.Status` saying why there is none. The report's own FD and
    Exudyn runs are reused when they are runs of the standard case at default resolution."""
    import time

    from comparisons.report.section import skipped
    from comparisons.report.verification import Failure
    from comparisons.studies import code_verification

    if args.verification == "off":
        return skipped("--verification off")
    standard = {}
    if args.case == code_verification.STANDARD and not args.set:
        standard = {m: r for m, r in results.items() if m in ("fd", "exudyn")
                    and not isinstance(r, Failure) and not options.get(m)}
    progress(f"code verification ({args.verification}) ...")
    start = time.perf_counter()
    found = code_verification.run(args.verification, standard)
    status = ("all passed" if found.passed else
              "FAILED: " + ", ".join(c.name for c in found.failed))
    progress(f"      done in {time.perf_counter() - start:.2f} s: {len(found.checks)} checks, "
             f"{status}")
    return found


def report_convergence(case, mode: str, results: dict, directory, executor=None,
                       known: dict | None = None):
    """The convergence study of ``paradox report --convergence MODE`` (FD and Exudyn, and MuJoCo
    where the report solved it: the verdict for each pair; its levels solved
    through ``executor``, default a pool of its own; ``known`` the report's runs at default
    options, see :func:`comparisons.studies.convergence.run_levels`) written into
    ``directory``: (the
    directory, or the :class:`comparisons.report.section.Status` saying why there is none;
    the :class:`comparisons.studies.convergence.ConvergenceStudy` or None)."""
    from comparisons.report.convergence import write_study
    from comparisons.report.section import failed, skipped
    from comparisons.report.verification import Failure
    from comparisons.studies.convergence import SELECTIONS, run_study

    solved = {m for m, r in results.items() if not isinstance(r, Failure)}
    if mode == "off":
        return skipped("--convergence off"), None
    if not {"fd", "exudyn"} <= solved:
        return skipped("it needs both fd and exudyn to have solved the case; "
                       + ", ".join(sorted({"fd", "exudyn"} - solved)) + " did not"), None
    selection = "all" if "mujoco" in solved else "both"      # MuJoCo's pairs where it solved
    progress(f"convergence study ({mode}) of {', '.join(SELECTIONS[selection])} ...")
    try:
        study = run_study(case, selection, quick=mode == "quick", progress=progress,
                          executor=executor, known=known)
    except (SolverError, OptionError, CaseError) as err:
        return failed(f"the study failed: {err}"), None
    return write_study(study, directory), study


def report_verdict(args, convergence, directory, executor=None, reuse=None):
    """The three-class verdict of ``paradox report`` and the model-difference study behind it
    (run against the quick convergence study ``convergence`` through ``executor``, with the
    runs ``reuse`` of :class:`comparisons.studies.model_difference.Study`, written into
    ``directory``): (verdict or Status, directory or Status)."""
    import json

    from comparisons.report import difference as difference_report
    from comparisons.report.section import Status, failed, skipped
    from comparisons.studies import model_difference as md
    from comparisons.studies.verdict import three_class

    if isinstance(convergence, Status):
        why = skipped(f"there is no convergence study ({convergence.reason})")
        return why, why
    cross = json.loads((convergence / "convergence.json").read_text()).get("cross_code")
    if not cross:
        why = skipped("the convergence study has no cross-code comparison")
        return why, why
    if args.convergence != "quick":
        return three_class(cross), skipped("the model-difference study compares with the quick "
                                           "convergence levels (--convergence quick)")
    progress("model-difference study: the known differences of fd and exudyn ...")
    try:
        study = md.Study(args.case, args.set, convergence=convergence, progress=progress,
                         executor=executor, reuse=reuse)
    except (CaseError, OptionError) as err:
        return three_class(cross), skipped(f"the study does not apply: {err}")
    except SolverError as err:
        return three_class(cross), failed(f"the study failed: {err}")
    return three_class(cross, study.table_rows()), difference_report.write(study, directory)


def report_contact(case, mode: str, out, progress, models=None, options: dict | None = None,
                   executor=None, known: dict | None = None):
    """The contact study for ``paradox report --contact MODE`` (quick, full or off), of the
    report's ``models`` (None: every model of :data:`comparisons.studies.contact.MODELS`) with
    its ``options`` {model: {key: value}}, written into ``out``; its runs and its directory
    (the figures) are tasks of ``executor`` (default: a pool of its own and this process), the
    runs ``known`` {model: Result of the case at default options} not solved again.

    Returns the study directory, or the :class:`comparisons.report.section.Status` saying why
    there is none: skipped (off, no model of the study, or the study could not run: a
    CaseError, OptionError, SolverError or OSError), or failed (it raised anything else, a bug of
    the study code, with the traceback through ``progress``), so the report is still written.
    Runs that fail are rows of the study, not a reason to leave it out."""
    from comparisons.report.contact import write_study
    from comparisons.report.section import failed, skipped
    from comparisons.report.tables import one_line
    from comparisons.studies import contact

    if mode == "off":
        return skipped("--contact off")
    models = [m for m in (models or contact.MODELS) if m in contact.MODELS]
    if not models:
        return skipped("none of the report's models is a model of the contact study")
    options = {m: dict((options or {}).get(m, {})) for m in models}
    progress(f"contact study ({mode}) of {', '.join(models)} ...")
    try:
        study = contact.run_study(case, quick=mode == "quick", models=models, options=options,
                                  progress=progress, executor=executor, known=known)
        if executor is None:
            return write_study(study, out)
        return executor.submit(write_study, study, out).result()
    except (CaseError, OptionError, SolverError, OSError) as err:
        return skipped(f"the study could not run: {one_line(err)}")
    except Exception as err:                    # a bug: shown as a failed section, not a crash
        import traceback

        interrupt.raise_if_requested()          # the pool stopped by an interrupt: no bug

        progress(traceback.format_exc())
        return failed(f"the study raised {type(err).__name__}: {one_line(err)} (a bug of "
                      "comparisons.studies.contact; the traceback is on stderr)")


def report_bows(case, mode: str, results: dict, fd_options: dict):
    """The seed's claims with both bows (:func:`comparisons.studies.bow_claims.solve_bows`), with
    the report's FD run reused: {bow: Result}, or the
    :class:`comparisons.report.section.Status` saying why there are none."""
    from comparisons.report.section import failed, skipped
    from comparisons.report.verification import Failure
    from comparisons.studies.bow_claims import solve_bows

    if mode == "off":
        return skipped("--bows off")
    import time

    fd = results.get("fd")
    progress("the seed's claims with both bows: FD with the case's bow and with the other ...")
    start = time.perf_counter()
    try:
        runs = solve_bows(case, fd_options, None if isinstance(fd, Failure) else fd)
    except CaseError as err:
        progress(f"      not run: {err}")
        return skipped(str(err))
    except SolverError as err:
        progress(f"      FAILED: {err}")
        return failed(str(err))
    progress(f"      done in {time.perf_counter() - start:.2f} s: " + "; ".join(
        f"{label}: t_l = {r.events['t_l'] * 1e3:.4f} ms" if r.events.get("t_l") is not None
        else label for label, r in runs.items()))
    return runs


# -- the studies -------------------------------------------------------------------------------
def cmd_converge(args) -> None:
    """``paradox converge``: prints the Markdown summary. A SolverError (exit status 1) if every
    level failed; the directory is written anyway."""
    from bowarrow.case_file import load_case
    from bowarrow.result import check_output_directory
    from comparisons.report.convergence import STUDY_MARKER, write_study
    from comparisons.studies.convergence import run_study

    case = load_case(args.case, args.set)
    from comparisons.studies.convergence import SELECTIONS

    for model in SELECTIONS.get(args.model, (args.model,)):
        registry.get(model).check_case(case)         # a case the model cannot represent
    check_output_directory(args.out, STUDY_MARKER)
    study = run_study(case, args.model, quick=not args.full, workers=args.workers,
                      ratio=args.ratio, levels=args.levels)
    out = write_study(study, args.out)
    print((out / "convergence.md").read_text())
    print(f"wrote {out}/")
    if all(record["status"] != "ok" for record in study.records.values()):
        raise SolverError(f"every level of the convergence study failed; see {out}/convergence.md")


def cmd_contact(args) -> None:
    """``paradox contact``: prints the Markdown summary. A SolverError (exit status 1) if every
    run failed; the directory is written anyway."""
    from bowarrow.case_file import load_case
    from bowarrow.result import check_output_directory
    from comparisons.report.contact import STUDY_MARKER, write_study
    from comparisons.studies import contact
    from comparisons.studies.convergence import check_workers

    case = load_case(args.case, args.set)
    import importlib.util

    installed = [m for m in contact.MODELS if m != "mujoco"
                 or importlib.util.find_spec("mujoco") is not None]
    models = model_names(args.models or ",".join(installed), contact.MODELS)
    groups = ([g.strip() for g in args.groups.split(",") if g.strip()] if args.groups
              else list(contact.GROUPS))
    check_workers(args.workers)
    contact.plan(case, not args.full, models, groups)   # a selection without runs is refused here
    options = model_options(args.opt, models)
    check_output_directory(args.out, STUDY_MARKER)
    study = contact.run_study(case, quick=not args.full, models=models, groups=groups,
                              options=options, workers=args.workers)
    out = write_study(study, args.out)
    print((out / "contact.md").read_text())
    print(f"wrote {out}/")
    if all(r["status"] != "ok" for r in study.runs):
        raise SolverError(f"every run of the contact study failed; see {out}/contact.md")


def cmd_difference(args) -> None:
    """``paradox difference``: prints the table."""
    from bowarrow.result import check_output_directory
    from comparisons.report import difference
    from comparisons.studies import model_difference as md

    check_output_directory(args.out, difference.MARKER)
    study = md.Study(args.case, args.set, numbers(args.scales, "--scales", md.SCALES),
                     numbers(args.stiffening, "--stiffening", md.STIFFENING),
                     numbers(args.damping, "--damping", md.DAMPING),
                     fine=not args.no_fine, convergence=args.convergence)
    print(difference.text(study))
    if args.convergence:
        import json
        from pathlib import Path

        from comparisons.report.verdict import text
        from comparisons.studies.verdict import three_class

        summary = json.loads((Path(args.convergence) / "convergence.json").read_text())
        print("\n" + text(three_class(summary["cross_code"], study.table_rows())))
    print(f"wrote {difference.write(study, args.out)}/")


def numbers(text: str | None, option: str, default: tuple) -> tuple[float, ...]:
    """Comma-separated numbers of a command-line option (``default`` for None).

    Raises
    ------
    OptionError
        Naming the option and the text.
    """
    if text is None:
        return tuple(default)
    try:
        return tuple(float(x) for x in text.split(","))
    except ValueError:
        raise OptionError(f"{option} {text!r}: give comma-separated numbers") from None


def cmd_bow(args) -> None:
    """``paradox bow``."""
    import time

    from bowarrow.bow_design import load_bow_design
    from bowarrow.result import check_output_directory
    from comparisons.report import bow as bow_report
    from comparisons.studies import bow

    design = load_bow_design(args.case)
    options = parse_options(args.opt)
    static, _ = bow.split_options(options)
    check_output_directory(args.out, bow_report.MARKER)
    start = time.perf_counter()
    calibration = None
    if args.calibrate:
        from multibody.bow.calibration import calibrate

        knobs = [k.strip() for k in args.calibrate.split(",") if k.strip()]
        progress(f"calibrating {design.name} over {', '.join(knobs)} ...")
        calibration = calibrate(args.case, knobs=knobs,
                                **{k: v for k, v in static.items() if k != "n_points"})
        design = calibration.design
    run = bow.solve_bow(design, options, progress, calibration)
    command = shlex.join(["paradox", "bow", args.case, "--out", args.out]
                         + [a for x in args.opt for a in ("--opt", x)]
                         + (["--calibrate", args.calibrate] if args.calibrate else []))
    out = bow_report.write_bow_report(run, args.out, command)
    warning = bow.brace_warning(design, run.curve, run.release)
    if warning:
        print(f"WARNING: {warning}", file=sys.stderr)
    print(f"bow {design.name}: {run.curve.message}; {run.release.message} "
          f"({time.perf_counter() - start:.1f} s)")
    print(f"wrote {out}/index.md")


def cmd_sweep(args) -> None:
    """``paradox sweep``: a SolverError (exit status 1) if every run failed; the directory is
    written anyway."""
    from comparisons.report.sweep import write_sweep
    from comparisons.studies import sweep

    spec = sweep.load_spec(args.spec)
    found = sweep.run(spec, args.out, executor_kind=args.executor, workers=args.workers,
                      scheduler=args.scheduler, progress=progress)
    command = shlex.join(["paradox", "sweep", args.spec, "--out", args.out]
                         + (["--executor", args.executor] if args.executor != "processes" else [])
                         + (["--scheduler", args.scheduler] if args.scheduler else []))
    out = write_sweep(found, args.out, command)
    failed = sum(r["status"] != "ok" for r in found.records.values())
    print(f"sweep of {spec.case}: {len(found.points)} points, {len(found.records)} runs, "
          f"{failed} failed")
    print(f"wrote {out}/index.md")
    if found.records and failed == len(found.records):
        raise SolverError(f"every run of the sweep failed; see {out}/sweep.csv")


def _values(key: str, texts, unit: str) -> tuple:
    """Command-line values of a case key in SI (numbers in ``unit``, or "<number> <unit>")."""
    from bowarrow.units import to_si

    out = []
    for text in texts or ():
        try:
            out.append(float(to_si(key, text, unit)))
        except ValueError as err:
            raise CaseError(f"{key}: {err}") from None
    return tuple(out)


def cmd_tune(args) -> None:
    """``paradox tune``: the spine study (:mod:`comparisons.studies.tune`)."""
    from pathlib import Path

    from comparisons.report.tune import check_tune_directory, write_tune
    from comparisons.studies import tune

    check_tune_directory(Path(args.out))
    spines = _values("arrow.spine", args.spines, "in/1000") or tune.SPINES
    heads = _values("arrow.head_mass", args.head_masses, "kg")
    buttons = _values("grip.button_stiffness", args.button_stiffness, "N/m")
    study = tune.run_study(args.case, args.out, spines, heads, buttons, chart=not args.no_chart,
                           workers=args.workers, progress=progress, arrows=args.arrows)
    command = shlex.join(["paradox", "tune", args.case, "--out", args.out]
                         + (["--spines", *args.spines] if args.spines else [])
                         + (["--head-masses", *args.head_masses] if args.head_masses else [])
                         + (["--button-stiffness", *args.button_stiffness]
                            if args.button_stiffness else [])
                         + (["--no-chart"] if args.no_chart else [])
                         + (["--arrows"] if args.arrows else []))
    out = write_tune(study, args.out, command)
    for rec in study.recommendations:
        given = ", ".join(f"{k} = {v:.6g}" for k, v in rec.items() if "." in k)
        print(f"spine of {args.case}{' at ' + given if given else ''}: {rec['reason']}")
    print(f"wrote {out}/index.md")


# -- the parser --------------------------------------------------------------------------------
def _case_argument(p, default: str | None = None) -> None:
    if default is None:
        p.add_argument("case", help="preset name or TOML file")
    else:
        p.add_argument("case", nargs="?", default=default,
                       help=f"preset name or TOML file (default {default})")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a case value (repeatable), e.g. arrow.bending_stiffness=2.09")


def _force_argument(p) -> None:
    p.add_argument("--force", action="store_true",
                   help="run a resolution that does not resolve the finger release, the "
                        "button's contact oscillation or the first bending modes (refused "
                        "otherwise); the warning goes into summary.json")


def _workers_argument(p) -> None:
    p.add_argument("--workers", type=int, default=None,
                   help="worker processes (default: os.cpu_count())")


def add_run(sub) -> None:
    p = sub.add_parser("run", help="solve a case and write a result directory")
    _case_argument(p)
    p.add_argument("--model", required=True, choices=list(registry.MODELS))
    p.add_argument("--out", required=True, help="result directory to write")
    p.add_argument("--opt", action="append", default=[], metavar="KEY=VALUE",
                   help="resolution or solver option for the model (repeatable)")
    p.add_argument("--no-figures", action="store_true",
                   help="write the data files only, no overview.png (matplotlib is then not "
                        "loaded)")
    _force_argument(p)
    p.set_defaults(func=cmd_run)


def add_report(sub) -> None:
    p = sub.add_parser("report", help="solve with several models and compare")
    _case_argument(p, DEFAULT_CASE)
    p.add_argument("--out", default="report", help="report directory (default report/)")
    p.add_argument("--convergence", choices=("quick", "full", "off"), default="quick",
                   help="the convergence study of fd and exudyn (and mujoco where it is one of "
                        "the report's models) joins the report (default quick)")
    p.add_argument("--contact", choices=("quick", "full", "off"), default="quick",
                   help="the contact-model comparison (paradox contact) joins the report "
                        "(default quick)")
    p.add_argument("--bows", choices=("both", "off"), default="both",
                   help="the seed's claims with both bows: FD on the case with its own bow and "
                        "with the modern recurve's E(D) (or the linear bow), Figs 9, 10 (default "
                        "both)")
    p.add_argument("--verification", choices=("quick", "full", "off"), default="quick",
                   help="code verification computed in the run: manufactured-solution orders, "
                        "eigenfrequencies, Pekalski's exact solution, energy balance, mirror "
                        "test (default quick, a few seconds; full: the standalone tests' "
                        "sequences)")
    p.add_argument("--models", default=None,
                   help="comma-separated models, the first is the reference (default: fd, "
                        "exudyn, mujoco where its package is installed, and pekalski for a case "
                        "of his)")
    p.add_argument("--opt", action="append", default=[], metavar="MODEL.KEY=VALUE",
                   help="option for one model, e.g. fd.n_intervals=80 (repeatable)")
    _force_argument(p)
    p.set_defaults(func=cmd_report)


def add_converge(sub) -> None:
    p = sub.add_parser("converge", help="model-convergence study: observed orders, Richardson "
                       "extrapolates, GCI and the cross-code verdict")
    _case_argument(p)
    p.add_argument("--model", choices=("fd", "exudyn", "mujoco", "both", "all"), default="both",
                   help="one model, fd and exudyn (both, the default) or fd, exudyn and mujoco "
                        "(all: the cross-code verdict for each pair)")
    p.add_argument("--out", required=True, help="study directory to write")
    p.add_argument("--full", action="store_true",
                   help="the full study (6 levels per sequence: FD to 1024 intervals, Exudyn to "
                        "128 elements, both to 1.25e-6 s) instead of the "
                        "quick one (4)")
    p.add_argument("--ratio", type=float, default=2.0, help="refinement ratio (>= 1.3)")
    p.add_argument("--levels", type=int, default=None, help="levels per sequence")
    _workers_argument(p)
    p.set_defaults(func=cmd_converge)


def add_contact(sub) -> None:
    p = sub.add_parser("contact", help="contact-model comparisons at the grip: FD contact models, "
                       "Pekalski's eq 9, Exudyn's buttons, stiffness and preload sweeps")
    _case_argument(p)
    p.add_argument("--out", required=True, help="study directory to write")
    size = p.add_mutually_exclusive_group()
    size.add_argument("--quick", dest="full", action="store_false",
                      help="the quick study (default): 3 circle radii x 3 segment counts, 5 "
                      "stiffnesses, 3 preloads x 2 protrusions")
    size.add_argument("--full", dest="full", action="store_true",
                      help="5 radii x 5 segment counts, 11 stiffnesses, 5 preloads x 4 protrusions")
    p.set_defaults(full=False)
    p.add_argument("--models", default=None,
                   help="comma-separated models among fd, exudyn, mujoco, pekalski (default "
                        "all; mujoco where its package is installed)")
    p.add_argument("--groups", default=None,
                   help="comma-separated groups among fd-contact, pekalski, exudyn-button, "
                        "mujoco-button, stiffness, preload, bilateral-rigid (default all)")
    _workers_argument(p)
    p.add_argument("--opt", action="append", default=[], metavar="MODEL.KEY=VALUE",
                   help="option for every run of one model, e.g. fd.n_intervals=64")
    p.set_defaults(func=cmd_contact)


def add_difference(sub) -> None:
    p = sub.add_parser("difference", help="why FD and Exudyn differ on a case: geometric "
                       "nonlinearity, axial elasticity, discretisation, one at a time")
    _case_argument(p, DEFAULT_CASE)
    p.add_argument("--out", required=True, help="directory for the CSV, text and figure")
    p.add_argument("--scales", default=None,
                   help="three excitation scales 1 > s_mid > s_min (default 1,0.1,0.01)")
    p.add_argument("--stiffening", default=None,
                   help="three EA factors 1 < k1 < k2 < k3 in a constant ratio (default "
                        "4,16,64)")
    p.add_argument("--damping", default=None,
                   help="Exudyn axial damping values [N s] compared with its default "
                        f"{registry.EXUDYN.options['axial_damping'].default:g} (default 10,40)")
    p.add_argument("--no-fine", action="store_true", help="skip the fine-resolution runs")
    p.add_argument("--convergence", default=None, metavar="DIR",
                   help="a paradox converge --model both directory: compare what the nonlinear "
                        "and axial parts leave at the fine levels with its combined U")
    p.set_defaults(func=cmd_difference)


def add_bow(sub) -> None:
    p = sub.add_parser("bow", help="the Exudyn bow of a bow design: static draw, release, the "
                       "force table E(D), figures (seed Fig 6) and a report")
    p.add_argument("case", help="bow design: a shipped name or a TOML file")
    p.add_argument("--out", required=True, help="report directory to write")
    p.add_argument("--opt", action="append", default=[], metavar="KEY=VALUE",
                   help="resolution or solver option of the Exudyn bow (repeatable), e.g. "
                        "n_limb=32")
    p.add_argument("--calibrate", default=None, metavar="KNOB,KNOB,...",
                   help="first calibrate the design to its targets (brace height, draw force, "
                        "stored energy) with these knobs, e.g. string_length,bending_scale,"
                        "root_angle")
    p.set_defaults(func=cmd_bow)


def add_claims(sub) -> None:
    p = sub.add_parser("claims", help="regenerate the README's generated tables from fresh runs "
                       "(or --check them)")
    p.add_argument("names", nargs="*", metavar="NAME",
                   help="claims to rebuild (default all; see --list)")
    p.add_argument("--check", action="store_true",
                   help="rebuild in memory and exit 1 listing every claim whose numbers differ "
                        "from the README by more than one unit in the last printed digit")
    p.add_argument("--cheap", action="store_true",
                   help="only the claims from runs of a few seconds (not the studies)")
    p.add_argument("--list", action="store_true", help="list the claims and exit")
    p.add_argument("--readme", default=None, help="the README to read and write (default: the "
                   "source checkout's)")
    p.set_defaults(func=cmd_claims)


def cmd_claims(args) -> None:
    """``paradox claims``: rebuild or check the README's generated regions."""
    from pathlib import Path

    from comparisons.report import claims

    if args.list:
        for name, claim in claims.CLAIMS.items():
            print(f"{name:<12} {claim.cost:<6} {claim.shows}")
        return
    names = list(args.names) or [n for n, c in claims.CLAIMS.items()
                                 if c.cost == "cheap" or not args.cheap]
    readme = Path(args.readme) if args.readme else claims.README
    if not readme.is_file():
        raise OptionError(f"--readme {readme}: no such file")
    if not args.check:
        print(f"rebuilt {', '.join(claims.update(names, readme, progress))} in {readme}")
        return
    found = {n: d for n, d in claims.check(names, readme, progress).items() if d}
    for name, items in found.items():
        print(f"{name}: " + "; ".join(items))
    if found:
        raise SystemExit(1)
    print(f"the README holds: {', '.join(names)}")


def add_sweep(sub) -> None:
    p = sub.add_parser("sweep", help="a design-space sweep (grid, lhs, morris, sobol) of a "
                       "spec's varied case keys, with the sensitivity; continues a stopped sweep")
    p.add_argument("spec", help="sweep spec (TOML: [sweep], [vary], [set], [options.MODEL])")
    p.add_argument("--out", required=True, help="sweep directory to write")
    p.add_argument("--executor", choices=("processes", "threads", "dask"), default="processes",
                   help="where the runs go: local processes (default), threads, or dask "
                        "(a LocalCluster, or the cluster at --scheduler)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="a running dask scheduler, e.g. tcp://10.0.0.1:8786 (--executor dask)")
    p.add_argument("--workers", type=int, default=None,
                   help="worker processes or threads (default: os.cpu_count())")
    p.set_defaults(func=cmd_sweep)


def add_tune(sub) -> None:
    p = sub.add_parser("tune", help="the spine study: per spine the archer's quantities, "
                       "Kooi's criterion, the recommended spine range and a spine chart")
    _case_argument(p)
    p.add_argument("--out", required=True, help="tune directory to write")
    p.add_argument("--spines", nargs="+", metavar="S",
                   help="static spines [in/1000] (default 500 to 1500 by 50)")
    p.add_argument("--head-masses", nargs="+", metavar="M",
                   help='head masses, SI or with a unit ("70 gr"), crossed with the spines')
    p.add_argument("--button-stiffness", nargs="+", metavar="K",
                   help='button stiffnesses, N/m or with a unit, crossed with the spines')
    p.add_argument("--no-chart", action="store_true", help="skip the spine chart (325 runs)")
    p.add_argument("--arrows", action="store_true", help="also the seed's soft, standard and "
                   "stiff arrows with both bows: the nock's quiet time before t_l, Pękalski's "
                   "scaled paths")
    p.add_argument("--workers", type=int, default=None,
                   help="worker processes (default: os.cpu_count())")
    p.set_defaults(func=cmd_tune)


def cmd_shot(args) -> None:
    """``paradox shot``: the whole shot in one Exudyn system against the decoupled chain."""
    import csv
    import json

    from bowarrow.case_file import load_case
    from bowarrow.result import write_directory
    from comparisons.studies import shot as study
    from multibody.shot import check_options, shot

    case = load_case(args.case, args.set)
    options = parse_options(args.opt)
    check_options(options)
    progress(f"the whole shot of {case.name} ...")
    run = shot(case, **options)
    progress("the decoupled chain (the case's E(D) into the FD reference) ...")
    reference = registry.get("fd").solve_function()(case)
    summary = study.compare(run.result, run.columns, reference)

    def fill(tmp):
        run.result.write(tmp / "shot")
        reference.write(tmp / "fd")
        with open(tmp / "shot.csv", "w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(run.columns)
            writer.writerows(zip(*run.columns.values()))
        (tmp / "shot.json").write_text(json.dumps(summary, indent=2, default=float) + "\n")

    out = write_directory(args.out, fill, "shot.json")
    for name, (a, b, d) in summary["quantities"].items():
        print(f"{name:16s} shot {a:12.6g}  fd {b:12.6g}  difference {d:+.4g}")
    k = summary["stiffness"]
    print(f"lateral stiffness at the nock 2T/L: {k['k_tension_t0_N_per_m']:.4g} N/m at t = 0, "
          f"{k['k_tension_t_l_N_per_m']:.4g} at t_l, mean {k['k_tension_mean_N_per_m']:.4g}; "
          f"-F/y quartiles {', '.join(f'{x:.4g}' for x in k['k_eff_quartiles_N_per_m'])}; "
          f"the seed's k_ys eta_b {k['seed_k_n_N_per_m']:.4g} N/m")
    print(f"wrote {out}/ ({run.result.wall_time:.1f} s for the shot)")


def add_shot(sub) -> None:
    p = sub.add_parser("shot", help="the whole shot in one Exudyn system (bow, 3D string, arrow) "
                       "against the decoupled chain (the case's E(D) into the FD reference)")
    _case_argument(p)
    p.add_argument("--out", required=True, help="directory to write")
    p.add_argument("--opt", action="append", default=[], metavar="KEY=VALUE",
                   help="option of the whole shot (repeatable), e.g. bow=straight-validation, "
                        "n_string=16")
    p.set_defaults(func=cmd_shot)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="paradox", description="The archer's paradox: "
                                     "cross-validated arrow-launch models (Kooi 1998).")
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("cases", help="list the shipped presets").set_defaults(func=cmd_cases)
    sub.add_parser("keys", help="list every valid case key").set_defaults(func=cmd_keys)
    p = sub.add_parser("models", help="list the models and their options (defaults, units, "
                       "allowed values)")
    p.add_argument("model", nargs="?", default=None, help="one model (default all)")
    p.set_defaults(func=cmd_models)
    p = sub.add_parser("show", help="show a resolved case")
    _case_argument(p)
    p.set_defaults(func=cmd_show)
    for add in (add_run, add_report, add_converge, add_contact, add_difference, add_bow,
                add_sweep, add_claims, add_tune, add_shot):
        add(sub)
    return parser


def main(argv=None, prog: str = "paradox") -> int:
    """Entry point of the ``paradox`` console script: the exit status (0, 1 a solver failure,
    2 a user's mistake, 130 an interrupt: SIGINT or SIGTERM, see :mod:`bowarrow.interrupt`)."""
    args = build_parser().parse_args(argv)
    interrupt.install()
    try:
        args.func(args)
    except KeyboardInterrupt:
        print(f"{prog}: interrupted; nothing written for the unfinished work", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # the reader of stdout went away (``paradox keys | head``): stop quietly, as cat does
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    except (CaseError, OptionError, FileExistsError) as err:
        print(f"{prog}: error: {err}", file=sys.stderr)
        return 2
    except SolverError as err:
        print(f"{prog}: solver failed: {err}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
