r"""The nock: the rear mass, the bow force and the string's lateral spring, as native Exudyn items.

On the nock node (coordinates ``[u_x, u_y, x', y']``, displacements from the reference position
(0, 0)):

- the rear mass m_r = m_s - rho A l - m_g (fletching, nock), which moves with the nock axially
  only: an ``ObjectGenericODE2`` with the mass matrix :math:`\mathrm{diag}(m_r, 0, 0, 0)` and no
  user function;
- the string's lateral spring, :math:`F_y = -k_n u_y`: a ``CoordinateSpringDamper`` ground -
  nock Y with stiffness k_n = ``case.bow.string_stiffness`` [N/m];
- the bow force :math:`F_x = E(D)`, :math:`D = l_n - u_x`, ``case.bow.force`` [N]: for the linear
  bow, :math:`E = \eta_k k_{xs} (D - l_0)` while the string is on (D > l_0), a plain
  ``CoordinateSpringDamper`` ground - nock X with stiffness :math:`\eta_k k_{xs}` and the
  prescribed offset :math:`l_n - l_0` (Exudyn's spring force on the nock,
  :math:`-k (u_x - \mathrm{offset})`, is E); for a tabulated bow the same spring with a
  ``springForceUserFunction`` returning :math:`-E(l_n - u_x)`; no spring without a bow force.

Both springs act while the string is on the nock and are switched off (``activeConnector``) when
it leaves, at D = l_0, located by :class:`multibody.arrow.events.SegmentRunner`
(:meth:`NockElement.release`, called by :func:`multibody.arrow.integrate.run`).
"""

from __future__ import annotations

import numpy as np
from exudyn.itemInterface import CoordinateSpringDamper, MarkerNodeCoordinate, ObjectGenericODE2

from bowarrow.case import Case


class NockElement:
    """The nock's items in an Exudyn system.

    Parameters
    ----------
    case : Case
        Uses the bow force, l_n, l_0, k_n and the rear mass.

    Attributes
    ----------
    springs : dict
        'string' and, with a bow force, 'bow': the connector numbers (after :meth:`add`).
    string_on : bool
        True until :meth:`release`.
    """

    def __init__(self, case: Case):
        self.bow_force = case.bow.force
        self.draw = case.bow.draw_length
        self.k_n = case.bow.string_stiffness
        self.rear_mass = case.arrow.rear_mass
        self.springs = {}
        self.string_on = True
        self._mbs = None

    def mass_matrix(self) -> np.ndarray:
        m = np.zeros((4, 4))
        m[0, 0] = self.rear_mass
        return m

    def add(self, mbs, node: int, m_ground: int, with_loads: bool = True) -> None:
        """Add the rear mass on ``node`` and, with loads, the two springs to the ground marker
        ``m_ground`` (a coordinate of a ground node)."""
        mbs.AddObject(ObjectGenericODE2(nodeNumbers=[node], massMatrix=self.mass_matrix()))
        if not with_loads:
            return
        self._mbs = mbs
        m_x = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=0))
        m_y = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=1))
        self.springs["string"] = mbs.AddObject(CoordinateSpringDamper(
            markerNumbers=[m_ground, m_y], stiffness=self.k_n))
        force = self.bow_force
        if force.kind == "linear":
            self.springs["bow"] = mbs.AddObject(CoordinateSpringDamper(
                markerNumbers=[m_ground, m_x], stiffness=force.efficiency * force.stiffness,
                offset=self.draw - force.brace_height))
        elif force.kind != "none":
            self.springs["bow"] = mbs.AddObject(CoordinateSpringDamper(
                markerNumbers=[m_ground, m_x], springForceUserFunction=self._bow_spring))

    def _bow_spring(self, mbs, t, item, u_x, v_x, stiffness, damping, offset):
        """Exudyn's spring force of the tabulated bow: -E(l_n - u_x) [N] (the nock gets +E)."""
        return -float(self.bow_force(self.draw - u_x))

    def release(self) -> None:
        """The string leaves the nock: both springs off."""
        for spring in self.springs.values():
            self._mbs.SetObjectParameter(spring, "activeConnector", False)
        self.string_on = False
