r"""Newton's convergence test for the arrow: Exudyn's relative criterion with an absolute floor at
the rounding level of the residual.

Exudyn's test (1.13, ``CSolverBase::Newton`` with the generalized-alpha residual of
``CSolverImplicitSecondOrderTimeInt::ComputeNewtonResidual``): the residual of a step is

.. math::

    r = \| [\,M \ddot q - f(q, \dot q, t) + C_q^T \lambda \,;\; g(q)\,] \|_2

(ODE2 rows in N, unscaled; the algebraic rows of the index-3 constraints in m;
``weightTolerancePerCoordinate`` off, so no division by the number of coordinates), r_0 the
residual at the step's predicted state (replaced by the first iterate's if that is larger,
``adaptInitialResidual``). The step has converged when r / r_0 <= ``relativeTolerance`` or
r <= ``absoluteTolerance``; otherwise Newton goes on (modified Newton, restarted with a fresh
Jacobian, then full Newton) up to ``maxIterations``, and a step that has not converged fails.

Rounding floor. r cannot be made smaller than the rounding of its own evaluation. The cable's
elastic forces are formed from the nodal positions and slopes q_j (reference plus displacement,
of the order of the arrow's length) through the shape functions' derivatives (~1/h): rounding
q_j by eps |q_j| changes the force on coordinate i by up to sum_j |K_ij| eps |q_j|, with K the
cable's stiffness (its axial part EA/h per coordinate). So the floor is bounded by

.. math::

    B(q) = \varepsilon \, \| \, |K| \, |q| \, \|_2 ,\qquad
    K = \sum_e \int_e \left( EA\, S'^T S' + EI\, S''^T S'' \right) dx \;(\text{both directions}),

with eps the machine epsilon, |.| elementwise, S the Hermite weights of
:func:`multibody.ancf.element_shape` and q the current nodal positions and slopes (reference plus
displacement). B grows with the number of elements (K ~ EA/h) and with |X| as the arrow flies;
a fixed absolute tolerance (Exudyn's 1e-10) lies below it at fine resolutions, late in the
launch and when r_0 is small (a small-amplitude vibration), and Newton stalls there with
contractivity 1. The other terms of the residual (mass times acceleration, the bow force, the
button and string springs, the constraint rows) round at eps times the forces that drive the
arrow, which are orders below EA/h times |X|.

The absolute tolerance of every step is ``newton_atol`` x B(q) at the step's accepted start state
(:meth:`RoundingFloor.tolerance`, set by :class:`multibody.arrow.events.SegmentRunner` before
each step), the relative one ``newton_rtol``; a step that meets neither within
``newton_max_iterations`` still fails with a :class:`bowarrow.errors.SolverError`.
"""

from __future__ import annotations

import math

import numpy as np

from multibody.ancf import element_shape

#: Machine epsilon of the residual's arithmetic (IEEE double).
EPS = float(np.finfo(float).eps)

#: Gauss points of the element integrals of K (exact for the cubic elements' S'^T S', S''^T S'').
GAUSS_POINTS = 4


def element_stiffness(h: float, ea: float, ei: float) -> np.ndarray:
    """int_0^h (EA S'^T S' + EI S''^T S'') dx of one direction of an element of length h [m],
    order (r0, r0', r1, r1') (the weights of :func:`multibody.ancf.element_shape`) [N/m, N]."""
    xg, wg = np.polynomial.legendre.leggauss(GAUSS_POINTS)
    xi, w = (xg + 1) / 2, wg * h / 2
    _, d1, d2 = element_shape(xi, h)
    return ea * (d1 * w) @ d1.T + ei * (d2 * w) @ d2.T


class RoundingFloor:
    """The rounding bound B(q) of the arrow's Newton residual (module docstring).

    Parameters
    ----------
    n_elements : int
    length, axial_stiffness, bending_stiffness : float
        l [m], EA [N], EI [N m^2] of the shaft.
    indices : array of int
        Global ODE2 indices of the arrow's nodal coordinates, node by node [x, y, x', y']
        (:meth:`multibody.arrow.build.Model.ode2_indices`).
    reference : array
        Exudyn's reference coordinates of those (q = reference + displacement).
    """

    def __init__(self, n_elements: int, length: float, axial_stiffness: float,
                 bending_stiffness: float, indices, reference):
        k = np.abs(element_stiffness(length / n_elements, axial_stiffness, bending_stiffness))
        n = 2 * (n_elements + 1)            # (position, slope) pairs of one direction
        self._k = np.zeros((n, n))
        for e in range(n_elements):
            block = slice(2 * e, 2 * e + 4)
            self._k[block, block] += k
        # per direction (X, Y), the coordinates (r_i, r_i') node by node: [x, y, x', y'] per node
        # -> rows [x_0, x_0', x_1, ...] and [y_0, y_0', ...]
        def per_direction(a):
            return np.asarray(a).reshape(-1, 2, 2).transpose(2, 0, 1).reshape(2, -1)

        self._indices = per_direction(indices)
        self._reference = per_direction(np.asarray(reference, dtype=float))

    @classmethod
    def of(cls, model) -> "RoundingFloor":
        """The floor of a built :class:`multibody.arrow.build.Model`."""
        arrow = model.case.arrow
        idx = model.ode2_indices()
        ref = np.concatenate([np.asarray(model.mbs.GetNodeParameter(n, "referenceCoordinates"),
                                         dtype=float) for n in model.nodes])
        return cls(len(model.elements), arrow.length, arrow.axial_stiffness,
                   arrow.bending_stiffness, idx, ref)

    def bound(self, q) -> float:
        """B(q) [N] for the system's ODE2 displacements q (all of them; the arrow's are picked)."""
        per_direction = np.abs(self._reference + np.asarray(q)[self._indices])
        # the 2-norm of all entries (numpy.linalg.norm's arithmetic, without its overhead)
        k_q = (per_direction @ self._k.T).ravel()
        return EPS * math.sqrt(k_q.dot(k_q))
