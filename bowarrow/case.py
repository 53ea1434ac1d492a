r"""One case definition: the arrow, the bow, the grip, the release and the model switches.

Every solver takes a :class:`Case` and nothing else. All values are SI. A case is built by
:func:`bowarrow.case_file.load_case` from a TOML file; this module holds the frozen dataclasses,
the table of valid keys (:data:`PARAMETERS`) and the one place where derived quantities are
computed (:func:`build_case`).

Derived quantities (model spec, seed eq 5)
------------------------------------------
- cross-section :math:`A = \pi (d^2 - (d - 2g)^2)/4`, second moment :math:`J = \pi (d^4 - (d - 2g)^4)/64`;
- mass per length :math:`\rho A` (if not given), bending stiffness :math:`EI = E J` (if not given),
  axial stiffness :math:`EA` (always from the geometry);
- the rear mass :math:`m_r = m_s - \rho A l - m_g` (fletching and nock), which moves with the nock
  axially only; or, if the rear mass is given, :math:`m_s = \rho A l + m_g + m_r`;
- the draw length :math:`l_n = l - l_g` or the head overhang :math:`l_g = l - l_n`: the grip sits at
  :math:`X_g = l_n` and the head is :math:`l_g` beyond it at full draw;
- the string's lateral spring at the nock :math:`k_n = \eta_b k_{ys}` (seed eq 6);
- the archers' numbers: the static spine (ASTM F2031) :math:`\delta = F L^3 / (48 EI)` with
  :math:`F` = 1.94 lbf at mid-span of a :math:`L` = 28 in span, in thousandths of an inch
  (:func:`spine_bending_stiffness` is its inverse, :math:`EI = F L^3/(48 \delta)`), the front of
  centre :math:`FOC = 100 (x_b / l - 1/2)` % with the balance point
  :math:`x_b = (\rho A l^2/2 + m_g l)/m_s` from the nock (the rear mass at the nock), and the
  draw weight :math:`W = k_{xs} (l_n - l_0)` of the linear bow, its static force at full draw.

``arrow.spine`` and ``bow.draw_weight`` are the archers' alternatives to
``arrow.bending_stiffness`` and ``bow.stiffness`` (:data:`ALTERNATIVES`); ``arrow.spine`` is the
one key whose value is not SI: it is held, like the archers write it, in thousandths of an inch.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping

from bowarrow.bow_force import LinearBow, NoForce, TabulatedBow
from bowarrow.errors import CaseError
from bowarrow.units import INCH, POUND_FORCE

CONTACT_MODELS = ("unilateral", "bilateral", "rigid", "none")


@dataclass(frozen=True)
class Parameter:
    """One valid case key: its SI unit (or ``None`` for a choice, flag or text) and meaning."""

    key: str
    unit: str | None
    symbol: str
    description: str
    choices: tuple = ()
    default: object = None


#: Every key a case file may hold. Which of them are required depends on the choices made
#: (e.g. ``bow.stiffness`` only for ``bow.force_curve = "linear"``); see :func:`build_case`.
PARAMETERS: dict[str, Parameter] = {p.key: p for p in (
    Parameter("case.name", None, "", "short name of the case"),
    Parameter("case.description", None, "", "one-line description"),
    Parameter("case.base", None, "", "preset or TOML file this case starts from (its values are "
              "inherited, and those that do not apply to this case's choices are dropped)"),
    Parameter("arrow.length", "m", "l", "arrow length, nock to head"),
    Parameter("arrow.outer_diameter", "m", "d", "shaft outer diameter"),
    Parameter("arrow.wall_thickness", "m", "g", "shaft wall thickness"),
    Parameter("arrow.youngs_modulus", "Pa", "E", "Young's modulus of the shaft"),
    Parameter("arrow.density", "kg/m^3", "rho", "shaft material density (for rho*A if not given)"),
    Parameter("arrow.mass_per_length", "kg/m", "rhoA", "shaft mass per unit length"),
    Parameter("arrow.bending_stiffness", "N*m^2", "EI", "flexural rigidity of the shaft"),
    Parameter("arrow.spine", "in/1000", "spine", "static spine (ASTM F2031): deflection in "
              "thousandths of an inch of the shaft on a 28 in span under 1.94 lbf at mid-span; "
              "EI = F L^3 / (48 delta) (or arrow.bending_stiffness)"),
    Parameter("arrow.mass", "kg", "m_s", "total arrow mass (give this or arrow.rear_mass)"),
    Parameter("arrow.rear_mass", "kg", "m_r", "fletching and nock mass, axial only (or arrow.mass)"),
    Parameter("arrow.head_mass", "kg", "m_g", "point mass of the head"),
    Parameter("bow.force_curve", None, "", "acceleration force E(D)", ("linear", "table", "none")),
    Parameter("bow.stiffness", "N/m", "k_xs", "static draw stiffness of the linear bow"),
    Parameter("bow.draw_weight", "N", "W", "draw weight of the linear bow: its static force at "
              "full draw l_n, W = k_xs (l_n - l_0), e.g. \"40 lbf\" (or bow.stiffness)"),
    Parameter("bow.forward_efficiency", "1", "eta_k", "efficiency of the linear bow, E = eta_k F"),
    Parameter("bow.force_table", None, "", "CSV path (draw length [m], force [N]) or inline "
              "{draw_length = [...], force = [...]}"),
    Parameter("bow.draw_length", "m", "l_n", "full draw length, grip to nock (or grip.head_overhang)"),
    Parameter("bow.brace_height", "m", "l_0", "brace height: draw length when the string leaves"),
    Parameter("bow.lateral_stiffness", "N/m", "k_ys", "static transverse stiffness of the string"),
    Parameter("bow.lateral_efficiency", "1", "eta_b", "efficiency of the transverse stiffness"),
    Parameter("grip.head_overhang", "m", "l_g", "head beyond the grip at full draw (or bow.draw_length)"),
    Parameter("grip.button_stiffness", "N/m", "k_g", "pressure-button spring constant"),
    Parameter("grip.contact", None, "", "grip contact model", CONTACT_MODELS),
    Parameter("grip.button_preload", "N", "F_p", "spring force of the pressure button with its "
              "plunger on the stop: the plunger does not move in until the arrow pushes harder",
              default=0.0),
    Parameter("grip.button_protrusion", "m", "y_p", "how far the plunger tip on its stop stands "
              "beyond the median plane, toward the arrow (away from the riser); the arrow starts "
              "straight from the nock to the plunger tip", default=0.0),
    Parameter("grip.button_stop_stiffness", "N/m", "k_stop", "stiffness of the plunger's stop, "
              "which holds the arrow until the force reaches the preload (used if the preload > 0)",
              default=1e5),
    Parameter("grip.side", None, "", "side of the riser and button: the button pushes away from it "
              "(to mirror a case, flip this and the sign of release.finger_offset)",
              ("+y", "-y"), "+y"),
    Parameter("release.kind", None, "", "finger release (Kooi) or initial offset (Pekalski)",
              ("finger", "offset", "none")),
    Parameter("release.finger_travel", "m", "s_r", "forward travel of the nock over the fingertips"),
    Parameter("release.finger_offset", "m", "y_r", "lateral travel of the nock over the fingertips, "
              "toward -Y if positive: y(0, t_r) = -y_r"),
    Parameter("release.finger_path", None, "p", "shape p(xi) of the nock path, y(0) = -y_r p(s/s_r)",
              ("linear", "smooth"), "linear"),
    Parameter("release.offset", "m", "b", "Pekalski's initial nock offset, y(x, 0) = b (x - l)/l"),
    Parameter("model.axial_force", None, "", "include the axial force H of seed eq 13",
              (True, False)),
    Parameter("model.head", None, "", "head as a free point mass (eq 18) or hinged (Pekalski eq 7)",
              ("mass", "hinged")),
    Parameter("model.end_time", "s", "t_end", "end of the run (default: t_g, nock passes the grip)"),
)}

#: Keys that only some values of a choice use: choice -> {value: keys}. A key governed by a
#: choice that does not use it is refused (in the user's file) or dropped (inherited).
GOVERNED = {
    "bow.force_curve": {"linear": ("bow.stiffness", "bow.draw_weight", "bow.forward_efficiency"),
                        "table": ("bow.force_table",)},
    "release.kind": {"finger": ("release.finger_travel", "release.finger_offset",
                                "release.finger_path"),
                     "offset": ("release.offset",)},
    "grip.contact": {"a spring contact (unilateral, bilateral)": ("grip.button_stiffness",),
                     "unilateral": ("grip.button_preload", "grip.button_protrusion",
                                    "grip.button_stop_stiffness")},
}

#: Pairs of keys that say the same thing; a case gives exactly one of each pair.
EXCLUSIVE = (("arrow.mass", "arrow.rear_mass"), ("bow.draw_length", "grip.head_overhang"),
             ("arrow.mass_per_length", "arrow.density"))

#: Pairs of keys that say the same thing where a case may also give neither (the first derived
#: from the geometry, or the pair not used by the case's choices): at most one of each.
ALTERNATIVES = (("arrow.bending_stiffness", "arrow.spine"), ("bow.stiffness", "bow.draw_weight"))

#: The static spine test (ASTM F2031): the mid-span load F [N] and the span L [m].
SPINE_FORCE = 1.94 * POUND_FORCE
SPINE_SPAN = 28 * INCH

#: One thousandth of an inch [m], the unit of the static spine.
SPINE_UNIT = INCH / 1000


def spine_bending_stiffness(spine: float) -> float:
    """EI = F L^3 / (48 delta) [N m^2] of a shaft with static spine ``spine`` (delta in
    thousandths of an inch; ASTM F2031: F = 1.94 lbf at the middle of an L = 28 in span)."""
    return SPINE_FORCE * SPINE_SPAN**3 / (48 * spine * SPINE_UNIT)


def static_spine(bending_stiffness: float) -> float:
    """The static spine delta = F L^3 / (48 EI) [thousandths of an inch] of a shaft of flexural
    rigidity EI [N m^2] (the inverse of :func:`spine_bending_stiffness`)."""
    return SPINE_FORCE * SPINE_SPAN**3 / (48 * bending_stiffness) / SPINE_UNIT


def tube_area(d: float, g: float) -> float:
    """Cross-section A = pi (d^2 - (d - 2g)^2)/4 [m^2] of a tube, seed eq 5."""
    return math.pi * (d**2 - (d - 2 * g) ** 2) / 4


def tube_second_moment(d: float, g: float) -> float:
    """Second moment of area J = pi (d^4 - (d - 2g)^4)/64 [m^4] of a tube, seed eq 5."""
    return math.pi * (d**4 - (d - 2 * g) ** 4) / 64


@dataclass(frozen=True)
class Arrow:
    """The arrow (SI). See the module docstring for the derived quantities."""

    length: float                 #: l [m]
    outer_diameter: float         #: d [m]
    wall_thickness: float         #: g [m]
    youngs_modulus: float         #: E [Pa]
    mass_per_length: float        #: rho*A [kg/m]
    bending_stiffness: float      #: EI [N m^2]
    mass: float                   #: m_s, total mass [kg]
    head_mass: float              #: m_g [kg]

    @property
    def area(self) -> float:
        """Shaft cross-section A [m^2], seed eq 5."""
        return tube_area(self.outer_diameter, self.wall_thickness)

    @property
    def second_moment(self) -> float:
        """Second moment of area J [m^4], seed eq 5."""
        return tube_second_moment(self.outer_diameter, self.wall_thickness)

    @property
    def axial_stiffness(self) -> float:
        """EA [N] from the geometry and Young's modulus."""
        return self.youngs_modulus * self.area

    @property
    def shaft_mass(self) -> float:
        """rho*A*l [kg]."""
        return self.mass_per_length * self.length

    @property
    def rear_mass(self) -> float:
        """m_r = m_s - rho*A*l - m_g [kg]: fletching and nock, moving with the nock axially only."""
        return self.mass - self.shaft_mass - self.head_mass

    @property
    def front_of_centre(self) -> float:
        """FOC = 100 (x_b/l - 1/2) [%], x_b = (rho*A*l^2/2 + m_g l)/m_s the balance point from
        the nock (the rear mass sits at the nock)."""
        balance = (self.shaft_mass * self.length / 2 + self.head_mass * self.length) / self.mass
        return 100 * (balance / self.length - 0.5)


@dataclass(frozen=True)
class Bow:
    """The bow: acceleration force curve and the string's lateral spring (SI)."""

    force: LinearBow | TabulatedBow | NoForce  #: E(D) [N]
    draw_length: float            #: l_n [m]
    brace_height: float           #: l_0 [m]
    lateral_stiffness: float      #: k_ys [N/m]
    lateral_efficiency: float     #: eta_b [-]

    @property
    def string_stiffness(self) -> float:
        """k_n = eta_b k_ys [N/m], the lateral spring at the nock while the string is on (eq 6)."""
        return self.lateral_efficiency * self.lateral_stiffness


@dataclass(frozen=True)
class Grip:
    r"""The grip and its pressure button (SI).

    The unilateral button (``contact = 'unilateral'``) with preload :math:`F_p`, protrusion
    :math:`y_p` and stop stiffness :math:`k_{stop}`; :math:`\sigma` = ``side``. The plunger tip
    on its stop is at :math:`Y = -\sigma y_p`; the arrow at the button, :math:`y = y(x_\gamma, t)`,
    depresses it by :math:`\delta = \sigma y + y_p`. The force on the arrow is

    .. math::

        R = -\sigma f(\delta), \qquad
        f(\delta) = \begin{cases} 0 & \delta \le 0 \\
                     \min(k_{stop}\,\delta,\; F_p + k_g \delta) & \delta > 0 \end{cases}

    the stop holds the plunger (stiffness :math:`k_{stop} > k_g`) until the force reaches the
    preload, then the spring moves it. With :math:`F_p = y_p = 0`, :math:`f = k_g \delta` and
    :math:`R = -k_g y` on the button's side: the seed's button (eq 17) exactly.
    """

    head_overhang: float          #: l_g [m]
    button_stiffness: float       #: k_g [N/m]
    contact: str                  #: one of CONTACT_MODELS
    side: int                     #: +1 if the button is on the +Y side (pushes toward -Y), else -1
    button_preload: float = 0.0   #: F_p [N], unilateral only
    button_protrusion: float = 0.0        #: y_p [m], unilateral only
    button_stop_stiffness: float = math.inf  #: k_stop [N/m], used if F_p > 0

    @property
    def stop_depression(self) -> float:
        """delta* = F_p/(k_stop - k_g) [m]: where the stop hands the force to the spring."""
        if self.button_preload == 0.0:
            return 0.0
        return self.button_preload / (self.button_stop_stiffness - self.button_stiffness)

    def depression(self, y):
        """delta = sigma y + y_p [m]: how far the arrow at the button pushes the plunger in."""
        return self.side * y + self.button_protrusion

    def button_force(self, y):
        """R(y) [N] and dR/dy [N/m] of the unilateral button at deflection y [m] (array or
        float); the branch is chosen by delta, with delta = 0 (touching) giving 0 and 0."""
        import numpy as np

        if isinstance(y, float):          # the solvers' per-iteration path: plain floats
            delta = self.side * y + self.button_protrusion
            if delta <= 0.0:
                return 0.0, 0.0
            if delta <= self.stop_depression:
                return -self.side * self.button_stop_stiffness * delta, -self.button_stop_stiffness
            return (-self.side * (self.button_preload + self.button_stiffness * delta),
                    -self.button_stiffness)
        delta = np.asarray(self.depression(y), dtype=float)
        on_stop = (delta > 0) & (delta <= self.stop_depression)
        on_spring = delta > self.stop_depression
        f = np.where(on_stop, self.button_stop_stiffness * delta if self.button_preload else 0.0,
                     0.0)
        f = np.where(on_spring, self.button_preload + self.button_stiffness * delta, f)
        k = np.where(on_stop, self.button_stop_stiffness, np.where(on_spring,
                                                                     self.button_stiffness, 0.0))
        force, slope = -self.side * f, -k
        return (float(force), float(slope)) if np.ndim(force) == 0 else (force, slope)

    def button_energy(self, y):
        """Energy [J] stored in the button at deflection y [m]: the integral of f(delta)."""
        import numpy as np

        delta = np.maximum(np.asarray(self.depression(y), dtype=float), 0.0)
        star = self.stop_depression
        k_stop = self.button_stop_stiffness if self.button_preload else 0.0
        stop = 0.5 * k_stop * np.minimum(delta, star) ** 2
        beyond = np.maximum(delta - star, 0.0)
        spring = (self.button_preload + self.button_stiffness * star) * beyond \
            + 0.5 * self.button_stiffness * beyond**2
        energy = stop + spring
        return float(energy) if np.ndim(energy) == 0 else energy


@dataclass(frozen=True)
class Release:
    """How the arrow leaves the fingers (SI)."""

    kind: str                     #: 'finger', 'offset' or 'none'
    finger_travel: float | None = None   #: s_r [m]
    finger_offset: float | None = None   #: y_r [m]
    finger_path: str | None = None       #: 'linear' p = xi, or 'smooth' p = 10xi^3 - 15xi^4 + 6xi^5
    offset: float | None = None          #: b [m]

    def path(self, xi):
        """Nock path shape p(xi) and its first two derivatives, for xi = s/s_r in [0, 1]."""
        import numpy as np

        xi = np.clip(np.asarray(xi, dtype=float), 0.0, 1.0)
        if self.finger_path == "smooth":
            return (10 * xi**3 - 15 * xi**4 + 6 * xi**5,
                    30 * xi**2 - 60 * xi**3 + 30 * xi**4,
                    60 * xi - 180 * xi**2 + 120 * xi**3)
        return xi, np.ones_like(xi), np.zeros_like(xi)


@dataclass(frozen=True)
class ModelSwitches:
    """Which terms of the model are on."""

    axial_force: bool             #: H of seed eq 13 on
    head: str                     #: 'mass' (eq 18) or 'hinged' (Pekalski eq 7)
    end_time: float | None        #: run end [s]; None: at t_g


@dataclass(frozen=True)
class Case:
    """A complete, validated case. Build it with :func:`bowarrow.case_file.load_case`.

    Attributes
    ----------
    values : Mapping[str, object]
        The resolved input values by dotted key, in the key's unit of :data:`PARAMETERS` (SI but
        for ``arrow.spine``), as given or defaulted; feeding them back to
        :func:`build_case` gives the same case.
    provenance : Mapping[str, str]
        Where each value comes from, by dotted key (derived keys included).
    """

    name: str
    description: str
    arrow: Arrow
    bow: Bow
    grip: Grip
    release: Release
    model: ModelSwitches
    values: Mapping[str, object] = field(repr=False)
    provenance: Mapping[str, str] = field(repr=False)

    @property
    def grip_position(self) -> float:
        """X_g = l_n = l - l_g [m], the button's position on the X axis."""
        return self.bow.draw_length

    def initial_deflection(self, x):
        r"""y(x, 0) [m] at material points x [m]: the arrow starts straight and at rest.

        Pekalski's offset start (``release.kind = 'offset'``): :math:`b (x - l)/l`; a protruding
        button (``grip.button_protrusion`` :math:`y_p > 0`): the line from the nock, y(0) = 0, to
        the plunger tip, :math:`-\sigma y_p x / l_n`, touching it with zero force; otherwise 0
        (seed eq 14).
        """
        import numpy as np

        x = np.asarray(x, dtype=float)
        if self.release.kind == "offset":
            return self.release.offset * (x - self.arrow.length) / self.arrow.length
        return -self.grip.side * self.grip.button_protrusion * x / self.bow.draw_length

    def derived(self) -> dict[str, tuple[float, str, str]]:
        """Derived quantities: key -> (value, unit, how it is derived)."""
        a, b, g = self.arrow, self.bow, self.grip
        return {
            "arrow.area": (a.area, "m^2", "pi (d^2 - (d - 2g)^2)/4, seed eq 5"),
            "arrow.second_moment": (a.second_moment, "m^4", "pi (d^4 - (d - 2g)^4)/64, seed eq 5"),
            "arrow.mass_per_length": (a.mass_per_length, "kg/m", "rho*A"),
            "arrow.bending_stiffness": (a.bending_stiffness, "N*m^2",
                                        "E*J, or F L^3/(48 delta) of the spine"),
            "arrow.spine": (static_spine(a.bending_stiffness), "in/1000",
                            "F L^3/(48 EI), ASTM F2031: F = 1.94 lbf, L = 28 in"),
            "arrow.front_of_centre": (a.front_of_centre, "%",
                                      "100 (x_b/l - 1/2), x_b the balance point from the nock"),
            "arrow.axial_stiffness": (a.axial_stiffness, "N", "E*A"),
            "arrow.mass": (a.mass, "kg", "rho*A*l + m_g + m_r"),
            "arrow.rear_mass": (a.rear_mass, "kg", "m_s - rho*A*l - m_g"),
            "bow.draw_length": (b.draw_length, "m", "l - l_g"),
            "grip.head_overhang": (g.head_overhang, "m", "l - l_n"),
            "bow.string_stiffness": (b.string_stiffness, "N/m", "k_n = eta_b k_ys, seed eq 6"),
        } | ({"bow.draw_weight": (b.force.stiffness * (b.draw_length - b.brace_height), "N",
                                  "k_xs (l_n - l_0), the linear bow's force at full draw")}
             if isinstance(b.force, LinearBow) else {})


def build_case(values: Mapping[str, object], provenance: Mapping[str, str] | None = None,
               inherited: frozenset = frozenset()) -> Case:
    """Validate SI values by dotted key and build the :class:`Case`.

    Parameters
    ----------
    values : Mapping[str, object]
        Dotted key -> value, numbers already in SI (see :func:`bowarrow.case_file.load_case`,
        which converts units and reads files). ``bow.force_table`` is a mapping with
        ``draw_length`` and ``force`` sequences.
    provenance : Mapping[str, str], optional
        Source of each value.
    inherited : frozenset of str, optional
        Keys inherited from a base case: dropped, not refused, if they do not apply.

    Raises
    ------
    CaseError
        On a missing key, a key that does not apply to the choices made, or a value outside
        what is allowed; the message names the key, the value and the allowed range.
    """
    r = _CaseValues(values, provenance)
    r.check_exclusive()
    arrow = _build_arrow(r)
    bow = _build_bow(r, arrow.length)
    grip = _build_grip(r, arrow.length, bow.draw_length)
    release = _build_release(r, bow, grip)
    switches = _build_switches(r, bow)
    r.check_all_used(inherited)
    v = r.v
    return Case(str(v.get("case.name", "unnamed")), str(v.get("case.description", "")),
                arrow, bow, grip, release, switches,
                MappingProxyType(v), MappingProxyType(r.prov))


class _CaseValues:
    """The values being validated: each key read through :meth:`get` is checked and marked used;
    a missing key with a default takes it (provenance 'default')."""

    def __init__(self, values: Mapping[str, object], provenance: Mapping[str, str] | None):
        self.v = dict(values)
        self.prov = dict(provenance or {})
        self.used: set[str] = set()

    def has(self, key: str) -> bool:
        return key in self.v

    def get(self, key: str, check=None, allowed: str = ""):
        """The value of ``key``: of the parameter's choices, a finite number if it has a unit,
        and ``check(value)`` true (``allowed`` says what that means)."""
        self.used.add(key)
        param = PARAMETERS[key]
        if key not in self.v:
            if param.default is None:
                raise CaseError(f"missing key {key} ({param.description}"
                                f"{', ' + param.unit if param.unit else ''})")
            self.v[key] = param.default
            self.prov.setdefault(key, "default")
        value = self.v[key]
        if param.choices and (value not in param.choices
                              or isinstance(value, bool) != isinstance(param.choices[0], bool)):
            raise CaseError(f"{key} = {value!r} is not allowed; use one of "
                            f"{', '.join(repr(c) for c in param.choices)}")
        if param.unit is not None:
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise CaseError(f"{key} = {value!r}: expected a number in {param.unit}")
            if not math.isfinite(value):
                raise CaseError(f"{key} = {value!r}: must be a finite number in {param.unit}")
        if check is not None and not check(value):
            raise CaseError(f"{key} = {value!r}{' ' + param.unit if param.unit else ''} "
                            f"is not allowed: must be {allowed}")
        return value

    def positive(self, key: str) -> float:
        return self.get(key, lambda x: x > 0, "> 0")

    def efficiency(self, key: str) -> float:
        return self.get(key, lambda x: 0 < x <= 1, "in (0, 1]")

    def check_exclusive(self) -> None:
        """Exactly one key of each pair of :data:`EXCLUSIVE`, at most one of
        :data:`ALTERNATIVES`."""
        for first, second in ALTERNATIVES:
            if self.has(first) and self.has(second):
                raise CaseError(f"{first} and {second} both given; they say the same thing, "
                                "give one")
        for first, second in EXCLUSIVE:
            if self.has(first) and self.has(second):
                raise CaseError(f"{first} and {second} both given; they say the same thing, "
                                "give one")
            if not (self.has(first) or self.has(second)):
                raise CaseError(f"missing key {first} (or {second})")

    def check_all_used(self, inherited: frozenset) -> None:
        """Drop the unused keys that were inherited (and ``case.base``); refuse any other."""
        v = self.v
        self.used.update({"case.name", "case.description"})
        for key in set(v) - self.used:
            if key in inherited or key == "case.base":
                del v[key]
                self.prov.pop(key, None)
        unused = sorted(set(v) - self.used)
        if unused:
            raise CaseError(f"{unused[0]} = {v[unused[0]]!r} does not apply to this case "
                            f"({_why_unused(unused[0], v)}); remove it")


def _build_arrow(r: _CaseValues) -> Arrow:
    """The arrow, with rho*A, EI and m_s or m_r derived (module docstring)."""
    length = r.positive("arrow.length")
    d = r.positive("arrow.outer_diameter")
    g = r.get("arrow.wall_thickness", lambda x: 0 < x <= d / 2, f"in (0, d/2 = {d / 2:g}] m")
    e_mod = r.positive("arrow.youngs_modulus")
    area, second_moment = tube_area(d, g), tube_second_moment(d, g)
    if r.has("arrow.mass_per_length"):
        rho_a = r.positive("arrow.mass_per_length")
    else:
        rho_a = r.positive("arrow.density") * area
        r.prov["arrow.mass_per_length"] = "derived: density * A (seed eq 5)"
    if r.has("arrow.bending_stiffness"):
        ei = r.positive("arrow.bending_stiffness")
    elif r.has("arrow.spine"):
        ei = spine_bending_stiffness(r.positive("arrow.spine"))
        r.prov["arrow.bending_stiffness"] = "derived: F L^3/(48 spine), ASTM F2031"
    else:
        ei = e_mod * second_moment
        r.prov["arrow.bending_stiffness"] = "derived: youngs_modulus * J (seed eq 5)"
    head = r.get("arrow.head_mass", lambda x: x >= 0, ">= 0")
    if r.has("arrow.mass"):
        mass = r.positive("arrow.mass")
        if mass - rho_a * length - head < 0:
            raise CaseError(f"arrow.mass = {mass!r} kg is not allowed: must be >= shaft + head mass "
                            f"= {rho_a * length + head:.6g} kg (mass_per_length * length + head_mass)")
        r.prov["arrow.rear_mass"] = "derived: mass - mass_per_length * length - head_mass"
    else:
        mass = rho_a * length + head + r.get("arrow.rear_mass", lambda x: x >= 0, ">= 0")
        r.prov["arrow.mass"] = "derived: mass_per_length * length + head_mass + rear_mass"
    return Arrow(length, d, g, e_mod, rho_a, ei, mass, head)


def _build_bow(r: _CaseValues, length: float) -> Bow:
    """The bow: l_n or l_g derived, l_0 < l_n, and the force curve E(D)."""
    brace = r.positive("bow.brace_height")
    if r.has("bow.draw_length"):
        draw = r.positive("bow.draw_length")
        if draw >= length:
            raise CaseError(f"bow.draw_length = {draw!r} m is not allowed: must be < arrow.length = "
                            f"{length!r} m (the grip must lie on the arrow, l_g = l - l_n > 0)")
        r.prov["grip.head_overhang"] = "derived: arrow.length - bow.draw_length"
    else:
        overhang = r.get("grip.head_overhang", lambda x: 0 < x < length,
                         f"in (0, arrow.length = {length!r}) m")
        draw = length - overhang
        r.prov["bow.draw_length"] = "derived: arrow.length - grip.head_overhang"
    if brace >= draw:
        raise CaseError(f"bow.brace_height = {brace!r} m is not allowed: must be < the draw length "
                        f"l_n = {draw!r} m")
    curve = r.get("bow.force_curve")
    if curve == "linear":
        force = LinearBow(_linear_stiffness(r, draw - brace), r.efficiency("bow.forward_efficiency"),
                          brace)
    elif curve == "table":
        table = r.get("bow.force_table")
        force = TabulatedBow(*_check_table(table, brace, draw), brace)
        if not force(draw) > 0:
            raise CaseError(f"bow.force_table: the force at full draw l_n = {draw!r} m is "
                            f"{float(force(draw))!r} N; it must be > 0 or the arrow never moves")
    else:
        force = NoForce(brace)
    return Bow(force, draw, brace, r.get("bow.lateral_stiffness", lambda x: x >= 0, ">= 0 (0: no "
                                           "lateral string spring, a free nock)"),
               r.get("bow.lateral_efficiency", lambda x: 0 <= x <= 1,
                     "in [0, 1] (0: no lateral string spring)"))


def _linear_stiffness(r: _CaseValues, stroke: float) -> float:
    """k_xs [N/m] of the linear bow: given, or W/(l_n - l_0) from the draw weight W."""
    if r.has("bow.draw_weight"):
        r.prov["bow.stiffness"] = "derived: draw_weight / (draw_length - brace_height)"
        return r.positive("bow.draw_weight") / stroke
    return r.positive("bow.stiffness")


def _build_grip(r: _CaseValues, length: float, draw: float) -> Grip:
    """The grip: the contact model, k_g (inf if rigid, 0 if none) and the unilateral button's
    preload, protrusion and stop."""
    contact = r.get("grip.contact")
    stiffness = r.positive("grip.button_stiffness") if contact in ("unilateral", "bilateral") \
        else math.inf if contact == "rigid" else 0.0
    side = +1 if r.get("grip.side") == "+y" else -1
    if contact != "unilateral":
        return Grip(length - draw, stiffness, contact, side)
    preload = r.get("grip.button_preload", lambda x: x >= 0, ">= 0")
    protrusion = r.get("grip.button_protrusion", lambda x: 0 <= x < 0.1 * draw,
                       f"in [0, 0.1 l_n = {0.1 * draw:g}) m (a button tip beyond the median "
                       "plane, small against the draw length)")
    stop = math.inf
    if preload > 0:
        stop = r.get("grip.button_stop_stiffness", lambda x: x > stiffness,
                     f"> grip.button_stiffness = {stiffness!r} N/m (the stop is stiffer than "
                     "the spring)")
    return Grip(length - draw, stiffness, contact, side, preload, protrusion, stop)


def _build_release(r: _CaseValues, bow: Bow, grip: Grip) -> Release:
    """The release: a finger travel s_r in (0, l_n - l_0), or Pekalski's offset b (which fixes
    the start, so no button protrusion)."""
    kind = r.get("release.kind")
    if kind == "finger":
        span = bow.draw_length - bow.brace_height
        travel = r.get("release.finger_travel", lambda x: 0 < x < span,
                       f"in (0, l_n - l_0 = {span:g}) m")
        return Release(kind, travel, r.get("release.finger_offset"),
                       r.get("release.finger_path"))
    if kind == "offset":
        release = Release(kind, offset=r.get("release.offset"))
        if grip.button_protrusion > 0:
            raise CaseError(f"grip.button_protrusion = {grip.button_protrusion!r} m is not allowed "
                            "with release.kind = 'offset': Pekalski's initial line "
                            "y = b (x - l)/l fixes the start; use 0")
        return release
    return Release(kind)


def _build_switches(r: _CaseValues, bow: Bow) -> ModelSwitches:
    """The model switches; a run without a bow force needs an end time."""
    end = r.get("model.end_time", lambda x: x > 0, "> 0") if r.has("model.end_time") else None
    if end is None and isinstance(bow.force, NoForce):
        raise CaseError("missing key model.end_time: with bow.force_curve = 'none' the nock never "
                        "reaches the grip, so the run needs an end time")
    return ModelSwitches(r.get("model.axial_force"), r.get("model.head"), end)


def _why_unused(key: str, v: Mapping[str, object]) -> str:
    """Explain which choice makes ``key`` irrelevant."""
    if key == "grip.button_stop_stiffness" and v.get("grip.contact") == "unilateral":
        return "the stop only acts with grip.button_preload > 0"
    for choice, governed in GOVERNED.items():
        for value, keys in governed.items():
            if key in keys:
                return f"{choice} = {v.get(choice)!r}; it is used with {value!r} only"
    return "not used by the choices made"


def _check_table(table, brace: float, draw: float) -> tuple[tuple, tuple]:
    """Check an inline force table: increasing draw lengths >= 0 covering [l_0, l_n], forces
    >= 0."""
    key = "bow.force_table"
    if not isinstance(table, Mapping) or set(table) != {"draw_length", "force"}:
        raise CaseError(f"{key}: expected a CSV path or {{draw_length = [...], force = [...]}}")
    columns = []
    for name, unit in (("draw_length", "m"), ("force", "N")):
        column = table[name]
        if isinstance(column, (str, bytes, Mapping)) or not hasattr(column, "__len__") or not all(
                isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)
                for x in column):
            raise CaseError(f"{key}: {name} must be a list of finite numbers in {unit}, "
                            f"got {column!r}")
        columns.append([float(x) for x in column])
    d, f = columns
    if len(d) != len(f) or len(d) < 2:
        raise CaseError(f"{key}: draw_length and force need the same length, at least 2 "
                        f"(got {len(d)} and {len(f)})")
    if d[0] < 0:
        raise CaseError(f"{key}: draw length {d[0]!r} m is negative; draw lengths must be >= 0")
    for i in range(1, len(d)):
        if not d[i] > d[i - 1]:
            raise CaseError(f"{key}: draw length {d[i]!r} m after {d[i - 1]!r} m; the force must be a "
                            "function of draw length: draw lengths strictly increasing")
    for di, fi in zip(d, f):
        if fi < 0:
            raise CaseError(f"{key}: force {fi!r} N at draw length {di!r} m is negative; forces "
                            "must be >= 0")
    if d[0] > brace or d[-1] < draw:
        raise CaseError(f"{key}: the table covers [{d[0]!r}, {d[-1]!r}] m but must cover "
                        f"[l_0, l_n] = [{brace!r}, {draw!r}] m")
    return tuple(d), tuple(f)
