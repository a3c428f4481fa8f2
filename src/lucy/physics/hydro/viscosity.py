"""Viscosity switches: per-particle factors that scale the artificial viscosity."""

from __future__ import annotations

import math

from numba import njit, prange


@njit(cache=True, parallel=True)
def balsara_factors(active, divv, curlv, cs, h, out):
    """Balsara (1995) factor f_a = |div v| / (|div v| + |curl v| + 1e-4 c_a / h_a)."""
    for ia in prange(active.shape[0]):
        a = active[ia]
        d = abs(divv[a])
        c = math.sqrt(curlv[a, 0] ** 2 + curlv[a, 1] ** 2 + curlv[a, 2] ** 2)
        den = d + c + 1e-4 * cs[a] / h[a]
        out[a] = d / den if den > 0.0 else 1.0


@njit(cache=True, parallel=True)
def cullen_dehnen(active, divv, ddivv, curlv, ratio, cs, h, alpha, dt, alpha_min, alpha_max, decay):
    """Cullen & Dehnen (2010) switch, in place on ``alpha``:
        A_a = xi_a max(-d(div v_a)/dt, 0)                                    (CD10, eq. 13)
        xi_a = |2 (1 - R_a)^4 div v_a|^2 / (|2 (1 - R_a)^4 div v_a|^2 + |curl v_a|^2)
                                                                    (CD10, eq. 18, curl form)
        alpha_loc = alpha_max h^2 A / (c^2 + h^2 A)                          (CD10, eq. 14)
    alpha rises to alpha_loc at once and otherwise decays towards it on tau = h / (decay c):
    alpha <- alpha_loc + (alpha - alpha_loc) exp(-dt_a / tau), dt_a = dt[a] the time since a's
    last update; kept in [alpha_min, alpha_max]."""
    for ia in prange(active.shape[0]):
        a = active[ia]
        d = divv[a]
        f = 1.0 - ratio[a]
        lim = 2.0 * f * f * f * f * d
        c2 = curlv[a, 0] ** 2 + curlv[a, 1] ** 2 + curlv[a, 2] ** 2
        den = lim * lim + c2
        xi = lim * lim / den if den > 0.0 else 0.0
        A = xi * max(-ddivv[a], 0.0)
        ha = h[a]
        ca = cs[a]
        h2A = ha * ha * A
        den = ca * ca + h2A
        aloc = alpha_max * h2A / den if den > 0.0 else 0.0
        al = alpha[a]
        if aloc >= al:
            al = aloc
        elif ca > 0.0:
            tau = ha / (decay * ca)
            al = aloc + (al - aloc) * math.exp(-dt[a] / tau)
        alpha[a] = min(max(al, alpha_min), alpha_max)


@njit(cache=True, parallel=True)
def morris_monaghan(active, divv, cs, h, alpha, dt, alpha_min, alpha_max, decay):
    """Morris & Monaghan (1997) switch, in place on ``alpha``:
        d alpha/dt = -(alpha - alpha_min)/tau + max(-div v, 0) (alpha_max - alpha),
        tau = h / (decay c),
    integrated implicitly over dt[a], the time since a's last update (backward Euler:
    unconditionally stable, stays in bounds)."""
    for ia in prange(active.shape[0]):
        a = active[ia]
        ca = cs[a]
        inv_tau = decay * ca / h[a]
        src = max(-divv[a], 0.0)
        al = (alpha[a] + dt[a] * (alpha_min * inv_tau + src * alpha_max)) / (
            1.0 + dt[a] * (inv_tau + src)
        )
        alpha[a] = min(max(al, alpha_min), alpha_max)
