"""Equations of state: pressure and sound speed from density and specific internal energy."""

from __future__ import annotations

import math

from numba import njit, prange

IDEAL, ISOTHERMAL = 0, 1
EOS_NAMES = {"ideal": IDEAL, "isothermal": ISOTHERMAL}


@njit(cache=True, parallel=True)
def eos(active, rho, u, P, cs, kind, gamma, c_iso):
    """P and c_s of the particles in ``active``.

    ideal:      P = (gamma - 1) rho u,  c_s = sqrt(gamma P / rho)
    isothermal: P = c_s^2 rho,          c_s = c_iso
    """
    for ia in prange(active.shape[0]):
        a = active[ia]
        if kind == IDEAL:
            p = (gamma - 1.0) * rho[a] * u[a]
            P[a] = p
            cs[a] = math.sqrt(gamma * p / rho[a]) if rho[a] > 0.0 and p > 0.0 else 0.0
        else:
            P[a] = c_iso * c_iso * rho[a]
            cs[a] = c_iso
