r"""One Exudyn system for the whole shot: the bow's limb and string and the flexible arrow.

Frames: the bow's half model (:mod:`multibody.bow.model`) in the global XY plane as (u, w),
u toward the archer; the arrow (:mod:`multibody.arrow`'s items) as a planar ANCF cable in its
own coordinates (X along the arrow toward the target, Y lateral, normal to the bow's plane).
The two planar subsystems share one system and interact only through coordinate constraints
(2D nodes carry no geometry between them).

Symmetry: the bow is symmetric about its axis w = 0 and the arrow's lateral motion is symmetric
under that mirror, so one limb and half the string carry the whole bow when every mass and
stiffness of the half bow is doubled (:func:`whole_bow`: limb EI, rhoA, EA, tip mass, root
hinge, string EA and mass, the string-limb contact stiffness): the doubled half then exerts the
whole bow's force on the nock, and its half string (tension 2T) the whole string's lateral
force.

Items (SI):

- the bow: :func:`multibody.bow.statics.full_draw_state` of the doubled design, strung and
  held at full draw u = l_n (static equilibrium), then its draw constraint switched off;
- the string in 3D: :class:`multibody.shot.string3d.String3D` (each string node a lateral
  coordinate z, the planar segments replaced by 3D springs);
- the arrow: ``n_elements`` ``ObjectANCFCable2D`` from X = 0 (nock) to X = l, the head mass,
  the rear mass on the nock's X only (:class:`multibody.arrow.nock.NockElement` without its
  springs: no E(D) and no k_n, the string does both), the button
  (:class:`multibody.arrow.button.PointSpringButton`);
- the nock on the string: ``CoordinateConstraint`` X_nock = -(u_nock - l_n) (the string pushes
  the nock axially; its multiplier is E) and Y_nock = z_nock (the nock groove holds it
  laterally), both switched off when the arrow leaves the string; or, with ``string_lateral =
  'spring'`` (the decoupled chain's lateral cut, for the limit test), no lateral tie to the
  string: a ``CoordinateSpringDamper`` ground - nock Y of the case's k_n = eta_b k_ys instead
  (the string's lateral inertia and tension out of it), off at the same time;
- the fingers: ``CoordinateConstraint`` ground - arrow nock Y with the offset
  ``ForwardMotion(case).nock_at(t)`` (the shared rigid s(t), as the arrow model), off at t_r;
  through the nock groove it moves the string's centre too.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass

import exudyn.beams
import numpy as np
from exudyn.itemInterface import (
    CoordinateConstraint,
    CoordinateSpringDamper,
    MarkerNodeCoordinate,
    NodePointGround,
    ObjectANCFCable2D,
    ObjectGenericODE2,
    ObjectMassPoint2D,
)

from bowarrow.bow_design import BowDesign
from bowarrow.case import Case
from bowarrow.errors import CaseError
from bowarrow.forward import ForwardMotion
from multibody.arrow.build import Model as ArrowModel
from multibody.arrow.button import PointSpringButton
from multibody.arrow.nock import NockElement
from multibody.arrow.shape import Centreline
from multibody.bow.model import BowModel
from multibody.bow.statics import full_draw_state
from multibody.shot.string3d import String3D


@dataclass
class ShotModel:
    """The assembled whole shot: the bow, the 3D string, the arrow and the couplings."""

    bow: BowModel
    string: String3D
    arrow: ArrowModel
    axial: int       #: constraint X_nock = -(u_nock - l_n); its multiplier gives E
    lateral: int     #: constraint Y_nock = z_nock, or the spring of ``lateral_spring``
    stored_coordinates: np.ndarray  #: the bow's static full-draw coordinates
    #: () -> the lateral spring's stiffness now [N/m] ('spring', 'tension'); None: the 3D string
    lateral_spring: Callable[[], float] | None = None

    def tension_stiffness(self) -> float:
        """2T/L [N/m] now: the doubled half string's nock-segment tension (2 T) over the chord
        L from the limb tip to the nock in the bow's plane (a straight massless string)."""
        q = self.bow.mbs.systemData.GetODE2Coordinates()
        qs = np.asarray(q)[self.string_coordinates()]
        pts = self.string.points(qs)
        chord = float(np.hypot(*(pts[-1, :2] - pts[0, :2])))
        return float(self.string.tension(qs)[-1]) / chord

    def string_coordinates(self) -> np.ndarray:
        """ODE2 indices of the string element's coordinates (tip, string nodes, z)."""
        mbs = self.bow.mbs
        tip = mbs.GetNodeODE2Index(self.bow.limb_nodes[-1]) + np.arange(4)
        plane = self.bow.string_indices().ravel()
        z = np.array([mbs.GetNodeODE2Index(n) for n in self.string.lateral_nodes])
        return np.concatenate([tip, plane, z])


def whole_bow(design: BowDesign) -> BowDesign:
    """The half model's design with every mass and stiffness doubled (module docstring)."""
    hinge = design.root_hinge_stiffness
    return dataclasses.replace(
        design, bending_stiffness=tuple(2 * x for x in design.bending_stiffness),
        mass_per_length=tuple(2 * x for x in design.mass_per_length),
        limb_axial_stiffness=2 * design.limb_axial_stiffness, tip_mass=2 * design.tip_mass,
        root_hinge_stiffness=None if hinge is None else 2 * hinge,
        string_axial_stiffness=2 * design.string_axial_stiffness,
        string_mass=2 * design.string_mass)


def check_shot_case(case: Case, design: BowDesign) -> None:
    """CaseError for what the whole shot does not represent yet, naming the key."""
    for key, mine, bows in (("bow.draw_length", case.bow.draw_length, design.draw_length),
                            ("bow.brace_height", case.bow.brace_height, design.brace_height)):
        if not np.isclose(mine, bows, rtol=1e-9):
            raise CaseError(f"{key} = {mine:g} m differs from the bow design {design.name!r}'s "
                            f"{bows:g} m (its arrow case)")
    if case.release.kind != "finger":
        raise CaseError(f"release.kind = {case.release.kind!r}: the whole shot has the finger "
                        "release only")
    if case.grip.button_protrusion != 0:
        raise CaseError(f"grip.button_protrusion = {case.grip.button_protrusion!r} m: the "
                        "whole shot starts with the arrow on the axis (protrusion 0 only)")
    if case.model.head != "mass":
        raise CaseError(f"model.head = {case.model.head!r}: the whole shot has a free head")
    if case.grip.contact not in ("unilateral", "bilateral", "none"):
        raise CaseError(f"grip.contact = {case.grip.contact!r}: the whole shot has the point "
                        "spring button (unilateral or bilateral) or none")


def build(case: Case, design: BowDesign, opts: dict) -> ShotModel:
    """The strung bow at full draw with the arrow on its nock, assembled, at rest.

    ``opts``: ``n_limb``, ``n_string``, ``string_grading`` (a number), ``contact`` (k_c [N/m]
    of the half model or None), ``static_rtol``, ``n_elements``, ``axial_damping`` [N s],
    ``string_lateral`` ('3d', 'spring' or 'tension')."""
    check_shot_case(case, design)
    doubled = whole_bow(design)
    contact = None if opts["contact"] is None else 2 * opts["contact"]
    bow, _, q = full_draw_state(doubled, opts["n_limb"], opts["n_string"],
                                newton_rtol=opts["static_rtol"],
                                string_grading=opts["string_grading"], contact=contact)
    mbs = bow.mbs
    for node, size in [(n, 4) for n in bow.limb_nodes] + [(n, 2) for n in bow.string_nodes]:
        start = mbs.GetNodeODE2Index(node)
        mbs.SetNodeParameter(node, "initialCoordinates", [float(x) for x in q[start:start + size]])
    string = String3D(bow)
    arrow = _arrow(mbs, case, opts["n_elements"], opts["axial_damping"])
    shot = ShotModel(bow, string, arrow, -1, -1, q)
    _couple(shot, opts["string_lateral"])
    mbs.SetObjectParameter(bow.draw, "activeConnector", False)
    mbs.Assemble()
    return shot


def _couple(shot: ShotModel, lateral: str) -> None:
    """The nock on the string (axial constraint, the lateral hold of ``lateral``) and the
    fingers, into ``shot``'s system."""
    mbs, arrow, nock = shot.bow.mbs, shot.arrow, shot.arrow.nodes[0]
    ground = mbs.AddNode(NodePointGround(referenceCoordinates=[0, 0, 0]))
    m_ground = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))

    def coordinate(node, c):
        return mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=c))

    shot.axial = mbs.AddObject(CoordinateConstraint(
        markerNumbers=[coordinate(shot.bow.string_nodes[-1], 0), coordinate(nock, 0)],
        factor1=-1.0))
    if lateral == "3d":
        shot.lateral = mbs.AddObject(CoordinateConstraint(
            markerNumbers=[coordinate(shot.string.lateral_nodes[-1], 0), coordinate(nock, 1)]))
    else:
        k_n = arrow.case.bow.string_stiffness
        shot.lateral_spring = (lambda: k_n) if lateral == "spring" else shot.tension_stiffness

        def spring(mbs_, t, item, u, v, k, d, offset):
            return shot.lateral_spring() * u       # the nock gets -k u

        shot.lateral = mbs.AddObject(CoordinateSpringDamper(
            markerNumbers=[m_ground, coordinate(nock, 1)], springForceUserFunction=spring))
    nock_at = arrow.motion.nock_at

    def offset(mbs_, t, item, l_offset):
        return nock_at(t)

    arrow.finger = mbs.AddObject(CoordinateConstraint(markerNumbers=[m_ground, coordinate(nock, 1)],
                                                      offsetUserFunction=offset))


def _arrow(mbs, case: Case, n_elements: int, axial_damping: float) -> ArrowModel:
    """The arrow's shaft, head, rear mass and button in ``mbs`` (no bow force, no k_n)."""
    shaft = case.arrow
    template = ObjectANCFCable2D(massPerLength=shaft.mass_per_length,
                                 bendingStiffness=shaft.bending_stiffness,
                                 axialStiffness=shaft.axial_stiffness, axialDamping=axial_damping)
    beam = exudyn.beams.GenerateBeamElementsAlongLine(mbs, [0, 0, 0], [shaft.length, 0, 0],
                                                      n_elements, template)
    nodes, elements = list(beam["nodes"]), list(beam["elements"])
    if shaft.head_mass > 0:
        mbs.AddObject(ObjectMassPoint2D(mass=shaft.head_mass, nodeNumber=nodes[-1]))
    nock = NockElement(case)
    nock.add(mbs, nodes[0], None, with_loads=False)
    line = Centreline(shaft.length, n_elements)
    model = ArrowModel(None, mbs, case, line, nodes, elements, nock, ForwardMotion(case))
    if case.grip.contact != "none":
        model.button = PointSpringButton(line, case.grip_position, case.grip)
        n = line.reference.size
        mbs.AddObject(ObjectGenericODE2(nodeNumbers=nodes, massMatrix=np.zeros((n, n)),
                                        forceUserFunction=model.button.force_user_function,
                                        jacobianUserFunction=model.button.jacobian_user_function))
    return model
