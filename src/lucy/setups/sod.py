"""Riemann problems (Sod 1978 by default) in a "doubled" periodic tube of equal-mass particles.

The box is x in [0, 2L): the left state fills [0, L), the right state [L, 2L). Tube 1 has its
interface at x = L (left state on the left); tube 2 is its periodic mirror at x = 0. The density
jump lives in the particle spacing. In 2D/3D the tube is a thin periodic box across which the
lattice (hexagonal / hcp by default) is periodic; the low-density lattice is the high-density
one scaled by (rho_l / rho_r)^(1/d) with counts rounded to stay periodic.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lucy.config import HydroConfig
from lucy.domain.box import Box
from lucy.setups.common import h_from_density, require, u_from_pressure
from lucy.setups.lattices import LATTICES, SQ3_2, SQ23, make_lattice, resolve
from lucy.state.particles import Particles


@dataclass(frozen=True)
class Params:
    dim: int = 1
    n: int = 400  # particles per unit length along x in the left (denser) state
    lattice: str = "close-packed"  # 2D/3D: cubic | hexagonal | hcp | close-packed
    transverse: int = 24  # 2D/3D: rows of the left lattice across the thin box
    length: float = 1.0  # L: length of each state's region
    rho_l: float = 1.0
    P_l: float = 1.0
    v_l: float = 0.0
    rho_r: float = 0.125
    P_r: float = 0.1
    v_r: float = 0.0


def _region(dim, lattice, nx, ny, nz, lo_x, length, width):
    size = np.array([length, width[0], width[1]])
    return make_lattice(lattice, dim, (nx, ny, nz), size, lo=np.array([lo_x, 0.0, 0.0]))


def build(p: Params, hydro: HydroConfig) -> tuple[Particles, Box]:
    require(p.dim in (1, 2, 3), "dim", p.dim, "must be 1, 2 or 3")
    require(p.n >= 8, "n", p.n, "must be >= 8")
    require(p.length > 0, "length", p.length, "must be > 0")
    require(p.lattice in LATTICES, "lattice", p.lattice, f"must be one of {', '.join(LATTICES)}")
    require(p.transverse >= 4, "transverse", p.transverse, "must be >= 4")
    for key in ("rho_l", "rho_r"):
        require(getattr(p, key) > 0, key, getattr(p, key), "must be > 0")
    for key in ("P_l", "P_r"):
        require(getattr(p, key) >= 0, key, getattr(p, key), "must be >= 0")
    dim = p.dim
    lat = resolve(p.lattice, dim)
    d = 1.0 / p.n
    scale = (p.rho_l / p.rho_r) ** (1.0 / dim)  # spacing ratio right / left
    nx_l = max(1, int(round(p.n * p.length)))
    nx_r = max(1, int(round(p.n * p.length / scale)))
    if dim == 1:
        width = (1.0, 1.0)
        cl, cr = (nx_l, 1, 1), (nx_r, 1, 1)
    else:
        mult = 4 if lat != "cubic" else 1
        ny_l = max(mult, mult * int(round(p.transverse / mult)))
        row = SQ3_2 * d if lat != "cubic" else d
        wy = ny_l * row
        if dim == 3:
            layer = SQ23 * d if lat != "cubic" else d
            nz_l = max(mult, mult * int(round(wy / layer / mult)))
            wz = nz_l * layer
        else:
            nz_l, wz = 1, 1.0
        width = (wy, wz)
        even = 2 if lat != "cubic" else 1
        ny_r = max(even, even * int(round(ny_l / scale / even)))
        nz_r = max(even, even * int(round(nz_l / scale / even))) if dim == 3 else 1
        cl, cr = (nx_l, ny_l, nz_l), (nx_r, ny_r, nz_r)
    xl = _region(dim, lat, *cl, 0.0, p.length, width)
    xr = _region(dim, lat, *cr, p.length, p.length, width)
    vol = p.length * (width[0] if dim >= 2 else 1.0) * (width[1] if dim == 3 else 1.0)
    mass = p.rho_l * vol / len(xl)
    x = np.vstack([xl, xr])
    n = len(x)
    nl = len(xl)
    rho = np.empty(n)
    rho[:nl] = p.rho_l
    rho[nl:] = mass * len(xr) / vol  # = rho_r up to lattice rounding in 2D/3D
    P = np.where(np.arange(n) < nl, p.P_l, p.P_r)
    v = np.zeros((n, 3))
    v[:nl, 0] = p.v_l
    v[nl:, 0] = p.v_r
    m = np.full(n, mass)
    size = np.array([2.0 * p.length, width[0], width[1]])
    box = Box(dim=dim, size=size, periodic=[True, True, True])
    part = Particles(
        dim=dim,
        x=x,
        v=v,
        m=m,
        u=u_from_pressure(P, rho, hydro),
        h=h_from_density(m, rho, hydro.hfact, dim),
        ids=np.arange(1, n + 1),
    )
    return part, box


def tube1(x: np.ndarray, p: Params) -> np.ndarray:
    """Mask of the particles of tube 1 (x in [L/2, 3L/2)), whose interface started at x = L."""
    return (x[:, 0] >= 0.5 * p.length) & (x[:, 0] < 1.5 * p.length)


def l1_errors(
    x, v, rho, P, u, t, p: Params, gamma: float, window: float | None = None
) -> dict[str, float]:
    """Particle-mean L1 errors of rho, v_x, P, u against the exact Riemann solution, over tube 1
    or, with ``window``, over the particles with |x - L| < window (a window about the interface
    of tube 1 that the waves from the mirror interface have not reached)."""
    from lucy.analytic import exact_riemann

    if window is None:
        sel = tube1(x, p)
    else:
        sel = np.abs(x[:, 0] - p.length) < window
    ex = exact_riemann(
        x[sel, 0], t, p.rho_l, p.v_l, p.P_l, p.rho_r, p.v_r, p.P_r, gamma, x0=p.length
    )
    return {
        "rho": float(np.mean(np.abs(rho[sel] - ex[0]))),
        "v": float(np.mean(np.abs(v[sel, 0] - ex[1]))),
        "P": float(np.mean(np.abs(P[sel] - ex[2]))),
        "u": float(np.mean(np.abs(u[sel] - ex[3]))),
    }


def analyse(sim, outdir) -> dict:
    """After a run: L1 errors against the exact solution and ``sod.png``."""
    from lucy.analysis.plotting import plot_riemann

    p = Params(**sim.config.initial_conditions.params)
    part = sim.particles
    gamma = sim.config.hydro.gamma
    errs = l1_errors(part.x, part.v, part.rho, part.P, part.u, sim.time, p, gamma)
    path = plot_riemann(part, sim.time, p, gamma, outdir, tube1(part.x, p), errs, name="sod")
    return {"l1": errs, "plot": str(path)}
