r"""Stepping the MuJoCo chain: the loads of each step, the events inside steps, the record.

Each step is MuJoCo's semi-implicit Euler, split as ``mj_step1`` (positions, velocities, the
mass matrix and its factorisation, the joint springs) and ``mj_step2`` (accelerations and the
update :math:`v_{n+1} = v_n + \Delta t\,\ddot q_n`, :math:`q_{n+1} = q_n + \Delta t\,v_{n+1}`).
Between the two, with the state at :math:`t_n`, ``qfrc_applied`` receives

- the bow force on the forward slide, :math:`E(l_n - s_n)` while the string is on (the
  string's lateral spring :math:`k_n` is the Y slide's joint stiffness; both are switched off at
  t_l);
- the button: the case's law :math:`R = R(Y_\gamma)` (:meth:`bowarrow.case.Grip.button_force`;
  bilateral: :math:`R = -k_g Y_\gamma` whatever its sign)
  at the material point at :math:`X = X_g` (:meth:`multibody.mujoco.chain.Chain.at_grip`),
  as a force in +Y on that point of its segment (``mj_applyFT``);
- with the 'mujoco-contact' button instead of the point spring, nothing: MuJoCo's contact of
  the plunger with the capsules acts in ``mj_step2``, and its Y force on the arrow is read after
  it (``mj_contactForce``); during the finger release the nock is then put on the path after the
  step (the fingers' force below does not know the contact's impulse);
- during the finger release (t < t_r), the fingers' lateral force :math:`F_f` on the nock's Y
  slide that puts the nock on the prescribed path at the step's end,
  :math:`y_{n+1} = y_p(t_{n+1})`: with :math:`a = (y_p(t_{n+1}) - y_n - \Delta t\,\dot y_n)
  /\Delta t^2` the required acceleration and :math:`\ddot q^0 = M^{-1} f` the accelerations
  without it, :math:`F_f = (a - \ddot q^0_y) / (M^{-1})_{yy}` (``mj_solveM``).

MuJoCo's step is the leapfrog scheme if its velocity is read as that of the middle of the
step: started with the velocity half a step behind, :math:`v(0) - \tfrac12\Delta t\,\ddot q(0)`
(not with the kick of a whole step from v(0), which shifts the whole motion by half a step in
time, an error of first order), the stored qvel stays :math:`\Delta t/2` behind the positions
through every step, of any length (:func:`multibody.mujoco.output.velocities` reads the
velocities at the records back).

Events: t_r is the shared forward motion's (the path is prescribed in time on the rigid s(t), as
in the other models); t_l (s = l_n - l_0) and t_g (s = l_n) are this chain's own. A step that
crosses t_r is shortened to end on it; a step that crosses a position level is redone from its
start with the step tau found by the secant method until :math:`|s(\tau) - level| / \dot s <`
``event_tol``.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from bowarrow.case import Case
from bowarrow.errors import SolverError
from bowarrow.forward import ForwardMotion
from bowarrow.validity import excitation_amplitude, growth_failure_message
from multibody.mujoco.chain import FIRST_HINGE, SLIDE_X, SLIDE_Y, Chain, mjcf

#: Times closer than this are one time [s].
TIME_EPS = 1e-13


class Stepper:
    """One run of the chain (module docstring).

    Parameters
    ----------
    case : Case
    opts : dict
        The model's checked options (``n_segments``, ``step``, ``event_tol``, ``max_growth``).

    Attributes
    ----------
    times, q, v, finger, force : list
        Per record: time [s], qpos, qvel, the fingers' force [N] and the button force [N] of the
        step that starts there.
    events : dict
        t_r, t_l, t_g [s] (None if not reached).
    counters : dict
        ``steps`` (accepted), ``event_tries`` (steps redone to locate an event).
    """

    def __init__(self, case: Case, opts: dict):
        self.case, self.opts = case, opts
        self.chain = Chain(case, opts["n_segments"])
        #: MuJoCo's contact button (chain.plunger_body) instead of the point spring
        self.contact = opts["button"] == "mujoco-contact" and case.grip.contact != "none"
        plunger = {"radius": opts["plunger_radius"], "mass": opts["plunger_mass"],
                   "timeconst": opts["contact_timeconst"]} if self.contact else None
        self.model = mujoco.MjModel.from_xml_string(mjcf(case, opts["n_segments"], opts["step"],
                                                         plunger))
        self.data = mujoco.MjData(self.model)
        # a protruding button: the start on the line y = -sigma y_p x / l_n (Case.initial_deflection)
        self.data.qpos[FIRST_HINGE] = math.asin(-case.grip.side * case.grip.button_protrusion
                                                / case.bow.draw_length)
        self.forward = ForwardMotion(case)
        self.bodies = [mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, f"seg{k + 1}")
                       for k in range(self.chain.n)]
        self.t_r = self.forward.events.t_r if case.release.kind == "finger" else None
        self.string_on = case.bow.force.kind != "none"
        self.events = {"t_r": self.t_r, "t_l": None, "t_g": None}
        self.counters = {"steps": 0, "event_tries": 0}
        self.times, self.q, self.v, self.finger, self.force = [], [], [], [], []
        amplitude = excitation_amplitude(case)
        self.amplitude = amplitude
        self.limit = opts["max_growth"] * amplitude if amplitude > 0 else math.inf
        self._unit = np.zeros((1, self.model.nv))
        self._unit[0, SLIDE_Y] = 1.0
        self._scratch = np.zeros((1, self.model.nv))

    # -- one step -------------------------------------------------------------------------------
    def _loads(self, t: float, dt: float) -> tuple[float, float]:
        """Fill qfrc_applied for the step [t, t + dt]; (finger force, button force) [N]."""
        case, d = self.case, self.data
        d.qfrc_applied[:] = 0.0
        s = d.qpos[SLIDE_X]
        if self.string_on:
            d.qfrc_applied[SLIDE_X] = float(case.bow.force(case.bow.draw_length - s))
        button = 0.0
        k, y = self._grip_point() if not self.contact else (-1, 0.0)
        if k >= 0 and case.grip.contact == "bilateral":
            button = -case.grip.button_stiffness * y
        elif k >= 0 and case.grip.contact == "unilateral":
            button = case.grip.button_force(y)[0]
            if button != 0.0:
                mujoco.mj_applyFT(self.model, d, np.array([0.0, button, 0.0]), np.zeros(3),
                                  np.array([case.grip_position, y, 0.0]), self.bodies[k],
                                  d.qfrc_applied)
        finger = 0.0
        if self.t_r is not None and t < self.t_r - TIME_EPS:
            target = self.forward.nock_at(t + dt)
            a = (target - d.qpos[SLIDE_Y] - dt * d.qvel[SLIDE_Y]) / dt**2
            mujoco.mj_solveM(self.model, d, self._scratch,
                             (d.qfrc_passive - d.qfrc_bias + d.qfrc_applied)[None, :])
            free = self._scratch[0, SLIDE_Y]
            mujoco.mj_solveM(self.model, d, self._scratch, self._unit)
            finger = (a - free) / self._scratch[0, SLIDE_Y]
            d.qfrc_applied[SLIDE_Y] += finger
        return finger, button

    def _grip_point(self) -> tuple[int, float]:
        """(segment index, Y [m]) of the material point at X = X_g from MuJoCo's kinematics of
        the current step (segment origins ``xpos``, directions ``xmat``); (-1, 0) off the
        arrow."""
        origins = self.data.xpos[self.bodies]
        grip = self.case.grip_position
        k = int(np.searchsorted(origins[:, 0], grip)) - 1
        if k < 0:
            return -1, 0.0
        c, s = self.data.xmat[self.bodies[k], 0], self.data.xmat[self.bodies[k], 3]
        xi = (grip - origins[k, 0]) / c
        if xi > self.chain.h:
            return -1, 0.0
        return k, float(origins[k, 1] + xi * s)

    def advance(self, t: float, dt: float) -> tuple[float, float]:
        """One step of length dt from the current state at t; (finger, button force) [N]."""
        self.model.opt.timestep = dt
        mujoco.mj_step1(self.model, self.data)
        finger, button = self._loads(t, dt)
        mujoco.mj_step2(self.model, self.data)
        if self.contact:
            button = self._contact_force()
            if finger != 0.0:
                # the contact's impulse is not in the fingers' force: project onto the path
                target = self.forward.nock_at(t + dt)
                self.data.qvel[SLIDE_Y] += (target - self.data.qpos[SLIDE_Y]) / dt
                self.data.qpos[SLIDE_Y] = target
        return finger, button

    def _contact_force(self) -> float:
        """The Y force [N] of MuJoCo's contacts on the arrow in the step just taken (those of
        the state at its start)."""
        d, total = self.data, 0.0
        plunger = self.model.nbody - 1
        result = np.zeros(6)
        for i in range(d.ncon):
            geoms = d.contact.geom[i]
            bodies = self.model.geom_bodyid[geoms]
            if plunger not in bodies:
                continue
            mujoco.mj_contactForce(self.model, d, i, result)
            # the force geom1 exerts on geom2 along the frame's normal (from geom1 to geom2)
            on_second = result[0] * d.contact.frame[i][1]
            total += on_second if bodies[1] != plunger else -on_second
        return total

    # -- the run --------------------------------------------------------------------------------
    def run(self) -> None:
        """Step from t = 0 to the case's ``model.end_time``, or to this chain's t_g.

        Raises
        ------
        SolverError
            If the nock has not reached the grip by twice the rigid motion's t_g."""
        end = self.case.model.end_time
        t_end = end if end is not None else 2.0 * self.forward.events.t_g
        if not math.isfinite(t_end):
            raise SolverError("MuJoCo model: the case has no bow force and no model.end_time: "
                              "the run has no end")
        t, step = 0.0, self.opts["step"]
        levels = self._levels()
        self._stagger(min(step, self.t_r or step))
        while t < t_end - TIME_EPS:
            dt = min(step, t_end - t)
            if self.t_r is not None and t < self.t_r - TIME_EPS:
                dt = min(dt, self.t_r - t)
            start = self._save()
            loads = self.advance(t, dt)
            for name, level in list(levels.items()):
                if self.data.qpos[SLIDE_X] >= level:
                    dt, loads = self._locate(start, t, dt, level, name)
                    del levels[name]
                    break
            self._record(t, start, loads)
            t += dt
            self.counters["steps"] += 1
            if self._switch(t) == "stop":
                break
        else:
            if end is None:
                raise SolverError(f"MuJoCo model: the nock has not reached the grip (s = l_n) "
                                  f"by t = {t:.6g} s, twice the rigid motion's t_g")
        self._record(t, None, (0.0, 0.0))
        final = self._save()
        self.advance(t, step)
        #: qvel after one more step from the last record (for the velocities at the records)
        self.v_next = self.data.qvel.copy()
        self._restore(final)

    def _stagger(self, dt: float) -> None:
        """Start the stored velocity half a nominal step behind the state, v(0) - (step/2)
        a(0), with a(0) the acceleration of the first step (module docstring)."""
        start = self._save()
        self.advance(0.0, dt)
        acceleration = (self.data.qvel - start[1]) / dt
        self._restore(start)
        self.data.qvel[:] = start[1] - 0.5 * self.opts["step"] * acceleration

    def _levels(self) -> dict:
        """The position events still to come: name -> level of s [m]."""
        bow = self.case.bow
        levels = {"t_l": bow.draw_length - bow.brace_height} if self.string_on else {}
        return levels | {"t_g": bow.draw_length}

    def _switch(self, t: float):
        """Switch the model at an event just reached; 'stop' at t_g without an end time."""
        if self.events.get("_pending") == "t_l":
            self.events["t_l"] = t
            self.string_on = False
            self.model.jnt_stiffness[SLIDE_Y] = 0.0
        elif self.events.get("_pending") == "t_g":
            self.events["t_g"] = t
            if self.case.model.end_time is None:
                self.events.pop("_pending")
                return "stop"
        self.events.pop("_pending", None)
        self._guard(t)
        return None

    def _locate(self, start, t: float, dt: float, level: float, name: str):
        """Redo the step from ``start`` with the length tau at which s(tau) = level (secant
        method); (tau, loads)."""
        a, fa = 0.0, float(start[0][SLIDE_X]) - level
        b, fb = dt, float(self.data.qpos[SLIDE_X]) - level
        for _ in range(40):
            tau = b - fb * (b - a) / (fb - fa) if fb != fa else 0.5 * (a + b)
            tau = min(max(tau, 1e-12 * dt), dt)
            self._restore(start)
            loads = self.advance(t, tau)
            self.counters["event_tries"] += 1
            g = float(self.data.qpos[SLIDE_X]) - level
            if abs(g) / max(float(self.data.qvel[SLIDE_X]), 1e-300) < self.opts["event_tol"]:
                self.events["_pending"] = name
                return tau, loads
            a, fa, b, fb = b, fb, tau, g
        raise SolverError(f"MuJoCo model: the event {name} (s = {level:.6g} m) in the step at "
                          f"t = {t:.9g} s was not located to {self.opts['event_tol']:g} s in 40 "
                          "secant steps")

    # -- state and record -------------------------------------------------------------------------
    def _save(self):
        """The state to redo a step from: qpos, qvel, time and the constraint solver's warm
        start (without it a redone step with contacts starts its solver elsewhere)."""
        d = self.data
        return d.qpos.copy(), d.qvel.copy(), float(d.time), d.qacc_warmstart.copy()

    def _restore(self, state) -> None:
        d = self.data
        d.qpos[:], d.qvel[:], d.time, d.qacc_warmstart[:] = state

    def _record(self, t: float, start, loads) -> None:
        """Record the state at t (``start``, the state before the step just taken, or the
        current state) with the loads of the step that starts there."""
        q, v = (start[0], start[1]) if start is not None else (self.data.qpos, self.data.qvel)
        self.times.append(float(t))
        self.q.append(np.array(q))
        self.v.append(np.array(v))
        self.finger.append(loads[0])
        self.force.append(loads[1])

    def _guard(self, t: float) -> None:
        """Stop on a non-finite state or a lateral deflection above max_growth times the
        excitation amplitude (:mod:`bowarrow.validity`; the segment origins of the last
        ``mj_step1``, the state at the start of the step just taken), naming the time and the
        cause."""
        d = self.data
        if not math.isfinite(float(d.qpos.sum() + d.qvel.sum())):
            raise SolverError(f"t = {t * 1e3:.6f} ms: the MuJoCo state is not finite (step = "
                              f"{self.opts['step']:g} s with n_segments = {self.chain.n}: the "
                              "explicit integrator diverged; use a smaller step)")
        y = np.abs(self.data.xpos[self.bodies, 1])
        worst = int(y.argmax())
        if y[worst] > self.limit:
            arrow = self.case.arrow
            compression = float(d.qfrc_applied[SLIDE_X] - arrow.rear_mass * d.qacc[SLIDE_X])
            raise SolverError(growth_failure_message(
                "MuJoCo", t, y[worst] / self.amplitude, self.amplitude, compression,
                math.pi**2 * arrow.bending_stiffness / arrow.length**2,
                max_growth=self.opts["max_growth"], where=worst * self.chain.h))
