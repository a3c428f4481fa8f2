"""Regular waves in a tank: a wavemaker paddle and a damping zone (DualSPHysics' ``<wavepaddles>``
and ``<damping>``; Altomare et al. 2017, Coastal Eng. 127, 37-54), both motions of the symplectic
step (``lucy.physics.motion``).

The paddle is a wall box marked ``motion = "paddle"`` (``lucy.geometry``), its rows moved
rigidly with the prescribed stroke of first-order wavemaker theory (Dean & Dalrymple 1991,
sec. 6.2; Biesel 1951): for a wave of height H and period T in water of depth h,

    omega^2 = g k tanh(k h)                                         (dispersion)
    piston: H/S = 2 (cosh 2kh - 1) / (sinh 2kh + 2kh)              (D&D eq. 6.20)
    flap:   H/S = 4 sinh kh (kh sinh kh - cosh kh + 1) / (kh (sinh 2kh + 2kh))   (eq. 6.23)

(S the stroke; a flap's at the still-water level, hinged at the bottom) and the piston's
displacement X(t) = r(t) [S/2 sin(omega t + phase) + S2 sin(2 omega t + 2 phase)], with
Madsen's (1971) second-order term (``waveorder = 2``; Altomare et al. 2017, eq. 4)

    S2 = H^2 / (32 h) (3 cosh kh / sinh^3 kh - 2 / m1),   m1 = H/S (the piston's ratio),

and r(t) = min(t / (ramp T), 1) the ramp-up (DualSPHysics' ``ramp``, in periods). The damping
zone reduces the fluid's velocity after each step (Altomare et al. 2017, eq. 9):

    v <- v (1 - dt redumax s^2),   s = clip((x - limitmin) / (limitmax - limitmin), 0, 1).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numba import njit, prange

from lucy.physics.motion import Motion

if TYPE_CHECKING:
    from lucy.physics.water.spec import DampingConfig, WavemakerConfig

PADDLE_TYPES = ("piston", "flap")


# -- the wave theory ------------------------------------------------------------------------
def wavenumber(period: float, depth: float, g: float = 9.81) -> float:
    """k of omega^2 = g k tanh(k h) (Newton's iteration from Fenton & McKee's 1990 start)."""
    omega = 2.0 * math.pi / period
    k0h = omega * omega * depth / g  # the deep-water k h
    kh = k0h / math.tanh(k0h**0.75) ** (2.0 / 3.0)  # (Fenton & McKee 1990, eq. 2: < 1.5 %)
    for _ in range(50):
        t = math.tanh(kh)
        f = kh * t - k0h
        step = f / (t + kh * (1.0 - t * t))
        kh -= step
        if abs(step) < 1e-15 * kh:
            break
    return kh / depth


def piston_ratio(kh: float) -> float:
    """H/S of a piston (Dean & Dalrymple eq. 6.20): -> 2 deep, -> kh shallow."""
    if kh > 300.0:
        return 2.0
    return 2.0 * (math.cosh(2.0 * kh) - 1.0) / (math.sinh(2.0 * kh) + 2.0 * kh)


def flap_ratio(kh: float) -> float:
    """H/S of a flap hinged at the bottom (Dean & Dalrymple eq. 6.23): -> 2 deep, -> kh/2
    shallow."""
    if kh > 300.0:
        return 2.0 - 2.0 / kh
    s, c = math.sinh(kh), math.cosh(kh)
    return 4.0 * s * (kh * s - c + 1.0) / (kh * (math.sinh(2.0 * kh) + 2.0 * kh))


def madsen_s2(height: float, depth: float, kh: float) -> float:
    """The amplitude of the second-order stroke term (Madsen 1971; Altomare et al. 2017 eq. 4)."""
    return (
        height**2
        / (32.0 * depth)
        * (3.0 * math.cosh(kh) / math.sinh(kh) ** 3 - 2.0 / piston_ratio(kh))
    )


def group_speed(period: float, depth: float, g: float = 9.81) -> tuple[float, float]:
    """(phase speed c = omega / k, group speed c n, n = (1 + 2kh / sinh 2kh) / 2)."""
    k = wavenumber(period, depth, g)
    kh = k * depth
    c = 2.0 * math.pi / period / k
    n = 0.5 * (1.0 + (2.0 * kh / math.sinh(2.0 * kh) if kh < 300.0 else 0.0))
    return c, c * n


# -- the paddle ----------------------------------------------------------------------------
class Wavemaker(Motion):
    """A piston or flap of boundary rows (found by their ParticleIDs), at rest at ``x_rest``."""

    name = "wavemaker"

    def __init__(self, spec: WavemakerConfig, ids: np.ndarray, x_rest: np.ndarray,
                 g: float) -> None:  # fmt: skip
        order = np.argsort(ids)
        self.ids = np.ascontiguousarray(ids[order], dtype=np.int64)
        self.x_rest = np.ascontiguousarray(x_rest[order], dtype=np.float64)
        self.spec = spec
        self.omega = 2.0 * math.pi / spec.waveperiod
        self.k = wavenumber(spec.waveperiod, spec.depth, g)
        kh = self.k * spec.depth
        ratio = piston_ratio(kh) if spec.type == "piston" else flap_ratio(kh)
        self.stroke = spec.waveheight / ratio  # S
        self.s2 = madsen_s2(spec.waveheight, spec.depth, kh) if spec.waveorder == 2 else 0.0
        self.t_ramp = spec.ramp * spec.waveperiod
        self.hinge = np.array([spec.xpos, spec.bottom, 0.0])
        self._rows: tuple[np.ndarray, np.ndarray] | None = None  # (ids array seen, rows)

    def displacement(self, t: float) -> tuple[float, float]:
        """(X, dX/dt) of the piston (the flap's at the still-water level) at time t."""
        w, ph = self.omega, self.spec.phase
        f = 0.5 * self.stroke * math.sin(w * t + ph) + self.s2 * math.sin(2.0 * (w * t + ph))
        df = 0.5 * self.stroke * w * math.cos(w * t + ph) + 2.0 * w * self.s2 * math.cos(
            2.0 * (w * t + ph)
        )
        if self.t_ramp > 0.0 and t < self.t_ramp:
            r = max(t, 0.0) / self.t_ramp
            return r * f, r * df + f / self.t_ramp
        return f, df

    def positions(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(x, v) of the paddle's rows (in ``ids`` order) at time t."""
        X, dX = self.displacement(t)
        x = self.x_rest.copy()
        v = np.zeros_like(x)
        if self.spec.type == "piston":
            x[:, 0] += X
            v[:, 0] = dX
            return x, v
        # flap: the rest rows turned about the hinge by theta, tan theta = X / d at the
        # still-water level, d its height above the hinge
        d = self.spec.depth
        theta = math.atan2(X, d)
        dtheta = dX * d / (d * d + X * X)
        r = self.x_rest - self.hinge
        c, s = math.cos(theta), math.sin(theta)
        rx = r[:, 0] * c + r[:, 1] * s
        ry = -r[:, 0] * s + r[:, 1] * c
        x[:, 0] = self.hinge[0] + rx
        x[:, 1] = self.hinge[1] + ry
        v[:, 0] = dtheta * ry
        v[:, 1] = -dtheta * rx
        return x, v

    def rows(self, sim) -> np.ndarray:
        """The current rows of the paddle's ids (in ``ids`` order; the lists re-sort rows)."""
        ids = sim.particles.ids
        if self._rows is None or self._rows[0] is not ids:
            pos = np.searchsorted(self.ids, ids)
            pos = np.minimum(pos, len(self.ids) - 1)
            hit = np.flatnonzero(self.ids[pos] == ids)
            rows = np.empty(len(self.ids), dtype=np.int64)
            rows[pos[hit]] = hit
            self._rows = (ids, rows)
        return self._rows[1]

    def _set(self, sim, t: float) -> None:
        x, v = self.positions(t)
        rows = self.rows(sim)
        p = sim.particles
        p.x[rows] = x
        p.v[rows] = v

    def predict(self, sim, dt: float) -> None:
        self._set(sim, sim.time + 0.5 * dt)

    def correct(self, sim, dt: float) -> None:
        self._set(sim, sim.time + dt)


# -- the damping zone ----------------------------------------------------------------------
@njit(cache=True, parallel=True)
def damp(x, v, ptype, limitmin, limitmax, redumax, dt):
    """v <- v max(0, 1 - dt redumax s^2), s = clip((x - limitmin)/(limitmax - limitmin), 0, 1),
    of the fluid rows (Altomare et al. 2017, eq. 9)."""
    width = limitmax - limitmin
    for i in prange(x.shape[0]):
        if ptype[i] != 0 or x[i, 0] <= limitmin:
            continue
        s = min((x[i, 0] - limitmin) / width, 1.0)
        f = max(1.0 - dt * redumax * s * s, 0.0)
        for k in range(3):
            v[i, k] *= f


class Damping(Motion):
    """The damping zone, applied to the fluid rows after each corrector."""

    name = "damping"

    def __init__(self, spec: DampingConfig) -> None:
        self.spec = spec

    def correct(self, sim, dt: float) -> None:
        p = sim.particles
        s = self.spec
        damp(p.x, p.v, p.ptype, s.limitmin, s.limitmax, s.redumax, dt)
