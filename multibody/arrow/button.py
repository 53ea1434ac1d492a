r"""The pressure button as an exact point spring on the arrow: an Exudyn user element.

The button sits at the fixed point X = X_g of the bow. It acts on the material point of the arrow
that is at X = X_g now, found from the nodal coordinates q by Newton on the Hermite centre line
(:meth:`multibody.arrow.shape.Centreline.material_point_at`): :math:`X(\xi, q) = X_g`. With Y its
lateral position there, the force on the arrow is purely lateral (model spec, seed eqs 16-17):
the unilateral button is the case's law, :meth:`bowarrow.case.Grip.button_force` (called, not
copied), with depression :math:`\delta = \sigma Y + y_p` and

.. math::

    R = -\sigma f(\delta), \quad f = 0 \ (\delta \le 0), \quad
    f = \min(k_{stop}\delta,\ F_p + k_g \delta) \ (\delta > 0) \quad\text{(unilateral)},
    \qquad R = -k_g Y \quad\text{(bilateral)},

with :math:`\sigma` = ``grip.side`` (+1: the button is on the +Y side and pushes toward -Y),
F_p the preload, y_p the protrusion and k_stop the stop's stiffness (F_p = y_p = 0: R = -k_g Y
if sigma Y > 0, the seed's button). Its generalized force on the element's y
coordinates is :math:`F = R\,\mathbf w(\xi)`, :math:`\mathbf w = [S_1, L_e S_2, S_3, L_e S_4]`.
With :math:`R' = dR/dY` of the branch in use (0 off the button, -k_stop on the stop, -k_g on the
spring; the preload's affine part enters R only) and the motion of the contact point,
:math:`\partial\xi/\partial q_x = -\mathbf w / X_\xi`, the Jacobian is

.. math::

    \partial F/\partial q_y = R' \mathbf w \mathbf w^T, \qquad
    \partial F/\partial q_x = -(R' Y_\xi\, \mathbf w \mathbf w^T + R\, \mathbf w_\xi \mathbf w^T)/X_\xi .

The branch switches (delta = 0 and delta = delta* = F_p/(k_stop - k_g)) are kinks of R, not
jumps; they are not located in time (as the seed button's switch at Y = 0 never was): a step
over a kink carries an O(h^2) local error of the wrong branch's slope (its effect on the
results: ``multibody/README.md``).

The element is an ``ObjectGenericODE2`` over all arrow nodes with a zero mass matrix; Exudyn's
left-hand side is :math:`-F`, so its Jacobian user function returns
:math:`-f_{ODE2}\,\partial F/\partial q`.
"""

from __future__ import annotations

import numpy as np

from multibody.ancf import hermite, hermite_d1
from multibody.arrow.shape import Centreline


class PointSpringButton:
    """Exact point-spring button on an ANCF arrow.

    Parameters
    ----------
    centreline : Centreline
        The arrow's discretisation.
    x_button : float
        X_g [m].
    grip : bowarrow.case.Grip
        The button: ``contact`` 'unilateral' (the law :meth:`~bowarrow.case.Grip.button_force`)
        or 'bilateral' (R = -k_g Y), ``button_stiffness`` k_g [N/m], ``side`` sigma.
    """

    def __init__(self, centreline: Centreline, x_button: float, grip):
        if grip.contact not in ("unilateral", "bilateral"):
            raise ValueError(f"grip.contact = {grip.contact!r}: the point spring is 'unilateral' "
                             "or 'bilateral'")
        self.line = centreline
        self.x_button = float(x_button)
        self.grip = grip
        self.k = float(grip.button_stiffness)
        self.side = int(grip.side)
        self.unilateral = grip.contact == "unilateral"
        self.n = centreline.reference.size
        self._protrusion = float(grip.button_protrusion)
        # |S2|, |S4| <= 4/27 on [0, 1]: the slope terms' bound, with room for rounding
        self._slope_bound = 4.0 / 27.0 * centreline.h * (1.0 + 1e-9)

    def law(self, y: float):
        """(R [N], dR/dY [N/m]) at the contact point's Y [m]; None off the button (R = 0 with
        slope 0: the unilateral law's delta <= 0)."""
        if not self.unilateral:
            return -self.k * y, -self.k
        if not self.grip.depression(y) > 0:
            # the law is 0 for delta <= 0 (Grip's definition); skipping the call here saves
            # its numpy overhead in every Newton iteration off the button
            return None
        r, slope = self.grip.button_force(y)
        return None if slope == 0.0 else (r, slope)

    def _weights(self, q, e=None):
        """(e, xi, w) at the contact point, w = (S1, L_e S2, S3, L_e S4); None off the arrow.
        e: the element at X_g if known (:meth:`Centreline.element_at`)."""
        if e is None:
            e = self.line.element_at(q, self.x_button)
            if e is None:
                return None
        xi = self.line.xi_at(q, e, self.x_button)
        h = self.line.h
        s1, s2, s3, s4 = hermite(xi)
        return e, xi, (s1, h * s2, s3, h * s4)

    def _cannot_touch(self, q, e: int) -> bool:
        """True if the unilateral button's depression sigma Y + y_p is negative everywhere on
        element e, so that its force is zero wherever the contact point lies: with
        S1 + S3 = 1, S1, S3 >= 0 and |S2|, |S4| <= 4/27 on [0, 1],
        sigma Y <= max(sigma y_0, sigma y_1) + 4/27 L_e (|y_0'| + |y_1'|)."""
        j, side = 4 * e + 1, self.side
        bound = (max(side * q[j], side * q[j + 4])
                 + self._slope_bound * (abs(q[j + 2]) + abs(q[j + 6])))
        return bound + self._protrusion < 0.0

    def _force(self, q):
        """(first y index j, R, w) of the generalized force R w on q[j:j+8:2]; None for none.
        Scalar arithmetic on a list of floats: called every Newton iteration, so an element that
        cannot touch the unilateral button (:meth:`_cannot_touch`) skips the search for the
        contact point."""
        e = self.line.element_at(q, self.x_button)
        if e is None or (self.unilateral and self._cannot_touch(q, e)):
            return None
        e, _, w = self._weights(q, e)
        j = 4 * e + 1
        # the reference Y and Y' are zero: Y is the interpolated displacement
        y = w[0] * q[j] + w[1] * q[j + 2] + w[2] * q[j + 4] + w[3] * q[j + 6]
        law = self.law(y)
        if law is None:
            return None
        return j, law[0], w

    def contact(self, q):
        """(R [N], material coordinate x_gamma [m], Y [m]) now; (0, nan, nan) off the arrow."""
        where = self.line.material_point_at(q, self.x_button)
        if where is None:
            return 0.0, np.nan, np.nan
        return self.contact_at(q, *where)

    def contact_at(self, q, e: int, xi: float):
        """:meth:`contact` with the contact point (element e, local xi) known."""
        h = self.line.h
        s1, s2, s3, s4 = hermite(xi)
        y = float(np.dot((s1, h * s2, s3, h * s4), np.asarray(q)[4 * e + 1:4 * e + 8:2]))
        law = self.law(y)
        return (0.0 if law is None else law[0]), (e + xi) * h, y

    def force(self, q):
        """Generalized force F(q) on all arrow coordinates, an ndarray."""
        return np.array(self.force_list(q))

    def force_list(self, q) -> list:
        """F(q) as a list (what Exudyn converts fastest): the arithmetic of :meth:`_force`
        written out flat on a list of floats, as it runs in every Newton iteration."""
        f = [0.0] * self.n
        q = q.tolist() if isinstance(q, np.ndarray) else q
        line, x_g = self.line, self.x_button
        e = line.element_at(q, x_g)
        if e is None or (self.unilateral and self._cannot_touch(q, e)):
            return f
        xi = line.xi_at(q, e, x_g)
        xi2 = xi * xi
        xi3 = xi2 * xi
        h = line.h
        # w = (S1, L_e S2, S3, L_e S4), multibody.ancf.hermite
        w0, w1, w2, w3 = 1 - 3 * xi2 + 2 * xi3, h * (xi - 2 * xi2 + xi3), 3 * xi2 - 2 * xi3, \
            h * (xi3 - xi2)
        j = 4 * e + 1
        y = w0 * q[j] + w1 * q[j + 2] + w2 * q[j + 4] + w3 * q[j + 6]
        if self.unilateral:
            if not self.side * y + self._protrusion > 0:    # Grip.depression(y) <= 0
                return f
            r, slope = self.grip.button_force(y)
            if slope == 0.0:
                return f
        else:
            r = -self.k * y
        f[j], f[j + 2], f[j + 4], f[j + 6] = r * w0, r * w1, r * w2, r * w3
        return f

    def jacobian(self, q):
        """dF/dq, dense (n, n), on the branch of the law in use at q."""
        jac = np.zeros((self.n, self.n))
        if self._force(q) is None:
            return jac
        e, xi, w = self._weights(q)
        w = np.array(w)
        w_xi = np.array(hermite_d1(xi)) * [1.0, self.line.h, 1.0, self.line.h]
        c = self.line.reference[4 * e:4 * e + 8] + np.asarray(q)[4 * e:4 * e + 8]
        x_xi, y_xi = float(w_xi @ c[0::2]), float(w_xi @ c[1::2])
        r, slope = self.law(float(w @ c[1::2]))
        iy = np.arange(4 * e + 1, 4 * e + 8, 2)
        ix = iy - 1
        jac[np.ix_(iy, iy)] = slope * np.outer(w, w)
        jac[np.ix_(iy, ix)] = (-slope * y_xi * np.outer(w, w) - r * np.outer(w_xi, w)) / x_xi
        return jac

    # -- Exudyn user functions (ObjectGenericODE2) ---------------------------------------------
    def force_user_function(self, mbs, t, item, q, q_t):
        return self.force_list(q)

    def jacobian_user_function(self, mbs, t, item, q, q_t, f_ode2, f_ode2_t):
        return -f_ode2 * self.jacobian(q)
