r"""One time step of the semi-discrete arrow: Newmark's average-acceleration (trapezoidal) rule.

The semi-discrete system of :mod:`fd_model.arrow.discretization` (SI units)

.. math::

    M \ddot y + \big(K_b + E(t) K_{H1} + k_n e_0 e_0^T + k\,w w^T\big) y = F(t) + R_0\,w

(a button spring acting at the contact point, :math:`R = R_0 - k\,w^T y`, affine in y: the
stiffness k of its branch in the matrix, its force at :math:`w^T y = 0`, :math:`R_0`, on the
right-hand side; see :mod:`fd_model.arrow.solver`) is advanced from :math:`t_n` to
:math:`t_{n+1} = t_n + \Delta t` by

.. math::

    y_{n+1} = y_n + \tfrac{\Delta t}{2}(\dot y_n + \dot y_{n+1}), \qquad
    \dot y_{n+1} = \dot y_n + \tfrac{\Delta t}{2}(\ddot y_n + \ddot y_{n+1}),

with the equation of motion at :math:`t_{n+1}`, i.e. one symmetric banded solve (pentadiagonal,
plus the 4x4 block of a button spring)

.. math::

    \Big(\tfrac{4}{\Delta t^2} M + K_{n+1}\Big) y_{n+1}
        = M\Big(\tfrac{4}{\Delta t^2} y_n + \tfrac{4}{\Delta t}\dot y_n + \ddot y_n\Big) + F_{n+1}

(LAPACK ``dpbsv``, banded Cholesky, three super-diagonals). Second order, A-stable, no numerical
damping: the bending stiffness puts no limit on :math:`\Delta t`. The rule gives exactly
:math:`T_{n+1} - T_n = \tfrac12 (M\ddot y_n + M\ddot y_{n+1})^T (y_{n+1} - y_n)`, which is
the discrete energy balance every work term of :mod:`fd_model.arrow.solver` is built on.

Constraints, enforced at :math:`t_{n+1}` by symmetric elimination of the row and column:

- a prescribed nock, :math:`y_0 = y_{nock}(t_{n+1})` (finger release), whose velocity and
  acceleration are set from the path too, :math:`\dot y_0 = \dot y_{nock}`,
  :math:`\ddot y_0 = \ddot y_{nock}` (the trapezoidal recurrence driven by positions alone
  gives the held node an acceleration error that alternates from step to step and does not
  decay); with the lumped (diagonal) mass no other row sees them. The fingers' reaction is
  row 0 of the equation of motion with that exact acceleration,
  :math:`P = M_0 \ddot y_{nock} + (K y)_0 - f_0`;
- a hinged head, :math:`y_N = 0`;
- a rigid button: R acts along w as a force constant over the step, :math:`\bar R` (its step
  mean), added to the trapezoidal rule as :math:`\Delta t\,M^{-1} w \bar R` in the velocity
  (and :math:`\tfrac{\Delta t^2}{2} M^{-1} w \bar R` in the position); the accelerations kept
  in the state exclude it. :math:`\bar R` is the Lagrange multiplier of the constraint imposed at
  the velocity level at :math:`t_{n+1}` (index 2),
  :math:`\tfrac{d}{dt} y(x_\gamma(t), t) = w^T \dot y_{n+1} - \dot s\,y'(x_\gamma) = 0`, with
  :math:`\dot y_{n+1} = 2 (y_{n+1} - y_n)/\Delta t - \dot y_n`: i.e. :math:`g^T y_{n+1} = c`,
  :math:`g = \tfrac{2}{\Delta t} w - \dot s\,(e_{j+1} - e_j)/h`,
  :math:`c = \tfrac{2}{\Delta t} w^T y_n + w^T \dot y_n`. y(x_gamma) = 0 holds at engagement and
  drifts by O(dt^2) after. Why not the textbook end-point multiplier of the position constraint:
  with the trapezoidal rule it oscillates from step to step and is singular as the step shrinks,
  so a unilateral button chatters and its release cannot be located. Two right-hand sides for
  one factorization, :math:`A z = b`, :math:`A u = w`, :math:`2\bar R = (c - g^T z)/g^T u`,
  :math:`y = z + 2\bar R u`. The energy it puts in is :math:`\bar R\,w^T (y_{n+1} - y_n)`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from scipy.linalg.lapack import dpbsv, dpbtrf, dpbtrs

from bowarrow.errors import SolverError
from fd_model.arrow.discretization import BANDS, BeamGrid

# the upper triangle of a 4x4 block at nodes k0..k0+3, entries (p, q), p <= q, at
# ab[BANDS + p - q, k0 + q]: their offsets in the column-major storage of ab, for k0 = 0
_P, _Q = np.triu_indices(4)
_BLOCK = (BANDS + _P - _Q) + (BANDS + 1) * _Q
# the entries A[0, 1..BANDS] (ab[BANDS - i, i]) in the column-major storage of ab
_ROW0 = slice(2 * BANDS, BANDS * (BANDS + 1) + 1, BANDS)

#: Step sizes whose K_b + 4/dt^2 M is kept (each switch location trial brings a new one).
MAX_STEP_SIZES = 256


@dataclass(slots=True)
class State:
    """The discrete state at one time level: t [s], y [m], ydot [m/s], yddot [m/s^2], the
    contact force R [N], y(x_gamma) = w^T y [m] at the contact point of the loads, and the
    fingers' reaction on the nock [N], at that time."""

    t: float
    y: np.ndarray
    v: np.ndarray
    a: np.ndarray
    contact_force: float = 0.0
    contact_deflection: float = 0.0
    finger_force: float = 0.0


class Loads(NamedTuple):
    """What the system sees at the end of a step (a named tuple: cheap to build every step).

    Attributes
    ----------
    bow_force : float
        E [N], scales the axial stiffness.
    string : float
        k_n [N/m] (0 after t_l).
    nock : tuple or None
        Prescribed (y, ydot, yddot) of the nock [m, m/s, m/s^2], or None if the nock is free.
    hinged : bool
        y(l) = 0.
    contact : str
        'spring' (R = force0 - stiffness w^T y), 'rigid' (multiplier), or 'off'.
    point : tuple (k0, w, w')
        Interpolation at the contact point (see :meth:`BeamGrid.points`).
    source : ndarray or None
        External nodal forces [N] (method of manufactured solutions).
    speed : float
        Forward speed ds/dt [m/s], the rate at which x_gamma moves back along the arrow (rigid
        contact).
    stiffness : float
        k [N/m] of a spring contact (the slope -dR/dy of its branch).
    force0 : float
        R_0 [N] of a spring contact: its force at y(x_gamma) = 0 (the affine part of the branch).
    """

    bow_force: float
    string: float
    nock: tuple | None
    hinged: bool
    contact: str
    point: tuple
    source: np.ndarray | None = None
    speed: float = 0.0
    stiffness: float = 0.0
    force0: float = 0.0


def not_definite(t1: float, info: int) -> SolverError:
    """The error of a step matrix that is not positive definite at t1 [s] (info: the order of
    the leading minor that is not, as LAPACK's dpbsv reports it)."""
    return SolverError(f"t = {t1 * 1e3:.6f} ms: the step matrix is not positive definite "
                       f"(LAPACK dpbsv info = {info}): the compression exceeds what the "
                       "arrow can carry at this step size")


class Newmark:
    """The trapezoidal step for one grid.

    Parameters
    ----------
    grid : BeamGrid
    """

    method = "Newmark average acceleration (trapezoidal rule), banded Cholesky (LAPACK dpbsv)"

    def __init__(self, grid: BeamGrid):
        self.grid = grid
        self.solves = 0
        # band storage in column-major order, so that dpbsv factors the step matrix in place:
        # K_H1, K_b + 4/dt^2 M for the step sizes met so far (the steps of a segment differ in
        # their last bits), and the step matrix with a view of its storage
        self._axial = np.asfortranarray(grid.axial_band)
        # row 0 of K_b and K_H1, A[0, j] = ab[BANDS - j, j], j = 0..BANDS
        cols = np.arange(BANDS + 1)
        self._row0_bending = grid.bending_band[BANDS - cols, cols].copy()
        self._row0_axial = grid.axial_band[BANDS - cols, cols].copy()
        self._bases = {}
        self._factors = {}    # dt -> the factor of a constant step matrix (constant_matrix)
        self._ab = np.empty_like(self._axial)
        self._flat = self._ab.reshape(-1, order="F")

    def step(self, state: State, t1: float, loads: Loads) -> State:
        """The state at t1 > state.t with ``loads`` (evaluated at t1)."""
        dt = t1 - state.t
        c = 4.0 / (dt * dt)
        q = (4.0 / dt) * state.v
        rhs = self._right_hand_side(state, c, q, loads)
        if self.constant_matrix(loads):   # factored once per step size: solve only
            y, info = dpbtrs(self._factor(t1, dt, c, loads), self._constrain(rhs, loads, False))
        else:
            self._assemble(dt, c, loads)
            _, y, info = dpbsv(self._ab, self._constrain(rhs, loads), overwrite_ab=1,
                               overwrite_b=1)
        self.solves += 1
        if info != 0:
            raise not_definite(t1, info)
        return self._new_state(state, t1, dt, c, q, y, loads)

    @staticmethod
    def constant_matrix(loads: Loads) -> bool:
        """Whether the step matrix is 4/dt^2 M + K_b alone (with a hinged head's elimination),
        the same for every step of one size: no bow force (E = 0 after t_l), no string, a free
        nock and no spring contact (off or rigid, which only adds a right-hand side)."""
        return (loads.bow_force == 0.0 and loads.string == 0.0 and loads.nock is None
                and loads.contact != "spring")

    def _factor(self, t1: float, dt: float, c: float, loads: Loads) -> np.ndarray:
        """The banded Cholesky factor (LAPACK dpbtrf) of the constant step matrix for step dt,
        kept per step size: the factor dpbsv would compute, so the same solution bit for bit."""
        factor = self._factors.get(dt)
        if factor is None:
            if len(self._factors) == MAX_STEP_SIZES:
                self._factors.clear()
            self._assemble(dt, c, loads)
            self._constrain(np.zeros(self.grid.n + 1), loads)
            factor, info = dpbtrf(self._ab)
            if info != 0:
                raise not_definite(t1, info)
            self._factors[dt] = factor
        return factor

    def _assemble(self, dt: float, c: float, loads: Loads) -> None:
        """The step matrix 4/dt^2 M + K_b + E K_H1 + k_n e_0 e_0^T (+ k w w^T of a spring
        contact) into the band storage ``self._ab``; c = 4/dt^2."""
        g = self.grid
        d = BANDS
        base = self._bases.get(dt)
        if base is None:
            if len(self._bases) == MAX_STEP_SIZES:
                self._bases.clear()
            base = self._bases[dt] = np.array(g.bending_band, order="F")
            base[d] += c * g.mass
        ab = self._ab
        np.multiply(self._axial, loads.bow_force, out=ab)
        ab += base
        ab[d, 0] += loads.string
        if loads.contact == "spring":
            k0, w, _ = loads.point
            kgw = loads.stiffness * w
            self._flat[_BLOCK + (d + 1) * k0] += kgw[_P] * w[_Q]

    def _right_hand_side(self, state: State, c: float, q: np.ndarray, loads: Loads) -> np.ndarray:
        """M (c y_n + q + a_n) + F_n+1 (+ R_0 w of a spring contact), with q = 4/dt ydot_n."""
        rhs = c * state.y  # built in place
        rhs += q
        rhs += state.a
        rhs *= self.grid.mass
        if loads.source is not None:
            rhs += loads.source
        if loads.contact == "spring" and loads.force0:
            k0, w, _ = loads.point
            rhs[k0:k0 + 4] += loads.force0 * w
        return rhs

    def _constrain(self, rhs: np.ndarray, loads: Loads, matrix: bool = True) -> np.ndarray:
        """Eliminate a prescribed nock and a hinged head from the step matrix (unless not
        ``matrix``: a factored constant one has it) and ``rhs``; a rigid button adds the second
        right-hand side w (module docstring)."""
        ab, flat, d = self._ab, self._flat, BANDS
        if loads.nock is not None:
            rhs[1:d + 1] -= flat[_ROW0] * loads.nock[0]
            flat[_ROW0] = 0.0
            ab[d, 0] = 1.0
            rhs[0] = loads.nock[0]
        if loads.hinged:
            if matrix:
                ab[:d, -1] = 0.0
                ab[d, -1] = 1.0
            rhs[-1] = 0.0
        if loads.contact == "rigid":
            k0, w, _ = loads.point
            col = np.zeros_like(rhs)
            col[k0:k0 + 4] = w
            if loads.nock is not None:
                col[0] = 0.0
            if loads.hinged:
                col[-1] = 0.0
            rhs = np.column_stack([rhs, col])
        return rhs

    def _new_state(self, state: State, t1: float, dt: float, c: float, q: np.ndarray,
                   y: np.ndarray, loads: Loads) -> State:
        """The state at t1 from the solution y of the step (two columns with a rigid button):
        the contact force, the trapezoidal velocities and accelerations, the nock's path."""
        g = self.grid
        k0, w, dw = loads.point
        spring, rigid = loads.contact == "spring", loads.contact == "rigid"
        force = 0.0
        sl = slice(k0, k0 + 4)
        if rigid:
            z, u = y[:, 0], y[:, 1]
            gvec = (2.0 / dt) * w - loads.speed * dw
            target = (2.0 / dt) * (w @ state.y[sl]) + w @ state.v[sl]
            twice = (target - gvec @ z[sl]) / (gvec @ u[sl])
            y = z + twice * u
            force = twice / 2
        deflection = w.dot(y[sl])
        if spring:
            force = -loads.stiffness * deflection
            if loads.force0:
                force += loads.force0
        a = y - state.y  # a_n+1 = c (y_n+1 - y_n) - q - a_n, in place
        a *= c
        a -= q
        a -= state.a
        if rigid:  # keep the accelerations without the constraint force
            v = (2.0 / dt) * (y - state.y) - state.v
            a[sl] -= 2 * force * w / g.mass[sl]
            if loads.hinged:
                a[-1] = 0.0
        else:
            v = state.a + a  # v_n+1 = v_n + dt/2 (a_n + a_n+1)
            v *= dt / 2
            v += state.v
        new = State(t1, y, v, a, force, deflection)
        if loads.nock is not None:
            v[0], a[0] = loads.nock[1], loads.nock[2]
            new.finger_force = g.mass[0] * a[0] + self.nock_internal(y, loads)
        return new

    def nock_internal(self, y: np.ndarray, loads: Loads) -> float:
        """Row 0 of the stiffness forces less the external force, (K y)_0 - f_0 [N]: what the
        held nock passes on to the shaft. No contact term: while the fingers hold the nock the
        contact point x_gamma >= l_n - s_r lies far beyond the nock's row (checked by the
        solver)."""
        y0 = y[:BANDS + 1]
        force = self._row0_bending @ y0 + loads.bow_force * (self._row0_axial @ y0)
        force += loads.string * y[0]
        if loads.source is not None:
            force -= loads.source[0]
        return float(force)

    def acceleration(self, state: State, loads: Loads) -> State:
        """The state with accelerations from the equation of motion (a restart after a jump in the
        loads); a prescribed nock takes the path's velocity and acceleration, a hinged head
        none. A rigid button's force is not included (see the module docstring); the state
        keeps its mean force of the last step."""
        g, y, v = self.grid, state.y, state.v
        force = -(g.bending_force(y) + loads.bow_force * g.axial_force_per_e(y))
        force[0] -= loads.string * y[0]
        if loads.source is not None:
            force = force + loads.source
        r = state.contact_force if loads.contact == "rigid" else 0.0
        k0, w, _ = loads.point
        deflection = w.dot(y[k0:k0 + 4])
        if loads.contact == "spring":
            r = -loads.stiffness * deflection
            if loads.force0:
                r += loads.force0
            force[k0:k0 + 4] += r * w
        a = force / g.mass
        if loads.hinged:
            a[-1] = 0.0
        new = State(state.t, y, v, a, r, deflection)
        if loads.nock is not None:
            v = new.v = v.copy()
            v[0], a[0] = loads.nock[1], loads.nock[2]
            new.finger_force = g.mass[0] * a[0] + self.nock_internal(y, loads)
        return new
