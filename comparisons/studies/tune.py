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

The **seed's arrow studies** (:func:`arrow_study`): the soft (1514), standard (1714) and stiff
(2114) arrows with both bows; how long the nock stays near zero before t_l
(:func:`quiet_before_exit`, Pękalski's statement) and Pękalski's similarity made computable
(:func:`scaled_path`: y(0, t)/b against t/θ with θ = t_l and b = y_r; the dimensionless
t_l/T_1 with T_1 the shaft's first free bending period, :func:`first_mode_period`, is the
parameter that must match the standard's for the motions to collapse).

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
    arrows : dict
        :func:`arrow_study` (empty unless asked for).
    """

    case: str
    rows: list
    recommendations: list
    chart: list = field(default_factory=list)
    sweeps: dict = field(default_factory=dict)
    arrows: dict = field(default_factory=dict)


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
                        f"(clearance {r['clearance'] * 1e3:.2f} mm, {_kooi_text(r)}): no spine "
                        "recommended"}
    low = high = centre
    while low > 0 and good[low - 1]:
        low -= 1
    while high < len(rows) - 1 and good[high + 1]:
        high += 1
    return found | {"low": spines[low], "high": spines[high], "reason": (
        f"{where}; {spines[low]:.0f} to {spines[high]:.0f} clear the button by >= "
        f"{MIN_CLEARANCE * 1e3:g} mm and cross the median plane within {KOOI_FRACTION:g} "
        f"(t_g - t_l) of t_l" + _beyond(rows, low, high))}


def _kooi_text(row: dict) -> str:
    """t_cross - t_l of a row in words."""
    if math.isnan(row["kooi_offset"]):
        return "the nock does not cross the median plane between t_r and t_g"
    return f"t_cross - t_l = {row['kooi_offset'] * 1e3:.2f} ms"


def _beyond(rows: list[dict], low: int, high: int) -> str:
    """Why the spines just outside the range fail."""
    parts = []
    for k, side in ((low - 1, "stiffer"), (high + 1, "softer")):
        if 0 <= k < len(rows):
            r = rows[k]
            why = (f"clearance {r['clearance'] * 1e3:.2f} mm" if not r["clears"] else
                   _kooi_text(r))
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
              options=None, progress=None, arrows: bool = False) -> TuneStudy:
    """Run the spine sweep (and the chart's, if ``chart``) into the sweep directories
    ``out/spine`` and ``out/chart`` (their caches: a stopped study continues) and evaluate them;
    with ``arrows`` also :func:`arrow_study` (six FD runs, not cached).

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
                     chart_rows(found["chart"]) if chart else [], found,
                     arrow_study(options) if arrows else {})


# -- the seed's arrow studies (issue 17 item 6) ------------------------------------------------
#: The seed's arrows: label -> preset (Easton 1514 soft, 1714 standard, 2114 stiff).
ARROWS = {"soft 1514": "easton-1514-soft", "standard 1714": "kooi1998-linear",
          "stiff 2114": "easton-2114-stiff"}

#: |y_nock| <= NEAR_ZERO max|y_nock| counts as "zero" (Pękalski's fig 8B, read off a plot).
NEAR_ZERO = 0.1

#: (4.730)^2: the first free-free bending mode of a uniform beam, omega_1 l^2 sqrt(rho A / EI).
FREE_FREE = 4.730040745 ** 2

#: Points of the scaled time t/theta in [0, 1] on which the scaled nock paths are compared.
SCALED_POINTS = 201


def first_mode_period(case) -> float:
    r""":math:`T_1 = 2\pi / \omega_1` [s], :math:`\omega_1 = 4.730^2 \sqrt{EI/(\rho A\,l^4)}`:
    the first bending mode of the free shaft (no head, nock or string)."""
    a = case.arrow
    return 2 * math.pi / (FREE_FREE * math.sqrt(a.bending_stiffness
                                                 / (a.mass_per_length * a.length ** 4)))


def quiet_before_exit(result) -> dict:
    """How long the nock stays "zero" before it leaves the string (Pękalski's statement):
    with eps = :data:`NEAR_ZERO` max|y_nock| over [0, t_l], ``ending`` [s] the length of the
    interval ending at t_l in which |y_nock| <= eps (0 if it is not near zero at t_l) and
    ``longest`` [s] the longest such interval in [t_r, t_l] (sample to sample)."""
    ev = result.events
    t_l = ev["t_l"]
    window = (result.t >= (ev.get("t_r") or 0.0)) & (result.t <= t_l)
    t, y = result.t[window], np.abs(result.series["y_nock"][window])
    quiet = y <= NEAR_ZERO * float(np.max(np.abs(result.series["y_nock"][result.t <= t_l])))
    longest = start = 0.0
    for k in range(len(t)):
        if quiet[k] and (k == 0 or not quiet[k - 1]):
            start = t[k]
        if quiet[k]:
            longest = max(longest, t[k] - start)
    ending = float(t[-1] - start) if quiet[-1] else 0.0
    return {"ending": ending, "longest": float(longest)}


def scaled_path(result) -> np.ndarray:
    """Pękalski's scaled nock path y(0, t)/b on t/theta = 0..1 (:data:`SCALED_POINTS`), with
    theta = t_l (the launch's duration) and b = the finger offset y_r (the nock's lateral
    excursion the release imposes; Pękalski's initial offset b in his model)."""
    tau = np.linspace(0.0, 1.0, SCALED_POINTS)
    t_l = result.events["t_l"]
    return np.interp(tau * t_l, result.t, result.series["y_nock"]) / result.case.release.finger_offset


def arrow_study(options=None) -> dict:
    """The seed's three arrows with both bows (linear, and the modern recurve's E(D) by
    :func:`comparisons.studies.bow_claims.other_bow_case`), FD at ``options``: ``rows`` per
    arrow and bow (t_l, T_1, t_l/T_1, the quiet times, k_n y(0, t_l), ``collapse``: the RMS of
    the scaled path's difference to the same bow's standard arrow over the standard's peak) and
    ``paths`` {(arrow, bow): (tau, y/b)}."""
    import fd_model.arrow
    from comparisons.studies.bow_claims import other_bow_case

    results = {}
    for label, preset in ARROWS.items():
        linear = load_case(preset)
        for bow, case in (("linear", linear), ("modern", other_bow_case(linear))):
            results[label, bow] = fd_model.arrow.solve(case, **(options or {}))
    rows, paths = [], {}
    for (label, bow), result in results.items():
        path = scaled_path(result)
        standard = scaled_path(results["standard 1714", bow])
        paths[label, bow] = (np.linspace(0.0, 1.0, SCALED_POINTS), path)
        t_l, period = result.events["t_l"], first_mode_period(result.case)
        rows.append({"arrow": label, "bow": bow, "t_l": t_l, "T_1": period,
                     "t_l_over_T_1": t_l / period} | {
            f"quiet_{k}": v for k, v in quiet_before_exit(result).items()} | {
            "nock_force_jump_t_l": result.case.bow.string_stiffness
            * float(np.interp(t_l, result.t, result.series["y_nock"])),
            "collapse": float(np.sqrt(np.mean((path - standard) ** 2))
                              / np.max(np.abs(standard)))})
    return {"rows": rows, "paths": paths}
