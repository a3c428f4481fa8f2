"""Evrard (1988) collapse: a cold, self-gravitating gas sphere falls in, bounces and virialises.

M = R = G = 1: density rho = M / (2 pi R^2 r) inside R (so M(<r) = M (r/R)^2), specific internal
energy u = 0.05 G M / R, gamma = 5/3, at rest (Evrard 1988, sec. 3; Springel 2005, sec. 6.2).
Positions: a uniform lattice sphere (``n`` points across the diameter, N ~ n^3/2) stretched
radially, r -> R (r/R)^(3/2), which maps a uniform density to rho ∝ 1/r. E_pot(0) = -2/3 G M^2/R;
the thermal energy 0.05 M, so the sphere is far from equilibrium and collapses within t ~ 1
(free fall of the centre, t_ff ~ 1.1 sqrt(R^3/GM)). Run it with ``[gravity] enabled = true``.
The box is open, ``box`` R across (the outer shells re-expand to a few R after the bounce).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lucy.config import HydroConfig
from lucy.domain.box import Box
from lucy.errors import InputError
from lucy.setups.common import h_from_density, require
from lucy.setups.lattices import LATTICES, counts_for, make_lattice, volume_per_point
from lucy.state.particles import Particles


@dataclass(frozen=True)
class Params:
    n: int = 24  # lattice points across the diameter (N ~ n^3/2: 6874 at 24, 2122 at 16)
    lattice: str = "close-packed"  # cubic | close-packed
    mass: float = 1.0  # M
    radius: float = 1.0  # R
    u: float = 0.05  # specific internal energy, in units of G M / R with G = 1
    box: float = 10.0  # edge of the open box, in units of R


def build(p: Params, hydro: HydroConfig) -> tuple[Particles, Box]:
    require(p.n >= 6, "n", p.n, "must be >= 6")
    require(p.lattice in LATTICES, "lattice", p.lattice, f"must be one of {', '.join(LATTICES)}")
    require(p.mass > 0, "mass", p.mass, "must be > 0")
    require(p.radius > 0, "radius", p.radius, "must be > 0")
    require(p.u >= 0, "u", p.u, "must be >= 0")
    require(p.box > 2.0, "box", p.box, "must be > 2 (the sphere's diameter)")
    if hydro.eos != "ideal":
        raise InputError(
            "the Evrard collapse needs an ideal gas", key="[hydro] eos", value=hydro.eos
        )
    R = p.radius
    # a lattice of n^3 points in the cube [-R, R]^3, cut to the sphere r < R
    size = np.full(3, 2.0 * R)
    spacing = ((2.0 * R) ** 3 / p.n**3 / volume_per_point(p.lattice, 3, 1.0)) ** (1.0 / 3.0)
    counts = counts_for(p.lattice, 3, size, spacing)
    x = make_lattice(p.lattice, 3, counts, size, lo=np.full(3, -R))
    r = np.linalg.norm(x, axis=1)
    x = x[r < R]
    r = r[r < R]
    # stretch: M(<r)/M = (r/R)^3 uniform -> (r'/R)^2 with r' = R (r/R)^(3/2) (rho ∝ 1/r)
    x *= np.sqrt(r / R)[:, None]
    x -= x.mean(axis=0)  # (equal masses: the centre of mass at the origin)
    n = len(x)
    m = np.full(n, p.mass / n)
    rs = np.linalg.norm(x, axis=1)
    # rho = M / (2 pi R^2 r), floored at its mean within the innermost particle spacing
    rmin = R * (1.0 / n) ** 0.5 * 0.5
    rho = p.mass / (2.0 * math.pi * R * R * np.maximum(rs, rmin))
    part = Particles(
        dim=3,
        x=x,
        v=np.zeros((n, 3)),
        m=m,
        u=np.full(n, p.u * p.mass / R),
        h=h_from_density(m, rho, hydro.hfact, 3),  # a first guess; the h-rho iteration sets it
        ids=np.arange(1, n + 1),
    )
    half = 0.5 * p.box * R
    box = Box(dim=3, size=np.full(3, 2 * half), periodic=[False] * 3, lo=np.full(3, -half))
    return part, box


def analytic_potential_energy(mass: float = 1.0, radius: float = 1.0, G: float = 1.0) -> float:
    """E_pot of rho ∝ 1/r inside R: -G int M(r) dM / r = -2/3 G M^2 / R."""
    return -2.0 / 3.0 * G * mass * mass / radius
