"""Numbers that compare results and test the seed's qualitative claims; they read Results only.

- :func:`path_difference`: the largest difference of a time series between two results on their
  common time span, absolute and relative to the reference's peak magnitude;
- :func:`quantity`: a quantity of interest of :mod:`bowarrow.quantities` (None where it does not
  exist);
- :func:`event_differences`: event times, exit speed and peak contact force of one result minus
  the reference's, and the numbers of contact intervals;
- :func:`seed_claims`: the seed's three qualitative results, as observed in one result;
- at the grip (issue 7): :func:`contact_impulse` (the integral of |R| dt, per contact interval
  and in total) and :func:`fitted_power` (a log-log slope); the gap, the clearance and a series'
  value and rate at an instant are quantities of the shared layer
  (:func:`bowarrow.quantities.button_gap`, :func:`~bowarrow.quantities.clearance`,
  :func:`~bowarrow.quantities.value_at`, :func:`~bowarrow.quantities.rate_at`).
"""

from __future__ import annotations

import math

import numpy as np

from bowarrow.quantities import QUANTITIES

EVENT_NAMES = ("t_r", "t_f", "t_l", "t_g")

#: Fraction of the peak contact force below which a contact interval counts as a brush.
APPRECIABLE = 0.01


def appreciable_contacts(result) -> list:
    """Contact intervals whose peak |R| (from the time series) is >= APPRECIABLE x the peak."""
    t, force = result.t, np.abs(result.series["R"])
    if not np.isfinite(force).any():
        return []
    peak = np.nanmax(force)
    kept = []
    for on, off in result.events.get("contact_intervals") or []:
        inside = (t >= on) & (t <= off)
        if inside.any() and np.nanmax(force[inside]) >= APPRECIABLE * peak:
            kept.append([on, off])
    return kept


def path_difference(reference, other, column: str) -> dict:
    """Max |other - reference| of ``column`` on the reference's times inside both time spans.

    The other result is interpolated linearly onto the reference's output times.

    Returns
    -------
    dict
        ``max_abs`` and ``rms`` (column's unit), ``peak`` of |reference|, ``max_rel`` and
        ``rms_rel`` relative to the peak, ``at`` (time of the largest difference [s]).
    """
    t, signed = difference_series(reference, other, column)
    ref = np.interp(t, reference.t, reference.series[column])
    diff = np.abs(signed)
    ok = np.isfinite(diff)
    if not ok.any():
        return {"max_abs": None, "peak": None, "max_rel": None, "at": None}
    k = int(np.argmax(np.where(ok, diff, -1)))
    peak = float(np.max(np.abs(ref[ok])))
    rms = float(np.sqrt(np.mean(diff[ok] ** 2)))
    return {"max_abs": float(diff[k]), "rms": rms, "peak": peak,
            "max_rel": float(diff[k] / peak) if peak > 0 else None,
            "rms_rel": rms / peak if peak > 0 else None,
            "at": float(t[k])}


def difference_series(reference, other, column: str) -> tuple[np.ndarray, np.ndarray]:
    """(t, other - reference) of ``column`` on the reference's times inside both time spans."""
    t_ref, t_oth = reference.t, other.t
    inside = (t_ref >= t_oth[0]) & (t_ref <= t_oth[-1])
    t = t_ref[inside]
    return t, np.interp(t, t_oth, other.series[column]) - reference.series[column][inside]


def quantity(result, name: str) -> float | None:
    """A quantity of interest of :data:`bowarrow.quantities.QUANTITIES`, None where it does not
    exist (for tables and JSON)."""
    value = QUANTITIES[name].value(result)
    return None if math.isnan(value) else value


def event_differences(reference, other) -> dict:
    """Event time differences other - reference [s] (None where either lacks the event)."""
    out = {}
    for name in EVENT_NAMES:
        a, b = reference.events.get(name), other.events.get(name)
        out[name] = None if a is None or b is None else float(b - a)
    out["contact_intervals"] = (len(reference.events["contact_intervals"]),
                                len(other.events["contact_intervals"]))
    for name in ("exit_speed", "peak_R"):
        a, b = quantity(reference, name), quantity(other, name)
        out[name] = None if a is None or b is None else b - a
    return out


def crossing_time(result) -> float | None:
    """First time [s] after t_l, up to t_g, at which y_nock changes sign (linear interpolation
    between the samples either side), or None."""
    t_l, t_g = result.events.get("t_l"), result.events.get("t_g")
    if t_l is None or t_g is None:
        return None
    window = (result.t >= t_l) & (result.t <= t_g)
    t, y = result.t[window], result.series["y_nock"][window]
    t, y = t[y != 0], y[y != 0]
    flips = np.nonzero(np.diff(np.sign(y)) != 0)[0]
    if not flips.size:
        return None
    k = flips[0]
    return float(t[k] - y[k] * (t[k + 1] - t[k]) / (y[k + 1] - y[k]))


def seed_claims(result) -> dict:
    """The seed's qualitative results as seen in ``result`` (reported, never tuned toward).

    - ``leaves_button_before_string``: t_f < t_l (Kooi 1998, Fig 10);
    - ``short_separation_after_release``: the first appreciable contact interval ends, and
      appreciable contact resumes, before t_l: the "arrow is freed from the grip for a short
      time". Appreciable: the interval's peak |R| is at least :data:`APPRECIABLE` of the run's
      peak |R|; brushes below that (bending waves touching the button at millinewtons) would
      make the claim hold trivially;
    - ``nock_crosses_median_plane``: y_nock changes sign between t_l and t_g (Fig 11).

    Returns
    -------
    dict
        Each claim: ``{"holds": bool or None, "detail": str}``; None if the result cannot tell.
    """
    ev = result.events
    t_f, t_l, t_g = ev.get("t_f"), ev.get("t_l"), ev.get("t_g")
    intervals = ev.get("contact_intervals") or []
    claims = {}
    if t_f is None or t_l is None:
        claims["leaves_button_before_string"] = {"holds": None, "detail": "t_f or t_l missing"}
    else:
        claims["leaves_button_before_string"] = {
            "holds": bool(t_f < t_l), "detail": f"t_f = {t_f * 1e3:.3f} ms, t_l = {t_l * 1e3:.3f} ms"}
    appreciable = appreciable_contacts(result)
    if not intervals or t_l is None:
        claims["short_separation_after_release"] = {
            "holds": None, "detail": "no contact intervals (no contact model) or no t_l"}
    else:
        listed = ", ".join(f"[{a * 1e3:.3f}, {b * 1e3:.3f}]" for a, b in appreciable)
        holds = len(appreciable) >= 2 and appreciable[1][0] < t_l
        detail = (f"free for {(appreciable[1][0] - appreciable[0][1]) * 1e3:.3f} ms between the "
                  "first two" if holds else "no separation between appreciable contacts before t_l")
        claims["short_separation_after_release"] = {
            "holds": bool(holds),
            "detail": f"{detail}; appreciable contacts (peak |R| >= {APPRECIABLE:.0%} of the "
                      f"largest) {listed} ms, of {len(intervals)} intervals"}
    if t_l is None or t_g is None:
        claims["nock_crosses_median_plane"] = {"holds": None, "detail": "t_l or t_g missing"}
    else:
        t_cross = crossing_time(result)
        if t_cross is not None:
            claims["nock_crosses_median_plane"] = {
                "holds": True, "detail": f"first crossing after t_l at {t_cross * 1e3:.3f} ms"}
        else:
            y = result.series["y_nock"][(result.t >= t_l) & (result.t <= t_g)]
            side = "+Y" if y.size and y[0] > 0 else "-Y"
            claims["nock_crosses_median_plane"] = {
                "holds": False, "detail": f"y_nock stays on the {side} side from t_l to t_g"}
    return claims


# -- the grip (issue 7) ------------------------------------------------------------------------
def _trapezoid(t, f) -> float:
    return float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(t)))


def contact_impulse(result) -> dict | None:
    r"""The impulse of the button force, :math:`\int |R|\,dt` [N s], in total and per interval.

    Trapezoidal rule on the output times; an interval [on, off] is integrated from ``on`` to
    ``off`` with R interpolated linearly at its ends. ``total`` is the integral over the whole
    run (brushes and all), ``intervals`` one value per ``events['contact_intervals']``.
    None for a model without a contact force (R is NaN, e.g. Pękalski's kinematic contact).
    """
    t, force = result.t, result.series["R"]
    if not np.isfinite(force).all():
        return None
    parts = []
    for on, off in result.events.get("contact_intervals") or []:
        inside = (t > on) & (t < off)
        tt = np.concatenate(([on], t[inside], [off]))
        parts.append(_trapezoid(tt, np.abs(np.interp(tt, t, force))))
    return {"total": QUANTITIES["contact_impulse"].value(result), "intervals": parts}


def fitted_power(x, y) -> float:
    """Least-squares slope of log|y| against log x (NaN with fewer than two usable points)."""
    pts = [(math.log(a), math.log(abs(b))) for a, b in zip(x, y)
           if a is not None and b is not None and a > 0 and b and math.isfinite(b)]
    if len(pts) < 2:
        return math.nan
    u, v = np.array(pts).T
    return float(np.polyfit(u, v, 1)[0])
