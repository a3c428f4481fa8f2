"""External forces (``[external]``): a constant body force and a softened point mass.

    a = g + a_pm,   a_pm = -G M (x - x_M) / (|x - x_M|^2 + eps^2)^(3/2)
    phi = -g . x - G M / sqrt(|x - x_M|^2 + eps^2)

(Plummer softening of the point mass; e.g. Binney & Tremaine 2008, eq. 2.44a.) Not pair-wise:
with block steps each particle is kicked with its own leapfrog weights. Its timestep criterion
is that of an orbit about the point mass, dt = C_force sqrt(r_s^3 / (G M)), r_s^2 = r^2 + eps^2
(a twentieth of an orbit at C_force = 0.25; cf. Phantom's dtextforce, Price et al. 2018 §2.8).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from lucy.physics.modules import ForceModule


@dataclass(frozen=True)
class ExternalParams:
    gravity: tuple[float, float, float]
    mass: float
    position: tuple[float, float, float]
    softening: float
    G: float

    @property
    def enabled(self) -> bool:
        return any(g != 0.0 for g in self.gravity) or self.mass > 0.0


@njit(cache=True, parallel=True)
def add_external(rows, x, a, g, gm, xp, eps2):
    """a[rows] += g + the point mass's softened pull (gm = G M)."""
    for ir in prange(rows.shape[0]):
        i = rows[ir]
        ax = g[0]
        ay = g[1]
        az = g[2]
        if gm > 0.0:
            dx = x[i, 0] - xp[0]
            dy = x[i, 1] - xp[1]
            dz = x[i, 2] - xp[2]
            r2 = dx * dx + dy * dy + dz * dz + eps2
            f = gm / (r2 * math.sqrt(r2))
            ax -= f * dx
            ay -= f * dy
            az -= f * dz
        a[i, 0] += ax
        a[i, 1] += ay
        a[i, 2] += az


@njit(cache=True, parallel=True)
def external_dt(rows, x, gm, xp, eps2, c_force, dt):
    """dt[rows] = min(dt, C_force sqrt(r_s^3 / (G M)))."""
    for ir in prange(rows.shape[0]):
        i = rows[ir]
        dx = x[i, 0] - xp[0]
        dy = x[i, 1] - xp[1]
        dz = x[i, 2] - xp[2]
        r2 = dx * dx + dy * dy + dz * dz + eps2
        dt[i] = min(dt[i], c_force * math.sqrt(r2 * math.sqrt(r2) / gm))


@njit(cache=True)
def potential_energy(m, x, g, gm, xp, eps2):
    """sum_a m_a phi(x_a) (summed in order: the same total for any thread count)."""
    e = 0.0
    for i in range(m.shape[0]):
        phi = -(g[0] * x[i, 0] + g[1] * x[i, 1] + g[2] * x[i, 2])
        if gm > 0.0:
            dx = x[i, 0] - xp[0]
            dy = x[i, 1] - xp[1]
            dz = x[i, 2] - xp[2]
            phi -= gm / math.sqrt(dx * dx + dy * dy + dz * dz + eps2)
        e += m[i] * phi
    return e


class External(ForceModule):
    """The ``[external]`` forces of a run."""

    name = "external"

    def __init__(self, params: ExternalParams, dim: int) -> None:
        self.params = params
        g = np.zeros(3)
        g[:dim] = params.gravity[:dim]
        xp = np.zeros(3)
        xp[:dim] = params.position[:dim]
        self._g = g
        self._xp = xp
        self._gm = params.G * params.mass
        self._eps2 = params.softening**2

    @classmethod
    def from_config(cls, ext, dim: int) -> External | None:
        """The module of an ``[external]`` config section, or None when it adds no force."""
        params = ExternalParams(
            gravity=tuple(float(v) for v in ext.gravity),
            mass=float(ext.point_mass),
            position=tuple(float(v) for v in ext.point_position),
            softening=float(ext.point_softening),
            G=float(ext.G),
        )
        return cls(params, dim) if params.enabled else None

    def add_rates(self, sim, rows: np.ndarray) -> None:
        add_external(
            rows, sim.particles.x, sim.particles.a, self._g, self._gm, self._xp, self._eps2
        )

    def dt_limit(self, sim, rows: np.ndarray, dt: np.ndarray) -> None:
        if self._gm > 0.0:
            c = sim.physics.c_force
            external_dt(rows, sim.particles.x, self._gm, self._xp, self._eps2, c, dt)

    def energy(self, sim) -> dict[str, float]:
        sim._sync_positions()
        p = sim.particles
        m = p.m if p.all_gas else np.where(p.ptype == 0, p.m, 0.0)
        e = potential_energy(m, p.x, self._g, self._gm, self._xp, self._eps2)
        return {"e_pot": float(sim.comm.sum(np.array([e]))[0])}
