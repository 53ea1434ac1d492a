r"""The arrow's centre line from the ANCF nodal coordinates.

The shaft is ``n_elements`` equal ``ObjectANCFCable2D`` elements along X from the nock (x = 0) to
the head (x = l), each with the cubic Hermite centre line of :mod:`multibody.ancf`. Exudyn's ODE2
coordinates are the displacements from the reference (straight, along X, slope (1, 0));
:class:`Centreline` adds the reference. Used for the button (the material point at X = X_g), the
field on the common material grid and the bending energy.
"""

from __future__ import annotations

import numpy as np

from bowarrow.errors import SolverError

from multibody.ancf import hermite, hermite_d1, hermite_d2


class Centreline:
    """The centre line of ``n_elements`` equal ANCF cable elements on [0, length] along X.

    Parameters
    ----------
    length : float
        Arrow length l [m].
    n_elements : int
        Number of elements; node i sits at x_i = i l / n_elements.
    """

    def __init__(self, length: float, n_elements: int):
        self.length = float(length)
        self.n_elements = int(n_elements)
        self.h = self.length / self.n_elements
        self.x_nodes = np.linspace(0.0, self.length, self.n_elements + 1)
        self._last_element = 0    # where material_point_at found the point last time
        self._x_list = self.x_nodes.tolist()   # floats for the scalar path
        ref = np.zeros((self.n_elements + 1, 4))
        ref[:, 0] = self.x_nodes
        ref[:, 2] = 1.0
        #: Reference nodal coordinates [x, y, x', y'] per node, flattened (4 per node).
        self.reference = ref.ravel()
        # Weight of each nodal coordinate in an element: [S1, L S2, S3, L S4].
        self._scale = np.array([1.0, self.h, 1.0, self.h])

    def nodal(self, q):
        """Absolute nodal coordinates, shape (n_nodes, 4), from the displacements q."""
        return (self.reference + np.asarray(q, dtype=float)).reshape(-1, 4)

    def locate(self, x):
        """Element index and local xi for material coordinate(s) x in [0, l]."""
        x = np.clip(np.asarray(x, dtype=float), 0.0, self.length)
        e = np.minimum((x / self.h).astype(int), self.n_elements - 1)
        return e, x / self.h - e

    def weights(self, xi, derivative: int = 0):
        """Per-coordinate weights of r^(k)(xi) (d/dx^k) for one element, shape (4, ...)."""
        xi = np.asarray(xi, dtype=float)
        shape = np.array((hermite, hermite_d1, hermite_d2)[derivative](xi))
        return shape * self._scale.reshape(4, *([1] * np.ndim(xi))) / self.h**derivative

    def evaluate(self, q, x, derivative: int = 0):
        """Position r (or dr/dx, d2r/dx2) at material coordinate(s) x: arrays X, Y."""
        nodes = self.nodal(q)
        e, xi = self.locate(x)
        w = self.weights(xi, derivative)                     # (4, n)
        a, b = nodes[e], nodes[e + 1]                        # (n, 4)
        comp_x = w[0] * a[:, 0] + w[1] * a[:, 2] + w[2] * b[:, 0] + w[3] * b[:, 2]
        comp_y = w[0] * a[:, 1] + w[1] * a[:, 3] + w[2] * b[:, 1] + w[3] * b[:, 3]
        return comp_x, comp_y

    def material_point_at(self, q, x_fixed: float):
        """The material point whose current X equals x_fixed (Newton on the Hermite cubic):
        :meth:`element_at`, then :meth:`xi_at`.

        Returns
        -------
        (e, xi) or None
            Element and local coordinate, or None if x_fixed is outside the arrow's X range.

        Raises
        ------
        bowarrow.errors.SolverError
            As :meth:`xi_at`.
        """
        e = self.element_at(q, x_fixed)
        return None if e is None else (e, self.xi_at(q, e, x_fixed))

    def element_at(self, q, x_fixed: float):
        """The element whose nodes' current X enclose x_fixed (X is monotone along the arrow),
        or None outside the arrow's X range; q: the displacements (a list of floats is fastest).
        Tries the element of the last call first."""
        e = self._last_element
        x_ref = self._x_list
        if x_ref[e] + q[4 * e] <= x_fixed <= x_ref[e + 1] + q[4 * e + 4]:
            return e
        xs = self.x_nodes + np.asarray(q)[0::4]
        if x_fixed < xs[0] or x_fixed > xs[-1]:
            return None
        e = int(np.searchsorted(xs, x_fixed, side="right") - 1)
        e = min(max(e, 0), self.n_elements - 1)
        self._last_element = e
        return e

    def xi_at(self, q, e: int, x_fixed: float) -> float:
        """The local xi in element e where X(xi) = x_fixed: Newton on the Hermite cubic from the
        linear guess, stopped at a step below 1e-9 (the error after it is ~ C step^2,
        C = |X_xixi / (2 X_xi)| < 1e-3 for a nearly straight element: < 1e-21).

        Raises
        ------
        bowarrow.errors.SolverError
            If Newton does not converge (|step| < 1e-9) in 20 steps, or ends outside the
            element (xi outside [0, 1] by more than 1e-9; a monotone X along the element,
            X_xi > 0, gives a unique root inside, which Newton from the linear guess finds in
            2-3 steps).
        """
        x0 = float(self._x_list[e] + q[4 * e])
        x1 = float(self._x_list[e + 1] + q[4 * e + 4])
        h = self.h
        s0 = h * (1.0 + float(q[4 * e + 2]))      # L_e * x' at both nodes
        s1 = h * (1.0 + float(q[4 * e + 6]))
        xi = (x_fixed - x0) / (x1 - x0)
        for _ in range(20):
            # the shape functions of multibody.ancf.hermite and hermite_d1, inlined (this runs
            # in every Newton iteration of the solver)
            xi2 = xi * xi
            xi3 = xi2 * xi
            step = (((1 - 3 * xi2 + 2 * xi3) * x0 + (xi - 2 * xi2 + xi3) * s0
                     + (3 * xi2 - 2 * xi3) * x1 + (xi3 - xi2) * s1 - x_fixed)
                    / ((6 * xi2 - 6 * xi) * x0 + (1 - 4 * xi + 3 * xi2) * s0
                       + (6 * xi - 6 * xi2) * x1 + (3 * xi2 - 2 * xi) * s1))
            xi -= step
            if abs(step) < 1e-9:
                break
        else:
            raise SolverError(f"the material point at X = {x_fixed:g} m was not found in element "
                              f"{e} in 20 Newton steps (last step {step:.3g})")
        if not -1e-9 <= xi <= 1 + 1e-9:
            raise SolverError(f"the material point at X = {x_fixed:g} m: Newton in element {e} "
                              f"gave xi = {xi:.6g} outside [0, 1] (the element folds back?)")
        return min(max(xi, 0.0), 1.0)
