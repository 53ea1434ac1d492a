r"""The rigid forward motion of the arrow, shared by every solver (model spec, seed eqs 1, 2, 10).

.. math::

    m_s \ddot s = E(D), \quad D = l_n - s, \quad s(0) = \dot s(0) = 0,

while :math:`D > l_0`; :math:`E = 0` afterwards, so the arrow coasts at the exit speed.

- Linear bow, closed form: :math:`s = (l_n - l_0)(1 - \cos\omega t)`,
  :math:`\omega = \sqrt{\eta_k k_{xs} / m_s}`, until :math:`t_l = \pi / (2\omega)`.
- Tabulated bow (:class:`bowarrow.bow_force.TabulatedBow`, E(D) a PCHIP, cubic between its
  knots): by the energy integral and a quadrature, no ODE integration (:class:`TableMotion`),
  computed once per (table, l_n, m_s) in a process.

Events: :math:`t_r` (s = s_r, end of the finger release), :math:`t_l` (D = l_0, the string
leaves), :math:`t_g` (s = l_n, the nock passes the grip). The finger-release nock path is
:math:`y(0, t) = -y_r\,p(s(t)/s_r)` for :math:`t < t_r`, with its first two time derivatives.
"""

from __future__ import annotations

import bisect
import functools
import math
from dataclasses import dataclass

import numpy as np

from bowarrow.case import Case
from bowarrow.errors import CaseError

#: Gauss-Legendre points per interval of the quadrature of t(D) (exact for degree 2 GAUSS - 1).
GAUSS = 10

#: Extra nodes of the tabulated motion, equally spaced in u = sqrt(l_n - D), besides the table's
#: knots: they bound the interval length near full draw, where the knots are far apart in time.
REFINE = 64

#: A node interval is split (at most MAX_SPLITS times over) while its interpolant misses the
#: exact s or v at its quarter point by more than SPLIT_TOL of the stroke l_n - l_0 or the exit
#: speed.
SPLIT_TOL = 1e-13
MAX_SPLITS = 8


@dataclass(frozen=True)
class Events:
    """Event times of the forward motion [s]; ``inf`` if it never happens."""

    t_r: float | None  #: end of finger release, s = s_r (None without a finger release)
    t_l: float  #: string leaves the nock, D = l_0
    t_g: float  #: nock passes the grip, s = l_n


class ForwardMotion:
    """The rigid forward motion s(t) of a case and the quantities derived from it.

    Parameters
    ----------
    case : Case
        The case; uses m_s, the bow force E(D), l_n, l_0 and the release.

    Attributes
    ----------
    events : Events
        t_r, t_l, t_g.
    exit_speed : float
        v(t_l) [m/s] (0 if the string never leaves).
    method : str
        'closed form' (linear bow), :attr:`TableMotion.method` (table) or 'at rest' (no force).
    """

    def __init__(self, case: Case):
        self.case = case
        bow = case.bow
        self._mass = case.arrow.mass
        self._travel = bow.draw_length - bow.brace_height  # s at t_l
        kind = bow.force.kind
        if kind == "linear":
            f = bow.force
            self._omega = math.sqrt(f.efficiency * f.stiffness / self._mass)
            t_l = math.pi / (2 * self._omega)
            self.method = "closed form"
        elif kind == "table":
            self._table = table_motion(bow.force, bow.draw_length, self._mass)
            t_l = self._table.t_l
            self.method = TableMotion.method
        else:
            t_l = math.inf
            self.method = "at rest"
        self._t_l = t_l
        self.exit_speed = float(self._before_exit(np.asarray(t_l))[1]) if math.isfinite(t_l) else 0.0
        t_g = t_l + bow.brace_height / self.exit_speed if math.isfinite(t_l) else math.inf
        release = case.release
        t_r = self.time_at(release.finger_travel) if release.kind == "finger" else None
        self.events = Events(t_r, t_l, t_g)

    # -- motion ------------------------------------------------------------------------------
    def _before_exit(self, t):
        """(s, v, a) for 0 <= t <= t_l."""
        kind = self.case.bow.force.kind
        if kind == "linear":
            w, amp = self._omega, self._travel
            return amp * (1 - np.cos(w * t)), amp * w * np.sin(w * t), amp * w**2 * np.cos(w * t)
        if kind == "table":
            s, v = self._table.state(t)
            return s, v, self.case.bow.force(self.case.bow.draw_length - s) / self._mass
        zero = np.zeros_like(t)
        return zero, zero, zero

    def state(self, t):
        """s [m], v = ds/dt [m/s] and a = dv/dt [m/s^2] at time(s) t >= 0 [s]."""
        t = np.asarray(t, dtype=float)
        if np.any(t < 0):
            raise ValueError("forward motion: t must be >= 0")
        t_l = self._t_l
        inside = np.minimum(t, t_l) if math.isfinite(t_l) else t
        s, v, a = (np.asarray(q, dtype=float) for q in self._before_exit(inside))
        if math.isfinite(t_l):
            after = t > t_l
            s = np.where(after, self._travel + self.exit_speed * (t - t_l), s)
            v = np.where(after, self.exit_speed, v)
            a = np.where(after, 0.0, a)
        return s, v, a

    def at(self, t: float) -> tuple[float, float, float, float]:
        """(s [m], v [m/s], a [m/s^2], E [N]) at one time t >= 0, as floats.

        The scalar form of :meth:`state` and :meth:`force` for a solver's inner loop (no array
        overhead); the same formulas, so the same values to rounding.
        """
        t_l = self._t_l
        if t > t_l:
            return self._travel + self.exit_speed * (t - t_l), self.exit_speed, 0.0, 0.0
        bow = self.case.bow
        kind = bow.force.kind
        if kind == "linear":
            w, amp = self._omega, self._travel
            c = math.cos(w * t)
            s, v, a = amp * (1 - c), amp * w * math.sin(w * t), amp * w**2 * c
            f = bow.force
            e = f.efficiency * f.stiffness * max(bow.draw_length - s - f.brace_height, 0.0)
        elif kind == "table":
            s, v = self._table.at(t)
            e = bow.force(bow.draw_length - s)
            a = e / self._mass
        else:
            return 0.0, 0.0, 0.0, 0.0
        return s, v, a, (e if t < t_l else 0.0)

    def nock_at(self, t: float) -> float:
        """The prescribed nock deflection y(0, t) [m] at one time t <= t_r, as a float."""
        release = self.case.release
        xi = min(self.at(min(t, self.events.t_r))[0] / release.finger_travel, 1.0)
        p = xi if release.finger_path != "smooth" else xi**3 * (10 - 15 * xi + 6 * xi**2)
        return -release.finger_offset * p

    def s(self, t):
        """Nock displacement s(t) [m]."""
        return self.state(t)[0]

    def v(self, t):
        """Forward speed ds/dt [m/s]."""
        return self.state(t)[1]

    def force(self, t):
        """Acceleration force E(t) = E(l_n - s(t)) [N]; zero after t_l."""
        s = self.s(t)
        e = self.case.bow.force(self.case.bow.draw_length - s)
        return np.where(np.asarray(t) < self._t_l, e, 0.0)

    def work(self, s):
        """The work of the bow force, int_{l_n - s}^{l_n} E(D) dD [J], at displacements s >= 0
        [m] (exact; constant once D reaches l_0)."""
        bow = self.case.bow
        d = np.maximum(bow.draw_length - np.asarray(s, dtype=float), bow.brace_height)
        kind = bow.force.kind
        if kind == "linear":
            k = bow.force.efficiency * bow.force.stiffness
            return 0.5 * k * (self._travel**2 - (d - bow.brace_height) ** 2)
        if kind == "table":
            return self._table.work(d)
        return np.zeros_like(d)

    def contact_point(self, t):
        """Material coordinate at the button, x_gamma(t) = l_n - s(t) [m] (seed eq 10)."""
        return self.case.bow.draw_length - self.s(t)

    def time_at(self, distance: float) -> float:
        """The time t at which s(t) = distance [s] (s is increasing); inf if never."""
        if distance <= 0:
            return 0.0
        if not math.isfinite(self._t_l):
            return math.inf  # no bow force: the arrow never moves
        if distance >= self._travel:
            return self._t_l + (distance - self._travel) / self.exit_speed
        if self.case.bow.force.kind == "linear":
            return math.acos(1 - distance / self._travel) / self._omega
        return self._table.time_at(self.case.bow.draw_length - distance)

    # -- finger release ---------------------------------------------------------------------
    def nock_path(self, t):
        r"""Prescribed nock path during the finger release and its time derivatives.

        :math:`y = -y_r p(\xi)`, :math:`\xi = s/s_r`; :math:`\dot y = -y_r p'(\xi) v / s_r`;
        :math:`\ddot y = -y_r (p''(\xi) v^2/s_r^2 + p'(\xi) a / s_r)`. Valid for t <= t_r; after t_r
        the nock is free and this returns the frozen end value with zero rates.

        Returns
        -------
        y, ydot, yddot : ndarray
            [m], [m/s], [m/s^2].
        """
        release = self.case.release
        if release.kind != "finger":
            raise ValueError("nock_path: this case has no finger release (release.kind = "
                             f"{release.kind!r})")
        t = np.asarray(t, dtype=float)
        s, v, a = self.state(np.minimum(t, self.events.t_r))
        s_r, y_r = release.finger_travel, release.finger_offset
        p, dp, ddp = release.path(s / s_r)
        during = t < self.events.t_r
        y = -y_r * p
        ydot = np.where(during, -y_r * dp * v / s_r, 0.0)
        yddot = np.where(during, -y_r * (ddp * v**2 / s_r**2 + dp * a / s_r), 0.0)
        return y, ydot, yddot

    @property
    def end_time(self) -> float:
        """End of a run [s]: the case's model.end_time, or t_g."""
        end = self.case.model.end_time
        return end if end is not None else self.events.t_g


class TableMotion:
    r"""The forward motion under a tabulated bow, from the energy integral (no ODE integration).

    E(D) is the table's PCHIP: a cubic on each knot interval (it is zero below l_0). With
    :math:`W(D) = \int_D^{l_n} E\,dD'`, exact on each knot interval (its cubic integrated in
    :math:`\delta = D_{hi} - D` from the interval's upper end, so that no large sums cancel),

    .. math::

        \tfrac12 m_s v^2 = W(D), \qquad
        t(D) = \int_D^{l_n} \frac{dD'}{v(D')} = \int_0^{u} \frac{2u'}{v(l_n - u'^2)}\,du',
        \quad u = \sqrt{l_n - D},

    the second form without the start's :math:`v \sim \sqrt{l_n - D}` singularity (its
    integrand is analytic on each knot interval), by Gauss-Legendre quadrature, GAUSS points per
    interval between nodes: the table's knots in [l_0, l_n], l_0, l_n and REFINE points equally
    spaced in u. At the nodes t, s = l_n - D, v and a = E/m_s are exact to the quadrature (and
    t_l, the exit speed :math:`\sqrt{2 W(l_0)/m_s}` to rounding); between them s(t) is the quintic
    Hermite interpolant of (s, v, a) at both ends (s is analytic inside an interval, where E is one
    cubic, so it converges as the interval's sixth power).

    Parameters
    ----------
    force : TabulatedBow
        E(D) [N].
    draw_length : float
        l_n [m], where the motion starts at rest.
    mass : float
        m_s [kg].

    Attributes
    ----------
    t_l : float
        The time [s] at which D = l_0.
    """

    method = (f"energy integral of the PCHIP table and Gauss-Legendre quadrature of t(D) "
              f"({GAUSS} points per interval), quintic Hermite s(t) between the nodes")

    def __init__(self, force, draw_length: float, mass: float):
        e0 = float(force(float(draw_length)))
        if not e0 > 0:
            raise CaseError(f"bow.force_table: E(l_n) = {e0} N at full draw; the arrow does not move")
        self._force, self._l_n, self._mass = force, float(draw_length), float(mass)
        knots = np.asarray(force._knots)
        l_0 = force.brace_height
        u = np.linspace(0.0, math.sqrt(self._l_n - l_0), REFINE + 1)
        inside = knots[(knots > l_0) & (knots < self._l_n)]
        d = np.unique(np.concatenate([[l_0, self._l_n], inside, self._l_n - u[1:-1] ** 2]))[::-1]
        for _ in range(MAX_SPLITS):
            self._nodes(d)
            split = self._unresolved()
            if len(split) == 0:
                break
            d = np.unique(np.concatenate([d, split]))[::-1]
        self.t_l = float(self._t[-1])
        self._rows = self._coef.T.tolist()
        self._times = self._t.tolist()

    def _nodes(self, d):
        """t, W and the interpolant on the nodes d (from l_n down to l_0)."""
        self._d = d
        k = np.arange(len(d) - 1)
        self._w = np.concatenate([[0.0], np.cumsum(self._increments(d[:-1] - d[1:], k))])
        dt = self._durations(d)
        self._t = np.concatenate([[0.0], np.cumsum(dt)])
        v = np.sqrt(2.0 * self._w / self._mass)
        a = np.asarray(self._force(d)) / self._mass
        self._coef = self._hermite(self._t, dt, d[:-1] - d[1:], self._l_n - d, v, a)

    def _unresolved(self):
        """The quarter points (in u; the interpolant's error in v vanishes at the midpoint) of
        the node intervals whose interpolant misses the exact s or v there by more than
        SPLIT_TOL of the stroke or the exit speed, as draw lengths [m]."""
        d, l_n = self._d, self._l_n
        k = np.arange(len(d) - 1)
        u = np.sqrt(l_n - d)
        off = (d[:-1] - d[1:]) / (u[:-1] + u[1:]) / 4     # a quarter of the interval in u
        delta = off * (2 * u[:-1] + off)                   # D_k - D there
        t_m = self._t[:-1] + self._durations(d, k, d[:-1] - delta)
        s, v = self.state(t_m)
        exact_v = self._speed(delta, k)
        bad = ((np.abs(s - (l_n - d[:-1] + delta)) > SPLIT_TOL * (l_n - d[-1]))
               | (np.abs(v - exact_v) > SPLIT_TOL * exact_v[-1]))
        return (d[:-1] - delta)[bad]

    # -- the energy integral ----------------------------------------------------------------
    def _increments(self, delta, k):
        r"""int_{D_k - delta}^{D_k} E dD [J] for 0 <= delta within node interval k (below node
        k), exact: the cubic of its knot interval expanded at :math:`D_k` in delta."""
        x, c = self._force._interp.x, self._force._interp.c
        piece = self._piece(k)
        c = c[:, piece]
        h = self._d[k] - x[piece]
        e = ((c[0] * h + c[1]) * h + c[2]) * h + c[3]      # E and its derivatives over 1, 1, 2, 6 at D_k
        e1 = (3 * c[0] * h + 2 * c[1]) * h + c[2]
        e2 = 3 * c[0] * h + c[1]
        e3 = c[0]
        return delta * (e - delta * (e1 / 2 - delta * (e2 / 3 - delta * e3 / 4)))

    def _piece(self, k):
        """The PCHIP piece of the node interval k = [D_k+1, D_k] (by its midpoint)."""
        x = self._force._interp.x
        mid = 0.5 * (self._d[k] + self._d[k + 1])
        return np.clip(np.searchsorted(x, mid, "right") - 1, 0, len(x) - 2)

    def _speed(self, delta, k):
        """v [m/s] at D = D_k - delta inside node interval k (arrays of one shape)."""
        return np.sqrt(2.0 * (self._w[k] + self._increments(delta, k)) / self._mass)

    def _durations(self, d, k=None, lower=None):
        r"""The time [s] to travel each node interval k from its upper end D_k down to ``lower``
        (default: its lower end), by Gauss-Legendre in u (class docstring)."""
        k = np.arange(len(d) - 1) if k is None else np.atleast_1d(k)
        lo = d[k + 1] if lower is None else np.atleast_1d(lower)
        u_a = np.sqrt(self._l_n - d[k])
        # the interval's length in u and the offsets D_k - D of the Gauss points, from the
        # exact D_k - lower (differences of u lose digits on a short interval)
        half = ((d[k] - lo) / (u_a + np.sqrt(self._l_n - lo)))[:, None] / 2
        x, wq = np.polynomial.legendre.leggauss(GAUSS)
        off = half * (1 + x)
        uq = u_a[:, None] + off
        delta = off * (u_a[:, None] + uq)
        kk = np.broadcast_to(k[:, None], uq.shape)
        return np.sum(wq * 2 * uq / self._speed(delta, kk), axis=1) * half[:, 0]

    @staticmethod
    def _hermite(t, h, ds, s, v, a):
        """Per node interval, (t_0, s_0, v_0, a_0/2, c_3, c_4, c_5) of the quintic Hermite
        s(t_0 + tau) = s_0 + v_0 tau + a_0/2 tau^2 + c_3 tau^3 + c_4 tau^4 + c_5 tau^5, from the
        nodes' t, s, v, a and each interval's duration h and travel ds, taken as computed (not
        as differences of t and s, which lose digits on a short interval)."""
        big_a = (ds - (v[:-1] + a[:-1] * h / 2) * h) / h**3
        big_b = (np.diff(v) - a[:-1] * h) / h**2
        big_c = np.diff(a) / h
        c3 = 10 * big_a - 4 * big_b + big_c / 2
        c4 = (-15 * big_a + 7 * big_b - big_c) / h
        c5 = (6 * big_a - 3 * big_b + big_c / 2) / h**2
        return np.array([t[:-1], s[:-1], v[:-1], a[:-1] / 2, c3, c4, c5])

    # -- evaluation -------------------------------------------------------------------------
    def state(self, t):
        """(s [m], v [m/s]) at times 0 <= t <= t_l (arrays)."""
        t = np.asarray(t, dtype=float)
        k = np.clip(np.searchsorted(self._t, t, "right") - 1, 0, len(self._t) - 2)
        t0, s0, v0, a2, c3, c4, c5 = self._coef[:, k]
        tau = t - t0
        s = s0 + tau * (v0 + tau * (a2 + tau * (c3 + tau * (c4 + tau * c5))))
        v = v0 + tau * (2 * a2 + tau * (3 * c3 + tau * (4 * c4 + tau * 5 * c5)))
        return s, v

    def at(self, t: float) -> tuple[float, float]:
        """:meth:`state` at one time, in Python floats (the same operations)."""
        k = min(max(bisect.bisect_right(self._times, t) - 1, 0), len(self._times) - 2)
        t0, s0, v0, a2, c3, c4, c5 = self._rows[k]
        tau = t - t0
        return (s0 + tau * (v0 + tau * (a2 + tau * (c3 + tau * (c4 + tau * c5)))),
                v0 + tau * (2 * a2 + tau * (3 * c3 + tau * (4 * c4 + tau * 5 * c5))))

    def time_at(self, draw: float) -> float:
        """The time [s] at which D = draw, l_0 <= draw <= l_n, by the quadrature (exact)."""
        k = min(max(int(np.searchsorted(-self._d, -draw, "left")) - 1, 0), len(self._d) - 2)
        return float(self._t[k] + self._durations(self._d, k, draw)[0])

    def work(self, draw):
        """W(D) = int_D^{l_n} E dD' [J] at draw lengths l_0 <= D <= l_n (arrays)."""
        draw = np.asarray(draw, dtype=float)
        k = np.clip(np.searchsorted(-self._d, -draw, "left") - 1, 0, len(self._d) - 2)
        return self._w[k] + self._increments(self._d[k] - draw, k)


@functools.lru_cache(maxsize=16)
def table_motion(force, draw_length: float, mass: float) -> TableMotion:
    """The :class:`TableMotion` of a table, l_n [m] and m_s [kg], built once per process (a
    tabulated bow's runs, a study's levels, share it)."""
    return TableMotion(force, draw_length, mass)
