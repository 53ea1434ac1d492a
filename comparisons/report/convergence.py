"""The convergence study's output directory (:mod:`comparisons.studies.convergence`).

:func:`write_study` writes (atomically): ``levels.csv`` (each level's options, status, wall time
and quantities), ``convergence.csv`` (one row per model, sequence and quantity: the triplet and
every GCI field), ``convergence.md`` (tables and the cross-code verdict), ``convergence.json``
(:meth:`~comparisons.studies.convergence.ConvergenceStudy.to_dict`), ``errors.png`` (log-log
error against h with the fitted slopes and the formal order) and ``quantities_<model>.png`` (each
quantity against h with the extrapolate and its GCI band). :func:`section` is the verification
report's section of a study directory.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from bowarrow.result import jsonable, write_directory

from comparisons.report.section import Section
from comparisons.report.tables import digits, model_label, number, write_rows
from comparisons.studies.convergence import (PATH_QUANTITY, QUANTITIES, SEQUENCES,
                                             ConvergenceStudy, finest_record)

#: The file whose presence marks a directory as a convergence study's.
STUDY_MARKER = "convergence.csv"
TITLE = "Convergence and the cross-code verdict"


def write_study(study: ConvergenceStudy, out, figures: bool = True) -> Path:
    """Write the study's directory ``out`` (replaced if it holds an earlier study); returns it."""
    return write_directory(out, lambda tmp: _fill(tmp, study, figures), STUDY_MARKER)


def _fill(directory: Path, study: ConvergenceStudy, figures: bool) -> None:
    write_rows(directory / "levels.csv", study.level_rows())
    write_rows(directory / "convergence.csv", study.convergence_rows())
    (directory / "convergence.md").write_text(markdown(study))
    (directory / "convergence.json").write_text(json.dumps(jsonable(study.to_dict()), indent=1)
                                                + "\n")
    if figures:
        error_figure(study, directory / "errors.png")
        for model in study.models:
            quantity_figure(study, model, directory / f"quantities_{model}.png")


def markdown(study: ConvergenceStudy) -> str:
    """The study as Markdown tables."""
    lines = [f"# Convergence study: {study.case}", "",
             f"Models: {', '.join(study.models)}; ratio {study.ratio:g}; "
             f"{'quick' if study.quick else 'full'} levels; wall time {study.wall_time:.1f} s. "
             "GCI after Celik et al. (2008), J. Fluids Eng. 130, 078001, on the three finest "
             "successful levels of each sequence.", ""]
    failed = [(lv, rec) for lv, rec in study.records.items() if rec["status"] != "ok"]
    lines += ["## Levels", "", "| model | space | step [s] | status | wall [s] |", "|---|---|---|---|---|"]
    for row in study.level_rows():
        lines.append(f"| {row['model']} | {row['space_option']}={row['space']} | {row['step']:.4g} "
                     f"| {row['status']} | {row['wall_time_s']:.2f} |")
    if failed:
        lines += ["", "Failed levels:"] + [f"- {lv.label()}: {rec['message']}" for lv, rec in failed]
    for model, per_seq in study.analyses.items():
        for seq, an in per_seq.items():
            lines += ["", f"## {model}, sequence `{seq}` (formal order "
                      f"{digits(an.get('formal_order'))})", ""]
            if an.get("all_failed"):
                lines += [f"**No estimate: {an['all_failed']}.**", ""]
            lines += [
                      "| quantity | phi1 | p obs | p used | class | phi_ext | e_a21 | GCI21 | U | "
                      "asym. ratio | slope (all) | note |",
                      "|---|---|---|---|---|---|---|---|---|---|---|---|"]
            for name in QUANTITIES:
                res = an["gci"].get(name)
                if res is None:
                    lines.append(f"| {name} | | | | | | | | | | | {an['notes'].get(name, '')} |")
                    continue
                lines.append(
                    f"| {name} [{QUANTITIES[name][0]}] | {digits(res.phi[0], 7)} | {digits(res.p_observed, 3)} "
                    f"| {digits(res.p, 3)}{' (F_s=3)' if res.fallback else ''} | {res.classification} "
                    f"| {digits(res.phi_ext, 7)} | {digits(res.e_a21, 2)} | {digits(res.gci21, 2)} "
                    f"| {digits(res.uncertainty, 2)} | {digits(res.asymptotic_ratio, 3)} "
                    f"| {digits(an['slopes'].get(name), 3)} | {an['notes'].get(name, '')} |")
    for pair, verdicts in study.cross_codes.items():
        a, b = pair.split("-")
        la, lb = model_label(a), model_label(b)
        lines += ["", f"## Cross-code verdict, {la} and {lb} (finest levels)", "",
                  f"Agree when |S_{la} - S_{lb}| <= sqrt(U_{la}^2 + U_{lb}^2); U = max(U_both, "
                  "sqrt(U_grid^2 + U_step^2)). For the nock path, the difference is the RMS of "
                  f"y_{la} - y_{lb}.", "",
                  f"| quantity | S {la} | U {la} | S {lb} | U {lb} | difference | combined U | "
                  "ratio | verdict |", "|---|---|---|---|---|---|---|---|---|"]
        for name, v in verdicts.items():
            lines.append(f"| {name} [{QUANTITIES[name][0]}] | {digits(v[f'S_{a}'], 7)} "
                         f"| {digits(v[f'U_{a}'], 2)} | {digits(v[f'S_{b}'], 7)} "
                         f"| {digits(v[f'U_{b}'], 2)} "
                         f"| {digits(v['difference'], 3)} | {digits(v['combined_U'], 3)} "
                         f"| {digits(v['ratio'], 3)} | {v['verdict']} |")
    return "\n".join(lines) + "\n"


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def error_figure(study: ConvergenceStudy, path: Path) -> None:
    """Log-log |phi_k - phi_ext| / scale against h / h_finest, one panel per model and sequence,
    the formal order drawn dashed; one colour per quantity in every panel and one legend per
    model below its panels (the fitted slopes are ``convergence.csv``'s ``fitted_slope``). The
    scale is |phi_ext| (the nock-path RMS: the finest level's peak |y_nock|). Drawn 9 in wide,
    the report's page width, fonts of 9 pt and more."""
    import matplotlib.ticker

    plt = _pyplot()
    models = study.models
    colours = {name: f"C{k % 10}" for k, name in enumerate(QUANTITIES)}
    markers = {name: "os^"[k // 10] for k, name in enumerate(QUANTITIES)}
    fig = plt.figure(figsize=(9, 3.9 * len(models)), constrained_layout=True)
    rows = fig.subfigures(len(models), 1, squeeze=False)[:, 0]
    for model, row in zip(models, rows):
        axes = row.subplots(1, len(SEQUENCES), sharey=True)
        handles = {}
        for ax, seq in zip(axes, SEQUENCES):
            an = study.analyses[model][seq]
            finest = finest_record(an, study.records)
            peak = float(np.max(np.abs(finest["y_nock"]))) if finest else math.nan
            hs = sorted(m["h"] for m in an["levels"])
            h0 = hs[0] if hs else 1.0
            anchor = None
            for name in QUANTITIES:
                res = an["gci"].get(name)
                if res is None:
                    continue
                scale = peak if name == PATH_QUANTITY else abs(res.phi_ext)
                pts = [(h / h0, abs(v - res.phi_ext) / scale) for h, v in an["values"][name]
                       if math.isfinite(v) and v != res.phi_ext and scale > 0]
                if len(pts) < 2:
                    continue
                h, err = np.array(sorted(pts)).T
                line, = ax.loglog(h, err, marker=markers[name], ls="-", ms=3.5, lw=1.2,
                                  color=colours[name], label=name)
                handles[name] = line
                anchor = anchor or (h[-1], err[-1])
            p = an.get("formal_order")
            if anchor and p:
                x = np.array(hs) / h0
                handles[f"formal order {p:g}"], = ax.loglog(
                    x, anchor[1] * (x / anchor[0]) ** p, color="k", lw=1.2,
                    ls={2: "--", 4: "-."}.get(p, ":"), label=f"formal order {p:g}")
            finest_text = (f"N = {round(1 / h0)}" if seq == "grid" else f"dt = {h0 * 1e3:g} ms")
            ax.set_title(f"{model}, {seq} (finest {finest_text})", fontsize=9.5)
            ax.set_xlabel("h / h_finest", fontsize=9.5)
            ax.minorticks_off()
            ticks = [x for x in (np.array(hs) / h0) if x > 0]
            if ticks:
                ax.set_xticks(ticks)
                ax.xaxis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
            ax.tick_params(labelsize=9)
            ax.grid(True, which="major", alpha=0.3)
        axes[0].set_ylabel("|phi − phi_ext| / scale", fontsize=9.5)
        if handles:
            row.legend(handles.values(), handles.keys(), loc="outside lower center", ncols=5,
                       fontsize=9, frameon=False)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def quantity_figure(study: ConvergenceStudy, model: str, path: Path) -> None:
    """Each quantity against h for each sequence of a model, with the Richardson extrapolate
    (dotted) and the band phi_1 +- U of the finest solution (shaded)."""
    plt = _pyplot()
    names = list(QUANTITIES)
    fig, axes = plt.subplots(2, 4, figsize=(18, 7.5))
    for ax, name in zip(axes.flat, names):
        for k, seq in enumerate(SEQUENCES):
            an = study.analyses[model][seq]
            pts = [(h, v) for h, v in an["values"].get(name, []) if math.isfinite(v)]
            if not pts:
                continue
            h, v = np.array(sorted(pts)).T
            x = h / h[0]                                   # sequences share the finest level
            colour = f"C{k}"
            ax.semilogx(x, v, "o-", ms=3, color=colour, label=seq)
            res = an["gci"].get(name)
            if res is not None:
                ax.axhline(res.phi_ext, color=colour, ls=":", lw=1)
                ax.fill_between([x[0], x[-1]], res.phi[0] - res.uncertainty,
                                res.phi[0] + res.uncertainty, color=colour, alpha=0.15)
        ax.set_title(f"{name} [{QUANTITIES[name][0]}]", fontsize=9)
        ax.set_xlabel("h / h_finest")
        ax.grid(True, which="both", alpha=0.3)
        if ax.has_data():
            ax.legend(fontsize=6)
    fig.suptitle(f"{model} on {study.case}: quantities, extrapolates (dotted), GCI bands")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def pair_table(pair: str, verdicts: dict, heading: bool) -> list[tuple]:
    """The blocks of one pair's cross-code table (``pair`` 'a-b'; a heading naming it with
    ``heading``): S and U of both models, their difference, combined U, ratio, verdict."""
    from comparisons.report.verdict import shown_unit

    a, b = pair.split("-")
    la, lb = model_label(a), model_label(b)
    rows = []
    for name, v in verdicts.items():
        unit, f = shown_unit(name)
        rows.append((name, unit, number(v[f"S_{a}"], scale=f), number(v[f"U_{a}"], ".2g", scale=f),
                     number(v[f"S_{b}"], scale=f), number(v[f"U_{b}"], ".2g", scale=f),
                     number(v["difference"], ".3g", scale=f),
                     number(v["combined_U"], ".3g", scale=f), number(v["ratio"], ".3g"),
                     v["verdict"]))
    table = ("table", ("quantity", "unit", f"S {la} [unit]", f"U {la} [unit]", f"S {lb} [unit]",
                       f"U {lb} [unit]", "difference [unit]", "combined U [unit]", "ratio [1]",
                       "verdict"), rows)
    return [("h", 3, f"{la} against {lb}"), table] if heading else [table]


def section(summary: dict) -> Section:
    """The verification report's section: the cross-code verdict and the error figure of a
    study directory's ``convergence.json`` (``summary``), copied into ``convergence/``."""
    body = [("p", f"{'Quick' if summary['quick'] else 'Full'} study, refinement ratio "
                  f"{summary['ratio']:g}, {len(summary['levels'])} levels in "
                  f"{summary['wall_time']:.1f} s; observed orders, Richardson extrapolates and "
                  "GCI (Celik et al. 2008) per sequence in `convergence/convergence.md` and "
                  "`.csv`. Two codes agree on a quantity when |S_a − S_b| ≤ √(U_a² + U_b²) "
                  "(models: " + ", ".join(model_label(m) for m in summary["models"]) + ").")]
    pairs = summary.get("cross_codes") or (
        {"fd-exudyn": summary["cross_code"]} if summary.get("cross_code") else {})
    for pair, verdicts in pairs.items():
        body += pair_table(pair, verdicts, len(pairs) > 1)
    body.append(("p", "The study runs every model at its default settings: the report's --opt "
                      "do not apply to it."))
    body.append(("figure", "convergence/errors.png", "Error against resolution (h over the "
                                                     "finest h) with the formal orders; the "
                                                     "fitted slopes are in "
                                                     "convergence/convergence.csv"))
    return Section(TITLE, body, figures=["convergence/errors.png"],
                   data_files=["convergence/convergence.csv", "convergence/levels.csv",
                               "convergence/convergence.json"])
