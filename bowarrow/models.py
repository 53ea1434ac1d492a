"""The model registry: every arrow model of the suite, once.

Each :class:`ModelSpec` says how to call the model (``solver``, ``"module:function"``, imported
only when a solve needs it, so this module imports no solver), its options with defaults, units
and allowed values (:class:`Option`), the options that set its spatial resolution and time step
with their formal orders, a cost estimate, and which case values it can represent
(``supports``). The CLI, the convergence, contact and model-difference studies and the report
take every one of these from here.

Contract of a solver: ``solve(case, **options) -> bowarrow.result.Result``, the options those of
its spec (a solver may take more keyword arguments, hooks for tests; they are not options here).
"""

from __future__ import annotations

import importlib
import math
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Callable, Mapping

from bowarrow.errors import CaseError, OptionError
from bowarrow.validity import MAX_GROWTH


def _integer(low: int, high: float = math.inf) -> Callable[[Any], bool]:
    return lambda v: isinstance(v, int) and not isinstance(v, bool) and low <= v <= high


def _real(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _positive(v) -> bool:
    return _real(v) and v > 0


def _boolean(v) -> bool:
    return isinstance(v, bool)


@dataclass(frozen=True)
class Option:
    """One option of a model.

    Attributes
    ----------
    default : object
        Its value when not given.
    unit : str
        SI unit ('' for a count or a switch).
    meaning : str
        What it sets.
    allowed : str
        What it must be, in words (the error message of a bad value says it).
    check : callable
        ``check(value) -> bool``.
    """

    default: Any
    unit: str
    meaning: str
    allowed: str
    check: Callable[[Any], bool] = field(repr=False)


@dataclass(frozen=True)
class ModelSpec:
    """One model of the registry.

    Attributes
    ----------
    name : str
        Its name on the command line (``--model``).
    solver : str
        ``"module:function"`` of its solve.
    description : str
        One line.
    options : Mapping[str, Option]
        Its options.
    space, time : str or None
        The options that set its spatial resolution (a count: finer when larger) and its time
        step [s] (finer when smaller); None for an exact method.
    orders : Mapping[str, float]
        Formal orders of accuracy: ``{"space": p, "time": q}`` for a discretised model.
    step_cost : float
        Estimated wall time per (spatial unit x time step) [s] on the development machine (2
        cores), for the time printed before a study; 0 for a model without steps.
    relative_cost : float
        Expected wall time of one default run relative to FD's (runs of a study start longest
        first).
    min_space : int
        The smallest spatial resolution that resolves the arrow's first three bending modes
        (:mod:`bowarrow.resolution`); 0 for an exact method.
    title : str
        How messages name it ("the Exudyn model").
    supports : Mapping[str, tuple]
        Case values it can represent: attribute path of the case (a key, or a derived value such
        as ``bow.string_stiffness``) -> (the allowed values, why others are not), or -> (a
        predicate of the value, what it needs); either optionally with a third item
        ``exempt(case) -> bool``, true where the value makes no difference to the model (then
        any value is accepted); paths not named: any value.
    """

    name: str
    solver: str
    description: str
    options: Mapping[str, Option]
    space: str | None
    time: str | None
    orders: Mapping[str, float]
    step_cost: float
    relative_cost: float
    title: str
    min_space: int = 0
    supports: Mapping[str, tuple] = field(default_factory=dict)

    def defaults(self) -> dict:
        """{option: default}."""
        return {name: option.default for name, option in self.options.items()}

    def check_options(self, options: Mapping) -> dict:
        """The options merged with the defaults.

        Raises
        ------
        OptionError
            An option the model does not take, or a value it does not allow (the message names
            the option, the value and what is allowed)."""
        for key, value in options.items():
            if key not in self.options:
                raise OptionError(f"unknown option {key!r} of model {self.name!r} ({self.title}); "
                                  f"it takes {', '.join(self.options) or 'none'}")
            option = self.options[key]
            if not option.check(value):
                raise OptionError(f"option {key} = {value!r}: must be {option.allowed} (model "
                                  f"{self.name!r})")
        return self.defaults() | dict(options)

    def check_case(self, case) -> None:
        """Refuse a case with values the model cannot represent.

        Raises
        ------
        CaseError
            Naming the key, its value and what the model needs."""
        for key, (allowed, why, *exempt) in self.supports.items():
            if exempt and exempt[0](case):
                continue
            section, _, name = key.partition(".")
            value = getattr(getattr(case, section), name)
            if callable(allowed) and not allowed(value):
                raise CaseError(f"{key} = {value!r} is not supported by {self.title}: it needs "
                                f"{why}")
            if not callable(allowed) and value not in allowed:
                raise CaseError(f"{key} = {value!r} is not supported by {self.title}: it needs "
                                f"{' or '.join(repr(a) for a in allowed)} ({why})")

    def represents(self, case) -> bool:
        """Whether :meth:`check_case` accepts the case."""
        try:
            self.check_case(case)
        except CaseError:
            return False
        return True

    def solve_function(self) -> Callable:
        """The solve function (its module imported now).

        Raises
        ------
        OptionError
            If it is not available in this version."""
        module, _, name = self.solver.partition(":")
        try:
            return getattr(importlib.import_module(module), name)
        except (ImportError, AttributeError) as err:
            raise OptionError(f"model {self.name!r} is not available in this version "
                              f"({self.solver}: {err})") from None


def _spec(name, solver, title, description, options, space=None, time=None, orders=None,
          step_cost=0.0, relative_cost=1.0, min_space=0, supports=None) -> ModelSpec:
    return ModelSpec(name, solver, description, MappingProxyType(options), space, time,
                     MappingProxyType(orders or {}), step_cost, relative_cost, title, min_space,
                     MappingProxyType(supports or {}))


_GROWTH = Option(MAX_GROWTH, "", "bound on max|y| over the excitation amplitude "
                 "(bowarrow.validity); beyond it the run fails", "> 0", _positive)

FD = _spec(
    "fd", "fd_model.arrow:solve", "the FD reference",
    "FD reference: finite differences of the Kooi-Sparenberg PDE, Newmark average acceleration",
    # defaults from the convergence study (benchmarks/bench_fd.py)
    {"n_intervals": Option(128, "", "grid intervals N (N + 1 nodes)", "an integer >= 4",
                           _integer(4)),
     "dt": Option(1.0e-5, "s", "largest time step (steps shorten to land on events and contact "
                  "switches)", "a positive number of seconds", _positive),
     "max_growth": _GROWTH,
     "max_slope": Option(1.0, "", "bound on max|y'| (small slopes); beyond it the run fails",
                         "a positive number", _positive)},
    space="n_intervals", time="dt", orders={"space": 2.0, "time": 2.0},
    step_cost=6e-7, relative_cost=1.0, min_space=32)

EXUDYN = _spec(
    "exudyn", "multibody.arrow:solve", "the Exudyn model",
    "Exudyn model: ANCF cable elements, point-spring button, generalized-alpha",
    {"n_elements": Option(16, "", "ANCF cable elements", "an integer >= 1", _integer(1)),
     "step": Option(1e-5, "s", "time step", "a step > 0 [s]", _positive),
     "spectral_radius": Option(0.8, "", "generalized-alpha spectral radius at infinity",
                               "in [0, 1]", lambda v: _real(v) and 0 <= v <= 1),
     "modified_newton": Option(True, "", "modified Newton (Jacobian kept across iterations)",
                               "true or false", _boolean),
     "newton_rtol": Option(1e-8, "", "Newton's relative tolerance (Exudyn's: the step's "
                           "residual over its initial residual)", "> 0", _positive),
     "newton_atol": Option(1.0, "", "Newton's absolute tolerance as a multiple of the "
                           "residual's rounding bound B(q) = eps |||K| |q|||_2 at the step's "
                           "start (multibody.arrow.tolerance)", "> 0", _positive),
     "newton_max_iterations": Option(25, "", "Newton iterations of a step before it fails",
                                     "an integer >= 1", _integer(1)),
     "axial_damping": Option(20.0, "N s", "axial (stretch-rate) damping of the cable",
                             ">= 0 [N s]", lambda v: _real(v) and v >= 0),
     "event_tol": Option(1e-10, "s", "tolerance of the located events", "> 0 [s]", _positive),
     "max_growth": Option(MAX_GROWTH, "", "bound on the nodal |Y| over the excitation "
                          "amplitude (bowarrow.validity); beyond it the run fails",
                          "> 0 (a multiple of the excitation amplitude)", _positive),
     "button": Option("point", "", "the button: the exact point spring or Exudyn's "
                      "circle-cable contact", "'point' or 'circle-cable'",
                      lambda v: v in ("point", "circle-cable")),
     "circle_radius": Option(1e-2, "m", "radius of the circle-cable button", "> 0 [m]",
                             _positive),
     "circle_segments": Option(8, "", "contact segments per element of the circle-cable "
                               "button",
                               "an integer in [1, 12] (Exudyn's limit per element; for shorter "
                               "segments use more elements: n_elements = 32 with "
                               "circle_segments = 8 has the segment length of 16 segments per "
                               "element of 16 elements)", _integer(1, 12))},
    space="n_elements", time="step", orders={"space": 4.0, "time": 2.0},
    step_cost=2e-5, relative_cost=5.0, min_space=4,
    supports={"grip.contact": (("unilateral", "bilateral", "none"),
                               "a bilateral rigid support at a sliding material point is not "
                               "representable; use the fd model"),
              "model.axial_force": ((True,), "the ANCF cable always carries the axial force of "
                                    "the axial inertia; without a bow force, "
                                    "bow.force_curve = 'none', H = 0 and false is accepted",
                                    lambda case: case.bow.force.kind == "none")})

MUJOCO = _spec(
    "mujoco", "multibody.mujoco:solve", "the MuJoCo model",
    "MuJoCo model: planar chain of rigid segments (hinges EI/h), point-spring or MuJoCo-contact "
    "button, semi-implicit Euler",
    {"n_segments": Option(32, "", "rigid segments N of the chain", "an integer >= 2",
                          _integer(2)),
     "step": Option(2e-6, "s", "time step (explicit: below 2/omega_max, which falls as "
                    "1/n_segments^2)", "a step > 0 [s]", _positive),
     "event_tol": Option(1e-10, "s", "tolerance of the located events t_l and t_g", "> 0 [s]",
                         _positive),
     "max_growth": Option(MAX_GROWTH, "", "bound on the chain's |Y| over the excitation "
                          "amplitude (bowarrow.validity); beyond it the run fails",
                          "> 0 (a multiple of the excitation amplitude)", _positive),
     "button": Option("point", "", "the button: the exact point spring at the moving contact "
                      "point, or MuJoCo's contact of a plunger on a spring slide with the "
                      "segments' capsules", "'point' or 'mujoco-contact'",
                      lambda v: v in ("point", "mujoco-contact")),
     "plunger_radius": Option(5e-4, "m", "radius of the mujoco-contact plunger (a sphere)",
                              "> 0 [m]", _positive),
     "plunger_mass": Option(1e-6, "kg", "mass of the mujoco-contact plunger (its recoil "
                            "period on k_g, 2 pi sqrt(m/k_g), delays the contacts if long)",
                            "> 0 [kg]", _positive),
     "contact_timeconst": Option(4e-6, "s", "time constant of MuJoCo's soft contact and stop "
                                 "(solref, damping ratio 1) of the mujoco-contact button; at "
                                 "least twice the step", "> 0 [s]", _positive)},
    # min_space: the third free-free mode is 1.7 % off at 6 segments, 4.3 % at 5
    # (tests/test_mujoco_modes.py); costs from benchmarks/bench_mujoco.py
    space="n_segments", time="step", orders={"space": 2.0, "time": 1.0},
    step_cost=6e-6, relative_cost=7.0, min_space=6,
    supports={"grip.contact": (("unilateral", "bilateral", "none"),
                               ("a point spring; a rigid support at a sliding material point is "
                                "not implemented in this model; use the fd model")),
              "model.axial_force": ((True,), ("the chain always carries the axial force of the "
                                              "axial inertia through its joints")),
              "model.head": (("mass",), ("a free head with its mass; a hinged head (Pekalski's "
                                         "beam) is not represented")),
              "release.kind": (("finger", "none"), ("a start from the straight line; Pekalski's "
                                                    "offset start is not represented"))})

PEKALSKI = _spec(
    "pekalski", "fd_model.pekalski:solve", "Pekalski's model",
    "Pekalski's model: exact modal solution of his linear beam (seed eqs 3-11)",
    # n_modes from benchmarks/pekalski_convergence.py (pekalski1990 against 1600 modes): past the
    # point where the total y stops improving (its floor is the jitter of t_f, not the truncation)
    {"n_modes": Option(400, "", "modes of the truncated sum", "an integer >= 1", _integer(1)),
     "output_step": Option(1e-5, "s", "step of the uniform output grid", "> 0 s", _positive),
     "string_leaves": Option(True, "", "the string spring is released at t_l (projected on the "
                             "free modes)", "true or false", _boolean),
     "n_search": Option(4001, "", "grid points of the search for the contact's end t_f",
                        "an integer >= 3", _integer(3))},
    relative_cost=2.0,
    supports={key: (allowed, "his linear beam; see the preset pekalski1990")
              for key, allowed in (("release.kind", ("offset",)), ("model.axial_force", (False,)),
                                   ("model.head", ("hinged",)),
                                   ("grip.contact", ("rigid", "none")))}
    | {"bow.string_stiffness": (_positive, "a string spring at the nock, k_n = "
                                "bow.lateral_efficiency x bow.lateral_stiffness > 0 N/m (his "
                                "beam is hinged on it)")})

#: Model name -> its spec (the command line's order: the reference first).
MODELS: Mapping[str, ModelSpec] = MappingProxyType(
    {m.name: m for m in (FD, EXUDYN, MUJOCO, PEKALSKI)})


def get(name: str) -> ModelSpec:
    """The spec of a model name.

    Raises
    ------
    OptionError
        For an unknown name, listing the models."""
    try:
        return MODELS[name]
    except (KeyError, TypeError):
        raise OptionError(f"unknown model {name!r}; use one of {', '.join(MODELS)}") from None
