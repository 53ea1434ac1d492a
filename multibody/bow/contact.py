r"""String-limb contact of a recurve: unilateral penalty springs from the string nodes to the
limb's belly (a working recurve).

A user element (``ObjectGenericODE2``, zero mass matrix) over the limb nodes and the string
nodes. For every string node p the nearest point r(s*) of the limb centre line among the outer
elements (``first_element`` on) is found (the nearest of 9 samples per element, then Newton on
:math:`(r(\xi) - p)\cdot r'(\xi) = 0` in that element, clipped to it); with the belly normal
:math:`n = (w', -u')/|r'|` (the limb's side toward the archer) the gap is
:math:`g = (p - r)\cdot n`. Where :math:`-g_{max} < g < 0` (the node has gone through the
belly, by less than ``max_depth``) the node is pushed out with
:math:`f = -k_c\,g\,n` and the limb feels :math:`-f` at r(s*), distributed by the Hermite shape
functions :math:`S(\xi)^T`. The ends of the limb are excluded (a projection onto the tip is the
string's attachment, not a contact). No friction; the belly is the centre line (the limb has no
thickness in this planar model). Jacobian: :math:`k_c\,b\,b^T` with
:math:`b = [-S^T n;\, n]`, the sliding and normal-rotation terms left out (Newton converges
with it; they change the tangent, not the force).

Energy: :math:`\tfrac12 k_c g^2` per contacting node (:meth:`StringLimbContact.energy`).

The user functions are called with the same coordinates several times (the force, then the
Jacobian, of a Newton iteration; the penetration check, then the energy, of an output step):
the last :data:`REUSED` searches are kept and reused for equal coordinates.
"""

from __future__ import annotations

import numpy as np

from multibody.ancf import element_shape

#: Searches kept for reuse (their coordinates' bytes -> contacts, deepest penetration): more
#: than the output steps of a release, whose checks and energies are two passes over them.
REUSED = 4096


class StringLimbContact:
    """The contact element's state and user functions.

    Parameters
    ----------
    limb_reference : array (n + 1, 4)
        Reference [u, w, u', w'] of the limb nodes.
    string_reference : array (m, 2)
        Reference (u, w) of the string nodes in contact candidacy.
    h : float
        Limb element length [m].
    stiffness : float
        k_c [N/m] per node.
    first_element : int
        Elements searched: first_element .. n - 1.
    max_depth : float
        g_max [m]: deeper nodes are not pushed (they are on the limb's other side or through
        it); :attr:`deepest` records the deepest penetration seen (beyond max_depth too: a
        node the contact let through), for the callers' check.
    """

    def __init__(self, limb_reference, string_reference, h: float, stiffness: float,
                 first_element: int, max_depth: float = 0.02):
        self.limb_ref = np.asarray(limb_reference, dtype=float)
        self.string_ref = np.asarray(string_reference, dtype=float)
        self.n_nodes = len(self.limb_ref)
        self.m = len(self.string_ref)
        self.h = h
        self.k = stiffness
        self.first = first_element
        self.max_depth = max_depth
        self.deepest = 0.0
        self._xi = np.linspace(0, 1, 9)
        self._samples = element_shape(self._xi, h)[0]          # (4, 9)
        self._found = {}            # q.tobytes() -> (contacts, deepest penetration), see REUSED

    @property
    def size(self) -> int:
        return 4 * self.n_nodes + 2 * self.m

    def _split(self, q):
        q = np.asarray(q)
        limb = self.limb_ref + q[:4 * self.n_nodes].reshape(self.n_nodes, 4)
        points = self.string_ref + q[4 * self.n_nodes:].reshape(self.m, 2)
        return limb, points

    def contacts(self, q):
        """[(string node j, element e, xi, gap g, normal n, shape S(xi))] of the penetrating
        nodes (vectorised over the nodes; a search of the same coordinates reused, see the
        module docstring)."""
        q = np.asarray(q, dtype=float)
        key = q.tobytes()
        if key not in self._found:
            if len(self._found) >= REUSED:
                del self._found[next(iter(self._found))]         # the oldest
            self._found[key] = self._search(q)
        found, deepest = self._found[key]
        self.deepest = max(self.deepest, deepest)
        return found

    def _search(self, q):
        """(contacts, the deepest penetration behind the belly [m], 0 for none)."""
        limb, points = self._split(q)
        lo = self.first
        cu = np.stack([limb[lo:-1, 0], limb[lo:-1, 2], limb[lo + 1:, 0], limb[lo + 1:, 2]], 1)
        cw = np.stack([limb[lo:-1, 1], limb[lo:-1, 3], limb[lo + 1:, 1], limb[lo + 1:, 3]], 1)
        su, sw = cu @ self._samples, cw @ self._samples            # (E, 9)
        dist = ((su.ravel()[None, :] - points[:, :1]) ** 2
                + (sw.ravel()[None, :] - points[:, 1:]) ** 2)      # (m, E * 9)
        e_local, k = np.divmod(np.argmin(dist, axis=1), len(self._xi))
        xi = self._xi[k]
        a_u, a_w = cu[e_local], cw[e_local]                       # (m, 4)
        for _ in range(6):
            s, d1, d2 = element_shape(xi, self.h)                       # (4, m)
            r_u, r_w = np.sum(a_u * s.T, 1), np.sum(a_w * s.T, 1)
            t_u, t_w = np.sum(a_u * d1.T, 1), np.sum(a_w * d1.T, 1)
            c_u, c_w = np.sum(a_u * d2.T, 1), np.sum(a_w * d2.T, 1)
            du, dw = r_u - points[:, 0], r_w - points[:, 1]
            f = du * t_u + dw * t_w
            df = t_u**2 + t_w**2 + du * c_u + dw * c_w
            xi = np.clip(xi - f / (df * self.h), 0.0, 1.0)
        s, d1, _ = element_shape(xi, self.h)
        r_u, r_w = np.sum(a_u * s.T, 1), np.sum(a_w * s.T, 1)
        t_u, t_w = np.sum(a_u * d1.T, 1), np.sum(a_w * d1.T, 1)
        norm = np.hypot(t_u, t_w)
        n = np.stack([t_w / norm, -t_u / norm], 1)
        g = (points[:, 0] - r_u) * n[:, 0] + (points[:, 1] - r_w) * n[:, 1]
        s_glob = e_local + xi                                      # in elements from lo
        inside = (s_glob > 1e-9) & (s_glob < self.n_nodes - 1 - lo - 1e-9)
        behind = inside & (g < 0)
        # deeper than max_depth too: a node the contact let through
        deepest = float(-g[behind].min()) if behind.any() else 0.0
        hit = np.flatnonzero(behind & (g > -self.max_depth))
        return [(int(j), int(lo + e_local[j]), float(xi[j]), float(g[j]), n[j], s[:, j])
                for j in hit], deepest

    def _b(self, e, n, shape):
        b = np.zeros(self.size)
        for i, coeff in enumerate(shape):      # node e: S1, S2 (slope); node e + 1: S3, S4
            base = 4 * (e + i // 2) + 2 * (i % 2)
            b[base:base + 2] -= coeff * n
        return b

    def force_user_function(self, mbs, t, item, q, q_t):
        force = np.zeros(self.size)
        for j, e, xi, g, n, shape in self.contacts(q):
            b = self._b(e, n, shape)
            b[4 * self.n_nodes + 2 * j:4 * self.n_nodes + 2 * j + 2] += n
            force -= self.k * g * b
        return force

    def jacobian_user_function(self, mbs, t, item, q, q_t, f_ode2, f_ode2_t):
        jac = np.zeros((self.size, self.size))
        for j, e, xi, g, n, shape in self.contacts(q):
            b = self._b(e, n, shape)
            b[4 * self.n_nodes + 2 * j:4 * self.n_nodes + 2 * j + 2] += n
            jac += f_ode2 * self.k * np.outer(b, b)
        return jac

    def energy(self, q) -> float:
        """1/2 k_c sum g^2 of the penetrating nodes [J] (half model)."""
        return float(sum(0.5 * self.k * c[3] ** 2 for c in self.contacts(q)))

    def contact_extent(self, q) -> tuple[float, float] | None:
        """(s_min, s_max) [m] of the limb arc length touched by the string, or None."""
        found = self.contacts(q)
        if not found:
            return None
        s = [(e + xi) * self.h for _, e, xi, *_ in found]
        return min(s), max(s)
