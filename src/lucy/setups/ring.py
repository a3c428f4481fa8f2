"""A cold ring of gas in circular orbit about a point mass (2D): the example of the external
force module. Run it with ``[external] point_mass`` equal to ``central_mass`` (``lucy run
ring``): each particle starts at the circular speed v = sqrt(G M / r) (with ``[external]``
Plummer softening eps: v^2 = G M r^2 / (r^2 + eps^2)^(3/2)), and the total energy e_kin +
e_therm + e_pot is conserved by the leapfrog."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lucy.config import HydroConfig
from lucy.domain.box import Box
from lucy.setups.common import require
from lucy.state.particles import Particles


@dataclass(frozen=True)
class Params:
    n: int = 128  # particles along the ring
    radius: float = 1.0
    central_mass: float = 1.0  # G M of the point mass (set [external] point_mass to it)
    softening: float = 0.0  # the point mass's softening (as [external] point_softening)
    mass: float = 1e-3  # of the whole ring
    u: float = 1e-6  # specific internal energy (cold: pressure negligible against gravity)


def build(p: Params, hydro: HydroConfig) -> tuple[Particles, Box]:
    require(p.n >= 8, "n", p.n, "must be >= 8")
    require(p.radius > 0, "radius", p.radius, "must be > 0")
    require(p.central_mass > 0, "central_mass", p.central_mass, "must be > 0")
    require(p.softening >= 0, "softening", p.softening, "must be >= 0")
    require(p.mass > 0, "mass", p.mass, "must be > 0")
    require(p.u >= 0, "u", p.u, "must be >= 0")
    phi = 2.0 * np.pi * (np.arange(p.n) + 0.5) / p.n
    x = np.zeros((p.n, 3))
    x[:, 0] = p.radius * np.cos(phi)
    x[:, 1] = p.radius * np.sin(phi)
    r2 = p.radius**2 + p.softening**2
    vc = math.sqrt(p.central_mass * p.radius**2 / (r2 * math.sqrt(r2)))
    v = np.zeros((p.n, 3))
    v[:, 0] = -vc * np.sin(phi)
    v[:, 1] = vc * np.cos(phi)
    spacing = 2.0 * np.pi * p.radius / p.n
    part = Particles(
        dim=2,
        x=x,
        v=v,
        m=np.full(p.n, p.mass / p.n),
        u=np.full(p.n, p.u),
        h=np.full(p.n, hydro.hfact * spacing),  # a first guess; the h-rho iteration sets it
        ids=np.arange(1, p.n + 1),
    )
    half = 4.0 * p.radius
    box = Box(dim=2, size=[2 * half, 2 * half, 1.0], periodic=[False] * 3, lo=[-half, -half, 0.0])
    return part, box
