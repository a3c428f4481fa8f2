"""Gravitational softening by the SPH kernel (Price & Monaghan 2007, MNRAS 374, 1347, sec. 2).

A particle of mass m is a kernel-shaped mass distribution rho(r) = m W(r, h) (3D, lucy's
normalisation, ``lucy.physics.kernels``: W = sigma/h^3 w(q), q = r/h, support q < R). Its mass
inside r is m mfrac(q), mfrac(q) = 4 pi sigma int_0^q x^2 w(x) dx (= 1 for q >= R), and

    force       a(r)   = -G m fsoft(q) / h^2 r_hat,   fsoft(q)  = mfrac(q) / q^2   (Gauss)
    potential   phi(r) = -G m phisoft(q) / h,         phisoft(q) = mfrac(q)/q + 4 pi sigma
                                                                   int_q^R x w(x) dx
    d phi / d h        = +G m dphidh(q) / h^2,        dphidh(q) = phisoft - q fsoft
                                                                = 4 pi sigma int_q^R x w(x) dx

(Price & Monaghan 2007, sec. 2; outside the support fsoft = 1/q^2, phisoft = 1/q, dphidh = 0:
Newton). The pair loops use ``gsoft(q) = fsoft(q)/q = mfrac/q^3``, so that
a_a = -G m_b gsoft(r/h)/h^3 (x_a - x_b) needs no division by r. dphidh gives the grad-h term of
PM07, zeta_a = (dh_a/drho_a) sum_b m_b d phi(r_ab, h_a)/dh_a, with their kernel potential
phi(r, h) = -phisoft(r/h)/h per unit G m, so d phi/dh = dphidh(r/h)/h^2.

Every kernel of lucy is a sum of truncated powers, w(q) = sum_k c_k (a_k - q)_+^n_k (the B-splines
by definition; Wendland's (1 - s)^n p(s), s = q/2, expanded in powers of (1 - s) = (2 - q)/2), so
on each interval between knots mfrac, phisoft, dphidh are polynomials in q plus one term in 1/q^3
(gsoft) or 1/q (phisoft). The coefficients are computed here exactly (rational arithmetic: 4 pi
sigma is rational for all six kernels) at import, and the njit functions evaluate all pieces by
Horner and select one (branch-free: selects, no jumps, so the pair loops vectorise).
"""

from __future__ import annotations

import functools
from fractions import Fraction as F

import numpy as np
from numba import njit

from lucy.physics.kernels import (
    CUBIC,
    KERNELS,
    QUARTIC,
    QUINTIC,
    SUPPORT,
    WENDLAND_C2,
    WENDLAND_C4,
    canonical_name,
)

# ---------------------------------------------------------------------------------------------
# exact piecewise coefficients (Python, at import)

#: 4 pi sigma_3D of each kernel (lucy.physics.kernels.NORM[:, 2] times 4 pi), exact
_FOUR_PI_SIGMA = [F(4), F(1, 5), F(1, 30), F(21, 4), F(495, 64), F(1365, 128)]

#: Wendland psi_{4,k}(s) = (1 - s)^n p(s) (Dehnen & Aly 2012, Table 1): (n, p ascending)
_WENDLAND = {
    WENDLAND_C2: (4, [F(1), F(4)]),
    WENDLAND_C4: (6, [F(1), F(6), F(35, 3)]),
    5: (8, [F(1), F(8), F(25), F(32)]),
}


def _pmul(p, r):
    out = [F(0)] * (len(p) + len(r) - 1)
    for i, a in enumerate(p):
        for j, b in enumerate(r):
            out[i + j] += a * b
    return out


def _padd(p, r):
    n = max(len(p), len(r))
    return [
        a + b for a, b in zip(p + [F(0)] * (n - len(p)), r + [F(0)] * (n - len(r)), strict=True)
    ]


def _ppow(p, n):
    out = [F(1)]
    for _ in range(n):
        out = _pmul(out, p)
    return out


def _truncated_powers(kid: int) -> list[tuple[F, F, int]]:
    """w(q) = sum c (a - q)_+^n as [(c, a, n)] (Price 2012, eqs. 6-8; Dehnen & Aly 2012)."""
    if kid == CUBIC:
        return [(F(1, 4), F(2), 3), (F(-1), F(1), 3)]
    if kid == QUARTIC:
        return [(F(1), F(5, 2), 4), (F(-5), F(3, 2), 4), (F(10), F(1, 2), 4)]
    if kid == QUINTIC:
        return [(F(1), F(3), 5), (F(-6), F(2), 5), (F(15), F(1), 5)]
    n, p = _WENDLAND[kid]
    # p(s) with s = 1 - t, then t^(n+j) = ((2 - q)/2)^(n+j)
    pt = [F(0)] * len(p)
    for i, c in enumerate(p):
        for j, b in enumerate(_ppow([F(1), F(-1)], i)):
            pt[j] += c * b
    return [(e / F(2) ** (n + j), F(2), n + j) for j, e in enumerate(pt) if e != 0]


def _antider(p, shift):
    """int x^shift p(x) dx as an ascending polynomial (no constant)."""
    out = [F(0)] * (len(p) + shift + 1)
    for j, c in enumerate(p):
        out[j + shift + 1] = c / (j + shift + 1)
    return out


def _peval(p, x):
    v = F(0)
    for c in reversed(p):
        v = v * x + c
    return v


def _pieces(kid: int):
    """Knots and, per piece, the polynomial parts and 1/q^k coefficients of gsoft, phisoft, dphidh.

    Returns (knots, g, p, d) with g[i] = (C3, poly) meaning gsoft = C3/q^3 + poly(q) on piece i,
    p[i] = (C1, poly): phisoft = C1/q + poly(q), d[i] = (0, poly): dphidh = poly(q).
    """
    terms = _truncated_powers(kid)
    R = F(SUPPORT[kid]).limit_denominator(8)
    knots = sorted({a for _, a, _ in terms if a < R}) + [R]
    edges = [F(0)] + knots
    k4 = _FOUR_PI_SIGMA[kid]
    wp = []  # w on each piece, ascending in q
    for i in range(len(knots)):
        poly = [F(0)]
        for c, a, n in terms:
            if a > edges[i]:  # (a - q)^n is live on [edges[i], edges[i+1])
                poly = _padd(poly, [c * b for b in _ppow([a, F(-1)], n)])
        wp.append(poly)
    # mass fraction: M_i(q) = mfrac(edge_i) + 4 pi sigma int_{edge_i}^q x^2 w_i
    m_at, g, p, d = F(0), [], [], []
    outer = []  # 4 pi sigma int_{edge_{i+1}}^R x w dx
    shell = [
        k4 * (_peval(_antider(w, 1), edges[i + 1]) - _peval(_antider(w, 1), edges[i]))
        for i, w in enumerate(wp)
    ]
    for i in range(len(wp)):
        outer.append(sum(shell[i + 1 :], F(0)))
    for i, w in enumerate(wp):
        a2 = [k4 * c for c in _antider(w, 2)]  # powers >= 3
        const = m_at - _peval(a2, edges[i])
        # gsoft = M/q^3
        g.append((const, a2[3:]))
        # dphidh = 4 pi sigma int_q^R x w = outer_i + 4 pi sigma (A1(edge_{i+1}) - A1(q))
        a1 = [k4 * c for c in _antider(w, 1)]  # powers >= 2
        dpoly = [-c for c in a1]
        dpoly[0] = outer[i] + _peval(a1, edges[i + 1])
        d.append((F(0), dpoly))
        # phisoft = M/q + dphidh
        p.append((const, _padd(dpoly, [F(0), F(0)] + a2[3:])))
        m_at = const + _peval(a2, edges[i + 1])
    assert m_at == 1, (kid, m_at)  # normalisation, exactly
    return knots, g, p, d


def _as_tuples(knots, parts):
    """Three pieces (padded by repeating the last), polynomials descending, common length."""
    n = max(len(poly) for _, poly in parts)
    rows = [
        (float(c), tuple(float(x) for x in reversed(poly + [F(0)] * (n - len(poly)))))
        for c, poly in parts
    ]
    rows += [rows[-1]] * (3 - len(rows))
    k = [float(x) for x in knots[:-1]]
    k += [float(knots[-1])] * (2 - len(k))
    return (k[0], k[1]), tuple(rows)


def _tables(kid: int):
    knots, g, p, d = _pieces(kid)
    kk, tg = _as_tuples(knots, g)
    _, tp = _as_tuples(knots, p)
    _, td = _as_tuples(knots, d)
    return kk, float(SUPPORT[kid]), tg, tp, td


#: per kernel id: (knots (k1, k2) padded with R, R, gsoft, phisoft, dphidh pieces), each piece
#: (coefficient of the inverse power, polynomial coefficients descending); the hot loops take
#: one kernel's entry as closure constants (``TABLES[kid]``), so only its code is compiled
TABLES = tuple(_tables(k) for k in range(6))


# ---------------------------------------------------------------------------------------------
# njit evaluation


@njit(cache=True, inline="always", error_model="numpy")
def _horner(c, q):
    v = 0.0
    for a in c:
        v = v * q + a
    return v


@njit(cache=True, inline="always", error_model="numpy")
def _select(q, qinv, k, R, t, outside):
    """Piece 0 (no inverse power: finite at q = 0), 1, 2 or outside (q >= R), by selects."""
    v0 = _horner(t[0][1], q)
    v1 = _horner(t[1][1], q) + t[1][0] * qinv
    v2 = _horner(t[2][1], q) + t[2][0] * qinv
    v = v0 if q < k[0] else (v1 if q < k[1] else v2)
    return v if q < R else outside


@njit(cache=True, inline="always", error_model="numpy")
def g_of(q, tab):
    """gsoft(q) = mfrac(q)/q^3 of the kernel whose ``TABLES`` entry is tab."""
    qi = 1.0 / q
    qi3 = qi * qi * qi
    return _select(q, qi3, tab[0], tab[1], tab[2], qi3)


@njit(cache=True, inline="always", error_model="numpy")
def phi_of(q, tab):
    """phisoft(q) of the kernel whose ``TABLES`` entry is tab."""
    qi = 1.0 / q
    return _select(q, qi, tab[0], tab[1], tab[3], qi)


@njit(cache=True, inline="always", error_model="numpy")
def dphidh_of(q, tab):
    """dphidh(q) of the kernel whose ``TABLES`` entry is tab."""
    return _select(q, 0.0, tab[0], tab[1], tab[4], 0.0)


@functools.cache
def _compiled(kid: int):
    """gsoft, fsoft, phisoft, dphidh of kernel ``kid`` (closure constant), scalar njit."""
    tab = TABLES[kid]

    def gsoft(q):
        """mfrac(q)/q^3: a_a = -G m gsoft(r/h)/h^3 (x_a - x_b); 1/q^3 for q >= R, finite at 0."""
        return g_of(q, tab)

    def fsoft(q):
        """mfrac(q)/q^2: |a| = G m fsoft(r/h)/h^2; 1/q^2 for q >= R."""
        return g_of(q, tab) * q

    def phisoft(q):
        """phi = -G m phisoft(r/h)/h (phisoft > 0; 1/q for q >= R; phisoft(0) finite)."""
        return phi_of(q, tab)

    def dphidh(q):
        """d phi/dh = +G m dphidh(r/h)/h^2 = 4 pi sigma int_q^R x w dx (0 for q >= R)."""
        return dphidh_of(q, tab)

    # (writes into its arguments and returns nothing: numba 0.68 loads a cached closure's
    # array boxing wrongly when several copies of it share one cache, "'descr' is NULL")
    def arrays(q, g, f, p, d):
        for i in range(q.size):
            g[i] = g_of(q[i], tab)
            f[i] = g[i] * q[i]
            p[i] = phi_of(q[i], tab)
            d[i] = dphidh_of(q[i], tab)

    out = []
    for f in (gsoft, fsoft, phisoft, dphidh, arrays):  # a cache entry per kernel
        f.__qualname__ = f"{f.__name__}_{kid}"
        inline = "never" if f is arrays else "always"
        out.append(njit(cache=True, inline=inline, error_model="numpy")(f))
    return tuple(out)


def functions(kernel: str):
    """(gsoft, fsoft, phisoft, dphidh) of ``kernel``: scalar njit functions of q = r/h."""
    return _compiled(KERNELS[canonical_name(kernel)])[:4]


def evaluate(kernel: str, q) -> dict[str, np.ndarray]:
    """gsoft, fsoft, phisoft, dphidh of ``kernel`` at the array q (for tests and plots)."""
    qa = np.ascontiguousarray(q, dtype=np.float64).ravel()
    g, f, p, d = (np.empty_like(qa) for _ in range(4))
    _compiled(KERNELS[canonical_name(kernel)])[4](qa, g, f, p, d)
    shape = np.shape(q)
    return {
        "gsoft": g.reshape(shape),
        "fsoft": f.reshape(shape),
        "phisoft": p.reshape(shape),
        "dphidh": d.reshape(shape),
    }
