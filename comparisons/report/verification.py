"""The verification report: one case solved by several models, compared, written as files.

``paradox report [CASE] --out DIR`` (default ``kooi1998-linear`` into ``report/``) solves the case
with the FD reference and the Exudyn model (and the MuJoCo model where its package is installed,
and Pękalski's model where the case is his), and writes

- ``index.md`` and a self-contained ``index.html`` (figures embedded): a first screen that says
  what was found (the case in one line, the models, the cross-code verdict per quantity and,
  with MuJoCo, per pair of models, the
  seed's claims per model and bow, the code-verification status, the run date, the revision and
  the command), the code-verification checks, the case with units and provenance, the seed's figures with all models overlaid, the differences against the reference
  over time and as a table, the seed's claims per model, the energy balance, and how it was
  computed (methods, resolutions, settings, wall times, versions, git revision, the command);
- ``report.json``: every number of the tables; ``metrics.csv``: the difference table;
- the figures as PNG, each with the CSV of the data it plots;
- ``<model>/``: each model's result directory (see :mod:`bowarrow.result`);
- ``convergence/``: with ``--convergence quick`` (the default) or ``full``, the convergence study
  of FD and Exudyn, and MuJoCo where it solved (:mod:`comparisons.studies.convergence`), whose
  cross-code verdicts join the report (``report.json``'s ``verdict``, FD against Exudyn, and
  ``verdicts``, every pair);
- ``contact/``: with ``--contact quick`` (the default) or ``full``, the contact-model comparison at
  the grip (:mod:`comparisons.studies.contact`), whose main table and figures join the report.
- with ``--bows both`` (the default), the seed's claims with both bows
  (:mod:`comparisons.studies.bow_claims`): the case solved by the FD reference with its own bow
  and with the other (the modern recurve's E(D) of ``kooi1998-modern``, or ``kooi1998-linear``'s
  linear bow for a case with a force table), the seed's Figs 9 and 10 for both
  (``bows_shapes``, ``bows_contact_force`` ``.png`` + ``.csv``), the claims with their numbers
  (``report.json``'s ``bows``), and both runs in ``bows/``;
- with ``--verification quick`` (the default) or ``full``, the code verification
  (:mod:`comparisons.studies.code_verification`: manufactured-solution orders, eigenfrequencies,
  Pękalski's exact solution, energy balance, mirror test), computed in the run
  (``report.json``'s ``code_verification``).

Times are shown in ms in every table and figure; the data files (``metrics.csv``, the figures'
CSVs, ``report.json``) keep SI units.

The documents are composed of :class:`comparisons.report.section.Section` objects
(:func:`sections`), each with its title, status, body, figures and data files; a study that was
not run or failed is its section with a :class:`comparisons.report.section.Status` saying why.
A model that fails (a :class:`bowarrow.errors.SolverError`, or a case it cannot represent) is
listed with its error in "Failed runs", and the report goes on with the others. The directory is
assembled in a temporary sibling and renamed into place when complete.
"""

from __future__ import annotations

import datetime
import json
import shutil
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from bowarrow import models
from bowarrow.case import PARAMETERS
from bowarrow.errors import CaseError, SolverError
from bowarrow.result import ENERGY_COLUMNS, jsonable, write_directory
from comparisons.report import bows as bows_report
from comparisons.report import code_verification as code_report
from comparisons.report import contact as contact_report
from comparisons.report import convergence as convergence_report
from comparisons.report import difference as difference_report
from comparisons.report import figures
from comparisons.report import verdict as verdict_report
from comparisons.report.document import slug, to_html, to_markdown
from comparisons.report.revision import git_revision
from comparisons.report.section import Section, Status, skipped
from comparisons.report.tables import model_label, number, one_line, write_rows
from comparisons.studies import bow_claims
from comparisons.studies.metrics import (
    EVENT_NAMES,
    event_differences,
    path_difference,
    quantity,
    seed_claims,
)

REPORT_MARKER = "report.json"
COMPARED_COLUMNS = ("s", "y_nock", "y_head", "R")
#: The energy of the lateral motion, the scale of the balance residual: the forward kinetic
#: energy, orders of magnitude larger, would hide a residual in the lateral energy.
LATERAL_ENERGY = ("lateral_kinetic", "bending", "string_spring", "button_spring")


@dataclass(frozen=True)
class Failure:
    """A model that did not produce a result: its error's kind and message."""

    kind: str
    message: str


def default_models(case) -> list[str]:
    """FD and Exudyn, MuJoCo where its package (the ``mujoco`` extra) is installed and it
    represents the case, and Pękalski's model where the case is within his."""
    import importlib.util

    mujoco = importlib.util.find_spec("mujoco") is not None and models.MUJOCO.represents(case)
    return (["fd", "exudyn"] + (["mujoco"] if mujoco else [])
            + (["pekalski"] if models.PEKALSKI.represents(case) else []))


def solve_models(case, solvers: dict, options=None, progress=print) -> dict:
    """Solve ``case`` with each {name: solve}; returns {name: Result or Failure}."""
    options = options or {}
    results = {}
    for k, (name, solve) in enumerate(solvers.items(), start=1):
        progress(f"[{k}/{len(solvers)}] {name} on {case.name} ...")
        start = time.perf_counter()
        try:
            results[name] = solve(case, **options.get(name, {}))
            progress(f"      done in {time.perf_counter() - start:.2f} s: "
                     f"{reached(results[name])}")
        except (SolverError, CaseError) as err:
            kind = "solver failed" if isinstance(err, SolverError) else "case not representable"
            results[name] = Failure(kind, str(err))
            progress(f"      FAILED ({kind}): {err}")
    return results


def reached(result) -> str:
    """A result's progress line in one unit for every model: the end time [ms], the steps, the
    contact intervals and the peak |R| (solvers word their own messages differently)."""
    steps = result.counters.get("steps")
    parts = [f"reached t = {result.t[-1] * 1e3:.4f} ms"
             + (f" in {steps} steps" if steps is not None else "")]
    if result.events.get("contact_intervals") is not None:
        parts.append(f"{len(result.events['contact_intervals'])} contact interval(s)")
    peak = quantity(result, "peak_R")
    if peak is not None and np.isfinite(peak):
        parts.append(f"peak |R| = {peak:.4g} N")
    return "; ".join(parts)


def compare_results(results: dict, case) -> dict:
    """Differences against the first successful model, energy residuals, claims, failures.

    With no successful model the report holds the case and the failures only."""
    ok = {n: r for n, r in results.items() if not isinstance(r, Failure)}
    names = list(ok)
    reference = ok[names[0]] if ok else None
    report = {"case": case.name, "reference": names[0] if ok else None, "models": {},
              "failed": {n: {"kind": f.kind, "error": f.message}
                         for n, f in results.items() if isinstance(f, Failure)}}
    for name, result in ok.items():
        entry = {
            "method": result.method, "resolution": result.resolution, "settings": result.settings,
            "counters": result.counters, "wall_time_s": result.wall_time,
            "message": result.message, "versions": result.versions,
            "events": {k: result.events.get(k) for k in EVENT_NAMES}
            | {"contact_intervals": result.events["contact_intervals"]},
            "exit_speed": quantity(result, "exit_speed"), "peak_R": quantity(result, "peak_R"),
            "seed_claims": seed_claims(result),
        }
        if result.energy is not None:
            residual = result.energy_residual()
            lateral = sum(result.energy.get(k, 0 * residual) for k in LATERAL_ENERGY)
            scale = float(np.max(np.abs(lateral)))
            entry["energy_residual_max_J"] = float(np.max(np.abs(residual)))
            entry["energy_residual_rel_lateral"] = (float(np.max(np.abs(residual))) / scale
                                                    if scale > 0 else None)
            entry["energy_terms_missing"] = [k for k in ENERGY_COLUMNS if k not in result.energy]
            entry["energy_note"] = result.settings.get("energy_note")
        if name != names[0]:
            entry["vs_reference"] = {
                "events": event_differences(reference, result),
                "paths": {c: path_difference(reference, result, c) for c in COMPARED_COLUMNS},
            }
        report["models"][name] = entry
    return report


def write_report(results: dict, out: str | Path, command: str = "",
                 convergence: Path | Status | None = None, *, case=None,
                 contact: Path | Status | None = None, bows: dict | Status | None = None,
                 difference: Path | Status | None = None,
                 verdict: dict | Status | None = None,
                 verification=None) -> Path:
    """Write the report directory ``out`` (see the module docstring); returns its path.

    ``convergence`` is a study directory (:func:`comparisons.report.convergence.write_study`),
    copied into ``out/convergence/``, whose cross-code verdict joins the report; ``contact`` a
    contact study directory (:func:`comparisons.report.contact.write_study`), copied into
    ``out/contact/``; ``bows`` is {bow: Result} of
    :func:`comparisons.studies.bow_claims.solve_bows`. In place of each, a
    :class:`comparisons.report.section.Status` says why there is none (failed or skipped; None:
    skipped, none was asked for). ``difference`` is a model-difference study directory
    (:func:`comparisons.report.difference.write`), copied into ``out/difference/``, and
    ``verdict`` the three-class verdict (:func:`comparisons.studies.verdict.three_class`),
    the report's second section and ``report.json``'s ``verdict``. ``verification`` is a
    :class:`comparisons.studies.code_verification.CodeVerification` (or the Status saying why
    there is none; None: skipped), ``report.json``'s ``code_verification``. ``case`` (default:
    the first result's) is needed when every model failed.
    """
    ok = {n: r for n, r in results.items() if not isinstance(r, Failure)}
    case = case if case is not None else next(iter(ok.values())).case
    report = compare_results(results, case)
    report["command"] = command
    report["git_revision"] = git_revision()
    report["run_date"] = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
    verification = skipped("no code verification was asked for") if verification is None \
        else verification
    if not isinstance(verification, Status):
        report["code_verification"] = verification.as_dict()
    convergence = skipped("no study was asked for") if convergence is None else convergence
    contact = skipped("no study was asked for") if contact is None else contact
    bows = skipped("no run was asked for") if bows is None else bows
    difference = skipped("no study was asked for") if difference is None else difference
    verdict = skipped("no convergence study was asked for") if verdict is None else verdict
    if not isinstance(verdict, Status):
        report["verdict"] = verdict
        report["verdicts"] = other_pairs(convergence, verdict)
    report["bows"] = (bow_claims.summary(bows) if not isinstance(bows, Status) else
                      {bows.state: bows.reason})

    def fill(directory: Path) -> None:
        for name, result in ok.items():
            result.write(directory / name, figure=False)      # the report shows its own
        for name, study in (("convergence", convergence), ("contact", contact),
                            ("difference", difference)):
            if not isinstance(study, Status):
                shutil.copytree(study, directory / name)
        shown = {
            "shapes": figures.shapes(ok, directory),
            "contact": figures.time_series(ok, directory, "contact_force", ("R",), "N", 1.0),
            "paths": figures.time_series(ok, directory, "paths", ("y_nock", "y_head"), "mm", 1e3),
            "differences": figures.differences(ok, directory),
            "energy": figures.energy(ok, directory),
        } if ok else None
        rows = metric_rows(report)
        write_rows(directory / "metrics.csv", rows, METRIC_HEADER)
        (directory / "report.json").write_text(json.dumps(jsonable(report), indent=2) + "\n")
        studies = study_sections(directory, convergence, contact, bows, report)
        studies["verdict"] = verdict_report.section(verdict, not isinstance(difference, Status),
                                                    report.get("verdicts"))
        studies["difference"] = difference_report.section(difference)
        studies["code_verification"] = code_report.section(
            report.get("code_verification", verification))
        parts = sections(report, case, shown, rows, studies, verification)
        blocks = [("section", "summary" if k == 0 else slug(part.title), part.blocks())
                  for k, part in enumerate(parts)]
        (directory / "index.md").write_text(to_markdown(blocks))
        (directory / "index.html").write_text(to_html(blocks, directory,
                                                      f"Verification report: {report['case']}"))

    return write_directory(out, fill, REPORT_MARKER)


def other_pairs(convergence, verdict: dict) -> dict:
    """{pair name: three-class verdict} of every pair of the convergence study (directory
    ``convergence``): FD-Exudyn's the given ``verdict`` (with its decomposition), the others
    (FD-MuJoCo, Exudyn-MuJoCo) from its parts (:func:`comparisons.studies.verdict.pair_verdicts`)."""
    from comparisons.studies.verdict import pair_verdicts

    if isinstance(convergence, Status):
        return {"fd-exudyn": verdict}
    pairs = json.loads((Path(convergence) / "convergence.json").read_text()).get("cross_codes")
    return pair_verdicts(pairs or {}, verdict)


def study_sections(directory: Path, convergence, contact, bows, report: dict) -> dict:
    """The sections of the studies that join the report: {name: Section}, each from the
    study's directory copied into ``directory`` or its :class:`Status`."""
    def from_json(path, render, title, status):
        if isinstance(status, Status):
            return Section.not_run(title, status)
        return render(json.loads((directory / path).read_text()))

    return {
        "convergence": from_json("convergence/convergence.json", convergence_report.section,
                                 convergence_report.TITLE, convergence),
        "contact": from_json("contact/contact.json", contact_report.section,
                             contact_report.TITLE, contact),
        "bows": (Section.not_run(bows_report.TITLE, bows) if isinstance(bows, Status) else
                 bows_report.section(report["bows"], bows_report.write_figures(bows, directory))),
    }


METRIC_HEADER = ("model", "quantity", "unit", "model value", "reference value", "difference",
                 "max abs", "rms", "max / peak", "rms / peak")


#: The difference table's header as shown (the values in the row's unit).
METRIC_HEADER_SHOWN = ("model", "quantity", "unit", "model value [unit]",
                       "reference value [unit]", "difference [unit]", "max abs [unit]",
                       "rms [unit]", "max / peak [%]", "rms / peak [%]")


def metric_rows(report: dict, time_unit: str = "s") -> list[list[str]]:
    """The difference table (strings as printed; the raw numbers are in report.json), times in
    ``time_unit``: s (``metrics.csv``) or ms (the table shown)."""
    t_scale = {"s": 1.0, "ms": 1e3}[time_unit]
    ref_name = report["reference"]
    if ref_name is None:
        return []
    ref = report["models"][ref_name]
    rows = []
    for name, m in report["models"].items():
        vs = m.get("vs_reference")
        if vs is None:
            continue
        for key in EVENT_NAMES:
            rows.append([name, key, time_unit, number(m["events"][key], scale=t_scale),
                         number(ref["events"][key], scale=t_scale),
                         number(vs["events"][key], ".3g", scale=t_scale), "", "", "", ""])
        for key, unit in (("exit_speed", "m/s"), ("peak_R", "N")):
            rows.append([name, key, unit, number(m[key]), number(ref[key]),
                         number(vs["events"][key], ".3g"), "", "", "", ""])
        n_ref, n_oth = vs["events"]["contact_intervals"]
        rows.append([name, "contact intervals", "", str(n_oth), str(n_ref), str(n_oth - n_ref),
                     "", "", "", ""])
        for column, d in vs["paths"].items():
            unit = {"R": "N"}.get(column, "m")
            rows.append([name, column, unit, "", "", "", number(d["max_abs"], ".3g"),
                         number(d["rms"], ".3g"), number(d["max_rel"], ".2%"),
                         number(d["rms_rel"], ".2%")])
    return rows


SEED_DECISIONS = (
    "**EI**: Table 1 prints 0.209 N·m²; the printed tube (d = 6.75 mm, g = 0.356 mm) of aluminium "
    "(E = 71 GPa) gives 2.60 N·m², twelve times more. The presets derive EI from the geometry; "
    "the printed value is the preset `table1-as-printed` (the arrow then buckles).",
    "**Masses**: m_n = 0.004 kg cannot fit m_s = 0.0185 kg; m_s is used as printed, and "
    "m_s − ρA l − m_g moves with the nock axially only.",
    "**Draw length and overhang**: l_n = l − l_g; a case gives one of them.",
    "**Signs**: +Y toward the riser; the button at (l_n, 0) pushes toward −Y only; the fingers "
    "move the nock toward −Y by y_r over s_r of travel on a straight path.",
)


CLAIMS_TITLE = "The seed's claims (observed, not tuned toward)"


def sections(report: dict, case, shown: dict | None, rows, studies: dict,
             verification=None) -> list[Section]:
    """The report's sections in order; ``studies`` the sections of :func:`study_sections`
    (the convergence study's joins only a report with a successful model). The first is the
    summary (:func:`summary_section`), the first screen."""
    models = report["models"]
    parts = [summary_section(report, case, verification)]
    if models:
        parts.append(studies["verdict"])
    if "code_verification" in studies:
        parts.append(studies["code_verification"])
    if report["failed"]:
        parts.append(Section("Failed runs", [
            ("p", f"**`{name}` FAILED ({f['kind']})**: {f['error']}")
            for name, f in report["failed"].items()]))
    parts.append(case_section(case))
    if models:
        parts += [figures_section(shown), events_section(models)]
        if shown["differences"]:
            parts.append(Section(f"Differences against `{report['reference']}`", [
                ("figure", shown["differences"], f"Each model minus `{report['reference']}` "
                                                 "over time"),
                ("table", METRIC_HEADER_SHOWN, metric_rows(report, "ms"))],
                figures=[shown["differences"]], data_files=["differences.csv", "metrics.csv"]))
        parts.append(claims_section(models))
    parts.append(studies["bows"])
    if models:
        if shown["energy"]:
            parts.append(energy_section(models, shown["energy"]))
        parts += [studies["convergence"], studies["difference"]]
    parts.append(studies["contact"])
    if models:
        parts.append(computed_section(report))
    return parts


def summary_section(report: dict, case, verification=None) -> Section:
    """The first screen: the case in one line, the models, the code-verification status, the
    cross-code verdict per quantity (its three classes), the seed's claims per model and bow, the
    run date, the revision and the command that reproduces the report."""
    from comparisons.studies.verdict import CLASSES

    names = list(report["models"])
    failed_names = list(report["failed"])
    models = ", ".join([f"`{n}`" + (" (reference)" if n == report["reference"] else "")
                        for n in names] + [f"`{n}` (FAILED)" for n in failed_names])
    code = (code_report.status_line(report["code_verification"])
            if "code_verification" in report else
            code_report.status_line(verification if isinstance(verification, Status)
                                    else skipped("")))
    rows = [("case", f"`{case.name}`: {one_line(case.description)}"), ("models", models),
            ("code verification", code)]
    verdicts = report.get("verdict")
    if verdicts:
        from comparisons.report.verdict import summary_line

        rows.append(("cross-code verdict (FD against Exudyn)", summary_line(verdicts)))
        for verdict in CLASSES:
            found = [q for q, v in verdicts.items() if v["verdict"] == verdict]
            if found:
                rows.append((f"— {verdict}", ", ".join(found)))
        rows += pair_rows(report.get("verdicts") or {})
    else:
        rows.append(("cross-code verdict (FD against Exudyn)",
                     "not run (it needs the convergence study of fd and exudyn)"))
    date = datetime.datetime.fromisoformat(report["run_date"]).strftime("%Y-%m-%d %H:%M UTC")
    rows += [("run", f"{date}, revision `{report['git_revision']}`"),
             ("reproduce", f"`{report['command'] or 'paradox report ' + case.name}`")]
    body = [("table", ("", ""), rows)]
    claims = claims_summary(report)
    if claims:
        body.append(("table", ("the seed's claim (yes: it holds)", *claims[0]), claims[1]))
    return Section(f"Verification report: {case.name}", body, level=1,
                   data_files=["report.json"])


def pair_rows(verdicts: dict) -> list[tuple]:
    """The first screen's rows of the pairs beside FD-Exudyn (one line each: its counts and the
    quantities that disagree) and of the quantities on which the two engines agree with each
    other and differ from FD, with the model difference that explains it."""
    from comparisons.report.verdict import PAIR_REMOVED, summary_line
    from comparisons.studies.verdict import (
        DISAGREE,
        ENGINES_EXPLANATION,
        EXPLAINED,
        engines_against_reference,
    )

    rows = []
    for pair, found in verdicts.items():
        if pair == "fd-exudyn":
            continue
        a, b = (model_label(m) for m in pair.split("-"))
        off = [q for q, v in found.items() if v["verdict"] == DISAGREE]
        removed = pair in PAIR_REMOVED and any(v["verdict"] == EXPLAINED for v in found.values())
        rows.append((f"cross-code verdict ({a} against {b})", summary_line(found)
                     + (f" (removed: {PAIR_REMOVED[pair]})" if removed else "")
                     + (f"; {DISAGREE}: {', '.join(off)}" if off else "")))
    explained = engines_against_reference(verdicts)
    if explained:
        larger = "; ".join(f"{q}: {part}" for q, part in explained.items() if part)
        rows.append(("the engines agree, FD differs", f"{', '.join(explained)}: "
                     f"{ENGINES_EXPLANATION}"
                     + (f" (the larger part of the FD–Exudyn difference: {larger})"
                        if larger else "")))
    return rows


def claims_summary(report: dict):
    """(columns, rows) of the seed's claims, yes/no per model (the case's bow) and per bow (FD
    with the other bow of the both-bows runs); None without a model."""
    from comparisons.report.bows import CLAIMS

    columns, answers = [], []
    for name, m in report["models"].items():
        columns.append(f"{name}, the case's bow")
        answers.append({k: v["holds"] for k, v in m["seed_claims"].items()})
    bows = report.get("bows") or {}
    for label, b in list(bows.items())[1:]:
        if isinstance(b, dict) and "claims" in b:
            columns.append(f"{b.get('model', 'fd')}, {label}")
            answers.append({k: v["holds"] for k, v in b["claims"].items()})
    if not columns:
        return None
    word = {True: "yes", False: "no", None: "—"}
    return columns, [(text, *(word[a.get(key)] for a in answers)) for key, text in CLAIMS.items()]


def case_section(case) -> Section:
    """The case's values with units and sources, the derived values, the seed's misprints."""
    return Section("The case", [
        ("table", ("key", "value", "unit", "source"),
         [(k, _value(v), PARAMETERS[k].unit or "", case.provenance.get(k, ""))
          for k, v in case.values.items() if not k.startswith("case.")]),
        ("table", ("derived", "value", "unit", "how"),
         [(k, f"{v:.6g}", u, how) for k, (v, u, how) in case.derived().items()
          if k not in case.values]),
        ("h", 3, "The seed's misprints and what was chosen"),
        ("list", list(SEED_DECISIONS))])


def figures_section(shown: dict) -> Section:
    """The seed's Figs 1, 8, 10 and 11 with every model overlaid."""
    captions = (("shapes", "Arrow shapes every 2 ms until t_g in the bow-fixed frame "
                           "(seed Figs 1, 8), coloured by time (colour bar and labels in ms); "
                           "the reference wide and light, the other models dashed on top; the "
                           "dotted line is the grip, the grey line the median plane y = 0"),
                ("contact", "Contact force R(t) with t_r, t_f, t_l, t_g (seed Fig 10)"),
                ("paths", "Nock path (seed Fig 11) and head path"))
    return Section("The seed's figures, all models overlaid",
                   [("figure", shown[key], caption) for key, caption in captions],
                   figures=[shown[key] for key, _ in captions],
                   data_files=[shown[key].replace(".png", ".csv") for key, _ in captions])


def events_section(models: dict) -> Section:
    """The events, exit speed, peak |R| and contact intervals of every model."""
    def ms(value):
        return number(value * 1e3 if value is not None else None, ".4f")

    return Section("Events", [
        ("table", ("model", *(f"{k} [ms]" for k in EVENT_NAMES), "exit speed [m/s]",
                   "peak |R| [N]",
                   "contact intervals [ms]"),
         [(n, *(ms(m["events"][k]) for k in EVENT_NAMES), number(m["exit_speed"], ".5g"),
           number(m["peak_R"], ".4g"),
           "; ".join(f"[{a * 1e3:.3f}, {c * 1e3:.3f}]"
                     for a, c in m["events"]["contact_intervals"]))
          for n, m in models.items()])])


def claims_section(models: dict) -> Section:
    """The seed's claims per model."""
    verdict = {True: "holds", False: "does not hold", None: "—"}
    return Section(CLAIMS_TITLE, [
        ("table", ("model", "claim", "holds", "numbers"),
         [(n, c.replace("_", " "), verdict[v["holds"]], v["detail"])
          for n, m in models.items() for c, v in m["seed_claims"].items()])])


def energy_section(models: dict, figure: str) -> Section:
    """The energy balance residual of every model with energy terms."""
    return Section("Energy balance", [
        ("figure", figure, "Work supplied minus change of stored energy"),
        ("table", ("model", "max |residual| [J]", "relative to the peak lateral energy",
                   "terms the model lacks"),
         [(n, number(m["energy_residual_max_J"], ".3g"),
           number(m["energy_residual_rel_lateral"], ".3g"),
           (", ".join(m["energy_terms_missing"]) or "none")
           + (f" ({m['energy_note']})" if m.get("energy_note") else ""))
          for n, m in models.items() if "energy_residual_max_J" in m])],
        figures=[figure], data_files=["energy.csv"])


def computed_section(report: dict) -> Section:
    """Methods, resolutions, wall times, settings and versions of every model; the resolution
    and the settings as key–value tables with units (times in ms)."""
    models = report["models"]
    body = [("table", ("model", "method", "formal order (space, time)", "resolution",
                       "wall time [s]", "message"),
             [(n, m["method"].get("name", ""), f"{m['method'].get('order_space')}, "
                                               f"{m['method'].get('order_time')}",
               ", ".join(f"{k} = {v}" + (f" {u}" if u else "")
                         for k, v, u in key_values(m["resolution"])),
               f"{m['wall_time_s']:.2f}", one_line(m["message"]))
              for n, m in models.items()])]
    for n, m in models.items():
        body.append(("h", 3, f"Resolution and settings of `{n}`"))
        body.append(("table", ("key", "value", "unit"),
                     key_values(m["resolution"]) + key_values(m["settings"])))
    versions = next(iter(models.values()))["versions"]
    body.append(("table", ("software", "version"),
                 [*versions.items(), ("git revision of the suite", report["git_revision"])]))
    return Section("How it was computed", body)


#: Units of resolution and setting keys without a unit suffix: (unit shown, scale from SI).
KEY_UNITS = {"h": ("m", 1.0), "dt": ("ms", 1e3), "step": ("ms", 1e3),
             "excitation_amplitude": ("m", 1.0)}
#: Unit suffixes of setting keys: suffix -> (unit shown, scale from SI).
SUFFIX_UNITS = {"_s": ("ms", 1e3), "_Ns": ("N s", 1.0), "_N": ("N", 1.0), "_J": ("J", 1.0),
                "_m": ("m", 1.0)}


def key_values(values: dict, prefix: str = "") -> list[tuple[str, str, str]]:
    """(key, value, unit) rows of a resolution or settings dict, nested dicts flattened with
    dotted keys; a key's unit from :data:`KEY_UNITS` or its suffix (:data:`SUFFIX_UNITS`),
    times converted to ms; no unit: ``""``."""
    rows = []
    for key, value in values.items():
        if isinstance(value, dict):
            rows += key_values(value, f"{prefix}{key}.")
            continue
        unit, scale = KEY_UNITS.get(key, ("", 1.0))
        for suffix, (u, f) in SUFFIX_UNITS.items():
            if not unit and key.endswith(suffix):
                unit, scale = u, f
        if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float)):
            text = one_line(value)
        elif isinstance(value, int) and scale == 1.0:
            text = str(value)
        else:
            text = f"{value * scale:.6g}"
        rows.append((f"{prefix}{key}", text, unit))
    return rows


def _value(v) -> str:
    if isinstance(v, dict):
        return f"table of {len(v['draw_length'])} rows"
    return f"{v:.6g}" if isinstance(v, float) else str(v)
