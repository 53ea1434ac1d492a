r"""The spatial discretization of the arrow: a uniform grid, lumped masses and banded stiffnesses.

Grid :math:`x_i = i h`, :math:`h = l/N`, i = 0..N (SI units throughout). The discrete energies

.. math::

    T = \tfrac12 \sum_i M_i \dot y_i^2, \qquad
    M_i = \rho A h\,w_i + m_g\,[i = N], \quad w_0 = w_N = \tfrac12,\ w_i = 1,

    U_b = \tfrac12 EI\,h \sum_{i=1}^{N-1} \kappa_i^2, \qquad
    \kappa_i = (y_{i-1} - 2 y_i + y_{i+1})/h^2, \quad \kappa_0 = \kappa_N = 0,

    U_H = \tfrac12 \sum_{j=0}^{N-1} H_{j+1/2}\,h \left(\frac{y_{j+1} - y_j}{h}\right)^2, \qquad
    H_{j+1/2} = E(t)\,\eta_{j+1/2}, \quad \eta = -\frac{\rho A (l - x) + m_g}{m_s},

give the equations :math:`M \ddot y + (K_b + E K_{H1}) y = F` with :math:`K_b = \partial^2 U_b`,
:math:`E K_{H1} = \partial^2 U_H`. In the interior this is the central-difference scheme
:math:`\rho A \ddot y_i + EI \delta^4 y_i/h^4 - \delta(H \delta y)_i/h^2 = f_i`, second order.
At the
ends it is the ghost-point scheme with the ghost value from :math:`y'' = 0`
(:math:`y_{-1} = 2y_0 - y_1`, i.e. :math:`\kappa_0 = 0`) and the balance of the half cell, whose
natural boundary conditions are the shear conditions of the model,
:math:`EI y''' - H y' + k_n y = 0` at the nock and :math:`EI y''' - H y' - m_g \ddot y = 0` at the
head (seed eqs 15, 18). The scheme is self-adjoint (symmetric K): with the trapezoidal time
integrator the discrete energy balance holds exactly, see :mod:`fd_model.arrow.newmark`.

The contact point :math:`x_\gamma` (in cell j, :math:`\theta = x_\gamma/h - j`) is read by the
cubic Hermite interpolant with central-difference slopes (Catmull-Rom), on nodes j-1..j+2,
with the ghost values :math:`y_{-1} = 2y_0 - y_1`, :math:`y_{N+1} = 2y_N - y_{N-1}` of the
y'' = 0 conditions at the end cells: :math:`y(x_\gamma) = w^T y`, :math:`y'(x_\gamma) = w'^T y`.
It is C¹ in :math:`x_\gamma`, so :math:`\tfrac{d}{dt} y(x_\gamma(t), t)` has no jumps when the
point crosses a node (linear interpolation has them, and a rigid button then chatters), and
third-order accurate. A point force P is distributed as P w, the transpose of the
interpolation, so the button spring is :math:`k_g w w^T`, symmetric, and the energy balance
holds.

Banded matrices are stored in LAPACK's upper symmetric band form (``ab[3 + i - j, j] = A[i, j]``,
three super-diagonals: two for the scheme, one more for the contact), as taken by
:func:`scipy.linalg.lapack.dpbsv`.
"""

from __future__ import annotations

import numpy as np

from bowarrow.case import Case
from bowarrow.errors import OptionError
from bowarrow.resources import check_memory

#: Number of super-diagonals of the band storage (pentadiagonal scheme, 4-node contact block).
BANDS = 3


#: Dense (N + 1) x (N + 1) operators alive at once while the grid is built.
DENSE_OPERATORS = 3


def to_band(dense: np.ndarray) -> np.ndarray:
    """Upper symmetric band storage (BANDS + 1, n) of a symmetric banded matrix."""
    n = dense.shape[0]
    ab = np.zeros((BANDS + 1, n))
    for k in range(BANDS + 1):
        ab[BANDS - k, k:] = np.diagonal(dense, k)
    return ab


class BeamGrid:
    """Grid, masses and stiffnesses of the arrow for N intervals.

    Attributes
    ----------
    n : int
        Number of intervals N (N + 1 nodes).
    h : float
        Grid spacing l/N [m].
    x : ndarray
        Node coordinates [m].
    mass : ndarray
        Lumped masses M_i [kg] (head mass included at node N if the head is a point mass).
    bending_band, axial_band : ndarray, shape (BANDS + 1, N + 1)
        K_b [N/m] and K_H1 [1/m] (stiffness per newton of bow force) in band storage.
    eta : ndarray, shape (N,)
        H/E at the cell midpoints [-] (zero if the axial force is switched off).
    """

    def __init__(self, case: Case, n: int):
        if isinstance(n, bool) or not isinstance(n, (int, float)) or int(n) != n or n < 4:
            raise OptionError(f"n_intervals = {n!r}: must be an integer >= 4")
        # the operators are assembled dense, (N + 1)^2 floats each, before they are banded
        check_memory(DENSE_OPERATORS * 8.0 * (n + 1) ** 2, f"n_intervals = {n}")
        arrow = case.arrow
        self.n = n = int(n)
        self.length = arrow.length
        self.h = h = arrow.length / n
        self.x = np.linspace(0.0, arrow.length, n + 1)
        self.ei = arrow.bending_stiffness
        rho_a = arrow.mass_per_length
        self.mass = np.full(n + 1, rho_a * h)
        self.mass[[0, -1]] = rho_a * h / 2
        if case.model.head == "mass":
            self.mass[-1] += arrow.head_mass
        self.cell_weight = np.full(n + 1, h)  # quadrature weights of a line load
        self.cell_weight[[0, -1]] = h / 2

        kb = np.zeros((n + 1, n + 1))
        d = np.array([1.0, -2.0, 1.0])
        for i in range(1, n):
            kb[i - 1:i + 2, i - 1:i + 2] += np.outer(d, d)
        self.bending_band = to_band(kb * self.ei / h**3)

        mid = (self.x[:-1] + self.x[1:]) / 2
        if case.model.axial_force:
            self.eta = -(rho_a * (arrow.length - mid) + arrow.head_mass) / arrow.mass
        else:
            self.eta = np.zeros(n)
        kh = np.zeros((n + 1, n + 1))
        g = np.array([-1.0, 1.0])
        for j in range(n):
            kh[j:j + 2, j:j + 2] += self.eta[j] / h * np.outer(g, g)
        self.axial_band = to_band(kh)

    # -- point interpolation ---------------------------------------------------------------
    def points(self, xg) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Interpolation at points x_gamma in [0, l]: first node k0 of four consecutive nodes,
        and the weights w (value) and w' (slope, [1/m]) on them, shapes (m,), (m, 4), (m, 4)."""
        xg = np.atleast_1d(np.asarray(xg, dtype=float))
        u = np.clip(xg / self.h, 0.0, float(self.n))
        j = np.minimum(u.astype(int), self.n - 1)
        t = (u - j)[:, None]
        t2 = t * t
        t3 = t2 * t
        w = np.hstack([(-t + 2 * t2 - t3) / 2, (2 - 5 * t2 + 3 * t3) / 2,
                       (t + 4 * t2 - 3 * t3) / 2, (-t2 + t3) / 2])
        dw = np.hstack([(-1 + 4 * t - 3 * t2) / 2, (-10 * t + 9 * t2) / 2,
                        (1 + 8 * t - 9 * t2) / 2, (-2 * t + 3 * t2) / 2]) / self.h
        for q in (w, dw):  # ghost nodes folded in: y_-1 = 2 y_0 - y_1, y_N+1 = 2 y_N - y_N-1
            first, last = j == 0, j == self.n - 1
            if first.any():
                f = q[first]
                q[first] = np.column_stack([2 * f[:, 0] + f[:, 1], f[:, 2] - f[:, 0], f[:, 3],
                                            np.zeros(len(f))])
            if last.any():
                f = q[last]
                q[last] = np.column_stack([np.zeros(len(f)), f[:, 0], f[:, 1] - f[:, 3],
                                           f[:, 2] + 2 * f[:, 3]])
        k0 = np.clip(j - 1, 0, self.n - 3)
        return k0, w, dw

    def point(self, xg: float) -> tuple[int, np.ndarray, np.ndarray]:
        """:meth:`points` for one point: (k0, w, w'), in scalar arithmetic (no array overhead
        in the solver's inner loop); the same operations in the same order, so bitwise the same
        values (tested)."""
        u = min(max(float(xg) / self.h, 0.0), float(self.n))
        j = min(int(u), self.n - 1)
        t = u - j
        t2 = t * t
        t3 = t2 * t
        w = [(-t + 2 * t2 - t3) / 2, (2 - 5 * t2 + 3 * t3) / 2, (t + 4 * t2 - 3 * t3) / 2,
             (-t2 + t3) / 2]
        dw = [(-1 + 4 * t - 3 * t2) / 2 / self.h, (-10 * t + 9 * t2) / 2 / self.h,
              (1 + 8 * t - 9 * t2) / 2 / self.h, (-2 * t + 3 * t2) / 2 / self.h]
        for q in (w, dw):
            if j == 0:
                q[:] = [2 * q[0] + q[1], q[2] - q[0], q[3], 0.0]
            elif j == self.n - 1:
                q[:] = [0.0, q[0], q[1] - q[3], q[2] + 2 * q[3]]
        return min(max(j - 1, 0), self.n - 3), np.array(w), np.array(dw)

    # -- energies and forces (rows of y are time levels) -------------------------------------
    def curvature(self, y: np.ndarray) -> np.ndarray:
        """kappa_i at the interior nodes [1/m], along the last axis."""
        return (y[..., :-2] - 2 * y[..., 1:-1] + y[..., 2:]) / self.h**2

    def bending_energy(self, y: np.ndarray) -> np.ndarray:
        """U_b = 1/2 EI h sum kappa_i^2 [J]."""
        kappa = self.curvature(y)
        return 0.5 * self.ei * self.h * np.einsum("...i,...i->...", kappa, kappa)

    def kinetic_energy(self, v: np.ndarray) -> np.ndarray:
        """T = 1/2 sum M_i v_i^2 [J]."""
        return 0.5 * np.einsum("...i,i,...i->...", v, self.mass, v)

    def axial_force_per_e(self, y: np.ndarray) -> np.ndarray:
        """K_H1 y [m/m = -]: the nodal forces of the axial term per newton of bow force, negated."""
        flux = self.eta * np.diff(y, axis=-1) / self.h
        out = np.zeros_like(y)
        out[..., :-1] -= flux
        out[..., 1:] += flux
        return out

    def bending_force(self, y: np.ndarray) -> np.ndarray:
        """K_b y [N]: the nodal forces of the bending stiffness, negated."""
        kappa = self.curvature(y)
        out = np.zeros_like(y)
        c = self.ei / self.h
        out[..., :-2] += c * kappa
        out[..., 1:-1] -= 2 * c * kappa
        out[..., 2:] += c * kappa
        return out

    def resample(self, y: np.ndarray, x: np.ndarray) -> np.ndarray:
        """Linear interpolation of nodal values (rows: time levels) to points x [m]."""
        u = np.clip(x / self.h, 0.0, self.n)
        j = np.minimum(u.astype(int), self.n - 1)
        theta = u - j
        return y[..., j] * (1 - theta) + y[..., j + 1] * theta
