r"""From the recorded Exudyn states to the common result columns (SI).

At every accepted step time t (the event times included exactly):

- s = u_x of the nock node, v = its velocity (the nock, not the centre of mass: the nock leads
  the centre of mass by the axial compression and by the chord shortening of the bent shaft);
- v_cm: the forward speed of the centre of mass, the forward momentum over the mass,
  :math:`(r^T M \dot q_x + m_s' \dot X_{nock}) / (\rho A l + m_g + m_s')` with M the consistent
  mass matrix of the shaft and the head (:func:`mass_matrix_1d`), r the rigid translation (1 on
  the nodal positions, 0 on the slopes) and m_s' the rear mass at the nock;
- E = E(l_n - s) up to the measured t_l, 0 after;
- y_nock, y_head: Y of the first and last node;
- x_contact: material coordinate of the point at X = X_g (Newton on the Hermite centre line;
  NaN once the nock has passed the grip); R: the button force on the arrow in +Y;
- the field y(x, t) on ``material_grid(case)``: Y of each material point, by the Hermite shape
  functions of its element.

Energy terms (J): forward/lateral kinetic energy :math:`\tfrac12 \dot q_x^T M \dot q_x` /
:math:`\tfrac12 \dot q_y^T M \dot q_y` with the consistent ANCF mass matrix (shaft), the head mass
and, for the forward part, the rear mass; bending :math:`\tfrac12\int EI\kappa^2 dx`,
:math:`\kappa = (x'y'' - y'x'')/|r'|^3` (4-point Gauss per element); string spring
:math:`k_n y(0)^2/2` (frozen after t_l); button spring: the case's law,
:math:`\int_0^\delta f` (:meth:`bowarrow.case.Grip.button_energy`, :math:`k_g\delta^2/2`
without preload) for the unilateral point spring, :math:`R^2/(2 k_g)` otherwise; work of E,
:math:`\int E \dot s\,dt`, and of the fingers, :math:`\int F_f \dot y(0)\,dt` (trapezoidal,
the step split at t_r: :func:`finger_work`; F_f = minus the finger constraint's multiplier); work of the button through the sliding of the
contact point, :math:`-\int R\, Y_x(x_\gamma)\, \dot x_\gamma\,dt` with
:math:`\dot x_\gamma = -\dot X(x_\gamma)/X_x(x_\gamma)` the rate of the material coordinate at
X = X_g (the point spring's power on the material, :math:`R\dot Y`, is
:math:`-\tfrac{d}{dt} R^2/(2k_g)` plus this term; for the 'circle-cable' button, whose force is
spread over segments, the same formula is an approximation). ``work_axial`` has no counterpart:
the axial force is internal to the cable. Outside :data:`bowarrow.result.ENERGY_COLUMNS`
(:func:`axial_energy`): the axial strain energy :math:`\tfrac12\int EA\,\varepsilon^2 dx` and the
loss to the axial damping :math:`\int\int d\,\dot\varepsilon^2 dx\,dt`, with Exudyn's
:math:`\varepsilon = |r'| - 1` and damping force :math:`d\,\dot\varepsilon` (5-point Gauss per
element, Exudyn's order-9 rule for the axial terms).
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import cumulative_trapezoid

from bowarrow.errors import SolverError
from bowarrow.result import material_grid

from multibody.ancf import hermite, hermite_d1, hermite_d2

_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(4)
_GAUSS_X = 0.5 * (_GAUSS_X + 1)
_GAUSS_W = 0.5 * _GAUSS_W
_AXIAL_X, _AXIAL_W = np.polynomial.legendre.leggauss(5)
_AXIAL_X = 0.5 * (_AXIAL_X + 1)
_AXIAL_W = 0.5 * _AXIAL_W


def series(model, times, q, q_t, events, contact_force=None):
    """The columns of ``TIMESERIES_COLUMNS``, the depression delta = sigma*Y + y_p at the
    button (``Grip.depression``, > 0 in contact; NaN off the arrow) and the contact points
    (:func:`contact_points`, for :func:`energy`); contact_force: R per record for the
    'circle-cable' button."""
    case, line = model.case, model.line
    idx = model.ode2_indices()
    qa, va = q[:, idx], q_t[:, idx]
    s, v = qa[:, 0], va[:, 0]
    t_l = events.get("t_l")
    string_on = np.ones_like(times, bool) if t_l is None else times <= t_l
    e = np.where(string_on, case.bow.force(case.bow.draw_length - s), 0.0)
    e_c, xi_c = contact_points(model, qa)
    on = e_c >= 0
    x_c = np.where(on, (e_c + xi_c) * line.h, np.nan)
    depression = np.where(on, case.grip.depression(_at_contact(line, qa, e_c, xi_c)[1]), np.nan)
    r = np.zeros_like(times)
    if model.button is not None:
        for k in np.flatnonzero(on):
            r[k] = model.button.contact_at(qa[k], int(e_c[k]), float(xi_c[k]))[0]
    if contact_force is not None:
        r = np.asarray(contact_force, dtype=float)
    columns = {"t": times, "s": s, "v": v, "v_cm": centre_of_mass_speed(model, va), "E": e,
               "y_nock": qa[:, 1], "y_head": qa[:, -3], "R": r, "x_contact": x_c}
    return columns, depression, (e_c, xi_c)


def field(model, q) -> np.ndarray:
    """y(x, t) on the common material grid, shape (n_times, FIELD_POINTS)."""
    line = model.line
    e, xi = line.locate(material_grid(model.case))
    w = line.weights(xi)                                           # (4, P)
    nodes = (line.reference + q[:, model.ode2_indices()]).reshape(len(q), -1, 4)
    a, b = nodes[:, e], nodes[:, e + 1]                            # (T, P, 4)
    return w[0] * a[..., 1] + w[1] * a[..., 3] + w[2] * b[..., 1] + w[3] * b[..., 3]


def centre_of_mass_speed(model, va) -> np.ndarray:
    """Forward speed of the arrow's centre of mass [m/s] per record (module docstring); ``va``:
    the nodal velocities [x, y, x', y'] per node, shape (n_times, 4 n_nodes)."""
    m1 = mass_matrix_1d(model)
    rigid = np.tile([1.0, 0.0], m1.shape[0] // 2)
    vx = np.stack([va[:, 0::4], va[:, 2::4]], axis=2).reshape(len(va), -1)
    rear = model.case.arrow.rear_mass
    return (vx @ (m1 @ rigid) + rear * va[:, 0]) / (rigid @ m1 @ rigid + rear)


def mass_matrix_1d(model) -> np.ndarray:
    """Consistent mass matrix of the shaft plus head mass for one direction (x or y), per node
    coordinates [value, slope], shape (2 n_nodes, 2 n_nodes)."""
    line, arrow = model.line, model.case.arrow
    n = 2 * (line.n_elements + 1)
    m = np.zeros((n, n))
    w = np.array([np.array(hermite(x)) * np.array([1, line.h, 1, line.h]) for x in _GAUSS_X])
    me = arrow.mass_per_length * line.h * (w.T * _GAUSS_W) @ w
    for e in range(line.n_elements):
        sl = slice(2 * e, 2 * e + 4)
        m[sl, sl] += me
    m[-2, -2] += arrow.head_mass
    return m


def energy(model, times, q, q_t, ser, events, points, finger=None) -> dict:
    """Energy columns (see the module docstring); events: t_l and t_r [s] (None if not reached);
    points: the contact points of :func:`contact_points`; finger: the fingers' lateral force on
    the nock [N] per record, if there is a finger release."""
    t_l = events["t_l"]
    case, line = model.case, model.line
    idx = model.ode2_indices()
    qa, va = q[:, idx], q_t[:, idx]
    m1 = mass_matrix_1d(model)
    vx = np.stack([va[:, 0::4], va[:, 2::4]], axis=2).reshape(len(times), -1)
    vy = np.stack([va[:, 1::4], va[:, 3::4]], axis=2).reshape(len(times), -1)
    forward = 0.5 * np.einsum("ti,ij,tj->t", vx, m1, vx) + 0.5 * case.arrow.rear_mass * va[:, 0]**2
    lateral = 0.5 * np.einsum("ti,ij,tj->t", vy, m1, vy)
    bending = _bending(line, qa, case.arrow.bending_stiffness)
    string = 0.5 * case.bow.string_stiffness * ser["y_nock"] ** 2
    if t_l is not None:
        after = times > t_l
        if np.any(after):
            string[after] = string[np.argmax(after) - 1]
    button = _button_energy(model, qa, ser["R"], points)
    work = cumulative_trapezoid(ser["E"] * ser["v"], times, initial=0.0)
    out = {"forward_kinetic": forward, "lateral_kinetic": lateral, "bending": bending,
           "string_spring": string, "button_spring": button, "work_E": work,
           "work_slide": cumulative_trapezoid(_slide_power(model, qa, va, ser["R"], points), times,
                                              initial=0.0)}
    if finger is not None:
        out["work_fingers"] = finger_work(times, np.asarray(finger) * va[:, 1], events["t_r"])
    return out


def finger_work(times, power, t_r) -> np.ndarray:
    r"""The fingers' work :math:`\int_0^t F_f \dot y(0)\,dt` [J] per record: the trapezoidal
    rule on each step, the step split at the release t_r. ``power`` [W] at the record at t_r is
    the fingers' last (the left limit, :meth:`multibody.arrow.events.SegmentRunner.record`); the
    step that starts at t_r has the fingers off at both ends, so its left value is the right
    limit 0 (as the FD solver splits its step at t_r), not the force at t_r carried half a step
    on. t_r None: no release in the run."""
    left = np.asarray(power, dtype=float)[:-1]
    if t_r is not None:
        left = np.where(times[:-1] >= t_r, 0.0, left)
    steps = np.diff(times) * (power[1:] + left) / 2.0
    return np.concatenate([[0.0], np.cumsum(steps)])


def _button_energy(model, qa, force, points) -> np.ndarray:
    """Energy stored in the button [J] per record: the case's law
    (:meth:`bowarrow.case.Grip.button_energy` at the contact point's Y, 0 off the arrow) for the
    unilateral point spring; R^2/(2 k_g) for the bilateral one and the 'circle-cable' button
    (whose force is spread over segments: an approximation); 0 without a button."""
    grip = model.case.grip
    if grip.contact == "none" or grip.button_stiffness == 0:
        return np.zeros(len(qa))
    if model.button is None or grip.contact != "unilateral":
        return force ** 2 / (2 * grip.button_stiffness)
    e_c, xi_c = points
    y = _at_contact(model.line, qa, e_c, xi_c)[1]
    return np.where(e_c >= 0, grip.button_energy(y), 0.0)


def _bending(line, qa, ei) -> np.ndarray:
    """1/2 int EI kappa^2 dx for every record, qa of shape (n_times, n_coordinates)."""
    nodes = (line.reference + qa).reshape(len(qa), -1, 4)          # (T, N+1, 4)
    scale = np.array([1.0, line.h, 1.0, line.h])

    def coeffs(comp, slope):
        c = np.stack([nodes[:, :-1, comp], nodes[:, :-1, slope], nodes[:, 1:, comp],
                      nodes[:, 1:, slope]], axis=-1)
        return c * scale                                           # (T, E, 4)

    cx, cy = coeffs(0, 2), coeffs(1, 3)
    d1 = np.array(hermite_d1(_GAUSS_X)) / line.h                   # (4, G)
    d2 = np.array(hermite_d2(_GAUSS_X)) / line.h**2
    x1, y1, x2, y2 = cx @ d1, cy @ d1, cx @ d2, cy @ d2            # (T, E, G)
    kappa = (x1 * y2 - y1 * x2) / (x1**2 + y1**2) ** 1.5
    return 0.5 * ei * line.h * np.einsum("teg,g->t", kappa**2, _GAUSS_W)


def contact_points(model, qa):
    """(element, xi) of the material point at X = X_g per record; element -1 off the arrow.

    The arithmetic of :meth:`multibody.arrow.shape.Centreline.material_point_at` on all records
    at once: the element whose nodes' X enclose X_g, then Newton on the Hermite cubic from the
    linear guess, each record stopped at its first step below 1e-9 (so each xi is the scalar
    search's, bit for bit).

    Raises
    ------
    bowarrow.errors.SolverError
        As :meth:`~multibody.arrow.shape.Centreline.xi_at`, naming the record's element.
    """
    line, x_g = model.line, model.case.grip_position
    xs = line.x_nodes + qa[:, 0::4]                                # (T, N+1)
    on = (xs[:, 0] <= x_g) & (x_g <= xs[:, -1])
    e = np.clip(np.sum(xs <= x_g, axis=1) - 1, 0, line.n_elements - 1)   # X is monotone
    rows = np.arange(len(qa))
    x0, x1 = xs[rows, e], xs[rows, e + 1]
    s0 = line.h * (1.0 + qa[rows, 4 * e + 2])
    s1 = line.h * (1.0 + qa[rows, 4 * e + 6])
    with np.errstate(invalid="ignore", divide="ignore"):
        xi = _newton_xi((x_g - x0) / (x1 - x0), x0, s0, x1, s1, x_g, on)
    return np.where(on, e, -1), np.where(on, np.clip(xi, 0.0, 1.0), 0.0)


def _newton_xi(xi, x0, s0, x1, s1, x_g, active):
    """Newton on X(xi) = x_g per record (the records of ``active``), as the scalar
    :meth:`~multibody.arrow.shape.Centreline.xi_at`."""
    on, active = active, active.copy()
    for _ in range(20):
        if not active.any():
            break
        xi2 = xi * xi
        xi3 = xi2 * xi
        step = (((1 - 3 * xi2 + 2 * xi3) * x0 + (xi - 2 * xi2 + xi3) * s0
                 + (3 * xi2 - 2 * xi3) * x1 + (xi3 - xi2) * s1 - x_g)
                / ((6 * xi2 - 6 * xi) * x0 + (1 - 4 * xi + 3 * xi2) * s0
                   + (6 * xi - 6 * xi2) * x1 + (3 * xi2 - 2 * xi) * s1))
        xi = np.where(active, xi - step, xi)
        active &= ~(np.abs(step) < 1e-9)
    else:
        if active.any():
            raise SolverError(f"the material point at X = {x_g:g} m was not found in 20 Newton "
                              f"steps at record {int(np.argmax(active))}")
    bad = (xi < -1e-9) | (xi > 1 + 1e-9)
    if np.any(bad & on):
        raise SolverError(f"the material point at X = {x_g:g} m: Newton gave xi = "
                          f"{xi[np.argmax(bad)]:.6g} outside [0, 1] (the element folds back?)")
    return xi


def _at_contact(line, qa, e_c, xi_c, derivative=0, offset=None):
    """X and Y (or d/dx) at (e, xi) per record from the nodal values qa (+ offset, e.g. the
    reference); records with e = -1 give 0."""
    e = np.maximum(e_c, 0)
    w = line.weights(xi_c, derivative)                              # (4, T)
    c = qa if offset is None else qa + offset
    rows = np.arange(len(qa))[:, None]
    cx = c[rows, 4 * e[:, None] + np.array([0, 2, 4, 6])]          # (T, 4)
    cy = c[rows, 4 * e[:, None] + np.array([1, 3, 5, 7])]
    on = e_c >= 0
    return (np.where(on, np.einsum("it,ti->t", w, cx), 0.0),
            np.where(on, np.einsum("it,ti->t", w, cy), 0.0))


def _slide_power(model, qa, va, force, points) -> np.ndarray:
    """-R Y_x(x_gamma) dx_gamma/dt = R Y_x X_t / X_x per record [W]; 0 off the arrow."""
    line = model.line
    e_c, xi_c = points
    x_x, y_x = _at_contact(line, qa, e_c, xi_c, 1, offset=line.reference)
    x_t, _ = _at_contact(line, va, e_c, xi_c)
    return np.where(e_c >= 0, force * y_x * x_t / np.where(e_c >= 0, x_x, 1.0), 0.0)


def axial_energy(model, times, q, q_t, damping: float) -> tuple[np.ndarray, np.ndarray]:
    r"""(axial strain energy, energy lost to the axial damping since t = 0) [J] per record.

    Strain :math:`\varepsilon = |r'| - 1`, rate :math:`\dot\varepsilon = r'\cdot\dot r'/|r'|`
    at 5 Gauss points per element; the loss is the trapezoidal integral of
    :math:`\int d\,\dot\varepsilon^2 dx` with d = ``damping`` [N s].
    """
    line, ea = model.line, model.case.arrow.axial_stiffness
    idx = model.ode2_indices()
    nodes = (line.reference + q[:, idx]).reshape(len(q), -1, 4)
    rates = q_t[:, idx].reshape(len(q), -1, 4)
    d1 = line.weights(_AXIAL_X, 1)                                 # (4, G), d/dx

    def slope(a, comp, der):                                       # (T, E, G)
        c = np.stack([a[:, :-1, comp], a[:, :-1, der], a[:, 1:, comp], a[:, 1:, der]], axis=-1)
        return c @ d1

    xp, yp = slope(nodes, 0, 2), slope(nodes, 1, 3)
    xp_t, yp_t = slope(rates, 0, 2), slope(rates, 1, 3)
    norm = np.hypot(xp, yp)
    eps, eps_t = norm - 1.0, (xp * xp_t + yp * yp_t) / norm
    strain = 0.5 * ea * line.h * np.einsum("teg,g->t", eps**2, _AXIAL_W)
    loss_rate = damping * line.h * np.einsum("teg,g->t", eps_t**2, _AXIAL_W)
    return strain, cumulative_trapezoid(loss_rate, times, initial=0.0)
