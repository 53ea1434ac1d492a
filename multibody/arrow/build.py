r"""Build the planar Exudyn model of the arrow from a case (model spec; Kooi 1998).

Items (SI units):

- the shaft: ``n_elements`` ``ObjectANCFCable2D`` along X from the nock (X = 0) to the head
  (X = l) via ``exudyn.beams.GenerateBeamElementsAlongLine``; massPerLength = rho A,
  bendingStiffness = EI (case.arrow), axialStiffness = EA = E A from the shaft's geometry
  (``case.arrow.axial_stiffness``), axialDamping = ``axial_damping`` [N s] (default 0);
- the head: ``ObjectMassPoint2D`` with m_g on the last node;
- the nock: :class:`multibody.arrow.nock.NockElement`, native items (rear mass on the nock's X
  only, the bow force E(D) in +X as a spring ground - nock X, the string spring k_n on the nock's
  Y);
- the finger release (``release.kind = 'finger'``): a ``CoordinateConstraint`` ground - nock Y
  with the offset y(t) = ``ForwardMotion(case).nock_path(t)`` (evaluated on the shared rigid
  s(t)), so its reaction is purely lateral; switched off at t_r;
- the initial state, for every release kind: the straight arrow at rest on the line
  y(x, 0) = ``case.initial_deflection(x)`` at every material point, turned about the nock
  (nock at X = 0, unstrained): Pekalski's offset line b (x - l)/l (``'offset'``), the line from
  the nock to the tip of a protruding button, -sigma y_p x / l_n, or y = 0;
- a hinged head (``model.head = 'hinged'``): a ``CoordinateConstraint`` head Y = 0;
- the button: ``'point'`` (default), :class:`multibody.arrow.button.PointSpringButton` as an
  ``ObjectGenericODE2`` over all arrow nodes, unilateral (the case's law with preload,
  protrusion and stop, ``Grip.button_force``) or bilateral per ``grip.contact``; or
  ``'circle-cable'``, Exudyn's ``ObjectContactFrictionCircleCable2D`` (a penalty contact of a
  circle of radius ``circle_radius`` centred at (X_g, sigma (r - y_p)), so that it touches the
  plunger tip's line Y = -sigma y_p, against every element's segmented centre line,
  contactStiffness k_g per segment, no friction, no damping; no preload).

Not representable here (raise :class:`bowarrow.errors.CaseError`): ``grip.contact = 'rigid'``
(Pekalski's bilateral rigid support at a sliding material point) and ``model.axial_force =
false`` with a bow force (the ANCF cable always carries the axial force from the axial inertia;
without a bow force, ``bow.force_curve = 'none'``, H = -(rho A (l - x) + m_g) E / m_s = 0 and
the switch makes no difference, so false is accepted); with
``button = 'circle-cable'``: ``grip.contact`` other than 'unilateral' and
``grip.button_preload`` > 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import exudyn as exu
import exudyn.beams
import numpy as np
from exudyn.itemInterface import (CoordinateConstraint, MarkerBodyCable2DShape,
                                  MarkerBodyRigid, MarkerNodeCoordinate, NodeGenericData,
                                  NodePointGround, ObjectANCFCable2D,
                                  ObjectContactFrictionCircleCable2D, ObjectGenericODE2,
                                  ObjectGround, ObjectMassPoint2D)

from bowarrow import models
from bowarrow.case import Case
from bowarrow.errors import CaseError, OptionError
from bowarrow.forward import ForwardMotion

from multibody.arrow.button import PointSpringButton
from multibody.arrow.nock import NockElement
from multibody.arrow.shape import Centreline

BUTTON_MODELS = ("point", "circle-cable")


@dataclass
class Model:
    """The assembled system and the handles the solver needs."""

    sc: object
    mbs: object
    case: Case
    line: Centreline
    nodes: list
    elements: list
    nock: NockElement
    motion: ForwardMotion
    finger: int | None = None          #: finger constraint object, or None
    button: PointSpringButton | None = None
    contacts: list = field(default_factory=list)   #: circle-cable contact objects
    settings: dict = field(default_factory=dict)
    _indices: np.ndarray | None = field(default=None, repr=False)

    def ode2_indices(self) -> np.ndarray:
        """Global ODE2 indices of the arrow's nodal coordinates, node by node (read from the
        assembled system once; a copy)."""
        if self._indices is None:
            self._indices = np.concatenate([np.arange(4) + self.mbs.GetNodeODE2Index(n)
                                            for n in self.nodes])
        return self._indices.copy()


def check_case(case: Case) -> None:
    """Refuse what the Exudyn model cannot represent (:attr:`bowarrow.models.EXUDYN`'s
    ``supports``: no rigid grip contact, the axial force on unless there is no bow force).

    Raises
    ------
    CaseError
        Naming the key, its value and why."""
    models.EXUDYN.check_case(case)


def build(case: Case, n_elements: int = 16, axial_damping: float = 0.0, button: str = "point",
          circle_radius: float = 1e-2, circle_segments: int = 8,
          with_loads: bool = True) -> Model:
    """Build and assemble the model.

    Parameters
    ----------
    case : Case
    n_elements : int
        ANCF elements along the arrow.
    axial_damping : float
        ANCF axialDamping [N s] (strain-rate damping of the axial waves).
    button : {'point', 'circle-cable'}
        Button model (only used if ``case.grip.contact`` is not 'none').
    circle_radius, circle_segments : float, int
        Circle radius [m] and contact segments per element of the 'circle-cable' button.
    with_loads : bool
        False: the free arrow only (shaft, head mass, rear mass), e.g. for eigenvalues.
    """
    check_case(case)
    if button not in BUTTON_MODELS:
        raise OptionError(f"button = {button!r}; use one of {', '.join(BUTTON_MODELS)}")
    if n_elements < 1:
        raise OptionError(f"n_elements = {n_elements}: must be >= 1")
    arrow, length = case.arrow, case.arrow.length
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    template = ObjectANCFCable2D(massPerLength=arrow.mass_per_length,
                                 bendingStiffness=arrow.bending_stiffness,
                                 axialStiffness=arrow.axial_stiffness,
                                 axialDamping=axial_damping)
    beam = exudyn.beams.GenerateBeamElementsAlongLine(mbs, [0, 0, 0], [length, 0, 0], n_elements,
                                                      template)
    nodes, elements = list(beam["nodes"]), list(beam["elements"])
    line = Centreline(length, n_elements)
    if arrow.head_mass > 0:
        mbs.AddObject(ObjectMassPoint2D(mass=arrow.head_mass, nodeNumber=nodes[-1]))
    nock = NockElement(case)
    motion = ForwardMotion(case)
    model = Model(sc, mbs, case, line, nodes, elements, nock, motion)
    if not with_loads:
        nock.add(mbs, nodes[0], None, with_loads=False)
        mbs.Assemble()
        return model
    ground = mbs.AddNode(NodePointGround(referenceCoordinates=[0, 0, 0]))
    m_ground = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))
    nock.add(mbs, nodes[0], m_ground)
    if case.release.kind == "finger":
        model.finger = _finger(mbs, m_ground, motion, nodes[0])
    _initial_line(mbs, case, nodes, line)
    if case.model.head == "hinged":
        m_head_y = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=nodes[-1], coordinate=1))
        mbs.AddObject(CoordinateConstraint(markerNumbers=[m_ground, m_head_y]))
    if case.grip.contact != "none":
        _add_button(model, button, circle_radius, circle_segments)
    mbs.Assemble()
    return model


def _finger(mbs, m_ground: int, motion: ForwardMotion, nock: int) -> int:
    """The finger constraint ground - nock Y, offset the shared nock path y(min(t, t_r))
    (:meth:`bowarrow.forward.ForwardMotion.nock_at`, the scalar path of a solver loop)."""
    nock_at = motion.nock_at

    def offset(mbs_, t, item, l_offset):
        return nock_at(t)

    m_nock_y = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=nock, coordinate=1))
    return mbs.AddObject(CoordinateConstraint(markerNumbers=[m_ground, m_nock_y],
                                              offsetUserFunction=offset))


def _add_button(model: Model, button: str, circle_radius: float, circle_segments: int) -> None:
    """The button: the point spring (a user element over all nodes) or the circle-cable
    contact (unilateral, no preload: CaseError otherwise)."""
    mbs, case, line = model.mbs, model.case, model.line
    if button == "point":
        model.button = PointSpringButton(line, case.grip_position, case.grip)
        n = line.reference.size
        mbs.AddObject(ObjectGenericODE2(nodeNumbers=model.nodes, massMatrix=np.zeros((n, n)),
                                        forceUserFunction=model.button.force_user_function,
                                        jacobianUserFunction=model.button.jacobian_user_function))
        return
    if case.grip.contact != "unilateral":
        raise CaseError("button = 'circle-cable' is a unilateral contact; grip.contact = "
                        f"{case.grip.contact!r} needs button = 'point'")
    if case.grip.button_preload > 0:
        raise CaseError(f"grip.button_preload = {case.grip.button_preload!r} N is not "
                        "supported by button = 'circle-cable' (a linear penalty contact "
                        "from zero penetration has no preload); use button = 'point' "
                        "or grip.button_preload = 0")
    model.contacts = _circle_cable(mbs, case, model.elements, circle_radius, circle_segments)
    model.settings["circle_radius_m"] = circle_radius
    model.settings["circle_segments_per_element"] = circle_segments


def _initial_line(mbs, case: Case, nodes, line: Centreline) -> None:
    """The arrow at rest on the straight line y(x, 0) = ``case.initial_deflection(x)``
    (Pekalski's offset line, or the line from the nock to a protruding button's tip, or y = 0),
    unstrained: the straight arrow turned by sin(theta) = (y(l) - y(0))/l about its nock, so the
    material point x sits at X = x cos(theta), Y = y(x, 0)."""
    length = case.arrow.length
    y0 = case.initial_deflection(line.x_nodes)
    sin_t = float(y0[-1] - y0[0]) / length
    if sin_t == 0.0 and not np.any(y0):
        return
    cos_t = math.sqrt(1 - sin_t**2)
    for node, x, y in zip(nodes, line.x_nodes, y0):
        mbs.SetNodeParameter(node, "initialCoordinates",
                             [x * cos_t - x, float(y), cos_t - 1, sin_t])


def _circle_cable(mbs, case: Case, elements, radius: float, segments: int) -> list:
    """Exudyn's circle-cable contact: a fixed circle at (X_g, sigma (r - y_p)) against every
    element, so that its surface nearest the arrow is the plunger tip at Y = -sigma y_p."""
    centre = [case.grip_position, case.grip.side * (radius - case.grip.button_protrusion), 0.0]
    fixed = mbs.AddObject(ObjectGround(referencePosition=[0, 0, 0]))
    m_circle = mbs.AddMarker(MarkerBodyRigid(bodyNumber=fixed, localPosition=centre))
    contacts = []
    for element in elements:
        m_cable = mbs.AddMarker(MarkerBodyCable2DShape(bodyNumber=element,
                                                       numberOfSegments=segments))
        data = mbs.AddNode(NodeGenericData(initialCoordinates=[0.1] * segments + [-2] * segments
                                           + [0.0] * segments,
                                           numberOfDataCoordinates=3 * segments))
        contacts.append(mbs.AddObject(ObjectContactFrictionCircleCable2D(
            markerNumbers=[m_circle, m_cable], nodeNumber=data, numberOfContactSegments=segments,
            contactStiffness=case.grip.button_stiffness, contactDamping=0.0,
            frictionCoefficient=0.0, circleRadius=radius)))
    return contacts
