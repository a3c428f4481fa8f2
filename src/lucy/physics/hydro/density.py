"""Density, smoothing length and velocity derivatives of the active particles.

grad-h (Springel & Hernquist 2002; Price 2012, sec. 2.4): for each active a solve
    rho_a = sum_b m_b W(r_ab, h_a),  h_a = hfact (m_a / rho_a)^(1/d)     (Price 2012, eqs. 10, 11)
together by Newton-Raphson on f(h) = rho_sum(h) - m_a (hfact/h)^d, with a bisection fallback, and
    Omega_a = 1 - (dh_a/drho_a) sum_b m_b dW_ab(h_a)/dh_a                  (Price 2012, eq. 29)
The same pass gives (Price 2012, eqs. 39, 40, with grad-h)
    div v_a  = -1/(Omega_a rho_a) sum_b m_b v_ab . grad_a W_ab(h_a)
    curl v_a =  1/(Omega_a rho_a) sum_b m_b v_ab x grad_a W_ab(h_a)
and the continuity-equation rate  drho_a/dt = sum_b m_b v_ab . grad_a W_ab(h_a).

Every loop runs over an index array of active particles and writes only their own entries (gather),
so it is race-free and independent of the thread count.
"""

from __future__ import annotations

import functools
import math

import numpy as np
from numba import njit, prange

from lucy.jit import FASTMATH
from lucy.physics.hydro.forces import (
    _ipow,
    compact,
    inverse_periods,
    needs_wrap,
    separation_or_plain,
)
from lucy.physics.kernels import w_dw

MODE_GRADH, MODE_FIXED_H, MODE_CONTINUITY = 0, 1, 2


# flag values
OK, NEED_LIST, NOT_CONVERGED = 0, 1, 2

#: lists that cover more than this many times the kernel's volume ((1 + skin)^d: block steps'
#: skin 0.3 in 3D, 2.2) are compacted to the pairs within the support before the sums
#: (``compacted``); shorter ones (global steps' 0.15, 1.52) are summed whole. 64^3 box, list 88
#: entries for 58 pairs: whole 10% faster; 48^3 Sedov, block steps (129 for 57, ~half the
#: particles iterating twice): compacted 15-30% faster
COMPACT_ABOVE = 1.8

#: compacted: the h-rho iteration keeps the pairs within support (1 + GATHER_MARGIN) h of its
#: first pass, so that a second pass at an h up to that much larger sums them again without
#: walking the list (with block steps ~half the particles need one: their Newton step after the
#: predicted h is > 1e-4 for 47%, > 3e-3 for 0.5% of them, 32^3 Sedov); the extra pairs cost
#: ~3% of the sums
GATHER_MARGIN = 0.01


# rows of the per-chunk scratch of ``_stage`` and ``_sums``
DX, DY, DZ, DU0, DU1, DU2, MB, SMB = 0, 1, 2, 3, 4, 5, 6, 7


@njit(cache=True, inline="always")
def _stage_vm(a, b, t, va0, va1, va2, v, m, sgn, full, equal_m, st):
    # entry t of the scratch: v_a - v_b, m_b (not when ``equal_m``), sgn_b m_b (when ``full``)
    st[DU0, t] = va0 - v[b, 0]
    st[DU1, t] = va1 - v[b, 1]
    st[DU2, t] = va2 - v[b, 2]
    if not equal_m:
        st[MB, t] = m[b]
    if full:
        st[SMB, t] = sgn[b] * (m[a] if equal_m else m[b])


@njit(cache=True, inline="always")
def _stage(a, li, x, v, m, sgn, full, wrap, equal_m, periods, st):
    # x_a - x_b (periodic minimum image when ``wrap``, else plain differences: see
    # ``needs_wrap``), v_a - v_b, m_b (and sgn_b m_b when ``full``) of every entry of a's list
    # view ``li`` (entries unsigned: see lucy.jit), copied to the rows of ``st``, so that the
    # loop of ``_sums`` vectorises; m_b not when ``equal_m`` (every mass m_a: a load and a
    # store less an entry, the pass 15-20% faster, 64^3). The whole list, not the pairs within
    # the support only: those beyond add exact zeros there, a branch-free compaction of the
    # pairs costs more than their sums (64^3 box, list 88 entries for 58 pairs: the pass 10%
    # faster), and every pass of the h iteration sums the same scratch, up to the largest h
    # the list serves
    p0, p1, p2, i0, i1, i2 = periods
    xa0 = x[a, 0]
    xa1 = x[a, 1]
    xa2 = x[a, 2]
    va0 = v[a, 0]
    va1 = v[a, 1]
    va2 = v[a, 2]
    for t in range(li.shape[0]):
        b = li[t]
        dx, dy, dz = separation_or_plain(xa0, xa1, xa2, x, b, wrap, p0, p1, p2, i0, i1, i2)
        st[DX, t] = dx
        st[DY, t] = dy
        st[DZ, t] = dz
        _stage_vm(a, b, t, va0, va1, va2, v, m, sgn, full, equal_m, st)


@njit(cache=True, inline="always")
def _gather(a, r2max, x, li, wrap, periods, st, bb):
    # compacted: the separations of a's whole list (as ``_stage``'s) kept (branch-free
    # compaction into the rows DX, DY, DZ of ``st`` and bb, unsigned) when r^2 < r2max; returns
    # how many (h unread: a row stands in)
    p0, p1, p2, i0, i1, i2 = periods
    sx = st[DX]
    return compact(
        x, sx, a, r2max, li, 0.0, False, wrap, p0, p1, p2, i0, i1, i2, sx, st[DY], st[DZ], bb
    )


@njit(cache=True, inline="always")
def _stage_kept(a, nc, v, m, sgn, full, equal_m, bb, st):
    # compacted: v_a - v_b, m_b (and sgn_b m_b when ``full``) of the nc pairs kept by
    # ``_gather`` to the other rows of ``st`` (staged again before each pass of the h
    # iteration: as fast as once a gather, measured, and the copy is then hot)
    va0 = v[a, 0]
    va1 = v[a, 1]
    va2 = v[a, 2]
    for t in range(nc):
        b = bb[t]
        _stage_vm(a, b, t, va0, va1, va2, v, m, sgn, full, equal_m, st)


@njit(cache=True, inline="always")
def _sums(ha, nc, kid, dim, full, equal_m, ma, st):
    # (sum m w, -sum m (d w + q dw), sum m dw/r v_ab.dx, sum m dw/r (v_ab x dx)_{0,1,2},
    #  sum sgn_b m w) over the nc entries staged by ``_stage`` (those outside the support add
    #  exact zeros: the kernels are truncated powers; the particle itself adds its w(0) and no
    #  velocity terms: dx = 0, dw(0) = 0); the curl and sign sums only when ``full``; every
    #  m_b = ma when ``equal_m``.
    hinv = 1.0 / ha
    rs = 0.0
    drs = 0.0
    s_div = 0.0
    c0 = 0.0
    c1 = 0.0
    c2 = 0.0
    rsg = 0.0
    for t in range(nc):
        dx = st[DX, t]
        dy = st[DY, t]
        dz = st[DZ, t]
        r = math.sqrt(dx * dx + dy * dy + dz * dz)
        rinv = 1.0 / max(r, 1e-300)
        qq = r * hinv
        w, dw = w_dw(kid, qq, dim)
        mbt = ma if equal_m else st[MB, t]
        rs += mbt * w
        drs -= mbt * (dim * w + qq * dw)
        fr = mbt * dw * rinv
        u0 = st[DU0, t]
        u1 = st[DU1, t]
        u2 = st[DU2, t]
        s_div += fr * (u0 * dx + u1 * dy + u2 * dz)
        if full:
            rsg += st[SMB, t] * w
            c0 += fr * (u1 * dz - u2 * dy)
            c1 += fr * (u2 * dx - u0 * dz)
            c2 += fr * (u0 * dy - u1 * dx)
    return rs, drs, s_div, c0, c1, c2, rsg


@njit(cache=True, parallel=True)
def equal_masses(m) -> bool:
    """True when every entry of ``m`` is the same (or there is none)."""
    lo = np.inf
    hi = -np.inf
    for i in prange(m.shape[0]):
        lo = min(lo, m[i])
        hi = max(hi, m[i])
    return not hi > lo


@functools.cache
def _density_compiled(kid: int, mode: int, full: bool, compacted: bool, equal_m: bool):
    # ``density`` compiled with the kernel id, the mode, ``full``, ``compacted`` and
    # ``equal_m`` (closure) constants, so that w_dw inlines branch-free and the pair loop
    # vectorises (a run-time id in the loop blocks that; a run-time ``full`` costs 15% at 64^3
    # on 1 thread, Zen 4); compiled (or loaded from numba's cache, which keys each copy by the
    # constants) on first use of each combination, as in ``forces._pairs_compiled``
    @njit(cache=True, parallel=True, fastmath=FASTMATH)
    def density_kernel(
        active,
        x,
        v,
        m,
        sgn,
        h,
        rho,
        omega,
        divv,
        curlv,
        drho,
        ratio,
        flag,
        span,
        idx,
        lo,
        period,
        hmax,
        dim,
        sigma,
        support,
        hfact,
        tol,
        maxiter,
        maxlen,
    ):
        nact = active.shape[0]
        chunk = 64
        for ic in prange((nact + chunk - 1) // chunk):
            st = np.empty((8 if full else 7, maxlen))  # (row MB unused when equal_m)
            bb = np.empty(maxlen if compacted else 0, dtype=np.uint32)
            periods = inverse_periods(period)
            for ia in range(ic * chunk, min(nact, (ic + 1) * chunk)):
                # density, h, Omega and the velocity derivatives of a (st: scratch)
                a = active[ia]
                ha = h[a]
                flag[a] = OK
                ma = m[a]
                hlo = 0.0
                hhi = np.inf
                converged = mode != MODE_GRADH
                li = idx[span[a, 0] : span[a, 1]]
                nc = li.shape[0]
                # every h of the iteration is <= max(h_a, hmax_a) (it stops at hmax_a): the
                # plain differences serve them all when a is that support from the walls
                wrap = needs_wrap(x, a, lo, period, support * max(ha, hmax[a]))
                if not compacted:
                    if wrap:
                        _stage(a, li, x, v, m, sgn, full, True, equal_m, periods, st)
                    else:
                        _stage(a, li, x, v, m, sgn, full, False, equal_m, periods, st)
                # compacted: the pairs kept serve every h up to hkept: most iterations need only
                # the sums again (the Newton steps after a predicted h are mostly < 1e-2)
                hkept = -1.0
                # one call site of _sums (it is inlined): the other modes leave after one pass
                for _ in range(maxiter if mode == MODE_GRADH else 1):
                    if compacted:
                        if ha > hkept:
                            hkept = ha * (1.0 + GATHER_MARGIN) if mode == MODE_GRADH else ha
                            r2 = (support * hkept) ** 2
                            if wrap:
                                nc = _gather(a, r2, x, li, True, periods, st, bb)
                            else:
                                nc = _gather(a, r2, x, li, False, periods, st, bb)
                        _stage_kept(a, nc, v, m, sgn, full, equal_m, bb, st)
                    sums = _sums(ha, nc, kid, dim, full, equal_m, ma, st)
                    if mode != MODE_GRADH:
                        break
                    # (integer powers by multiplication: with pow() the pass 2-8% slower)
                    hinv = 1.0 / ha
                    hd = sigma * _ipow(hinv, dim)
                    rs = sums[0] * hd
                    drs = sums[1] * hd * hinv  # d rho_sum / dh
                    rh = ma * _ipow(hfact * hinv, dim)
                    f = rs - rh
                    # |rho_sum - rho_h| < d tol rho_h: h within tol (relative) of the root, as
                    # d rho_h / rho_h = -d dh / h (Phantom's tolh convention)
                    if abs(f) < dim * tol * rh:
                        converged = True
                        break
                    df = drs + dim * rh * hinv
                    if f < 0.0:
                        hlo = ha
                    else:
                        hhi = ha
                    hnew = ha - f / df if df > 0.0 else -1.0
                    if not (hnew > hlo and hnew < hhi):
                        # Newton left the bracket: bisect, or expand while no upper bound is known
                        hnew = 0.5 * (hlo + hhi) if hhi < np.inf else 2.0 * ha
                    if hnew > hmax[a]:
                        if ha >= hmax[a]:
                            flag[a] = NEED_LIST
                            break
                        hnew = hmax[a]
                    ha = hnew
                if not converged and flag[a] == OK:
                    flag[a] = NOT_CONVERGED
                h[a] = ha
                hinv = 1.0 / ha
                hd = sigma * _ipow(hinv, dim)
                g = hd * hinv  # sigma h^-(d+1): dW/dr = g dw
                if mode == MODE_CONTINUITY:
                    om = 1.0
                    rhoa = rho[a]
                else:
                    rhoa = sums[0] * hd
                    if mode == MODE_GRADH:
                        # Omega = 1 + h/(d rho) sum_b m_b dW_ab/dh   (dh/drho = -h/(d rho))
                        om = 1.0 + ha / (dim * rhoa) * (sums[1] * g)
                    else:
                        om = 1.0
                    rho[a] = rhoa
                omega[a] = om
                drho[a] = g * sums[2]
                inv = g / (om * rhoa)
                divv[a] = -inv * sums[2]
                curlv[a, 0] = inv * sums[3]
                curlv[a, 1] = inv * sums[4]
                curlv[a, 2] = inv * sums[5]
                ratio[a] = sums[6] * hd / rhoa if full else 1.0

    return density_kernel


def density(
    active,
    x,
    v,
    m,
    sgn,
    h,
    rho,
    omega,
    divv,
    curlv,
    drho,
    ratio,
    flag,
    span,
    idx,
    lo,
    period,
    hmax,
    kid,
    dim,
    sigma,
    support,
    hfact,
    tol,
    maxiter,
    mode,
    full,
    maxlen,
    compacted: bool = False,
    equal_m: bool | None = None,
) -> None:
    """Density, Omega, div v, curl v and drho/dt of the particles in ``active``.

    ``x``, ``v`` (N, 3) and ``m`` (N,): positions, velocities and masses (at least every row
    the lists of the active particles reach, read as they are); ``maxlen`` >= the longest list.
    With ``full`` False, curl v and ``ratio`` are not computed (set to 0 and 1).

    mode: MODE_GRADH iterates h_a (updated in place) until |rho_sum(h_a) - m_a (hfact/h_a)^d| <
    d tol rho (h within the relative tolerance tol of the h-rho relation), MODE_FIXED_H sums
    with the given h
    (Omega = 1); MODE_CONTINUITY keeps the evolved rho and computes only the velocity derivatives
    and drho/dt. Every pass also accumulates the velocity derivatives, so a particle whose first
    guess of h already satisfies the tolerance costs one pass over its neighbours.
    ``ratio[a]`` = (1/rho_a) sum_b sgn_b m_b W_ab (Cullen & Dehnen 2010, eq. 17, with
    sgn_b = sign of div v_b, or zeros when unused).
    ``lo``: the box's lower corner (positions lie in [lo, lo + period) on periodic axes).
    hmax[a] is the largest h the neighbour list of a can serve. flag[a] is set to NEED_LIST when
    h_a would have to exceed it, NOT_CONVERGED when the iteration failed, OK otherwise.
    ``compacted``: sum the pairs within the support only (see COMPACT_ABOVE), else every
    entry of the lists (the same sums, to round-off). Equal masses (``equal_masses``) are not
    read per neighbour (the same sums); ``equal_m``: whether they are, when known (a pass
    over ``m`` otherwise).
    """
    if equal_m is None:
        equal_m = equal_masses(m)
    _density_compiled(int(kid), int(mode), bool(full), bool(compacted), bool(equal_m))(
        active,
        x,
        v,
        m,
        sgn,
        h,
        rho,
        omega,
        divv,
        curlv,
        drho,
        ratio,
        flag,
        span,
        idx.view(np.uint32),
        lo,
        period,
        hmax,
        dim,
        sigma,
        support,
        hfact,
        tol,
        maxiter,
        maxlen,
    )
