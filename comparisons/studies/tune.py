r"""The spine study (issue 17 item 5): which static spine suits a case's bow and release.

For the case's bow and release a grid sweep (:mod:`comparisons.studies.sweep`) over the static
spine (``arrow.spine``, ASTM F2031, in thousandths of an inch), optionally crossed with head
masses and button stiffnesses, gives per spine the archer's quantities of
:mod:`bowarrow.quantities`: the clearance, the gap at t_g, t_f against t_l, the nock's lateral
velocity at t_g, the jump of the transverse nock force :math:`k_n y(0, t_l)` and the nock's
crossing of the median plane nearest t_l, ``t_cross``.

Two criteria, one per reading of the seed:

- **clears** (the archer's first demand): ``clearance`` >= :data:`MIN_CLEARANCE`: after the
  arrow leaves the button it does not come back closer than that before the nock passes it
  (``clearance`` = 0 if it leaves only as the nock passes);
- **Kooi's criterion** (the arrow leaves the string about when the nock crosses the median plane
  again): :math:`|t_{cross} - t_l| \le` :data:`KOOI_FRACTION` :math:`(t_g - t_l)`, a quarter of
  the time the nock takes from the string to the grip.

The **matched spine** is where :math:`k_n y(0, t_l)` changes sign between two grid spines
(linear interpolation): the nock on the median plane as it leaves the string, so the string lets
go of no transverse force (Pękalski's "well-selected" reading) and Kooi's criterion holds
exactly; without a sign change the grid spine of the smallest :math:`|k_n y(0, t_l)|` stands
in for it (the recommendation says so). The **recommended range** is the run of consecutive
grid spines that satisfy both criteria around the grid spine nearest the matched one (none if
that one fails either).

The **spine chart** repeats this over draw weights (``bow.draw_weight``) and arrow lengths
(``arrow.length``, at the case's draw length: a longer arrow has a longer overhang) like a
manufacturer's chart: the matched spine and the recommended range per cell.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from bowarrow.case_file import load_case
from bowarrow.units import to_si
from comparisons.studies import sweep as sweeps

#: Spines of the study [in/1000] (stiff to soft).
SPINES = tuple(float(s) for s in range(500, 1501, 50))

#: The spine chart's draw weights [lbf], arrow lengths [in] and spines [in/1000].
CHART_WEIGHTS = (24.0, 30.0, 36.0, 42.0, 48.0)
CHART_LENGTHS = (26.0, 27.0, 28.0, 29.0, 30.0)
CHART_SPINES = tuple(float(s) for s in range(300, 1501, 100))

#: Smallest clearance [m] of a spine that clears the button.
MIN_CLEARANCE = 1e-3

#: Kooi's window: |t_cross - t_l| <= KOOI_FRACTION (t_g - t_l).
KOOI_FRACTION = 0.25

#: The quantities the study reports per spine (all of bowarrow.quantities).
REPORTED = ("clearance", "gap_t_g", "t_f", "t_l", "t_g", "t_cross", "v_nock_lateral_t_g",
            "nock_force_jump_t_l", "exit_speed", "peak_strain")

_LBF = to_si("bow.draw_weight", "1 lbf", "N")
_INCH = to_si("arrow.length", "1 in", "m")


@dataclass
class TuneStudy:
    """The spine study of one case.

    Attributes
    ----------
    case : str
        The preset or case file.
    rows : list of dict
        One per point of the spine sweep (:func:`point_rows`).
    recommendations : list of dict
        One per (head mass, button stiffness) of the sweep (:func:`recommend`).
    chart : list of dict
        One per (draw weight, arrow length) cell (:func:`chart_rows`).
    sweeps : dict
        name -> the :class:`comparisons.studies.sweep.Sweep` behind them (``spine``, ``chart``).
    """

    case: str
    rows: list
    recommendations: list
    chart: list = field(default_factory=list)
    sweeps: dict = field(default_factory=dict)


def spine_spec(case: str, spines=SPINES, head_masses=(), button_stiffnesses=(),
               options=None) -> sweeps.Spec:
    """The grid spec of the spine sweep: spine x head mass [kg] x button stiffness [N/m] (the
    last two only if given); with head masses the case's rear mass is held (the arrow's mass
    follows the head)."""
    axes = [sweeps.Axis("arrow.spine", "in/1000", values=tuple(map(float, spines)))]
    if head_masses:
        axes.append(sweeps.Axis("arrow.head_mass", "kg", values=tuple(map(float, head_masses))))
    if button_stiffnesses:
        axes.append(sweeps.Axis("grip.button_stiffness", "N/m",
                                values=tuple(map(float, button_stiffnesses))))
    fixed = _held_rear_mass(case) if head_masses else {}
    return sweeps.Spec(case, ("fd",), "grid", tuple(axes), fixed=fixed,
                       options={"fd": dict(options or {})})


def chart_spec(case: str, weights=CHART_WEIGHTS, lengths=CHART_LENGTHS, spines=CHART_SPINES,
               options=None) -> sweeps.Spec:
    """The grid spec of the spine chart: draw weight [lbf] x arrow length [in] x spine, the
    case's draw length and rear mass held."""
    axes = (sweeps.Axis("bow.draw_weight", "N", values=tuple(w * _LBF for w in weights)),
            sweeps.Axis("arrow.length", "m", values=tuple(x * _INCH for x in lengths)),
            sweeps.Axis("arrow.spine", "in/1000", values=tuple(map(float, spines))))
    return sweeps.Spec(case, ("fd",), "grid", axes, fixed=_held_rear_mass(case),
                       options={"fd": dict(options or {})})


def _held_rear_mass(case: str) -> dict:
    return {"arrow.rear_mass": load_case(case).derived()["arrow.rear_mass"][0]}


def point_rows(sweep: sweeps.Sweep) -> list[dict]:
    """Per point: its varied values, the :data:`REPORTED` quantities (NaN where the run failed
    or the quantity does not exist), ``kooi_offset`` = t_cross - t_l [s], ``kooi_window``
    [s], ``kooi`` and ``clears`` (bool), ``status`` and ``message``."""
    values = {name: sweep.quantity("fd", name) for name in REPORTED}
    out = []
    for i, point in enumerate(sweep.points):
        record = sweep.records[sweep.keys[i, "fd"]]
        row = dict(point) | {name: float(values[name][i]) for name in REPORTED}
        row["kooi_offset"] = row["t_cross"] - row["t_l"]
        row["kooi_window"] = KOOI_FRACTION * (row["t_g"] - row["t_l"])
        row["kooi"] = bool(abs(row["kooi_offset"]) <= row["kooi_window"])
        row["clears"] = bool(row["clearance"] >= MIN_CLEARANCE)
        row["status"], row["message"] = record["status"], record["message"]
        out.append(row)
    return out


def matched_spine(rows: list[dict]) -> float | None:
    """The spine where k_n y(0, t_l) changes sign first, stiff to soft (linear interpolation
    between the grid spines either side); None without a sign change."""
    ok = sorted((r for r in rows if math.isfinite(r["nock_force_jump_t_l"])),
                key=lambda r: r["arrow.spine"])
    for a, b in itertools.pairwise(ok):
        fa, fb = a["nock_force_jump_t_l"], b["nock_force_jump_t_l"]
        if fa == 0:
            return a["arrow.spine"]
        if fa * fb < 0:
            return a["arrow.spine"] + fa * (b["arrow.spine"] - a["arrow.spine"]) / (fa - fb)
    return None


def recommend(rows: list[dict]) -> dict:
    """The recommendation of one set of rows that differ in the spine only: ``matched``
    (:func:`matched_spine`; None without a sign change), ``centre`` (the grid spine nearest it,
    or without one the grid spine of the smallest |k_n y(0, t_l)|), ``low`` and ``high`` (the
    recommended range of grid spines around the centre, None without one) and ``reason``."""
    rows = sorted(rows, key=lambda r: r["arrow.spine"])
    spines = [r["arrow.spine"] for r in rows]
    matched = matched_spine(rows)
    jumps = np.abs([r["nock_force_jump_t_l"] for r in rows])
    if matched is None and not np.isfinite(jumps).any():
        return {"matched": None, "centre": None, "low": None, "high": None,
                "reason": "no run gave k_n y(0, t_l)"}
    centre = (int(np.argmin([abs(s - matched) for s in spines])) if matched is not None
              else int(np.nanargmin(jumps)))
    found = {"matched": matched, "centre": spines[centre], "low": None, "high": None}
    where = (f"the nock is on the median plane at t_l (k_n y(0, t_l) = 0) at spine {matched:.0f}"
             if matched is not None else
             f"k_n y(0, t_l) keeps its sign over the spines; smallest at spine "
             f"{spines[centre]:.0f} ({rows[centre]['nock_force_jump_t_l']:.2f} N)")
    good = [r["clears"] and r["kooi"] for r in rows]
    if not good[centre]:
        r = rows[centre]
        why = "does not clear the button" if not r["clears"] else "misses Kooi's window"
        return found | {"reason": f"{where}; at {spines[centre]:.0f} the arrow {why} "
                        f"(clearance {r['clearance'] * 1e3:.2f} mm, t_cross - t_l = "
                        f"{r['kooi_offset'] * 1e3:.2f} ms): no spine recommended"}
    low = high = centre
    while low > 0 and good[low - 1]:
        low -= 1
    while high < len(rows) - 1 and good[high + 1]:
        high += 1
    return found | {"low": spines[low], "high": spines[high], "reason": (
        f"{where}; {spines[low]:.0f} to {spines[high]:.0f} clear the button by >= "
        f"{MIN_CLEARANCE * 1e3:g} mm and cross the median plane within {KOOI_FRACTION:g} "
        f"(t_g - t_l) of t_l" + _beyond(rows, low, high))}


def _beyond(rows: list[dict], low: int, high: int) -> str:
    """Why the spines just outside the range fail."""
    parts = []
    for k, side in ((low - 1, "stiffer"), (high + 1, "softer")):
        if 0 <= k < len(rows):
            r = rows[k]
            why = (f"clearance {r['clearance'] * 1e3:.2f} mm" if not r["clears"] else
                   f"t_cross - t_l = {r['kooi_offset'] * 1e3:.2f} ms")
            parts.append(f"{side} ({r['arrow.spine']:.0f}): {why}")
    return ("; " + ", ".join(parts)) if parts else ""


def recommendations(rows: list[dict], keys=("arrow.head_mass", "grip.button_stiffness")):
    """:func:`recommend` per combination of the other varied ``keys`` present in the rows,
    each with those keys' values."""
    present = [k for k in keys if k in rows[0]] if rows else []
    groups = {}
    for row in rows:
        groups.setdefault(tuple(row[k] for k in present), []).append(row)
    return [dict(zip(present, values)) | recommend(group) for values, group in groups.items()]


def chart_rows(sweep: sweeps.Sweep) -> list[dict]:
    """Per (draw weight, arrow length): :func:`recommend`, with ``draw_weight_lbf`` and
    ``arrow_length_in``."""
    return [{"draw_weight_lbf": r.pop("bow.draw_weight") / _LBF,
             "arrow_length_in": r.pop("arrow.length") / _INCH} | r
            for r in recommendations(point_rows(sweep), ("bow.draw_weight", "arrow.length"))]


def run_study(case: str, out: str | Path, spines=SPINES, head_masses=(), button_stiffnesses=(),
              chart: bool = True, executor_kind: str = "processes", workers: int | None = None,
              options=None, progress=None) -> TuneStudy:
    """Run the spine sweep (and the chart's, if ``chart``) into the sweep directories
    ``out/spine`` and ``out/chart`` (their caches: a stopped study continues) and evaluate them.

    Raises
    ------
    CaseError, OptionError
        As :func:`comparisons.studies.sweep.run`, before any run."""
    out = Path(out)
    found = {"spine": sweeps.run(spine_spec(case, spines, head_masses, button_stiffnesses,
                                            options), out / "spine", executor_kind=executor_kind,
                                 workers=workers, progress=progress)}
    if chart:
        found["chart"] = sweeps.run(chart_spec(case, options=options), out / "chart",
                                    executor_kind=executor_kind, workers=workers,
                                    progress=progress)
    rows = point_rows(found["spine"])
    return TuneStudy(case, rows, recommendations(rows),
                     chart_rows(found["chart"]) if chart else [], found)
