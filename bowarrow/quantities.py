r"""The quantities of interest: every number the suite compares between models, defined once.

Each :class:`Quantity` is computed from a :class:`bowarrow.result.Result` the same way for every
model, from the common columns and events only:

- ``t_f``, ``t_l``, ``t_g`` [s]: the events (end of the last contact with the button; the nock
  leaves the string; the nock passes the grip);
- ``exit_speed`` [m/s]: the forward speed of the arrow's centre of mass at t_l (the column
  ``v_cm``: the rigid forward speed in a model with a rigid forward motion, the momentum over the
  mass in a model with an elastic shaft);
- ``nock_speed`` [m/s]: the forward speed of the nock at t_l (the column ``v``);
- ``peak_R`` [N]: the largest :math:`|R|` of the grip contact force;
- ``contact_impulse`` [N s]: :math:`\int |R|\,dt` over the run (trapezoidal rule on the output
  times);
- ``y_nock_t_l``, ``y_nock_t_g``, ``y_head_t_l``, ``y_head_t_g`` [m]: the lateral deflection of
  the nock (x = 0) and of the head (x = l) at t_l and t_g, interpolated linearly in the output
  times;
- ``clearance``, ``gap_t_g`` [m]: how close the arrow comes back to the plunger tip after it
  has left it (0 if it leaves only at t_g), and the gap at t_g (:func:`archer_clearance`,
  :func:`clearance` from the field by :func:`button_gap`; :func:`gap_at_grip`);
- ``v_nock_lateral_t_g`` [m/s]: the nock's lateral velocity at t_g (:func:`rate_at`);
- ``nock_force_jump_t_l`` [N]: :math:`k_n y(0, t_l)`, what the string lets go at t_l
  (:func:`nock_force_jump`);
- ``t_cross`` [s]: the nock's crossing of the median plane nearest t_l (:func:`median_crossing`);
- ``peak_strain`` [-]: :math:`\max |y''|\,d/2` over the stored field (:func:`peak_strain`).

A quantity that does not exist in a run (an event that does not occur, a model without a contact
force) is NaN. ``lateral`` marks the quantities that scale with the lateral excitation (the finger
offset) in a linear model.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np
from scipy.interpolate import CubicSpline


@dataclass(frozen=True)
class Quantity:
    """One quantity of interest: its unit, meaning, whether it is lateral, and how it is read
    from a Result (``value(result) -> float``, NaN where it does not exist)."""

    unit: str
    meaning: str
    lateral: bool
    value: Callable


def event(result, name: str) -> float:
    """An event time [s] of the result, NaN if it does not occur."""
    when = result.events.get(name)
    return math.nan if when is None else float(when)


def at_event(result, column: str, name: str) -> float:
    """A column at an event, interpolated linearly in the output times (NaN without the event)."""
    when = result.events.get(name)
    if when is None:
        return math.nan
    return float(np.interp(when, result.t, result.series[column]))


def peak_force(result) -> float:
    """Largest |R| [N] (NaN for a model without a contact force)."""
    force = np.abs(result.series["R"])
    return float(np.nanmax(force)) if np.isfinite(force).any() else math.nan


def contact_impulse(result) -> float:
    r""":math:`\int |R|\,dt` [N s] over the run (NaN for a model without a contact force)."""
    force = result.series["R"]
    if not np.isfinite(force).all():
        return math.nan
    f, t = np.abs(force), result.t
    return float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(t)))


def exit_speed(result) -> float:
    """The arrow's exit speed [m/s]: its centre of mass's forward speed at t_l."""
    return at_event(result, "v_cm", "t_l")


def inside(result, when) -> bool:
    """Whether the instant ``when`` [s] lies in the series' time span [t[0], t[-1]]."""
    return when is not None and float(result.t[0]) <= when <= float(result.t[-1])


def value_at(result, column: str, when) -> float | None:
    """``column`` interpolated linearly at time ``when`` [s]; None if ``when`` is None or
    outside the series' time span [t[0], t[-1]] (no extrapolation: the caller says why)."""
    if not inside(result, when):
        return None
    return float(np.interp(when, result.t, result.series[column]))


def rate_at(result, column: str, when) -> float | None:
    """d(column)/dt at ``when`` [unit/s]: second-order finite differences of the series
    (:func:`numpy.gradient`, one-sided of second order at the ends, on distinct times),
    interpolated linearly at ``when``. Its error is O(dt_out^2 |d^3 y/dt^3|) at the samples plus
    the linear interpolation between them. None if ``when`` is None or outside [t[0], t[-1]]."""
    if not inside(result, when):
        return None
    t, keep = np.unique(result.t, return_index=True)
    rate = np.gradient(result.series[column][keep], t, edge_order=2)
    return float(np.interp(when, t, rate))


def button_gap(result, stride: int = 1) -> tuple[np.ndarray, np.ndarray]:
    r"""The gap between the arrow at the button and the plunger tip [m] at the field's times.

    .. math::  g(t) = -\left(\sigma\,y(x_\gamma(t), t) + y_p\right) = -\delta(t),

    positive when the arrow is clear of the plunger tip (on its stop at :math:`Y = -\sigma y_p`),
    negative when it depresses the plunger (or, without a button, where it passes through the
    button's place). :math:`x_\gamma` is the series ``x_contact`` interpolated linearly at the
    field times (rows where it is NaN, after t_g, are left out); :math:`y(x_\gamma, t)` is the
    natural cubic spline in x of the field row (natural: y'' = 0 at both ends, the beam's end
    conditions). Where R = 0 the field is smooth and the spline's error is O(h^4) (h the field
    grid spacing); under a point force, y''' jumps at :math:`x_\gamma` and it is O(h^3).
    ``stride`` uses every stride-th grid point (for the error estimate of :func:`clearance`).
    """
    x = result.field_x[::stride]
    if x[-1] != result.field_x[-1]:
        raise ValueError(f"button_gap: stride {stride} does not end on the last grid point")
    where = np.interp(result.field_t, result.t, result.series["x_contact"])
    rows = np.nonzero(np.isfinite(where) & (where >= x[0] - 1e-12) & (where <= x[-1] + 1e-12))[0]
    xc = np.clip(where[rows], x[0], x[-1])
    spline = CubicSpline(x, result.field_y[rows][:, ::stride], axis=1, bc_type="natural")
    k = np.clip(np.searchsorted(x, xc, side="right") - 1, 0, len(x) - 2)
    dx = xc - x[k]
    c = spline.c[:, k, np.arange(len(rows))]                       # (4, rows)
    y = ((c[0] * dx + c[1]) * dx + c[2]) * dx + c[3]
    return result.field_t[rows], -np.asarray(result.case.grip.depression(y), dtype=float)


def gap_at_grip(result) -> float | None:
    """The gap at t_g [m], when the nock passes the button: -(sigma y_nock(t_g) + y_p) from the
    y_nock series (x_gamma(t_g) = 0, the nock itself); None if t_g is missing or outside the
    series."""
    y_nock = value_at(result, "y_nock", result.events.get("t_g"))
    return None if y_nock is None else -float(result.case.grip.depression(y_nock))


def clearance(result) -> dict:
    r"""How close the arrow at the button comes back to the plunger tip after it has left it.

    From the gap g(t) of :func:`button_gap` on the field's times up to t_g, with the gap at t_g
    itself (``gap_t_g``) as the window's last point:

    - with contact (t_f given): g = 0 at t_f and grows as the arrow moves away. ``t_star`` is
      the time of g's first local maximum after t_f (the first field sample followed by a smaller
      one), or t_g if g grows all the way; ``clearance`` is the minimum of g over
      [t_star, t_g] and ``t_clearance`` its time: how close the arrow swings back to the button
      (g(t_g) when g only grows);
    - without contact (no t_f): the minimum of g over [0, t_g] (``t_star`` = 0); a negative value
      is how far the arrow passes into the button's place;
    - a contact held to t_g (bilateral spring, rigid constraint: no field sample after t_f), or
      a run that ends in contact before t_g (``model.end_time``): no clearance, ``note`` says why.

    Also ``gap_t_g``: the gap at t_g, when the nock passes the button: -(sigma y_nock(t_g) + y_p)
    from the y_nock series (x_gamma = 0; None if t_g is missing or outside the series);
    ``interpolation_error``: max over the window of |g_h - g_2h| / 15, the Richardson estimate of
    the O(h^4) spline error of g (g_2h from every second grid point); ``window``: [start, end]
    [s]. Without t_g (a run ended by ``model.end_time``) the window ends at the last sample.
    """
    ev = result.events
    t, gap = button_gap(result)
    t_f, t_g = ev.get("t_f"), ev.get("t_g")
    start = t_f if t_f is not None else 0.0
    end = t_g if t_g is not None else float(result.t[-1])
    out = {"clearance": None, "t_clearance": None, "t_star": None, "gap_t_g": None,
           "interpolation_error": None, "window": [start, end], "note": ""}
    out["gap_t_g"] = gap_at_grip(result)
    if out["gap_t_g"] is None and t_g is not None:
        out["note"] = f"t_g = {t_g * 1e3:.4g} ms is outside the series; "
    window = ((t > start) if t_f is not None else (t >= start)) & (t <= end)
    if not window.any():
        out["note"] += ("the contact holds until t_g" if t_g is not None else
                        f"the run ends at {end * 1e3:.4g} ms (model.end_time) in contact, "
                        "before t_g")
        return out
    tw, gw = t[window], gap[window]
    t2, gap2 = button_gap(result, stride=2)
    if np.array_equal(t2, t):
        out["interpolation_error"] = float(np.max(np.abs(gw - gap2[window]))) / 15
    if out["gap_t_g"] is not None and tw[-1] < t_g:   # the field's last row is before t_g
        tw, gw = np.append(tw, t_g), np.append(gw, out["gap_t_g"])
    first = 0
    if t_f is not None:
        falling = np.nonzero(np.diff(gw) < 0)[0]
        first = int(falling[0]) if falling.size else len(gw) - 1
    k = first + int(np.argmin(gw[first:]))
    out["t_star"] = float(tw[first]) if t_f is not None else start
    out["clearance"], out["t_clearance"] = float(gw[k]), float(tw[k])
    if t_f is None:
        out["note"] += "no contact: window from t = 0"
    elif t_g is None:
        out["note"] += f"the run ends at {end * 1e3:.4g} ms (model.end_time), before t_g"
    return out


def nock_force_jump(result) -> float:
    r"""The jump of the transverse force at the nock at t_l [N]: :math:`k_n\,y(0, t_l)`, the
    string's lateral spring force (:math:`k_n = \eta_b k_{ys}`, seed eq 6) that vanishes when
    the nock leaves the string; NaN without t_l. Signed: the string pulls the nock with
    :math:`-k_n y`, so a positive value is a string that let go while pulling toward -Y."""
    return result.case.bow.string_stiffness * at_event(result, "y_nock", "t_l")


def curvature(result, stride: int = 1) -> np.ndarray:
    r""":math:`y''(x, t)` [1/m] on the field's times and grid (every ``stride``-th point): the
    second derivative of the natural cubic spline in x of each field row (natural: y'' = 0 at
    both ends, the free beam's end conditions). At the knots its error is O(h^2) (h the field
    grid spacing) where y is smooth; under the button's point force the third derivative jumps and y''
    has a kink, resolved to O(h) between knots."""
    x = result.field_x[::stride]
    if x[-1] != result.field_x[-1]:
        raise ValueError(f"curvature: stride {stride} does not end on the last grid point")
    return CubicSpline(x, result.field_y[:, ::stride], axis=1, bc_type="natural")(x, 2)


def peak_strain(result) -> float:
    r"""The peak bending strain [-]: :math:`\max_{x,t} |y''(x, t)|\,d/2` over the run, from
    the stored field (:func:`curvature`; d the shaft's outer diameter). The maximum is taken
    over the field's output times and grid points, so it is low by the sampling in t and x
    besides the spline's O(h^2)."""
    return float(np.max(np.abs(curvature(result)))) * result.case.arrow.outer_diameter / 2


def median_crossing(result) -> float | None:
    """The time [s] the nock crosses the median plane nearest t_l: of the sign changes of the
    y_nock series between t_r (the end of the finger release; 0 without one) and t_g, located
    by linear interpolation between the samples either side, the one closest to t_l. None
    without t_l or t_g, or without a crossing. Kooi's criterion of a matched arrow: it is about
    t_l (the nock crosses the median plane again when it leaves the string)."""
    ev = result.events
    t_l, t_g = ev.get("t_l"), ev.get("t_g")
    if t_l is None or t_g is None:
        return None
    window = (result.t >= (ev.get("t_r") or 0.0)) & (result.t <= t_g)
    t, y = result.t[window], result.series["y_nock"][window]
    t, y = t[y != 0], y[y != 0]
    k = np.nonzero(np.diff(np.sign(y)) != 0)[0]
    if not k.size:
        return None
    crossings = t[k] - y[k] * (t[k + 1] - t[k]) / (y[k + 1] - y[k])
    return float(crossings[np.argmin(np.abs(crossings - t_l))])


def archer_clearance(result) -> float | None:
    """The clearance of :func:`clearance`, and 0 where the contact holds until t_g (t_f = t_g:
    the arrow leaves the button only as the nock passes it, nothing clears); None where the
    clearance does not exist otherwise (no t_g, a run ended in contact)."""
    ev = result.events
    if ev.get("t_f") is not None and ev.get("t_g") is not None and ev["t_f"] >= ev["t_g"]:
        return 0.0
    return clearance(result)["clearance"]

def _optional(function):
    """``function(result)`` with None as NaN (a quantity's value)."""
    def value(result):
        found = function(result)
        return math.nan if found is None else float(found)
    return value


def nock_lateral_velocity(result) -> float | None:
    """dy(0, t)/dt at t_g [m/s] (:func:`rate_at` of the y_nock series; None without t_g)."""
    return rate_at(result, "y_nock", result.events.get("t_g"))


def _event_quantity(name):
    return lambda result: event(result, name)


def _column_quantity(column, name):
    return lambda result: at_event(result, column, name)


#: name -> Quantity, in the order tables list them.
QUANTITIES: Mapping[str, Quantity] = MappingProxyType({
    "t_f": Quantity("s", "end of the last contact with the button (event t_f)", False,
                    _event_quantity("t_f")),
    "t_l": Quantity("s", "time the nock leaves the string (event t_l)", False,
                    _event_quantity("t_l")),
    "t_g": Quantity("s", "time the nock passes the grip (event t_g)", False,
                    _event_quantity("t_g")),
    "exit_speed": Quantity("m/s", "forward speed of the arrow's centre of mass at t_l", False,
                           exit_speed),
    "nock_speed": Quantity("m/s", "forward speed of the nock at t_l", False,
                           _column_quantity("v", "t_l")),
    "peak_R": Quantity("N", "peak |R| of the grip contact force", True, peak_force),
    "contact_impulse": Quantity("N s", "impulse of the grip contact force, the integral of |R|",
                                True, contact_impulse),
    "y_nock_t_l": Quantity("m", "nock deflection y(0, t) at t_l", True,
                           _column_quantity("y_nock", "t_l")),
    "y_nock_t_g": Quantity("m", "nock deflection y(0, t) at t_g", True,
                           _column_quantity("y_nock", "t_g")),
    "y_head_t_l": Quantity("m", "head deflection y(l, t) at t_l", True,
                           _column_quantity("y_head", "t_l")),
    "y_head_t_g": Quantity("m", "head deflection y(l, t) at t_g", True,
                           _column_quantity("y_head", "t_g")),
    "clearance": Quantity("m", "closest return of the arrow to the plunger tip after t_f, up to "
                          "t_g (the gap's minimum; 0 in contact until t_g)", True,
                          _optional(archer_clearance)),
    "gap_t_g": Quantity("m", "gap between the nock and the plunger tip at t_g, "
                        "-(sigma y_nock + y_p)", True, _optional(gap_at_grip)),
    "v_nock_lateral_t_g": Quantity("m/s", "nock's lateral velocity dy(0, t)/dt at t_g", True,
                                   _optional(nock_lateral_velocity)),
    "nock_force_jump_t_l": Quantity("N", "jump of the transverse nock force at t_l, "
                                    "k_n y(0, t_l)", True, nock_force_jump),
    "t_cross": Quantity("s", "the nock crosses the median plane, the crossing nearest t_l "
                        "(Kooi's criterion: about t_l)", False, _optional(median_crossing)),
    "peak_strain": Quantity("1", "peak bending strain max |y''| d/2 over the run (stored field)",
                            True, peak_strain),
})


def values(result) -> dict:
    """{name: value} of every quantity of :data:`QUANTITIES` (NaN where it does not exist)."""
    return {name: q.value(result) for name, q in QUANTITIES.items()}
