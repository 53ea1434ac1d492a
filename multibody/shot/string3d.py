r"""The bow's half string in 3D: its in-plane nodes plus one lateral coordinate each.

The Exudyn bow (:mod:`multibody.bow.model`) is planar: its string nodes are ``NodePoint2D`` in
the bow's plane (u, w). For the whole shot each string node i = 1..n also gets a lateral
coordinate z_i (a one-coordinate ``NodeGenericODE2``, normal to the bow's plane, the arrow's
lateral Y); the limb tip stays in the plane (z_0 = 0: the limb is rigid out of its plane). The
planar spring segments are switched off and replaced by this element: segment i between
:math:`p_i = (u_i, w_i, z_i)` and :math:`p_{i+1}` of rest length L_i and stiffness k_i
(``BowModel.segment_length``, ``string_stiffness``) has the length
:math:`\ell_i = |p_{i+1} - p_i|`, the tension :math:`T_i = k_i (\ell_i - L_i)` and the energy
:math:`V_i = \tfrac12 k_i (\ell_i - L_i)^2`; its force on :math:`p_{i+1}` is
:math:`-T_i n_i`, on :math:`p_i` :math:`+T_i n_i`, :math:`n_i = (p_{i+1} - p_i)/\ell_i`, with
the stiffness block :math:`k_i n_i n_i^T + (T_i/\ell_i)(I - n_i n_i^T)`. At z = 0 this is the
planar string exactly. The lateral masses are the string's lumped masses
(``BowModel.string_masses``) on the z_i, so the string's lateral inertia is in the model.
"""

from __future__ import annotations

import numpy as np
from exudyn.itemInterface import NodeGenericODE2, ObjectGenericODE2


class String3D:
    """The 3D spring chain over [limb tip node (4 coordinates), string nodes (2 each), lateral
    nodes (1 each)] as an ``ObjectGenericODE2`` with force and Jacobian user functions.

    Parameters
    ----------
    model : multibody.bow.model.BowModel
        The assembled (strung) bow; its string springs are switched off here.
    """

    def __init__(self, model):
        mbs = model.mbs
        self.n = model.n_string
        self.k = np.asarray(model.string_stiffness, dtype=float)
        self.rest = np.asarray(model.segment_length, dtype=float)
        tip = model.limb_reference[-1, :2]
        ref = np.array([mbs.GetNodeParameter(n, "referenceCoordinates")
                        for n in model.string_nodes])
        self.reference = np.vstack([tip, ref])                     # (n + 1, 2)
        self.lateral_nodes = [mbs.AddNode(NodeGenericODE2(
            referenceCoordinates=[0.0], initialCoordinates=[0.0], initialCoordinates_t=[0.0],
            numberOfODE2Coordinates=1)) for _ in range(self.n)]
        self.size = 4 + 3 * self.n
        mass = np.zeros((self.size, self.size))
        lateral = 4 + 2 * self.n + np.arange(self.n)
        mass[lateral, lateral] = model.string_masses[1:]
        self.masses = np.asarray(model.string_masses[1:], dtype=float)
        self._table = self._dof_table()
        for spring in model.springs:
            mbs.SetObjectParameter(spring, "activeConnector", False)
        self.item = mbs.AddObject(ObjectGenericODE2(
            nodeNumbers=[model.limb_nodes[-1]] + list(model.string_nodes) + self.lateral_nodes,
            massMatrix=mass, forceUserFunction=self.force_user_function,
            jacobianUserFunction=self.jacobian_user_function))

    # -- geometry ---------------------------------------------------------------------------
    def points(self, q) -> np.ndarray:
        """(..., n + 1, 3) positions (u, w, z) of the tip and the string nodes from the element's
        coordinates q (..., 4 + 3 n)."""
        q = np.asarray(q)
        plane = self.reference + np.concatenate(
            [q[..., None, 0:2], q[..., 4:4 + 2 * self.n].reshape(q.shape[:-1] + (self.n, 2))],
            axis=-2)
        z = np.concatenate([np.zeros(q.shape[:-1] + (1,)), q[..., 4 + 2 * self.n:]], axis=-1)
        return np.concatenate([plane, z[..., None]], axis=-1)

    def tension(self, q) -> np.ndarray:
        """(..., n) segment tensions T_i [N], tip to nock."""
        length = np.linalg.norm(np.diff(self.points(q), axis=-2), axis=-1)
        return self.k * (length - self.rest)

    def energy(self, q) -> np.ndarray:
        """Strain energy sum V_i [J]."""
        length = np.linalg.norm(np.diff(self.points(q), axis=-2), axis=-1)
        return np.sum(0.5 * self.k * (length - self.rest) ** 2, axis=-1)

    def kinetic_lateral(self, q_t) -> np.ndarray:
        """Lateral kinetic energy 1/2 sum m_i z_i_t^2 [J]."""
        z_t = np.asarray(q_t)[..., 4 + 2 * self.n:]
        return 0.5 * np.sum(self.masses * z_t ** 2, axis=-1)

    def _dof_table(self) -> np.ndarray:
        """(n, 6) element coordinates of (u, w, z) of both ends of every segment; the tip's
        fixed z goes to a scratch slot (index ``size``), dropped after assembly."""
        rows = []
        for i in range(self.n):
            ends = []
            for j in (i, i + 1):
                ends += ([0, 1, -1] if j == 0 else
                         [4 + 2 * (j - 1), 5 + 2 * (j - 1), 4 + 2 * self.n + j - 1])
            rows.append(ends)
        table = np.array(rows)
        return np.where(table < 0, self.size, table)

    # -- Exudyn user functions ----------------------------------------------------------------
    def _segments(self, q):
        d = np.diff(self.points(q), axis=0)
        length = np.linalg.norm(d, axis=1)
        return d, length, self.k * (length - self.rest)

    def force_user_function(self, mbs, t, item, q, q_t):
        d, length, tension = self._segments(q)
        pull = (tension / length)[:, None] * d                     # T_i n_i, on the first end
        force = np.zeros(self.size + 1)
        np.add.at(force, self._table, np.hstack([pull, -pull]))
        return force[:-1]

    def jacobian_user_function(self, mbs, t, item, q, q_t, f_ode2, f_ode2_t):
        d, length, tension = self._segments(q)
        n = d / length[:, None]
        nn = n[:, :, None] * n[:, None, :]
        block = (self.k[:, None, None] * nn
                 + (tension / length)[:, None, None] * (np.eye(3) - nn))   # (n, 3, 3)
        six = np.block([[block, -block], [-block, block]])                 # (n, 6, 6)
        jac = np.zeros((self.size + 1, self.size + 1))
        np.add.at(jac, (self._table[:, :, None], self._table[:, None, :]), f_ode2 * six)
        return jac[:-1, :-1]
