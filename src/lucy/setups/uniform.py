"""A uniform gas at rest (or in uniform motion) on a lattice in a periodic box."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from lucy.config import HydroConfig
from lucy.domain.box import Box
from lucy.setups.common import h_from_density, require, u_from_pressure
from lucy.setups.lattices import LATTICES, counts_for, make_lattice
from lucy.state.particles import Particles


@dataclass(frozen=True)
class Params:
    dim: int = 3
    n: int = 16  # particles per unit length along x (lattice resolution)
    lattice: str = "close-packed"  # cubic | hexagonal | hcp | close-packed
    size: list[float] = field(default_factory=lambda: [1.0, 1.0, 1.0])  # box edges
    rho: float = 1.0
    P: float = 1.0
    velocity: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    jitter: float = 0.0  # random displacement, fraction of the spacing
    seed: int = 42


def build(p: Params, hydro: HydroConfig) -> tuple[Particles, Box]:
    require(p.dim in (1, 2, 3), "dim", p.dim, "must be 1, 2 or 3")
    require(p.n >= 2, "n", p.n, "must be >= 2")
    require(p.lattice in LATTICES, "lattice", p.lattice, f"must be one of {', '.join(LATTICES)}")
    require(
        len(p.size) == 3 and all(s > 0 for s in p.size),
        "size",
        p.size,
        "must be three positive edge lengths",
    )
    require(p.rho > 0, "rho", p.rho, "must be > 0")
    require(p.P >= 0, "P", p.P, "must be >= 0")
    require(len(p.velocity) == 3, "velocity", p.velocity, "must have three components")
    require(0 <= p.jitter < 0.5, "jitter", p.jitter, "must lie in [0, 0.5)")
    size = np.array(p.size, dtype=np.float64)
    counts = counts_for(p.lattice, p.dim, size, 1.0 / p.n)
    x = make_lattice(p.lattice, p.dim, counts, size)
    n = len(x)
    vol = float(np.prod(size[: p.dim]))
    m = np.full(n, p.rho * vol / n)
    spacing = (vol / n) ** (1.0 / p.dim)
    if p.jitter > 0:
        rng = np.random.default_rng(p.seed)
        x[:, : p.dim] += p.jitter * spacing * rng.uniform(-1, 1, (n, p.dim))
    box = Box(dim=p.dim, size=size, periodic=[True] * 3)
    box.wrap(x)
    v = np.zeros((n, 3))
    v[:, : p.dim] = np.array(p.velocity)[: p.dim]
    rho = np.full(n, p.rho)
    part = Particles(
        dim=p.dim,
        x=x,
        v=v,
        m=m,
        u=u_from_pressure(np.full(n, p.P), rho, hydro),
        h=h_from_density(m, rho, hydro.hfact, p.dim),
        ids=np.arange(1, n + 1),
    )
    return part, box
