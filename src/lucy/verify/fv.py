"""A second-order finite-volume solver for the 2D Euler equations (reference solutions only).

MUSCL-Hancock (van Leer 1984; Toro 2009, *Riemann Solvers and Numerical Methods for Fluid
Dynamics*, 3rd ed., sec. 14.4): piecewise-linear primitive variables limited by the monotonised
central limiter (van Leer 1977), a half-step predictor in primitive form (Toro eq. 14.37 with
the primitive Jacobian of sec. 3.2.3), and the HLLC approximate Riemann solver (Toro, Spruce &
Speares 1994; Toro 2009 sec. 10.4-10.6) with Davis (1988) wave-speed estimates. The two
directions are split (Strang 1968), alternating x-y and y-x order between steps, which keeps the
scheme second order in time. Periodic boundaries on both axes; ideal gas of index gamma.

It exists to make the Kelvin-Helmholtz reference curve of the verification battery
(``python -m lucy.verify.kh_reference``) and is verified against the exact Riemann solver
(``tests/test_verify.py``). Arrays are [4, ny, nx] of conserved (rho, rho v_x, rho v_y, E),
E = P / (gamma - 1) + rho |v|^2 / 2; units are those of the initial state.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numba import njit, prange


@njit(cache=True, inline="always")
def _mc(a: float, b: float) -> float:
    """Monotonised central slope (van Leer 1977): minmod(2a, (a + b)/2, 2b)."""
    if a * b <= 0.0:
        return 0.0
    c = 0.5 * (a + b)
    if a > 0.0:
        return min(2.0 * a, c, 2.0 * b)
    return max(2.0 * a, c, 2.0 * b)


@njit(cache=True, inline="always")
def _hllc(rl, ul, vl, pl, rr, ur, vr, pr, g):
    """HLLC flux (mass, normal momentum, transverse momentum, energy) between two primitive
    states (Toro 2009, eqs. 10.37-10.39, 10.71), Davis (1988) wave speeds S_L, S_R."""
    cl = math.sqrt(g * pl / rl)
    cr = math.sqrt(g * pr / rr)
    el = pl / (g - 1.0) + 0.5 * rl * (ul * ul + vl * vl)
    er = pr / (g - 1.0) + 0.5 * rr * (ur * ur + vr * vr)
    sl = min(ul - cl, ur - cr)
    sr = max(ul + cl, ur + cr)
    if sl >= 0.0:
        return rl * ul, rl * ul * ul + pl, rl * ul * vl, (el + pl) * ul
    if sr <= 0.0:
        return rr * ur, rr * ur * ur + pr, rr * ur * vr, (er + pr) * ur
    # contact speed S* (Toro eq. 10.37)
    ss = (pr - pl + rl * ul * (sl - ul) - rr * ur * (sr - ur)) / (rl * (sl - ul) - rr * (sr - ur))
    if ss >= 0.0:
        f = rl * (sl - ul) / (sl - ss)  # star state U*_L (Toro eq. 10.39)
        s0 = f
        s1 = f * ss
        s2 = f * vl
        s3 = f * (el / rl + (ss - ul) * (ss + pl / (rl * (sl - ul))))
        return (
            rl * ul + sl * (s0 - rl),
            rl * ul * ul + pl + sl * (s1 - rl * ul),
            rl * ul * vl + sl * (s2 - rl * vl),
            (el + pl) * ul + sl * (s3 - el),
        )
    f = rr * (sr - ur) / (sr - ss)  # U*_R
    s0 = f
    s1 = f * ss
    s2 = f * vr
    s3 = f * (er / rr + (ss - ur) * (ss + pr / (rr * (sr - ur))))
    return (
        rr * ur + sr * (s0 - rr),
        rr * ur * ur + pr + sr * (s1 - rr * ur),
        rr * ur * vr + sr * (s2 - rr * vr),
        (er + pr) * ur + sr * (s3 - er),
    )


@njit(cache=True)
def _sweep_line(q, dtdx, g, w, dw, fl):
    """One MUSCL-Hancock step along a periodic line. q[4, n]: conserved (rho, m_normal,
    m_transverse, E), updated in place; w, dw [4, n], fl [4, n]: work arrays."""
    n = q.shape[1]
    for i in range(n):
        r = q[0, i]
        u = q[1, i] / r
        v = q[2, i] / r
        w[0, i] = r
        w[1, i] = u
        w[2, i] = v
        w[3, i] = (g - 1.0) * (q[3, i] - 0.5 * r * (u * u + v * v))
    for i in range(n):
        im = i - 1 if i > 0 else n - 1
        ip = i + 1 if i < n - 1 else 0
        for k in range(4):
            dw[k, i] = _mc(w[k, i] - w[k, im], w[k, ip] - w[k, i])
    # Hancock predictor: w_bar = w - dt/(2 dx) A(w) dw (primitive Jacobian, Toro sec. 14.4)
    for i in range(n):
        r, u, v, p = w[0, i], w[1, i], w[2, i], w[3, i]
        dr, du, dv, dp = dw[0, i], dw[1, i], dw[2, i], dw[3, i]
        h = 0.5 * dtdx
        rb = r - h * (u * dr + r * du)
        ub = u - h * (u * du + dp / r)
        vb = v - h * (u * dv)
        pb = p - h * (g * p * du + u * dp)
        if rb - 0.5 * abs(dr) <= 0.0 or pb - 0.5 * abs(dp) <= 0.0:
            # first order in this cell (keeps the face states positive)
            rb, ub, vb, pb = r, u, v, p
            dw[0, i] = 0.0
            dw[1, i] = 0.0
            dw[2, i] = 0.0
            dw[3, i] = 0.0
        # store the predicted centre state in place of w
        w[0, i] = rb
        w[1, i] = ub
        w[2, i] = vb
        w[3, i] = pb
    for i in range(n):  # flux through face i + 1/2
        ip = i + 1 if i < n - 1 else 0
        f0, f1, f2, f3 = _hllc(
            w[0, i] + 0.5 * dw[0, i],
            w[1, i] + 0.5 * dw[1, i],
            w[2, i] + 0.5 * dw[2, i],
            w[3, i] + 0.5 * dw[3, i],
            w[0, ip] - 0.5 * dw[0, ip],
            w[1, ip] - 0.5 * dw[1, ip],
            w[2, ip] - 0.5 * dw[2, ip],
            w[3, ip] - 0.5 * dw[3, ip],
            g,
        )
        fl[0, i] = f0
        fl[1, i] = f1
        fl[2, i] = f2
        fl[3, i] = f3
    for i in range(n):
        im = i - 1 if i > 0 else n - 1
        for k in range(4):
            q[k, i] -= dtdx * (fl[k, i] - fl[k, im])


@njit(cache=True, parallel=True)
def sweep_x(U, dtdx, g):
    """MUSCL-Hancock step along x for every row of U[4, ny, nx] (in place)."""
    ny, nx = U.shape[1], U.shape[2]
    for j in prange(ny):
        q = np.empty((4, nx))
        w = np.empty((4, nx))
        dw = np.empty((4, nx))
        fl = np.empty((4, nx))
        for i in range(nx):
            q[0, i] = U[0, j, i]
            q[1, i] = U[1, j, i]
            q[2, i] = U[2, j, i]
            q[3, i] = U[3, j, i]
        _sweep_line(q, dtdx, g, w, dw, fl)
        for i in range(nx):
            for k in range(4):
                U[k, j, i] = q[k, i]


@njit(cache=True, parallel=True)
def sweep_y(U, dtdy, g):
    """MUSCL-Hancock step along y for every column of U[4, ny, nx] (in place)."""
    ny, nx = U.shape[1], U.shape[2]
    for i in prange(nx):
        q = np.empty((4, ny))
        w = np.empty((4, ny))
        dw = np.empty((4, ny))
        fl = np.empty((4, ny))
        for j in range(ny):
            q[0, j] = U[0, j, i]
            q[1, j] = U[2, j, i]  # normal momentum: rho v_y
            q[2, j] = U[1, j, i]
            q[3, j] = U[3, j, i]
        _sweep_line(q, dtdy, g, w, dw, fl)
        for j in range(ny):
            U[0, j, i] = q[0, j]
            U[2, j, i] = q[1, j]
            U[1, j, i] = q[2, j]
            U[3, j, i] = q[3, j]


@njit(cache=True, parallel=True)
def max_speeds(U, g):
    """max(|v_x| + c) and max(|v_y| + c) over the grid [L/T]."""
    ny, nx = U.shape[1], U.shape[2]
    sx = np.zeros(ny)
    sy = np.zeros(ny)
    for j in prange(ny):
        ax = 0.0
        ay = 0.0
        for i in range(nx):
            r = U[0, j, i]
            u = U[1, j, i] / r
            v = U[2, j, i] / r
            p = (g - 1.0) * (U[3, j, i] - 0.5 * r * (u * u + v * v))
            c = math.sqrt(g * max(p, 0.0) / r)
            ax = max(ax, abs(u) + c)
            ay = max(ay, abs(v) + c)
        sx[j] = ax
        sy[j] = ay
    return sx.max(), sy.max()


def conserved(rho, vx, vy, P, gamma: float) -> np.ndarray:
    """U[4, ny, nx] from primitive fields [ny, nx]."""
    return np.ascontiguousarray(
        np.stack([rho, rho * vx, rho * vy, P / (gamma - 1.0) + 0.5 * rho * (vx**2 + vy**2)])
    )


def primitives(U: np.ndarray, gamma: float):
    """(rho, v_x, v_y, P) from U[4, ny, nx]."""
    rho = U[0]
    vx = U[1] / rho
    vy = U[2] / rho
    P = (gamma - 1.0) * (U[3] - 0.5 * rho * (vx**2 + vy**2))
    return rho, vx, vy, P


def evolve(
    U: np.ndarray,
    dx: float,
    dy: float,
    gamma: float,
    times,
    callback: Callable[[float, np.ndarray], None] | None = None,
    cfl: float = 0.8,
) -> np.ndarray:
    """Advance U (in place) through the increasing output ``times``, landing on each exactly and
    calling ``callback(t, U)`` there; dt = cfl min(dx / max(|v_x| + c), dy / max(|v_y| + c)).
    A 1D problem is a grid with ny = 1 (the y sweep is then skipped)."""
    t = 0.0
    order = 0
    for t_out in times:
        while t < t_out * (1 - 1e-13):
            ax, ay = max_speeds(U, gamma)
            dt = cfl * min(dx / ax, dy / ay if U.shape[1] > 1 else math.inf)
            dt = min(dt, t_out - t)
            if order == 0:
                sweep_x(U, dt / dx, gamma)
                if U.shape[1] > 1:
                    sweep_y(U, dt / dy, gamma)
            else:
                if U.shape[1] > 1:
                    sweep_y(U, dt / dy, gamma)
                sweep_x(U, dt / dx, gamma)
            order ^= 1
            t += dt
            if not np.isfinite(U[0, 0, 0]):
                raise FloatingPointError(f"finite-volume solver: non-finite state at t = {t}")
        t = float(t_out)
        if callback is not None:
            callback(t, U)
    return U
