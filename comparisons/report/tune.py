"""The files of a spine study (:mod:`comparisons.studies.tune`).

A tune directory holds

- ``spine/`` and ``chart/``: the two sweep directories (:mod:`comparisons.report.sweep`: their
  ``sweep.csv``, figures and caches; a study run again continues from them);
- ``tune.csv``: per point of the spine sweep the spine (and head mass, button stiffness), the
  archer's quantities, ``kooi_offset`` = t_cross - t_l, ``kooi_window``, ``kooi``, ``clears``;
- ``recommendation.csv``: per head mass and button stiffness the matched spine, the grid spine
  it stands for (``centre``), the recommended range and the reason;
- ``chart.csv``: the spine chart, per draw weight [lbf] and arrow length [in] the same;
- ``spine.png`` (the quantities against the spine, the recommended range shaded),
  ``chart.png`` (the matched spine against draw weight, one line per arrow length, the ranges as
  bars), ``index.md`` and ``index.html``;
- with the seed's arrow studies: ``arrows.csv`` (per arrow and bow: t_l, T_1, t_l/T_1, the nock's
  quiet times before t_l, k_n y(0, t_l), the scaled path's RMS difference to the standard's) and
  ``arrows.png`` (the scaled nock paths y(0, t)/y_r against t/t_l, one panel per bow).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from bowarrow.result import MANIFEST
from comparisons.report.document import to_html, to_markdown
from comparisons.report.sweep import write_sweep
from comparisons.report.tables import digits, write_rows
from comparisons.studies.tune import KOOI_FRACTION, MIN_CLEARANCE, TuneStudy

#: What a tune directory may hold (anything else there is refused, not overwritten).
FILES = ("spine", "chart", "tune.csv", "recommendation.csv", "chart.csv", "spine.png",
         "chart.png", "arrows.csv", "arrows.png", "index.md", "index.html", MANIFEST)

#: The spine figure's panels: (quantity, label, scale).
PANELS = (("clearance", "clearance [mm]", 1e3), ("gap_t_g", "gap at t_g [mm]", 1e3),
          ("t_f", "t_f and t_l [ms]", 1e3), ("kooi_offset", "t_cross - t_l [ms]", 1e3),
          ("v_nock_lateral_t_g", "nock dy/dt at t_g [m/s]", 1.0),
          ("nock_force_jump_t_l", "k_n y(0, t_l) [N]", 1.0))


def check_tune_directory(out: Path) -> None:
    """Refuse an ``out`` that holds anything but a tune study's files (FileExistsError)."""
    if out.exists():
        foreign = sorted(p.name for p in out.iterdir() if p.name not in FILES)
        if not out.is_dir() or foreign:
            raise FileExistsError(f"{out} holds files a tune study does not write "
                                  f"({', '.join(foreign[:5])}); not overwriting it")


def write_tune(study: TuneStudy, out: str | Path, command: str) -> Path:
    """Write the tune directory ``out`` (module docstring): the sweeps, the tables, the
    figures and the page."""
    out = Path(out)
    check_tune_directory(out)
    for name, found in study.sweeps.items():
        write_sweep(found, out / name, command)
    write_rows(out / "tune.csv", study.rows)
    write_rows(out / "recommendation.csv", study.recommendations)
    figures = [spine_figure(study, out / "spine.png")]
    if study.chart:
        write_rows(out / "chart.csv", study.chart)
        figures.append(chart_figure(study, out / "chart.png"))
    if study.arrows:
        write_rows(out / "arrows.csv", study.arrows["rows"])
        figures.append(arrows_figure(study, out / "arrows.png"))
    blocks = page(study, command, figures) + arrow_blocks(study)
    (out / "index.md").write_text(to_markdown(blocks))
    (out / "index.html").write_text(to_html(blocks, out, "Spine study"))
    return out


def _spine_groups(study: TuneStudy) -> list[tuple[dict, list[dict]]]:
    """(recommendation, its rows sorted by spine) per head mass and button stiffness."""
    out = []
    for rec in study.recommendations:
        keys = [k for k in ("arrow.head_mass", "grip.button_stiffness") if k in rec]
        rows = [r for r in study.rows if all(r[k] == rec[k] for k in keys)]
        out.append((rec, sorted(rows, key=lambda r: r["arrow.spine"])))
    return out


def spine_figure(study: TuneStudy, path: Path) -> str:
    """The quantities of :data:`PANELS` against the spine, one line per head mass and button
    stiffness, the first one's recommended range shaded."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, panels = plt.subplots(2, 3, figsize=(12, 6))
    groups = _spine_groups(study)
    for panel, (name, label, scale) in zip(panels.flat, PANELS):
        for rec, rows in groups:
            spine = [r["arrow.spine"] for r in rows]
            tag = ", ".join(f"{k.split('.')[1]} {digits(v, 3)}" for k, v in rec.items()
                            if "." in k) or "case"
            panel.plot(spine, [r[name] * scale for r in rows], "o-", ms=3, label=tag)
            if name == "t_f":
                panel.plot(spine, [r["t_l"] * scale for r in rows], "k--", lw=1)
        rec = groups[0][0] if groups else {}
        if rec.get("low") is not None:
            panel.axvspan(rec["low"], rec["high"], color="tab:green", alpha=0.15)
        panel.set_xlabel("spine [in/1000]", fontsize=8)
        panel.set_title(label, fontsize=9)
        panel.tick_params(labelsize=7)
    panels.flat[0].axhline(MIN_CLEARANCE * 1e3, color="grey", lw=0.8)
    panels.flat[0].legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path.name


def chart_figure(study: TuneStudy, path: Path) -> str:
    """The spine chart: the matched spine (or its stand-in) against draw weight per arrow
    length, the recommended ranges as error bars."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    lengths = sorted({c["arrow_length_in"] for c in study.chart})
    for k, length in enumerate(lengths):
        cells = sorted((c for c in study.chart if c["arrow_length_in"] == length),
                       key=lambda c: c["draw_weight_lbf"])
        w = np.array([c["draw_weight_lbf"] for c in cells]) + 0.3 * (k - len(lengths) / 2)
        m = np.array([c["matched"] if c["matched"] is not None else math.nan for c in cells])
        ax.plot(w, m, "o-", ms=4, label=f'{length:g} in')
        ranged = [(x, c) for x, c in zip(w, cells) if c["low"] is not None]
        for x, c in ranged:
            ax.plot([x, x], [c["low"], c["high"]], "-", color=f"C{k}", lw=4, alpha=0.4)
    ax.set_xlabel("draw weight [lbf]")
    ax.set_ylabel("spine [in/1000]")
    ax.invert_yaxis()
    ax.legend(title="arrow length", fontsize=7)
    ax.set_title("matched spine (line), recommended range (bars)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path.name


def _range(rec: dict) -> str:
    return "—" if rec["low"] is None else f"{rec['low']:.0f}–{rec['high']:.0f}"


def chart_table(study: TuneStudy) -> tuple[list[str], list[list[str]]]:
    """The chart as a manufacturer prints it: draw weight rows, arrow length columns, each cell
    the recommended range (the matched spine in brackets)."""
    lengths = sorted({c["arrow_length_in"] for c in study.chart})
    weights = sorted({c["draw_weight_lbf"] for c in study.chart})
    cell = {(c["draw_weight_lbf"], c["arrow_length_in"]): c for c in study.chart}
    rows = [[f"{w:g}"] + [f"{_range(cell[w, x])} ({digits(cell[w, x]['matched'], 3)})"
                          if cell[w, x]["matched"] is not None else f"{_range(cell[w, x])}"
                          for x in lengths] for w in weights]
    return ["draw weight [lbf]"] + [f"{x:g} in" for x in lengths], rows


def page(study: TuneStudy, command: str, figures: list[str]) -> list:
    """The blocks of ``index.md`` / ``index.html``."""
    blocks = [("h", 1, f"Spine study of {study.case}"),
              ("p", (f"Command: `{command}`. A spine clears the button if its clearance is "
                     f">= {MIN_CLEARANCE * 1e3:g} mm; it meets Kooi's criterion if the nock "
                     f"crosses the median plane within {KOOI_FRACTION:g} (t_g - t_l) of t_l; "
                     "the matched spine has k_n y(0, t_l) = 0 (comparisons.studies.tune).")),
              ("h", 2, "Recommendation"),
              ("table", ["for", "matched spine", "recommended", "reason"],
               [[", ".join(f"{k} = {digits(v, 4)}" for k, v in rec.items() if "." in k)
                 or "the case", digits(rec["matched"], 4), _range(rec), rec["reason"]]
                for rec in study.recommendations]),
              ("h", 2, "Per spine"),
              ("table", ["spine", "clearance [mm]", "gap t_g [mm]", "t_f [ms]", "t_l [ms]",
                         "t_cross − t_l [ms]", "dy/dt nock t_g [m/s]", "k_n y(0,t_l) [N]",
                         "clears", "Kooi"],
               [[digits(r["arrow.spine"], 4), digits(r["clearance"] * 1e3, 3),
                 digits(r["gap_t_g"] * 1e3, 3), digits(r["t_f"] * 1e3, 4),
                 digits(r["t_l"] * 1e3, 4), digits(r["kooi_offset"] * 1e3, 3),
                 digits(r["v_nock_lateral_t_g"], 3), digits(r["nock_force_jump_t_l"], 3),
                 "yes" if r["clears"] else "no", "yes" if r["kooi"] else "no"]
                for r in study.rows])]
    if study.chart:
        head, rows = chart_table(study)
        blocks += [("h", 2, "Spine chart"),
                   ("p", ("Recommended spine range (matched spine) per draw weight and arrow "
                          "length, at the case's draw length and release.")),
                   ("table", head, rows)]
    blocks.append(("h", 2, "Figures"))
    blocks += [("figure", name, name.removesuffix(".png")) for name in figures]
    return blocks


def arrows_figure(study: TuneStudy, path: Path) -> str:
    """The seed's arrows' scaled nock paths, one panel per bow."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    bows = list(dict.fromkeys(bow for _, bow in study.arrows["paths"]))
    fig, panels = plt.subplots(1, len(bows), figsize=(5 * len(bows), 3.5), squeeze=False)
    for panel, bow in zip(panels[0], bows):
        for (arrow, b), (tau, y) in study.arrows["paths"].items():
            if b == bow:
                panel.plot(tau, y, label=arrow)
        panel.axhline(0, color="grey", lw=0.6)
        panel.set_xlabel("t / t_l")
        panel.set_ylabel("y(0, t) / y_r")
        panel.set_title(f"{bow} bow", fontsize=9)
        panel.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path.name


def arrow_blocks(study: TuneStudy) -> list:
    """The page's section of the seed's arrow studies (none without them)."""
    if not study.arrows:
        return []
    return [("h", 2, "The seed's arrows"),
            ("p", ("Quiet: |y(0, t)| <= 10 % of its largest before t_l; 'ending at t_l' is the "
                   "quiet interval that ends at t_l (Pękalski: long for the standard arrow), "
                   "'longest' the longest in [t_r, t_l]. Collapse: the RMS difference of "
                   "y(0, t)/y_r on t/t_l to the same bow's standard arrow, over its peak.")),
            ("table", ["arrow", "bow", "t_l [ms]", "T_1 [ms]", "t_l/T_1",
                       "quiet ending at t_l [ms]", "longest quiet [ms]", "k_n y(0,t_l) [N]",
                       "collapse"],
             [[r["arrow"], r["bow"], digits(r["t_l"] * 1e3, 4), digits(r["T_1"] * 1e3, 4),
               digits(r["t_l_over_T_1"], 3), digits(r["quiet_ending"] * 1e3, 3),
               digits(r["quiet_longest"] * 1e3, 3), digits(r["nock_force_jump_t_l"], 3),
               digits(r["collapse"], 2)] for r in study.arrows["rows"]])]
