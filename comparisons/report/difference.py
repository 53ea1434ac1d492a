"""The model-difference study's output (:mod:`comparisons.studies.model_difference`): the
printed table, and the directory ``model_difference.csv`` (the decomposition), ``runs.csv`` (every
run's quantities), ``model_difference.md`` (the table) and ``model_difference.png``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from bowarrow.result import write_directory

from comparisons.report.section import Section, Status
from comparisons.report.tables import number, write_rows
from comparisons.studies.model_difference import PATHS, Study, norm_max, rms

#: The file whose presence marks a directory as this study's.
MARKER = "model_difference.csv"


def text(study: Study) -> str:
    """The table printed by the command (differences in % of |FD| or of the path peak)."""
    lines = [f"FD - Exudyn difference on {study.case.name}: Exudyn minus FD at the default "
             f"resolutions, split by cause ({study.key} x {', '.join(map(_g, study.scales))}; "
             f"EA x {', '.join(map(_g, study.stiffening))}; axial damping "
             f"{', '.join(map(_g, study.damping))} N s)"
             f"{'' if study.fine else '; no fine levels'}",
             "values in % of |FD| (paths: RMS / max over the FD path's peak |y|; t_l, t_g, "
             "t_f also in us)", ""]
    head = (f"{'quantity':<12} {'total':>16} {'nonlinear':>16} {'axial (EA)':>16} "
            f"{'discretis.':>16} {'remainder':>16} {_damping_label(study):>16} "
            f"{'at fine res.':>16}"
            f" {'fine-nl-ax':>16} {'/U':>6} {'quad.chk':>8} {'1/EA ord':>8}")
    lines += [head, "-" * len(head)]
    for row in study.rows:
        cells = [_cell(study, row, key) for key in ("total", "nonlinear", "axial",
                                                  "discretisation", "remainder",
                                                  "damping", "total_fine",
                                                  "fine_rest")]
        lines.append(f"{row['quantity']:<12} " + " ".join(f"{c:>16}" for c in cells)
                     + f" {_g(study.against_uncertainty(row)[1]):>6}"
                     + f" {_g(row['quadratic_check']):>8}" f" {_g(row['ea_order']):>8}")
    lines += ["", "fine-nl-ax: the difference at the fine levels less the nonlinear and axial "
              "parts; /U: its magnitude (paths: RMS) over the combined numerical uncertainty "
              "of the convergence study given with --convergence"]
    lines += ["", f"FD linearity: max |FD(s)/s - FD(1)| = {study.fd_linearity:.2g} of the "
              f"peak; FD ignores EA: {'yes' if study.fd_ignores_ea else 'NO'}; "
              f"{len(study.runs)} runs in {study.wall_time:.1f} s"]
    return "\n".join(lines)

def _damping_label(study: Study) -> str:
    return "damping " + "/".join(map(_g, study.damping))

def _cell(study: Study, row, key) -> str:
    if not study.fine and key in ("discretisation", "total_fine", "fine_rest"):
        return ""                                  # --no-fine: not measured
    value = row[key]
    if row["quantity"] in PATHS:
        return (f"{100 * rms(value) / row['scale']:.3f}/"
                f"{100 * norm_max([value]) / row['scale']:.3f}")
    if not math.isfinite(value):
        return ""
    text = f"{100 * value / row['scale']:+.4f}"
    if row["unit"] == "s":
        text += f" ({value * 1e6:+.2f})"
    return text

def write(study: Study, out) -> Path:
    """Write the study's output directory ``out`` atomically (see
    :func:`bowarrow.result.write_directory`: it replaces only an earlier output)."""
    return write_directory(out, lambda tmp: _fill(study, tmp), MARKER)

def _fill(study: Study, out: Path) -> None:
    write_rows(out / MARKER, study.table_rows())
    runs = []
    for (model, scale, k, opts), rec in study.runs.items():
        runs.append({"model": model, "scale": scale, "ea_factor": k,
                     "options": " ".join(f"{a}={b}" for a, b in rec["options"].items()),
                     "wall_time_s": rec["wall_time"]} | rec["values"])
    write_rows(out / "runs.csv", runs)
    (out / "model_difference.md").write_text(f"```text\n{text(study)}\n```\n")
    figure(study, out / "model_difference.png")


def _g(value) -> str:
    return number(value, ".3g", "", finite=True)


def figure(study: Study, path: Path) -> None:
    """Left: the nock-path difference at the case's y_r and its parts over time. Right: the
    relative difference of the lateral quantities against the scale s (|d(s) - d(s_min)| with
    the s^2 slope) -- the nonlinear part's law."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (left, right) = plt.subplots(1, 2, figsize=(13, 4.5))
    t = study.grid() * 1e3
    row = next(r for r in study.rows if r["quantity"] == "nock_path")
    for key, style in (("total", "k-"), ("nonlinear", "C0-"), ("axial", "C1-"),
                       ("discretisation", "C2-"), ("remainder", "C3--")):
        left.plot(t, 1e6 * row[key], style, lw=1, label=key)
    left.set_xlabel("t [ms]")
    left.set_ylabel("y_nock Exudyn - FD [um]")
    left.set_title(f"{study.case.name}: nock-path difference and its parts")
    left.grid(alpha=0.3)
    left.legend(fontsize=7)
    s_min = study.scales[-1]
    scales = np.array(study.scales[:-1])
    for k, name in enumerate(("y_nock_t_l", "y_nock_t_g", "peak_R")):
        base = study.diff(name, study.run("exudyn", s_min))
        ref = abs(study.run("fd", 1.0)["values"][name])
        dev = [abs(study.diff(name, study.run("exudyn", s)) - base) / ref for s in scales]
        right.loglog(scales, dev, "o-", color=f"C{k}", label=name)
    right.loglog(scales, 1e-2 * scales ** 2, "k--", lw=1, label="slope 2")
    right.set_xlabel(f"s = {study.key} / case value")
    right.set_ylabel("|d(s) - d(s_min)| / |FD|")
    right.set_title("nonlinear part against the excitation scale")
    right.grid(True, which="both", alpha=0.3)
    right.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


TITLE = "Why the codes differ"


def section(directory) -> Section:
    """The verification report's section of a model-difference study copied into
    ``difference/`` (``directory``), or of the Status saying why there is none."""
    if isinstance(directory, Status):
        return Section.not_run(TITLE, directory)
    body = [("p", "One cause at a time (`paradox difference`): Exudyn's geometric nonlinearity "
                  "(runs at 1, 0.1 and 0.01 times the finger offset), its axial elasticity "
                  "(EA x 4, 16, extrapolated in 1/EA) and the discretisation (the finest "
                  "convergence levels); the table in `difference/model_difference.md`, every "
                  "number in `difference/model_difference.csv`."),
            ("figure", "difference/model_difference.png",
             "The decomposition of the difference and its nonlinear part against the scale")]
    return Section(TITLE, body, figures=["difference/model_difference.png"],
                   data_files=["difference/model_difference.csv", "difference/runs.csv"])
