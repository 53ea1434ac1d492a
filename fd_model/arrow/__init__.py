r"""The reference solver: the Kooi–Sparenberg transverse arrow model by finite differences.

Solves (model spec, seed eqs 12-18; SI units, x from the nock, y lateral)

.. math::

    \rho A\,\ddot y + EI\,y'''' - (H y')' = R(t)\,\delta(x - x_\gamma(t)), \quad 0 < x < l,

    H(x, t) = -(\rho A (l - x) + m_g)\,E(t)/m_s \quad (\text{or } 0),

    x = 0:\ y'' = 0, \ \begin{cases} y = y_{nock}(t) & t < t_r \text{ (finger release)} \\
        EI y''' - H y' + k_n y = 0 & t \ge t_r,
        \ k_n = \eta_b k_{ys} \text{ until } t_l,\ 0 \text{ after}
        \end{cases}

    x = l:\ y'' = 0,\ EI y''' - H y' - m_g \ddot y = 0 \quad (\text{or hinged: } y = 0),

with the rigid forward motion s(t), E(t), the events and the nock path from
:class:`bowarrow.forward.ForwardMotion`, the grip contact at :math:`x_\gamma = l_n - s(t)`, and the
initial state at rest on the line of :meth:`bowarrow.case.Case.initial_deflection` (y = 0;
Pękalski's offset :math:`y = b (x - l)/l`; with a protruding button the line from the nock to
the plunger tip).

Method: central finite differences on a uniform grid, in self-adjoint form with ghost points for
y'' = 0 (:mod:`fd_model.arrow.discretization`), Newmark's average-acceleration rule (trapezoidal,
implicit, second order, no step limit; :mod:`fd_model.arrow.newmark`), one banded Cholesky solve per
step, events and contact switches located inside the step (:mod:`fd_model.arrow.solver`).

Use ``fd_model.arrow.solve(case, n_intervals=N, dt=dt)``; ``paradox run CASE --model fd --out DIR``.
Pękalski's beam with a true grip contact: ``fd_model.arrow.solve(case, initial=grip_line_start(case))``
(:mod:`fd_model.arrow.initial_states`).
"""

from fd_model.arrow.initial_states import grip_line_start
from fd_model.arrow.solver import DEFAULT_DT, DEFAULT_INTERVALS, solve

__all__ = ["DEFAULT_DT", "DEFAULT_INTERVALS", "grip_line_start", "solve"]
