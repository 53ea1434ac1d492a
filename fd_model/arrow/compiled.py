r"""The time steps of :mod:`fd_model.arrow.newmark` compiled by numba (optional: ``pip install
'archers-paradox[fast]'``), for the stretches of a run where nothing switches.

:func:`march` takes the steps of one segment (:mod:`fd_model.arrow.solver`) from the state
(y, ydot, yddot) in one contact branch, and does in machine code what
:meth:`fd_model.arrow.newmark.Newmark.step` and the solver's bookkeeping do per step: the step
matrix :math:`\tfrac{4}{\Delta t^2} M + K_b + E K_{H1} + k_n e_0 e_0^T + k\,w w^T`, the right-hand
side with the spring's :math:`R_0 w`, the prescribed nock and hinged head eliminated, a banded
Cholesky factorization and solve (:func:`factor_solve`: three super-diagonals, BANDS of
:mod:`fd_model.arrow.discretization`, the operations of each column written out), the
trapezoidal velocities and accelerations, the contact force, the fingers' reaction and work, and
the records of every level. It stops before the first step whose end leaves the branch's
depression range (the solver locates that switch in Python) and at a matrix that is not positive
definite. The arithmetic is the Python step's, except the factorization's order of operations
(LAPACK's loops against these): the two paths agree to rounding, which
tests/test_fd_compiled.py checks. Not covered (the Python step does them): a rigid contact and a
``source``.
"""

from __future__ import annotations

import math

import numba
import numpy as np

#: Return codes of :func:`march`: every step done; stopped before a step that crosses the
#: branch's range; stopped at a step whose matrix is not positive definite.
DONE, CROSSED, NOT_DEFINITE = 0, 1, 2


@numba.njit(cache=True)
def factor_solve(ab, rhs, out, inv):
    """Solve A out = rhs, A symmetric positive definite with three super-diagonals stored by
    columns, ab[j, 3 + i - j] = A[i, j] (j - 3 <= i <= j; the transpose of LAPACK's upper band
    storage), by Cholesky A = U^T U in place of ab, with inv the reciprocals of U's diagonal (one
    division per column); 0, or as LAPACK's info the order of the leading minor that is not
    positive definite."""
    n = ab.shape[0]
    for j in range(n):
        u0 = ab[j, 0] * inv[j - 3] if j >= 3 else 0.0
        u1 = (ab[j, 1] - (ab[j - 2, 2] * u0 if j >= 3 else 0.0)) * inv[j - 2] if j >= 2 else 0.0
        if j >= 1:
            t = ab[j, 2]
            if j >= 3:
                t -= ab[j - 1, 1] * u0
            if j >= 2:
                t -= ab[j - 1, 2] * u1
            u2 = t * inv[j - 1]
        else:
            u2 = 0.0
        s = ab[j, 3] - u0 * u0 - u1 * u1 - u2 * u2
        if not s > 0.0:
            return j + 1
        ab[j, 0], ab[j, 1], ab[j, 2] = u0, u1, u2
        ab[j, 3] = math.sqrt(s)
        inv[j] = 1.0 / ab[j, 3]
    for j in range(n):                       # U^T z = rhs
        s = rhs[j]
        if j >= 3:
            s -= ab[j, 0] * out[j - 3]
        if j >= 2:
            s -= ab[j, 1] * out[j - 2]
        if j >= 1:
            s -= ab[j, 2] * out[j - 1]
        out[j] = s * inv[j]
    for i in range(n - 1, -1, -1):           # U out = z
        s = out[i]
        if i + 1 < n:
            s -= ab[i + 1, 2] * out[i + 1]
        if i + 2 < n:
            s -= ab[i + 2, 1] * out[i + 2]
        if i + 3 < n:
            s -= ab[i + 3, 0] * out[i + 3]
        out[i] = s * inv[i]
    return 0


@numba.njit(cache=True)
def _assemble(ab, rhs, at, bt, mass, y, v, a, ej, c, q, string, spring, stiffness, force0, k0,
              w, held, nock_y, hinged):
    """The step matrix and right-hand side of one step into ab (by columns, as
    :func:`factor_solve` takes it) and rhs, the nock and the head eliminated (the operations
    of :meth:`fd_model.arrow.newmark.Newmark.step`, in its order)."""
    n, d = ab.shape[0], ab.shape[1] - 1
    for col in range(n):
        for r in range(d):
            ab[col, r] = at[col, r] * ej + bt[col, r]
        ab[col, d] = at[col, d] * ej + (bt[col, d] + c * mass[col])
        rhs[col] = (c * y[col] + q * v[col] + a[col]) * mass[col]
    ab[0, d] += string
    if spring:
        for p in range(4):
            kgw = stiffness * w[p]
            for qq in range(p, 4):
                ab[k0 + qq, d + p - qq] += kgw * w[qq]
        if force0 != 0.0:
            for p in range(4):
                rhs[k0 + p] += force0 * w[p]
    if held:
        for i in range(1, d + 1):
            rhs[i] -= ab[i, d - i] * nock_y
            ab[i, d - i] = 0.0
        ab[0, d] = 1.0
        rhs[0] = nock_y
    if hinged:
        for r in range(d):
            ab[n - 1, r] = 0.0
        ab[n - 1, d] = 1.0
        rhs[n - 1] = 0.0


@numba.njit(cache=True)
def _advance(y, v, a, y1, c, q, dt):
    """The trapezoidal velocities and accelerations at the step's end, in place of y, v, a."""
    for i in range(y.shape[0]):
        a1 = ((y1[i] - y[i]) * c - q * v[i]) - a[i]
        v[i] = (a[i] + a1) * (dt / 2) + v[i]
        a[i] = a1
        y[i] = y1[i]


@numba.njit(cache=True)
def _fingers(y, v, a, y0, v0, a0, finger, at, bt, mass, ej, string, nock_row):
    """With the nock held: its path's velocity and acceleration into v, a; the fingers'
    reaction and their work over the step (the solver's), from the start's y0, v0, a0 and
    reaction ``finger``."""
    d = at.shape[1] - 1
    v[0], a[0] = nock_row[1], nock_row[2]
    internal = 0.0
    axial_part = 0.0
    for i in range(d + 1):                  # row 0 of K_b and K_H1
        internal += bt[i, d - i] * y[i]
        axial_part += at[i, d - i] * y[i]
    new_finger = mass[0] * a[0] + (internal + ej * axial_part + string * y[0])
    m0 = mass[0]
    work = (0.5 * m0 * (v[0] ** 2 - v0**2)
            + 0.5 * ((finger - m0 * a0) + (new_finger - m0 * a[0])) * (y[0] - y0))
    return new_finger, work


@numba.njit(cache=True)
def _record(row, t1, force, finger, y, v, a, e_prev, ej, work, rec_t, rec_y, rec_v, rec_r,
            rec_a0, rec_f, rec_steps):
    """The level at row and the step ending there (row - 1) into the records."""
    rec_t[row], rec_r[row], rec_a0[row], rec_f[row] = t1, force, a[0], finger
    for i in range(y.shape[0]):
        rec_y[row, i] = y[i]
        rec_v[row, i] = v[i]
    rec_steps[row - 1, 0], rec_steps[row - 1, 1], rec_steps[row - 1, 2] = e_prev, ej, work


@numba.njit(cache=True)
def march(t, y, v, a, finger, times, e, k0s, ws, nock, held, string, hinged, mass, bending,
          axial, stiffness, force0, spring, located, sigma, protrusion, low, high, e_start,
          rec_t, rec_y, rec_v, rec_r, rec_a0, rec_f, rec_steps, start):
    """The steps to ``times`` (ends of steps, with E, the contact interpolation (k0, w) and
    the prescribed nock (y, ydot, yddot) at each) from the state at t (y, v, a updated in
    place, ``finger`` its fingers' reaction), recorded into the rows from ``start`` on.
    Returns (steps done, DONE / CROSSED / NOT_DEFINITE, R, y(x_gamma), the fingers' reaction,
    the factorization's info) at the last state reached."""
    n = y.shape[0]
    bt = bending.T.copy()     # by columns: bt[j, d + i - j] = K_b[i, j]
    at = axial.T.copy()
    ab, rhs, y1, inv = np.empty_like(bt), np.empty(n), np.empty(n), np.empty(n)
    force, deflection, e_prev = 0.0, 0.0, e_start
    for j in range(times.shape[0]):
        t1, ej, k0, w = times[j], e[j], k0s[j], ws[j]
        dt = t1 - t
        c, q = 4.0 / (dt * dt), 4.0 / dt
        _assemble(ab, rhs, at, bt, mass, y, v, a, ej, c, q, string, spring, stiffness, force0,
                  k0, w, held, nock[j, 0], hinged)
        info = factor_solve(ab, rhs, y1, inv)
        if info != 0:
            return j, NOT_DEFINITE, force, deflection, finger, info
        new_deflection = 0.0
        for p in range(4):
            new_deflection += w[p] * y1[k0 + p]
        if located:
            delta = sigma * new_deflection + protrusion
            if delta > high or delta < low:       # as the solver's _crossing
                return j, CROSSED, force, deflection, finger, 0
        deflection = new_deflection
        force = 0.0
        if spring:
            force = -stiffness * deflection
            if force0 != 0.0:
                force += force0
        v0, y0, a0 = v[0], y[0], a[0]
        _advance(y, v, a, y1, c, q, dt)
        work = 0.0
        if held:
            finger, work = _fingers(y, v, a, y0, v0, a0, finger, at, bt, mass, ej, string,
                                    nock[j])
        else:
            finger = 0.0
        _record(start + j, t1, force, finger, y, v, a, e_prev, ej, work, rec_t, rec_y, rec_v,
                rec_r, rec_a0, rec_f, rec_steps)
        e_prev, t = ej, t1
    return times.shape[0], DONE, force, deflection, finger, 0
