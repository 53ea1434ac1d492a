r"""From the recorded MuJoCo states to the common result columns and energy terms (SI).

At every record (the step times, the events included exactly), from qpos and qvel by the
chain's kinematics (:class:`multibody.mujoco.chain.Chain`):

- s, v: the forward slide (the nock); v_cm: the forward momentum over the arrow's mass,
  :math:`(m_r \dot s + \rho A h \sum_k \dot X_{c,k} + m_g \dot X_N) / m_s` (X_c,k the centre of
  segment k);
- E: :math:`E(l_n - s)` up to this chain's t_l, 0 after; y_nock, y_head: Y of P_0 and P_N;
- x_contact, R: the material coordinate of the point at X = X_g (NaN off the arrow) and the
  button force there;
- the field y(x, t): Y of each material point of the common grid.

Energy terms [J]: forward and lateral kinetic energy, :math:`\tfrac12 m \dot X_c^2` and
:math:`\tfrac12 m \dot Y_c^2 + \tfrac12 (m h^2/12)\dot\theta^2` per segment, the head mass's and
(forward only) the rear mass's; bending :math:`\sum_k \tfrac12 (EI/h) \varphi_k^2`; string
spring :math:`k_n y_0^2/2` (frozen after t_l); button spring
:meth:`bowarrow.case.Grip.button_energy` at the contact point (bilateral:
:math:`k_g Y_\gamma^2/2`; after t_g its value at t_g, which the button keeps); the work of E, of the fingers and
of the button through the sliding of the contact point, each the trapezoidal
:math:`\sum \tfrac12 (F_n + F_{n+1}) (q_{n+1} - q_n)` with the force at the records (the force
of the step that starts there) and the displacement of its point (for the slide,
:math:`-R\,Y_x\,\Delta x_\gamma` with :math:`Y_x = \tan\theta_k` per unit X, i.e. the power
:math:`R \tan\theta_k \dot X`). ``work_axial`` has no counterpart: the axial force is carried by
the chain's joint reactions. The chain is inextensible: no axial strain or damping. With the
'mujoco-contact' button, ``button_spring`` is the plunger's spring energy above its rest plus
its kinetic energy and ``work_slide`` is 0 (the contact force acts on the capsule; MuJoCo's soft
contact dissipates, so the balance does not close by that loss).
"""

from __future__ import annotations

import numpy as np

from bowarrow.result import material_grid
from multibody.mujoco.chain import SLIDE_X, SLIDE_Y


def velocities(stepper) -> np.ndarray:
    r"""The generalised velocities at the record times, shape (T, nv).

    The stored qvel is the leapfrog's, half a nominal step behind the positions
    (:mod:`multibody.mujoco.run`): at :math:`t_n` the velocity is
    :math:`v_n + \tfrac12 \Delta t\,\ddot q_n`, with :math:`\ddot q_n` the acceleration of the
    step that starts there (the change of qvel over it divided by its length).
    """
    times, v = np.asarray(stepper.times), np.asarray(stepper.v)
    after = np.vstack([v[1:], stepper.v_next[None, :]])
    step = stepper.opts["step"]
    dt = np.append(np.diff(times), step)
    return v + (0.5 * step / dt)[:, None] * (after - v)


def series(stepper) -> dict:
    """The columns of ``TIMESERIES_COLUMNS`` from a finished :class:`Stepper` run."""
    case, chain = stepper.case, stepper.chain
    times, q, v = np.asarray(stepper.times), np.asarray(stepper.q), velocities(stepper)
    t_l = stepper.events["t_l"]
    string_on = times < t_l if t_l is not None else np.full(len(times), case.bow.force.kind
                                                             != "none")
    e = np.where(string_on, case.bow.force(case.bow.draw_length - q[:, SLIDE_X]), 0.0)
    _, y = chain.joints(q)
    vx, _, _ = chain.joint_velocities(q, v)
    a = case.arrow
    centres = 0.5 * (vx[:, :-1] + vx[:, 1:]).sum(axis=1)
    v_cm = (a.rear_mass * v[:, SLIDE_X] + chain.segment_mass * centres
            + a.head_mass * vx[:, -1]) / a.mass
    _, _, x_c, _ = chain.at_grip(q)
    return {"t": times, "s": q[:, SLIDE_X], "v": v[:, SLIDE_X], "v_cm": v_cm, "E": e,
            "y_nock": y[:, 0], "y_head": y[:, -1], "R": np.asarray(stepper.force),
            "x_contact": x_c}


def field(stepper) -> np.ndarray:
    """y(x, t) on the common material grid, shape (n_records, FIELD_POINTS)."""
    return stepper.chain.deflection(np.asarray(stepper.q), material_grid(stepper.case))


def energy(stepper, columns) -> dict:
    """The energy columns (module docstring)."""
    case, chain = stepper.case, stepper.chain
    q, v = np.asarray(stepper.q), velocities(stepper)
    vx, vy, omega = chain.joint_velocities(q, v)
    m, a = chain.segment_mass, case.arrow
    cx, cy = 0.5 * (vx[:, :-1] + vx[:, 1:]), 0.5 * (vy[:, :-1] + vy[:, 1:])
    forward = 0.5 * (m * (cx**2).sum(1) + a.head_mass * vx[:, -1]**2
                     + a.rear_mass * v[:, SLIDE_X]**2)
    lateral = 0.5 * (m * (cy**2).sum(1) + m * chain.h**2 / 12 * (omega**2).sum(1)
                     + a.head_mass * vy[:, -1]**2)
    bending = chain.bending_energy(q)
    string = 0.5 * case.bow.string_stiffness * q[:, SLIDE_Y] ** 2
    t_l = stepper.events["t_l"]
    if t_l is not None:
        after = columns["t"] > t_l
        string[after] = 0.5 * case.bow.string_stiffness * q[np.argmax(after) - 1, SLIDE_Y]**2 \
            if after.any() else string[after]
    k, _, _, y_c = chain.at_grip(q)
    on = k >= 0
    if case.grip.contact == "bilateral":
        button = np.where(on, 0.5 * case.grip.button_stiffness * np.where(on, y_c, 0.0)**2, 0.0)
    else:
        button = np.where(on & (case.grip.contact != "none"),
                          case.grip.button_energy(np.where(on, y_c, 0.0)), 0.0)
    if stepper.contact:
        button = _plunger_energy(stepper, q, v)
    elif on.any() and not on[-1]:
        # the nock has passed the grip: the button keeps the energy it held at t_g
        last = int(np.flatnonzero(on)[-1])
        button[last + 1:] = button[last]
    theta = chain.angles(q)
    slope = np.where(on, np.tan(theta[np.arange(len(q)), np.maximum(k, 0)]), 0.0)
    x_mat = _contact_velocity_x(chain, q, v, k)
    power = columns["R"] * slope * x_mat if not stepper.contact else np.zeros(len(q))
    return {"forward_kinetic": forward, "lateral_kinetic": lateral, "bending": bending,
            "string_spring": string, "button_spring": button,
            "work_E": _work(columns["E"], q[:, SLIDE_X]),
            "work_fingers": _work(np.asarray(stepper.finger), q[:, SLIDE_Y]),
            "work_slide": _work(power, columns["t"])}


def _plunger_energy(stepper, q, v) -> np.ndarray:
    """The mujoco-contact plunger's spring energy above its preloaded rest on the stop plus its
    kinetic energy [J], per record (its coordinate is the last of qpos)."""
    grip = stepper.case.grip
    ref = -grip.button_preload / grip.button_stiffness
    return (0.5 * grip.button_stiffness * ((q[:, -1] - ref) ** 2 - ref**2)
            + 0.5 * stepper.opts["plunger_mass"] * v[:, -1] ** 2)


def _work(force, position) -> np.ndarray:
    """Cumulative trapezoidal sum of (F_n + F_{n+1}) (q_{n+1} - q_n) / 2, starting at 0."""
    return np.concatenate([[0.0], np.cumsum(0.5 * (force[:-1] + force[1:]) * np.diff(position))])


def _contact_velocity_x(chain, q, v, k) -> np.ndarray:
    """X' of the material point at X = X_g per record (0 off the arrow)."""
    vx, _, omega = chain.joint_velocities(q, v)
    rows, kk = np.arange(len(q)), np.maximum(k, 0)
    _, xi, _, _ = chain.at_grip(q)
    theta = chain.angles(q)[rows, kk]
    return np.where(k >= 0, vx[rows, kk] - xi * np.sin(theta) * omega[rows, kk], 0.0)
