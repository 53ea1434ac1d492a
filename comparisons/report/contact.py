"""The contact study's output directory (:mod:`comparisons.studies.contact`) and its section in
the verification report.

:func:`write_study` writes (atomically): ``contact.csv`` (one row per run, units in the headers),
``contact.json`` (:meth:`~comparisons.studies.contact.ContactStudy.to_dict`), ``contact.md`` (a
table per group, the failures, the bilateral-rigid rate), ``series.csv`` and ``gap.csv`` (R, y_nock
and the gap over time of the runs on ``models.png``, long format, SI; left out, and ``contact.md``
says so, when no such run solved) and the figures of :mod:`comparisons.report.contact_figures`.
:func:`section` is the report's section of a study directory.
"""

from __future__ import annotations

import json
from pathlib import Path

from bowarrow.result import jsonable, write_directory

from comparisons.report import contact_figures
from comparisons.report.section import Section
from comparisons.report.tables import number, one_line, write_rows
from comparisons.studies.contact import BUTTON_GROUPS, GROUPS, ContactStudy

#: The file whose presence marks a directory as a contact study's.
STUDY_MARKER = "contact.csv"
TITLE = "Contact models at the grip"


def write_study(study: ContactStudy, out, figures: bool = True) -> Path:
    """Write the study's directory ``out`` (replaced if it holds an earlier study); returns it."""
    return write_directory(out, lambda tmp: _fill(tmp, study, figures), STUDY_MARKER)


def _n(value, n: int = 4, scale: float = 1.0) -> str:
    return number(value, f".{n}g", "—", scale)


#: contact.csv columns: (header with unit, row key or callable).
def _intervals(v):
    return "; ".join(f"{a:.6g}-{b:.6g}" for a, b in v) if v else ""


def _clear(key):
    return lambda r: (r.get("clearance") or {}).get(key)


CSV_COLUMNS = (
    ("label", "label"), ("groups", lambda r: " ".join(r["groups"])), ("model", "model"),
    ("system", "system"), ("contact", "contact"), ("button", "button"),
    ("k_g [N/m]", "k_g"), ("F_p [N]", "F_p"), ("y_p [m]", "y_p"),
    ("circle_radius [m]", "circle_radius"), ("circle_segments", "circle_segments"),
    ("options", lambda r: json.dumps(jsonable(r["options"]), sort_keys=True)),
    ("status", "status"), ("error", "error"), ("wall_time [s]", "wall_time"),
    ("n_contact_intervals", lambda r: len(r["contact_intervals"]) if "contact_intervals" in r
     else None),
    ("n_appreciable_contacts", lambda r: len(r["appreciable_contacts"])
     if r.get("appreciable_contacts") is not None else None),
    ("appreciable_contacts [s]", lambda r: _intervals(r.get("appreciable_contacts"))),
    ("t_f [s]", "t_f"), ("t_l [s]", "t_l"), ("t_g [s]", "t_g"), ("peak_R [N]", "peak_R"),
    ("impulse_total [N s]", "impulse_total"),
    ("impulse_intervals [N s]", lambda r: " ".join(f"{v:.6g}" for v in r["impulse_intervals"])
     if r.get("impulse_intervals") is not None else ""),
    ("y_nock_t_g [m]", "y_nock_t_g"), ("v_nock_t_g [m/s]", "v_nock_t_g"),
    ("clearance [m]", _clear("clearance")), ("t_clearance [s]", _clear("t_clearance")),
    ("t_star [s]", _clear("t_star")), ("gap_t_g [m]", _clear("gap_t_g")),
    ("clearance_interp_error [m]", _clear("interpolation_error")),
    ("nock_rms_vs_point [m]", "nock_rms_vs_point"), ("nock_max_vs_point [m]", "nock_max_vs_point"),
    ("note", "note"), ("message", "message"),
)


def csv_rows(study: ContactStudy) -> list[dict]:
    """One row per run (the values of :data:`CSV_COLUMNS`)."""
    rows = []
    for r in study.runs:
        row = {}
        for header, get in CSV_COLUMNS:
            value = get(r) if callable(get) else r.get(get)
            row[header] = "" if value is None else value
        rows.append(row)
    return rows


#: The Markdown table of a group: (header, value of a row as text).
TABLE = (
    ("run", lambda r: r["label"]),
    ("t_f [ms]", lambda r: _n(r.get("t_f"), 5, 1e3)),
    ("contacts (appr.)", lambda r: f"{len(r['contact_intervals'])} "
     f"({_n(len(r['appreciable_contacts']) if r['appreciable_contacts'] is not None else None)})"
     if r["status"] == "ok" else "—"),
    ("peak R [N]", lambda r: _n(r.get("peak_R"))),
    ("impulse [mN s]", lambda r: _n(r.get("impulse_total"), 4, 1e3)),
    ("y_nock(t_g) [mm]", lambda r: _n(r.get("y_nock_t_g"), 4, 1e3)),
    ("v_nock(t_g) [m/s]", lambda r: _n(r.get("v_nock_t_g"))),
    ("clearance [mm] at [ms] (from t* [ms])", lambda r: f"{_n(_clear('clearance')(r), 3, 1e3)} "
     f"at {_n(_clear('t_clearance')(r), 5, 1e3)} (from {_n(_clear('t_star')(r), 5, 1e3)})"
     if _clear("clearance")(r) is not None else "—"),
    ("gap(t_g) [mm]", lambda r: _n(_clear("gap_t_g")(r), 4, 1e3)),
    ("wall [s]", lambda r: f"{r['wall_time']:.2f}"),
)

#: Extra columns of the exudyn-button table: the nock path against the point spring's.
NOCK_VS_POINT = (
    ("y_nock − point: RMS [mm]", lambda r: _n(r.get("nock_rms_vs_point"), 3, 1e3)),
    ("max [mm]", lambda r: _n(r.get("nock_max_vs_point"), 3, 1e3)),
)

GROUP_TITLES = {
    "fd-contact": "FD: the contact models",
    "pekalski": "Pękalski's system: his kinematic contact (eq 9) beside the FD solver",
    "exudyn-button": "Exudyn: the point spring and the circle-cable contact",
    "mujoco-button": "MuJoCo: the point spring and MuJoCo's own contact (a plunger on a spring "
                     "slide touching the segments' capsules)",
    "stiffness": "Button stiffness sweep, both solvers",
    "preload": "Preload F_p and protrusion y_p, both solvers",
    "bilateral-rigid": "FD: the bilateral spring against the rigid constraint",
}

NOTES = (
    "Gap g(t) = -(sigma y(x_gamma(t), t) + y_p) [mm], positive when the arrow is clear of the "
    "plunger tip; y(x_gamma, t) is the natural cubic spline in x of the stored field (65 points, "
    "h = l/64) at the series' x_contact, on the field's times, and g(t_g) from y_nock. "
    "**clearance**: min g over [t*, t_g], t* the time of g's first local maximum after t_f "
    "(g = 0 at t_f and grows as the arrow leaves): how close the arrow swings back to the "
    "button; t* = t_g and the clearance is g(t_g) when g grows all the way. Without contact "
    "(no t_f) the window is [0, t_g] and a negative value is how far the arrow passes into the "
    "button's place; a contact held to t_g (bilateral, rigid) has none. **gap(t_g)**: when the "
    "nock passes the button.",
    "Nock velocity at t_g: second-order finite differences of the y_nock series "
    "(numpy.gradient, one-sided at the end), not from the field.",
    "Impulse: the trapezoidal integral of |R| dt over the whole run; per interval in contact.csv. "
    "Appreciable contacts: peak |R| >= 1 % of the run's peak. Pękalski's kinematic contact has no "
    "force (R is NaN: no impulse, no appreciable count). His eqs 9 and 11 add a rotation about "
    "the nock (x/x_gamma y1(x_gamma), x/l (...)) to his vibration y1, so his nock path is that of "
    "'fd none [Pekalski's beam]' by construction (models.png draws it wide and pale beneath).",
    "A run with a spring button takes the case's k_g, or the seed's (the kooi1998-linear "
    "preset's) when the case has none; every run of the exudyn-button, stiffness and preload "
    "groups has the unilateral button, and so has every run of mujoco-button. Exudyn's "
    "circle-cable runs and MuJoCo's mujoco-contact runs: RMS and max of y_nock minus the point "
    "spring's y_nock (the same engine's own point run) in their table.",
    "F_p = y_p = 0 gives the same case values as the seed's button, so that run is the seed's "
    "(one run, in both groups); that the solvers' law with both zero is the seed's eq 17 bit for "
    "bit is tested in tests/test_button_law.py.",
)


def markdown(study: ContactStudy, series_note: str = "") -> str:
    """The study as Markdown: a table per group, the failures, the bilateral-rigid rate, and
    ``series_note`` (which series files there are) at the end."""
    runs = study.runs
    failed = [r for r in runs if r["status"] != "ok"]
    errors = [r["clearance"]["interpolation_error"] for r in runs if r["status"] == "ok"
              and r["clearance"]["interpolation_error"] is not None]
    lines = [f"# Contact-model comparison: {study.case}", "",
             f"{'Quick' if study.quick else 'Full'} study: {len(runs)} runs "
             f"({len(failed)} failed) in {study.wall_time:.1f} s on {study.workers} workers. "
             + (f"Pękalski's system: `{study.pekalski_case}`. " if study.pekalski_case
                else ""), ""]
    lines += [f"- {n}" for n in NOTES]
    if errors:
        lines.append(f"- Estimated spline error of the gap (|g_h - g_2h| / 15): at most "
                     f"{max(errors) * 1e3:.2g} mm over all runs.")
    for group in GROUPS:
        members = [r for r in runs if group in r["groups"]]
        if not members:
            continue
        table = TABLE[:-1] + (NOCK_VS_POINT if group in BUTTON_GROUPS.values() else ()) \
            + TABLE[-1:]
        lines += ["", f"## {GROUP_TITLES[group]}", "",
                  "| " + " | ".join(h for h, _ in table) + " |", "|" + "---|" * len(table)]
        for r in members:
            if r["status"] == "ok":
                lines.append("| " + " | ".join(f(r) for _, f in table) + " |")
            else:
                lines.append(f"| {r['label']} | FAILED ({r['error']}): {one_line(r['message'])} |"
                             + " |" * (len(table) - 2))
        if group == "bilateral-rigid" and study.bilateral_rigid:
            br = study.bilateral_rigid
            lines += ["", "| k_g [N/m] | RMS of y_nock - y_nock(rigid) [mm] | peak R [N] "
                      "| peak R rigid [N] |", "|---|---|---|---|"]
            lines += [f"| {p['k_g']:g} | {_n(p['nock_rms'], 3, 1e3)} | {_n(p['peak_R'])} "
                      f"| {_n(p['peak_R_rigid'])} |" for p in br["points"]]
            lines += ["", f"The bilateral spring approaches the rigid contact as k_g^"
                      f"{br['power_nock_rms']:.2f} (nock-path RMS, fitted on the three stiffest)."]
    if failed:
        lines += ["", "## Failed runs", ""]
        lines += [f"- {r['label']}: {r['error']}: {one_line(r['message'])}" for r in failed]
    if series_note:
        lines += ["", series_note]
    return "\n".join(lines) + "\n"


def _fill(directory: Path, study: ContactStudy, figures: bool) -> None:
    write_rows(directory / "contact.csv", csv_rows(study), [h for h, _ in CSV_COLUMNS])
    note, names = "", None
    if figures:
        names = contact_figures.write_all(study, directory)
        case_runs, pek_runs = contact_figures.overview_runs(study)
        if case_runs + pek_runs:
            _write_series(directory, case_runs + pek_runs)
        else:
            note = ("No series.csv, gap.csv, models.png or gap.png: no run of the fd-contact, "
                    "pekalski or exudyn-button groups solved.")
    (directory / "contact.md").write_text(markdown(study, note))
    (directory / "contact.json").write_text(json.dumps(jsonable(study.to_dict(names)), indent=1)
                                            + "\n")


def _write_series(directory: Path, runs: list[dict]) -> None:
    """series.csv and gap.csv: the data of models.png and gap.png (long format, SI)."""
    write_rows(directory / "series.csv",
               [(r["label"], t, f, y) for r in runs
                for t, f, y in zip(r["series"]["t"], r["series"]["R"], r["series"]["y_nock"])],
               ("label", "t [s]", "R [N]", "y_nock [m]"))
    write_rows(directory / "gap.csv",
               [(r["label"], t, g) for r in runs
                for t, g in zip(r["series"]["gap_t"], r["series"]["gap"])],
               ("label", "t [s]", "gap [m]"))


def _settings(summary: dict) -> str:
    """Which models the contact study ran, with which of the report's --opt."""
    options = {m: o for m, o in (summary.get("options") or {}).items() if o}
    models = ", ".join(summary.get("models") or ())
    return (f"It runs {models or 'the models'} (the report's --models) "
            + (f"with the report's options {json.dumps(jsonable(options), sort_keys=True)}."
               if options else "at their default settings (no --opt)."))


#: The figures of the study the report's section shows: (name, caption).
SECTION_FIGURES = (
    ("models.png", "Contact force and nock path of every contact model (Pękalski's eq 9 nock "
                   "path, wide and pale, is the FD run without contact on his beam by "
                   "construction: his eqs 9 and 11 rotate y1 about the nock)"),
    ("sweep.png", "The button-stiffness sweep, both solvers"),
    ("circle.png", "Exudyn's circle-cable button against the circle radius"))


def _shown(runs: list) -> list:
    """The runs of the section's table: the contact models, Pękalski's system, the stiffness
    sweep, Exudyn's point button and MuJoCo's two buttons (point and its own contact)."""
    return [r for r in runs if {"fd-contact", "pekalski", "stiffness", "mujoco-button"}
            & set(r["groups"])
            or (r["model"] == "exudyn" and "exudyn-button" in r["groups"]
                and r.get("button") == "point")]


def _section_row(r: dict) -> tuple:
    def ms(v):
        return number(v, ".4g", scale=1e3)

    clear = r.get("clearance") or {}
    return (r["label"], "ok" if r["status"] == "ok" else f"FAILED ({r['error']})",
            ms(r.get("t_f")), number(r.get("peak_R"), ".4g"),
            number(r.get("impulse_total"), ".4g", scale=1e3),
            number(r.get("y_nock_t_g"), ".4g", scale=1e3),
            number(clear.get("clearance"), ".3g", scale=1e3), ms(clear.get("t_star")),
            number(clear.get("gap_t_g"), ".3g", scale=1e3))


def section(summary: dict) -> Section:
    """The verification report's section: the contact models and the stiffness sweep of a study
    directory's ``contact.json`` (``summary``), its figures, and where the rest is."""
    runs = summary["runs"]
    failed = [r for r in runs if r["status"] != "ok"]
    body = [("p", f"{'Quick' if summary['quick'] else 'Full'} contact study: {len(runs)} runs "
                  f"({len(failed)} failed) in {summary['wall_time']:.1f} s; every run with its "
                  "metrics in `contact/contact.md` and `.csv`. Gap: between the arrow at the "
                  "button and the plunger tip. Clearance: how close the arrow swings back to the "
                  "button, the smallest gap from the gap's first maximum after t_f to t_g (the "
                  "gap at t_g if it only grows; without contact from t = 0, negative: into the "
                  "button's place; none for a contact held to t_g); gap(t_g): as the nock passes "
                  "the button. " + _settings(summary)),
            ("table", ("run", "status", "t_f [ms]", "peak |R| [N]", "impulse [mN s]",
                       "y_nock(t_g) [mm]", "clearance [mm]", "t* [ms]", "gap(t_g) [mm]"),
             [_section_row(r) for r in _shown(runs)])]
    br = summary.get("bilateral_rigid")
    if br:
        body.append(("p", "The FD bilateral spring approaches the rigid contact as k_g^"
                          f"{br['power_nock_rms']:.2f} (RMS of the nock path's difference, "
                          "fitted on the three stiffest springs)."))
    shown = [(f"contact/{name}", caption) for name, caption in SECTION_FIGURES
             if name in (summary.get("figures") or [])]
    body += [("figure", path, caption) for path, caption in shown]
    return Section(TITLE, body, figures=[path for path, _ in shown],
                   data_files=["contact/contact.csv", "contact/contact.json"])
