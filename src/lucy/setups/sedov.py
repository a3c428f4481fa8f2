"""Sedov-Taylor point blast: energy E deposited at the centre of a uniform periodic box.

The energy goes into the particles within ``r_inject`` (in units of the mean spacing) of the box
centre, weighted by the M4 kernel of radius ``r_inject`` (so it is smooth on the particle scale),
on top of a cold ambient gas of pressure ``P0``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lucy.config import HydroConfig
from lucy.domain.box import Box
from lucy.errors import InputError
from lucy.physics.kernels import get_kernel
from lucy.setups.common import h_from_density, require, u_from_pressure
from lucy.setups.lattices import LATTICES, counts_for, make_lattice, volume_per_point
from lucy.state.particles import Particles


@dataclass(frozen=True)
class Params:
    dim: int = 3
    n: int = 32  # ~particles per box length (N ~ n^dim)
    lattice: str = "close-packed"  # cubic | hexagonal | hcp | close-packed
    E: float = 1.0  # blast energy
    rho: float = 1.0  # ambient density
    P0: float = 1e-5  # ambient pressure
    r_inject: float = 2.0  # injection radius / mean particle spacing
    size: float = 1.0  # box edge length


def build(p: Params, hydro: HydroConfig) -> tuple[Particles, Box]:
    require(p.dim in (2, 3), "dim", p.dim, "must be 2 or 3")
    require(p.n >= 4, "n", p.n, "must be >= 4")
    require(p.lattice in LATTICES, "lattice", p.lattice, f"must be one of {', '.join(LATTICES)}")
    require(p.E > 0, "E", p.E, "must be > 0")
    require(p.rho > 0, "rho", p.rho, "must be > 0")
    require(p.P0 >= 0, "P0", p.P0, "must be >= 0")
    require(p.r_inject > 0, "r_inject", p.r_inject, "must be > 0")
    require(p.size > 0, "size", p.size, "must be > 0")
    if hydro.eos != "ideal":
        raise InputError("the Sedov blast needs an ideal gas", key="[hydro] eos", value=hydro.eos)
    dim = p.dim
    size = np.full(3, p.size)
    # spacing of a lattice with n^dim points in the box
    spacing = (p.size**dim / p.n**dim / volume_per_point(p.lattice, dim, 1.0)) ** (1.0 / dim)
    counts = counts_for(p.lattice, dim, size, spacing)
    x = make_lattice(p.lattice, dim, counts, size)
    n = len(x)
    m = np.full(n, p.rho * p.size**dim / n)
    rho = np.full(n, p.rho)
    u = u_from_pressure(np.full(n, p.P0), rho, hydro)
    mean_spacing = (p.size**dim / n) ** (1.0 / dim)
    r = np.linalg.norm(x[:, :dim] - 0.5 * p.size, axis=1)
    rinj = p.r_inject * mean_spacing
    w = get_kernel("cubic", dim).W(r, rinj / 2.0)  # support = rinj
    if np.count_nonzero(w) < 2:
        raise InputError(
            "no particles inside the injection radius",
            key="[initial_conditions] r_inject",
            value=p.r_inject,
        )
    u += p.E * w / np.sum(m * w)
    box = Box(dim=dim, size=size, periodic=[True] * 3)
    part = Particles(
        dim=dim,
        x=x,
        v=np.zeros((n, 3)),
        m=m,
        u=u,
        h=h_from_density(m, rho, hydro.hfact, dim),
        ids=np.arange(1, n + 1),
    )
    return part, box


def radial_profile(x, v, rho, P, centre, dim, nbins=64, rmax=None):
    """Mass-free binned means of rho, radial v and P against r (bin centres)."""
    dx = x[:, :dim] - centre[:dim]
    r = np.linalg.norm(dx, axis=1)
    vr = np.einsum("ij,ij->i", v[:, :dim], dx) / np.maximum(r, 1e-300)
    rmax = r.max() if rmax is None else rmax
    edges = np.linspace(0.0, rmax, nbins + 1)
    idx = np.clip(np.digitize(r, edges) - 1, 0, nbins - 1)
    cnt = np.bincount(idx, minlength=nbins).astype(float)
    keep = cnt > 0
    mids = 0.5 * (edges[1:] + edges[:-1])

    def mean(q):
        return np.bincount(idx, weights=q, minlength=nbins)[keep] / cnt[keep]

    return mids[keep], mean(rho), mean(vr), mean(P)


def shock_radius(x, rho, centre, dim, rho0, nbins=100, rmax=None):
    """Shock radius: where the binned density falls to (rho_peak + rho0) / 2 outside its peak
    (the middle of the SPH-smeared front)."""
    r = np.linalg.norm(x[:, :dim] - centre[:dim], axis=1)
    rmax = r.max() if rmax is None else rmax
    edges = np.linspace(0.0, rmax, nbins + 1)
    idx = np.clip(np.digitize(r, edges) - 1, 0, nbins - 1)
    cnt = np.bincount(idx, minlength=nbins)
    s = np.bincount(idx, weights=rho, minlength=nbins)
    prof = np.where(cnt > 0, s / np.maximum(cnt, 1), rho0)
    mids = 0.5 * (edges[1:] + edges[:-1])
    ipk = int(np.argmax(prof))
    half = 0.5 * (prof[ipk] + rho0)
    for i in range(ipk, nbins - 1):
        if prof[i] >= half > prof[i + 1]:
            f = (prof[i] - half) / (prof[i] - prof[i + 1])
            return float(mids[i] + f * (mids[i + 1] - mids[i]))
    return float(mids[ipk])


def analyse(sim, outdir) -> dict:
    """After a run: shock radius vs Sedov-Taylor and ``sedov.png``."""
    from lucy.analysis.plotting import plot_sedov
    from lucy.analytic import sedov_radius

    p = Params(**sim.config.initial_conditions.params)
    part = sim.particles
    gamma = sim.config.hydro.gamma
    centre = np.full(3, 0.5 * p.size)
    R = shock_radius(part.x, part.rho, centre, p.dim, p.rho, rmax=0.5 * p.size)
    R_exact = sedov_radius(sim.time, p.E, p.rho, gamma, p.dim)
    path = plot_sedov(part, sim.time, p, gamma, centre, outdir)
    return {
        "shock_radius": R,
        "shock_radius_exact": R_exact,
        "shock_radius_error": R / R_exact - 1.0,
        "plot": str(path),
    }
