"""Gresho-Chan (1990) vortex: a steady, pressure-supported rotating flow in a periodic unit box.

Uniform density rho = 1 on a lattice (hexagonal by default); azimuthal velocity
v_phi = 5 r (r < 0.2), 2 - 5 r (0.2 <= r < 0.4), 0 beyond, about the box centre, and the pressure
that balances it, dP/dr = rho v_phi^2 / r, with P = p0 = 5 at the centre (Gresho & Chan 1990;
Liska & Wendroff 2003; Springel 2010, sec. 8.2; see ``lucy.analytic.gresho``). The exact solution
is steady, so any change of v_phi(r) is numerical error: the test measures how much the
artificial viscosity (and the E0 error of SPH) dissipates a shear flow.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lucy.config import HydroConfig
from lucy.domain.box import Box
from lucy.errors import InputError
from lucy.setups.common import h_from_density, require, u_from_pressure
from lucy.setups.lattices import LATTICES, counts_for, make_lattice, volume_per_point
from lucy.state.particles import Particles


@dataclass(frozen=True)
class Params:
    n: int = 64  # N ~ n^2 particles in the unit box (mean spacing 1/n)
    lattice: str = "close-packed"  # cubic | hexagonal | close-packed
    rho: float = 1.0  # density [M L^-2]
    p0: float = 5.0  # central pressure [M T^-2]


CENTRE = np.array([0.5, 0.5, 0.0])


def build(p: Params, hydro: HydroConfig) -> tuple[Particles, Box]:
    from lucy.analytic import gresho_pressure, gresho_vphi

    require(p.n >= 16, "n", p.n, "must be >= 16")
    require(p.lattice in LATTICES, "lattice", p.lattice, f"must be one of {', '.join(LATTICES)}")
    require(p.rho > 0, "rho", p.rho, "must be > 0")
    require(p.p0 > 2.0, "p0", p.p0, "must be > 2 (P > 0 everywhere)")
    if hydro.eos != "ideal":
        raise InputError("the Gresho vortex needs an ideal gas", key="[hydro] eos", value=hydro.eos)
    size = np.array([1.0, 1.0, 1.0])
    spacing = (1.0 / p.n**2 / volume_per_point(p.lattice, 2, 1.0)) ** 0.5
    x = make_lattice(p.lattice, 2, counts_for(p.lattice, 2, size, spacing), size)
    n = len(x)
    dx = x[:, :2] - CENTRE[:2]
    r = np.hypot(dx[:, 0], dx[:, 1])
    vphi = gresho_vphi(r)
    safe = np.where(r > 0, r, 1.0)
    v = np.zeros((n, 3))
    v[:, 0] = -vphi * dx[:, 1] / safe
    v[:, 1] = vphi * dx[:, 0] / safe
    # the vortex has rho = 1; a different density scales P by rho (same Mach number)
    P = p.rho * gresho_pressure(r, p.p0)
    m = np.full(n, p.rho / n)
    rho = np.full(n, p.rho)
    part = Particles(
        dim=2,
        x=x,
        v=v,
        m=m,
        u=u_from_pressure(P, rho, hydro),
        h=h_from_density(m, rho, hydro.hfact, 2),
        ids=np.arange(1, n + 1),
    )
    return part, Box(dim=2, size=size, periodic=[True, True, True])


def vphi_of(x: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Radius about the box centre and azimuthal velocity of each particle."""
    dx = x[:, :2] - CENTRE[:2]
    r = np.hypot(dx[:, 0], dx[:, 1])
    vphi = (dx[:, 0] * v[:, 1] - dx[:, 1] * v[:, 0]) / np.where(r > 0, r, 1.0)
    return r, vphi


def l1_vphi(x: np.ndarray, v: np.ndarray, rmax: float = 0.5) -> float:
    """Particle-mean L1 error of v_phi against the steady solution over r < rmax [L T^-1]
    (equal masses and rho = 1: the area-weighted L1 norm of Springel 2010, Hopkins 2015)."""
    from lucy.analytic import gresho_vphi

    r, vphi = vphi_of(x, v)
    sel = r < rmax
    return float(np.mean(np.abs(vphi[sel] - gresho_vphi(r[sel]))))


def analyse(sim, outdir) -> dict:
    """After a run: L1(v_phi) against the steady solution and ``gresho.png``."""
    from pathlib import Path

    from lucy.analysis.plotting import _atomic_savefig, plt
    from lucy.analytic import gresho_vphi

    part = sim.particles
    err = l1_vphi(part.x, part.v)
    r, vphi = vphi_of(part.x, part.v)
    rs = np.linspace(0, 0.5, 500)
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(r, vphi, ".", ms=1, alpha=0.4, label=f"lucy (N = {part.n})")
    ax.plot(rs, gresho_vphi(rs), "k-", lw=1.2, label="steady solution")
    ax.set_xlim(0, 0.5)
    ax.set_xlabel("r")
    ax.set_ylabel(r"$v_\phi$")
    ax.set_title(f"Gresho vortex at t = {sim.time:.3g}: L1($v_\\phi$) = {err:.4g}", fontsize=10)
    ax.legend(fontsize=8)
    fig.tight_layout()
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    path = _atomic_savefig(fig, outdir / "gresho.png")
    return {"l1": {"vphi": err}, "plot": str(path)}
