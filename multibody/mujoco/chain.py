r"""The arrow as a planar MuJoCo chain of rigid segments, and its kinematics.

The shaft of length l is cut into N segments of length h = l/N, each a rigid rod of mass
:math:`\rho A h` (centre at its middle, moment of inertia :math:`\rho A h^3/12` about the hinge
axis Z). Segment 1 hangs on the nock, segment k on segment k-1, by hinges about Z; the N-1
inner hinges carry the joint stiffness :math:`EI/h`, so that
:math:`\sum \tfrac12 (EI/h)\,\varphi_k^2 = \sum \tfrac12 EI (\varphi_k/h)^2 h` is the bending
energy of the curvature :math:`\varphi_k/h`. The head mass :math:`m_g` is a point mass at the
end of segment N. The nock is a body on the slide X (the forward motion s, carrying the
axial-only rear mass :math:`m_r`); segment 1 hangs on it by a slide Y (the nock's lateral
deflection, with the string's lateral spring :math:`k_n` as its joint stiffness while the
string is on) and its hinge.
Gravity, contacts and every other MuJoCo force are off.

Generalised coordinates ``qpos`` = [s, y_0, theta_1, phi_2, ..., phi_N]: the absolute angle of
segment k is :math:`\theta_k = \theta_1 + \sum_{j=2}^k \varphi_j`; the hinge k - 1 (between
segments k - 1 and k) is at :math:`P_{k-1} = (s, y_0) + h \sum_{j<k} (\cos\theta_j,
\sin\theta_j)`, so the material point x in segment k = floor(x/h) + 1 is at
:math:`P_{k-1} + (x - (k-1) h)(\cos\theta_k, \sin\theta_k)`. The chain is inextensible: the
axial force is carried by the joints' reactions, and its geometry is exact (no small-slope
approximation).
"""

from __future__ import annotations

import numpy as np

from bowarrow.case import Case

#: Index of the forward slide s, of the nock's lateral slide y_0 and of the first hinge in qpos.
SLIDE_X, SLIDE_Y, FIRST_HINGE = 0, 1, 2
#: Inertia [kg m^2] given to the rear mass's and the head's axes (MuJoCo needs
#: a positive inertia on a body with mass; these axes carry no motion in the plane).
_TINY = 1e-12


def mjcf(case: Case, n_segments: int, step: float, plunger: dict | None = None) -> str:
    """The MJCF text of the chain (module docstring) with the semi-implicit Euler integrator at
    ``step`` [s]; with ``plunger`` ({radius [m], mass [kg], timeconst [s]}), MuJoCo's contact
    button of :func:`plunger_body` (contacts and constraints on; the segments get capsules of
    the arrow's radius that touch only the plunger)."""
    arrow = case.arrow
    h = arrow.length / n_segments
    m = arrow.mass_per_length * h
    rod = f'mass="{m!r}" pos="{h / 2!r} 0 0" diaginertia="{_TINY} {m * h * h / 12!r} ' \
          f'{m * h * h / 12!r}"'
    capsule = (f'<geom type="capsule" fromto="0 0 0 {h!r} 0 0" '
               f'size="{arrow.outer_diameter / 2!r}" contype="0" conaffinity="1" condim="1" '
               f'solref="{plunger["timeconst"]!r} 1"/>' if plunger else "")
    stiffness = arrow.bending_stiffness / h
    body = (f'<body name="head" pos="{h!r} 0 0"><inertial pos="0 0 0" '
            f'mass="{max(arrow.head_mass, _TINY)!r}" diaginertia="{_TINY} {_TINY} {_TINY}"/>'
            '</body>') if arrow.head_mass > 0 else ""
    for k in range(n_segments, 0, -1):
        joint = (f'<joint name="hinge{k}" type="hinge" axis="0 0 1" '
                 f'stiffness="{stiffness if k > 1 else 0.0!r}"/>')
        if k == 1:
            joint = (f'<joint name="y0" type="slide" axis="0 1 0" '
                     f'stiffness="{case.bow.string_stiffness!r}"/>' + joint)
        pos = f"{h!r} 0 0" if k > 1 else "0 0 0"
        body = f'<body name="seg{k}" pos="{pos}">{joint}<inertial {rod}/>{capsule}{body}</body>'
    rear = max(arrow.rear_mass, _TINY)
    flags = '<flag gravity="disable"/>' if plunger else \
        '<flag contact="disable" constraint="disable" gravity="disable"/>'
    return f"""<mujoco model="arrow">
  <option timestep="{step!r}" integrator="Euler" gravity="0 0 0">
    {flags}
  </option>
  <worldbody>
    <body name="slide">
      <joint name="s" type="slide" axis="1 0 0"/>
      <inertial pos="0 0 0" mass="{rear!r}" diaginertia="{_TINY} {_TINY} {_TINY}"/>
      {body}
    </body>
    {plunger_body(case, **plunger) if plunger else ""}
  </worldbody>
</mujoco>"""


def plunger_body(case: Case, radius: float, mass: float, timeconst: float) -> str:
    r"""MuJoCo's contact button: a sphere of ``radius`` and ``mass`` on a slide along
    :math:`\sigma Y` at X = X_g, its joint stiffness :math:`k_g` with the spring's rest
    :math:`-F_p/k_g` behind the stop (so the stop holds it with the preload), its range
    [0, 1 m] from the stop (the stop is the joint limit). At rest its surface is at
    :math:`Y = \sigma (r_a - y_p)` (r_a the arrow's radius): it touches the arrow's capsule when
    the centre line reaches the point spring's :math:`\sigma Y = -y_p`. Contact and limit are
    MuJoCo's soft constraints with the time constant ``timeconst`` [s] and damping ratio 1 (the
    capsules carry the same: MuJoCo averages the two geoms' solref), frictionless (condim 1)."""
    grip, sigma = case.grip, case.grip.side
    centre = sigma * (case.arrow.outer_diameter / 2 + radius - grip.button_protrusion)
    ref = -grip.button_preload / grip.button_stiffness
    solref = f'solref="{timeconst!r} 1"'
    return (f'<body name="plunger" pos="{case.grip_position!r} {centre!r} 0">'
            f'<joint name="plunger" type="slide" axis="0 {sigma} 0" '
            f'stiffness="{grip.button_stiffness!r}" springref="{ref!r}" limited="true" '
            f'range="0 1" solreflimit="{timeconst!r} 1"/>'
            f'<inertial pos="0 0 0" mass="{mass!r}" diaginertia="{_TINY} {_TINY} {_TINY}"/>'
            f'<geom type="sphere" size="{radius!r}" contype="1" conaffinity="0" condim="1" '
            f'{solref}/></body>')


class Chain:
    """Kinematics of the chain from recorded coordinates (numpy, any number of records).

    Parameters
    ----------
    case : Case
    n_segments : int
        N.
    """

    def __init__(self, case: Case, n_segments: int):
        self.case = case
        self.n = n_segments
        self.h = case.arrow.length / n_segments
        self.segment_mass = case.arrow.mass_per_length * self.h

    def angles(self, q):
        """Absolute segment angles theta_k, shape (T, N)."""
        return np.cumsum(np.atleast_2d(q)[:, FIRST_HINGE:FIRST_HINGE + self.n], axis=1)

    def joints(self, q):
        """Hinge points P_0 (the nock) ... P_N (the head): X, Y of shape (T, N + 1)."""
        q = np.atleast_2d(q)
        theta = self.angles(q)
        zero = np.zeros((len(q), 1))
        x = q[:, [SLIDE_X]] + self.h * np.hstack([zero, np.cumsum(np.cos(theta), axis=1)])
        y = q[:, [SLIDE_Y]] + self.h * np.hstack([zero, np.cumsum(np.sin(theta), axis=1)])
        return x, y

    def joint_velocities(self, q, v):
        """Velocities of the hinge points, X' and Y' of shape (T, N + 1), and theta_k',
        shape (T, N)."""
        q, v = np.atleast_2d(q), np.atleast_2d(v)
        theta = self.angles(q)
        omega = np.cumsum(v[:, FIRST_HINGE:FIRST_HINGE + self.n], axis=1)
        zero = np.zeros((len(q), 1))
        vx = v[:, [SLIDE_X]] - self.h * np.hstack([zero, np.cumsum(np.sin(theta) * omega, 1)])
        vy = v[:, [SLIDE_Y]] + self.h * np.hstack([zero, np.cumsum(np.cos(theta) * omega, 1)])
        return vx, vy, omega

    def bending_energy(self, q):
        """sum_k (EI/h) phi_k^2 / 2 over the inner hinges [J], per record."""
        phi = np.atleast_2d(q)[:, FIRST_HINGE + 1:FIRST_HINGE + self.n]
        return 0.5 * self.case.arrow.bending_stiffness / self.h * (phi**2).sum(axis=1)

    def deflection(self, q, x):
        """Y of the material points x [m] (array), shape (T, len(x))."""
        k = np.minimum((np.asarray(x) / self.h).astype(int), self.n - 1)
        _, y = self.joints(q)
        return y[:, k] + (np.asarray(x) - k * self.h) * np.sin(self.angles(q)[:, k])

    def at_grip(self, q):
        """The material point at X = X_g per record: (segment index k >= 0, or -1 off the
        arrow; its distance xi [m] from the segment's start; material coordinate x [m], NaN off
        the arrow; Y [m], NaN off the arrow)."""
        x, y = self.joints(q)
        theta = self.angles(q)
        grip = self.case.grip_position
        ahead = x > grip
        k = np.argmax(ahead, axis=1) - 1
        k = np.where(ahead.any(axis=1) & ~ahead[:, 0], k, -1)
        rows, kk = np.arange(len(x)), np.maximum(k, 0)
        xi = (grip - x[rows, kk]) / np.cos(theta[rows, kk])
        on = k >= 0
        return (k, np.where(on, xi, 0.0), np.where(on, kk * self.h + xi, np.nan),
                np.where(on, y[rows, kk] + xi * np.sin(theta[rows, kk]), np.nan))
