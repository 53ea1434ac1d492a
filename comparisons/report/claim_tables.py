"""Builders of the README's generated claims (:mod:`comparisons.report.claims`).

Each builder solves what its table needs with the registered models at their default options
(or the study it names) and returns Markdown; it prints its numbers at the precision the
README's tolerance (one unit in the last printed digit) can hold across machines. Times are
printed in ms, lengths in mm, forces in N; the quantities are those of
:mod:`bowarrow.quantities`.
"""

from __future__ import annotations

import functools

import numpy as np

from bowarrow import models
from bowarrow.case_file import load_case
from bowarrow.errors import OptionError
from comparisons.studies.metrics import (
    APPRECIABLE,
    appreciable_contacts,
    crossing_time,
    path_difference,
    quantity,
    seed_claims,
)

LINEAR = "kooi1998-linear"
MODERN = "kooi1998-modern"
#: Energy terms that make up the lateral energy the balance is measured against [J].
LATERAL_ENERGY = ("lateral_kinetic", "bending", "string_spring", "button_spring")


@functools.lru_cache(maxsize=None)
def solve(model: str, case_name: str, overrides: tuple = (), **options):
    """A run of a registered model on a preset with ``overrides`` ((key, value) pairs), cached
    within the process (several claims read the same runs)."""
    case = load_case(case_name, [f"{k}={v}" for k, v in overrides])
    return models.get(model).solve_function()(case, **options)


def ms(seconds) -> str:
    """A time [s] in ms with 3 decimals (1 µs)."""
    return "–" if seconds is None else f"{seconds * 1e3:.3f}"


def interval_list(intervals) -> str:
    """Contact intervals [s] as '[a, b], [c, d]' in ms."""
    return ", ".join(f"[{ms(a)}, {ms(b)}]" for a, b in intervals) or "none"


def peak_in(result, on: float, off: float) -> tuple[float, float]:
    """The signed R [N] of largest magnitude in [on, off] and its time [s]."""
    t, force = result.t, result.series["R"]
    inside = np.nonzero((t >= on) & (t <= off))[0]
    k = inside[np.argmax(np.abs(force[inside]))]
    return float(force[k]), float(t[k])


def lateral_peak(result) -> float:
    """The largest lateral energy [J] of a run (:data:`LATERAL_ENERGY`)."""
    return float(np.max(sum(result.energy[k] for k in LATERAL_ENERGY if k in result.energy)))


def _contact_cells(result) -> str:
    shown = appreciable_contacts(result)
    cells = []
    for on, off in shown:
        force, when = peak_in(result, on, off)
        cells.append(f"[{ms(on)}, {ms(off)}] ms, peak {force:.3f} N at {ms(when)} ms")
    brushes = [iv for iv in result.events["contact_intervals"] if iv not in shown]
    if brushes:
        largest = max(abs(peak_in(result, a, b)[0]) for a, b in brushes)
        cells.append(f"{len(brushes)} brushes below {APPRECIABLE:.0%} of the peak between "
                     f"{ms(brushes[0][0])} and {ms(brushes[-1][1])} ms, the largest "
                     f"{largest * 1e3:.1f} mN")
    return "; ".join(cells)


def _nock_cell(result) -> str:
    y, t = result.series["y_nock"], result.t
    lo, hi = int(np.argmin(y)), int(np.argmax(y))
    at = {name: quantity(result, f"y_nock_{name}") for name in ("t_l", "t_g")}
    return (f"{y[lo] * 1e3:.2f} mm at {ms(t[lo])} ms, {y[hi] * 1e3:+.2f} mm at {ms(t[hi])} ms; "
            f"{at['t_l'] * 1e3:+.2f} mm at t_l, {at['t_g'] * 1e3:+.2f} mm at t_g")


def fd_standard() -> str:
    """The FD reference on ``kooi1998-linear`` at its defaults: events, contacts, nock."""
    r = solve("fd", LINEAR)
    ev, res = r.events, r.resolution
    residual = float(np.max(np.abs(r.energy_residual())))
    return "\n".join([
        f"`paradox run {LINEAR} --model fd` (N = {res['n_intervals']} intervals, dt = "
        f"{res['dt'] * 1e6:g} µs, {r.counters['steps']} steps). Events from the shared rigid "
        f"forward motion: t_r = {ms(ev['t_r'])} ms, t_l = {ms(ev['t_l'])} ms, t_g = "
        f"{ms(ev['t_g'])} ms; exit speed {quantity(r, 'exit_speed'):.3f} m/s.",
        "",
        "| quantity | value |",
        "|---|---|",
        f"| contact with the button | {_contact_cells(r)} |",
        f"| t_f (end of the last contact) | {ms(ev['t_f'])} ms |",
        f"| nock excursion | {_nock_cell(r)} |",
        f"| energy balance residual | {residual:.1e} J against a peak lateral energy of "
        f"{lateral_peak(r):.4f} J |",
    ])


def _yes(holds) -> str:
    return {True: "yes", False: "**no**", None: "–"}[holds]


def _bow_cells(fd, mb) -> list[str]:
    c_fd, c_mb = seed_claims(fd), seed_claims(mb)
    shown = appreciable_contacts(fd)
    free = [(b[0] - a[1]) * 1e3 for a, b in zip(shown[:1], shown[1:2])]
    return [
        f"{quantity(fd, 'exit_speed'):.2f} / {quantity(mb, 'exit_speed'):.2f} m/s",
        f"{quantity(fd, 'nock_speed'):.2f} / {quantity(mb, 'nock_speed'):.2f} m/s",
        ", ".join(ms(fd.events[k]) for k in ("t_r", "t_l", "t_g")) + " ms",
        interval_list(shown) + " ms",
        f"{quantity(fd, 'peak_R'):.2f} / {quantity(mb, 'peak_R'):.2f} N",
        f"{_yes(c_fd['leaves_button_before_string']['holds'])} (t_f {ms(fd.events['t_f'])} "
        f"/ {ms(mb.events['t_f'])} ms)",
        f"{_yes(c_fd['short_separation_after_release']['holds'])}"
        + (f", free for {free[0]:.2f} ms" if free and c_fd['short_separation_after_release']
           ['holds'] else "") + f" (Exudyn {_yes(c_mb['short_separation_after_release']['holds'])})",
        f"{_yes(c_fd['nock_crosses_median_plane']['holds'])}, {ms(crossing_time(fd))} / "
        f"{ms(crossing_time(mb))} ms",
    ]


def two_bows() -> str:
    """The seed's claims with the linear bow and the modern recurve, FD and Exudyn."""
    rows = ("exit speed, centre of mass (FD / Exudyn)", "nock speed at t_l (FD / Exudyn)",
            "t_r, t_l, t_g (FD)", "appreciable contacts (FD)", "peak \\|R\\| (FD / Exudyn)",
            "t_f < t_l: button before string (FD; t_f FD / Exudyn)",
            "short separation after release (FD)",
            "nock crosses the median plane between t_l and t_g (FD / Exudyn)")
    cells = {name: _bow_cells(solve("fd", name), solve("exudyn", name))
             for name in (LINEAR, MODERN)}
    lines = [f"| | linear bow (`{LINEAR}`) | modern recurve (`{MODERN}`) |", "|---|---|---|"]
    lines += [f"| {row} | {cells[LINEAR][k]} | {cells[MODERN][k]} |" for k, row in enumerate(rows)]
    return "\n".join(lines)


def fd_exudyn() -> str:
    """FD against Exudyn on ``kooi1998-linear`` at the default resolutions."""
    fd, mb = solve("fd", LINEAR), solve("exudyn", LINEAR)
    lines = ["| quantity | FD | Exudyn | Exudyn − FD |", "|---|---|---|---|"]
    for name, label in (("t_l", "t_l [ms]"), ("t_g", "t_g [ms]"), ("t_f", "t_f [ms]")):
        a, b = quantity(fd, name), quantity(mb, name)
        lines.append(f"| {label} | {ms(a)} | {ms(b)} | {(b - a) * 1e6:+.1f} µs |")
    lines.append(f"| appreciable contacts [ms] | {interval_list(appreciable_contacts(fd))} | "
                 f"{interval_list(appreciable_contacts(mb))} | |")
    for name, label, unit, scale in (("peak_R", "peak \\|R\\|", "N", 1.0),
                                     ("exit_speed", "exit speed (centre of mass)", "m/s", 1.0),
                                     ("y_nock_t_l", "y_nock(t_l)", "mm", 1e3)):
        a, b = quantity(fd, name), quantity(mb, name)
        lines.append(f"| {label} [{unit}] | {a * scale:.4f} | {b * scale:.4f} | "
                     f"{(b - a) / abs(a):+.2%} |")
    for column, label in (("y_nock", "nock path"), ("y_head", "head path")):
        d = path_difference(fd, mb, column)
        lines.append(f"| {label} | | | max {d['max_abs'] * 1e3:.3f} mm, {d['max_rel']:.2%} of "
                     f"its peak |")
    return "\n".join(lines)


def _residual_row(model: str, label: str, overrides=(), **options) -> str:
    r = solve(model, LINEAR, tuple(overrides), **options)
    residual = float(np.max(np.abs(r.energy_residual())))
    return (f"| {label} | {residual:.1e} J | {lateral_peak(r):.4f} J | "
            f"{residual / lateral_peak(r):.1e} |")


def energy() -> str:
    """The energy balance residuals of FD over grids at a fixed step and over steps at a fixed
    grid, and of Exudyn over steps, each against the run's peak lateral energy."""
    lines = ["| run | max \\|residual\\| | peak lateral energy | ratio |", "|---|---|---|---|"]
    for n in (64, 128, 256):
        lines.append(_residual_row("fd", f"FD N = {n}, dt = 10 µs", n_intervals=n, dt=1e-5))
    for dt in (2e-5, 5e-6):
        lines.append(_residual_row("fd", f"FD N = 128, dt = {dt * 1e6:g} µs", dt=dt))
    for step in (2e-5, 1e-5, 5e-6):
        lines.append(_residual_row("exudyn", f"Exudyn 16 elements, step {step * 1e6:g} µs",
                                   step=step))
    return "\n".join(lines)


# -- the studies ---------------------------------------------------------------------------------
_SHORT = {"oscillatory": "osc", "divergent": "div", "oscillatory divergent": "osc div",
          "monotone": "", "exact": "exact",
          "high order": "high", "low order": "low", "anomalous": "anomalous"}


@functools.lru_cache(maxsize=None)
def convergence(case_name: str, quick: bool):
    """The convergence study of FD and Exudyn on a preset (quick or full levels), quiet; the quick
    one with MuJoCo too where its package is installed (its pairs' verdicts)."""
    import importlib.util

    from comparisons.studies.convergence import run_study

    selection = "all" if quick and importlib.util.find_spec("mujoco") is not None else "both"
    return run_study(load_case(case_name), selection, quick=quick, progress=lambda _: None)


@functools.lru_cache(maxsize=None)
def difference_study(case_name: str):
    """The model-difference study of a preset against its quick convergence study, and the
    three-class verdict it gives."""
    import tempfile
    from pathlib import Path

    from comparisons.report.convergence import write_study
    from comparisons.studies import model_difference as md
    from comparisons.studies.verdict import three_class

    conv = convergence(case_name, True)
    with tempfile.TemporaryDirectory(prefix="paradox-claims-") as scratch:
        directory = write_study(conv, Path(scratch) / "convergence", figures=False)
        study = md.Study(case_name, (), convergence=directory, progress=lambda _: None)
    return study, three_class(conv.cross_code, study.table_rows())


def _order_cell(analysis: dict, name: str) -> str:
    res, lsq = analysis["gci"].get(name), analysis["lsq"].get(name)
    if res is None:
        return "–"
    if res.classification == "exact":
        return "exact"
    gci_part = f"{res.p_observed:.2f} {_SHORT.get(res.classification, res.classification)}"
    if lsq is None:
        return gci_part.strip()
    label = _SHORT.get(lsq.classification, lsq.classification)
    p = "" if label in ("high", "low", "anomalous") and not np.isfinite(lsq.p) else f"{lsq.p:.2f} "
    return f"{gci_part.strip()} / {p}{label}".strip()


def orders() -> str:
    """Observed orders of the full study of both codes on ``kooi1998-linear``: GCI's p on the
    three finest levels (and its class) / the least-squares p (and its class)."""
    from comparisons.studies.convergence import QUANTITIES, SEQUENCES

    study = convergence(LINEAR, False)
    heads = [f"{m} {s}" for m in ("FD", "Exudyn") for s in SEQUENCES]
    lines = ["| quantity | " + " | ".join(heads) + " |", "|---" * (len(heads) + 1) + "|"]
    for name in QUANTITIES:
        cells = [_order_cell(study.analyses[m][s], name) for m in ("fd", "exudyn")
                 for s in SEQUENCES]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    failed = [lv.label() for lv, rec in study.records.items()
              if rec["status"] != "ok"]
    lines += ["", f"Levels that failed: {', '.join(failed) or 'none'}."]
    return "\n".join(lines)


def _names(verdicts: dict, cls: str) -> str:
    return ", ".join(n for n, v in verdicts.items() if v["verdict"] == cls) or "none"


def verdict() -> str:
    """The three-class verdict on both standard cases (FD against Exudyn, and with MuJoCo its
    pairs, :func:`comparisons.studies.verdict.pair_verdicts`), with the remainders behind the
    second class, and for each FD-Exudyn quantity of the third its difference split by cause."""
    from comparisons.report.tables import model_label
    from comparisons.studies.verdict import (
        AGREE,
        DISAGREE,
        EXPLAINED,
        UNDETERMINED,
        pair_verdicts,
    )

    lines = [f"| case | {AGREE} | {EXPLAINED} | {DISAGREE} | {UNDETERMINED} |",
             "|---|---|---|---|---|"]
    notes = []
    for name in (LINEAR, MODERN):
        study, v = difference_study(name)
        lines.append(_verdict_row(f"`{name}`", v))
        pairs = pair_verdicts(convergence(name, True).cross_codes, v)
        lines += [_verdict_row(f"`{name}`, " + "–".join(map(model_label, pair.split("-"))), pv)
                  for pair, pv in pairs.items() if pair != "fd-exudyn"]
        rows = {row["quantity"]: row for row in study.table_rows()}
        notes += [_disagreement(name, q, v[q], rows[q]) for q in v
                  if v[q]["verdict"] == DISAGREE and q in rows]
    return "\n".join(lines + ([""] + notes if notes else []))


def _verdict_row(label: str, v: dict) -> str:
    """One row of the verdict table: the quantities of each class, the remainders behind the
    second."""
    from comparisons.studies.verdict import AGREE, DISAGREE, EXPLAINED, UNDETERMINED

    rests = [v[n]["remainder_over_U"] for n in v if v[n]["verdict"] == EXPLAINED]
    explained = _names(v, EXPLAINED) + (f" (remainders {min(rests):.2g}–{max(rests):.2g} U)"
                                        if rests else "")
    return (f"| {label} | {_names(v, AGREE)} | {explained} | {_names(v, DISAGREE)} | "
            f"{_names(v, UNDETERMINED)} |")


def _disagreement(case_name: str, name: str, verdict: dict, row: dict) -> str:
    """One sentence: a disagreeing time's difference, its parts and what is left, in µs."""
    us = 1e6 if row["unit"] == "s" else 1.0
    unit = "µs" if row["unit"] == "s" else row["unit"]
    return (f"- `{case_name}`, {name}: Exudyn − FD = {float(row['total']) * us:+.3g} {unit} at "
            f"the default resolutions, of which geometric nonlinearity "
            f"{verdict['parts']['nonlinear'] * us:+.3g} {unit} and axial elasticity "
            f"{verdict['parts']['axial'] * us:+.3g} {unit} (extrapolated to a rigid axial motion at "
            f"the observed order {float(row['ea_order']):.2g} in 1/EA, 1 for a quasi-static "
            f"compression); left at "
            f"the finest levels: {float(row['fine_rest']) * us:+.3g} {unit}, "
            f"{verdict['remainder_over_U']:.2g} times the combined uncertainty "
            f"{verdict['combined_U'] * us:.2g} {unit}.")


def _part_cell(row: dict, key: str) -> str:
    if f"{key}_rms_rel" in row and row[f"{key}_rms_rel"] != "":
        return f"{float(row[f'{key}_rms_rel']):.3%}"
    value = row.get(key, "")
    if value == "" or not np.isfinite(float(value)):
        return ""
    text = f"{float(row[f'{key}_rel']):+.3%}"
    return text + (f" ({float(value) * 1e6:+.2f} µs)" if row["unit"] == "s" else "")


def difference() -> str:
    """:func:`difference_table` of ``kooi1998-linear``."""
    return difference_table(LINEAR)


def difference_modern() -> str:
    """:func:`difference_table` of ``kooi1998-modern``, with the 1/EA orders observed."""
    rows = difference_study(MODERN)[0].table_rows()
    orders = ", ".join(f"{r['quantity']} {float(r['ea_order']):.2f}" for r in rows
                       if float(r["ea_order"]) != 1.0)
    return (difference_table(MODERN) + "\n\nObserved orders in 1/EA of the axial part (1 where "
            f"the first-order law was used): {orders or 'none'}.")


def difference_table(case_name: str) -> str:
    """Exudyn − FD on a preset at the default resolutions, split by cause (relative to |FD|;
    paths: RMS over the FD path's peak), and what the fine levels leave over U."""
    study = difference_study(case_name)[0]
    keys = ("total", "nonlinear", "axial", "discretisation", "remainder", "damping")
    lines = ["| quantity | difference | geometric nonlinearity | axial elasticity | "
             f"discretisation | left | axial damping {', '.join(f'{c:g}' for c in study.damping)}"
             " N s | fine rest / U |",
             "|---" * 8 + "|"]
    for row in study.table_rows():
        rest = row["fine_rest_over_U"]
        lines.append(f"| {row['quantity']} | " + " | ".join(_part_cell(row, k) for k in keys)
                     + f" | {'' if not np.isfinite(rest) else f'{rest:.2g}'} |")
    return "\n".join(lines)


# -- speed ----------------------------------------------------------------------------------------
def _cpu_best(run, repeat: int = 3) -> float:
    """The least CPU time [s] of ``repeat`` calls of ``run()`` (process time: both cores' load
    moves wall times more)."""
    import time

    best = float("inf")
    for _ in range(repeat):
        start = time.process_time()
        run()
        best = min(best, time.process_time() - start)
    return best


def speed() -> str:
    """CPU time of one default run of each model on ``kooi1998-linear`` (best of 3, measured in
    one process, interleaved), relative to FD's: the ratios are the claim; the absolute times
    are this machine's."""
    import os

    import fd_model.arrow

    case = load_case(LINEAR)
    free = load_case(LINEAR, ["grip.contact=none"])
    runs = {"FD, Python step": lambda: fd_model.arrow.solve(case, compiled=False),
            "FD, compiled march (numba)": lambda: fd_model.arrow.solve(case, compiled=True),
            "Exudyn, point-spring button": lambda: models.get("exudyn").solve_function()(case),
            "Exudyn, no button": lambda: models.get("exudyn").solve_function()(free)}
    try:
        mujoco = models.get("mujoco").solve_function()
        runs["MuJoCo, point-spring button"] = lambda: mujoco(case)
    except OptionError:                                   # the mujoco extra is not installed
        pass
    for run in runs.values():
        run()                                             # imports, numba's cache, warm-up
    load = os.getloadavg()[0]
    times = {name: _cpu_best(run) for name, run in runs.items()}
    base = times["FD, Python step"]
    lines = [f"CPU time of one default run on `{LINEAR}`, best of 3, on this machine "
             f"({os.cpu_count()} cores, load average {load:.1f} at the start):", "",
             "| run | CPU time [s] | relative to FD (Python step) |", "|---|---|---|"]
    lines += [f"| {name} | {t:.3f} | {t / base:.2f} |" for name, t in times.items()]
    overhead = times["Exudyn, point-spring button"] / times["Exudyn, no button"] - 1
    lines += ["", f"The exact button adds {overhead:.0%} to an Exudyn run without it."]
    return "\n".join(lines)
