"""Noh (1987) implosion: a cold disc (2D) or ball (3D) of gas falling onto its centre.

A lattice (hexagonal / hcp by default) of equal-mass particles cut to r < ``radius`` about the
origin, density rho0, velocity v = -v0 r_hat, and pressure ``P0`` ~ 0, in an open (non-periodic)
box. An infinitely strong shock leaves the centre at D = (gamma - 1) v0 / 2; behind it the gas
is at rest with rho = rho0 ((gamma + 1)/(gamma - 1))^dim (16 in 2D, 64 in 3D for gamma = 5/3)
and u = v0^2 / 2; ahead of it the inflow is compressed geometrically, rho0 (1 + v0 t / r)^(dim-1)
(Noh 1987; ``lucy.analytic.noh_profile``). Because P ~ 0 nothing propagates inwards from the free
outer edge: the gas within r of the centre at time t started within r + v0 t, so
``radius`` > r_eval + v0 t_end (plus a few smoothing lengths) keeps the region r < r_eval exact.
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
    dim: int = 2
    n: int = 64  # n^dim particles per unit volume (mean spacing 1/n)
    lattice: str = "close-packed"  # cubic | hexagonal | hcp | close-packed
    radius: float = 1.1  # radius of the disc / ball [L]
    rho0: float = 1.0  # initial density
    v0: float = 1.0  # inflow speed [L/T]
    P0: float = 1e-6  # initial pressure (cold: Mach ~ v0 / sqrt(gamma P0 / rho0))


def build(p: Params, hydro: HydroConfig) -> tuple[Particles, Box]:
    require(p.dim in (2, 3), "dim", p.dim, "must be 2 or 3")
    require(p.n >= 8, "n", p.n, "must be >= 8")
    require(p.lattice in LATTICES, "lattice", p.lattice, f"must be one of {', '.join(LATTICES)}")
    require(p.radius > 0, "radius", p.radius, "must be > 0")
    require(p.rho0 > 0, "rho0", p.rho0, "must be > 0")
    require(p.v0 > 0, "v0", p.v0, "must be > 0")
    require(p.P0 >= 0, "P0", p.P0, "must be >= 0")
    if hydro.eos != "ideal":
        raise InputError("the Noh problem needs an ideal gas", key="[hydro] eos", value=hydro.eos)
    dim = p.dim
    R = p.radius
    # a lattice filling the cube [-R', R')^dim, R' a little larger than R, then cut to r < R
    side = 2.0 * R * 1.05
    size = np.full(3, side)
    spacing = (1.0 / p.n**dim / volume_per_point(p.lattice, dim, 1.0)) ** (1.0 / dim)
    counts = counts_for(p.lattice, dim, size, spacing)
    x = make_lattice(p.lattice, dim, counts, size, lo=np.full(3, -0.5 * side))
    x[:, dim:] = 0.0
    r = np.linalg.norm(x[:, :dim], axis=1)
    keep = r < R
    x = np.ascontiguousarray(x[keep])
    r = r[keep]
    n = len(x)
    cell = side**dim / int(np.prod(counts[:dim]))  # volume per lattice point
    m = np.full(n, p.rho0 * cell)
    rho = np.full(n, p.rho0)
    v = np.zeros((n, 3))
    safe = np.where(r > 0, r, 1.0)
    v[:, :dim] = -p.v0 * x[:, :dim] / safe[:, None] * (r > 0)[:, None]
    box = Box(dim=dim, size=np.full(3, 2.0 * R), periodic=[False, False, False], lo=np.full(3, -R))
    part = Particles(
        dim=dim,
        x=x,
        v=v,
        m=m,
        u=u_from_pressure(np.full(n, p.P0), rho, hydro),
        h=h_from_density(m, rho, hydro.hfact, dim),
        ids=np.arange(1, n + 1),
    )
    return part, box


def radial_bins(r: np.ndarray, q: np.ndarray, edges: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Bin centres and mean of q in radial bins (empty bins dropped)."""
    idx = np.digitize(r, edges) - 1
    ok = (idx >= 0) & (idx < len(edges) - 1)
    nb = len(edges) - 1
    cnt = np.bincount(idx[ok], minlength=nb).astype(float)
    s = np.bincount(idx[ok], weights=q[ok], minlength=nb)
    keep = cnt > 0
    return 0.5 * (edges[1:] + edges[:-1])[keep], s[keep] / cnt[keep]


def measure(x, v, rho, u, t: float, p: Params, gamma: float) -> dict[str, float]:
    """Noh diagnostics at time t (D = shock radius (gamma - 1) v0 t / 2):

    * ``rho_post``: median density of the particles in 0.4 D < r < 0.8 D (the plateau away from
      the centre and from the smeared shock), and its ratio to the exact value;
    * ``wall_dip``: min over radial bins (width D/10) within r < 0.4 D of the mean density,
      relative to the exact post-shock density (the wall-heating dip; 1 = no dip);
    * ``l1_rho``: particle-mean |rho - rho_exact| / rho_post_exact over r < 1.5 D;
    * ``u_min``: minimum specific internal energy (must stay >= 0).
    """
    from lucy.analytic import noh_profile, noh_shock_radius

    dim = p.dim
    r = np.linalg.norm(x[:, :dim], axis=1)
    D = noh_shock_radius(t, gamma, p.v0)
    rho_in = p.rho0 * ((gamma + 1.0) / (gamma - 1.0)) ** dim
    plateau = (r > 0.4 * D) & (r < 0.8 * D)
    rho_post = float(np.median(rho[plateau])) if plateau.any() else float("nan")
    _, prof = radial_bins(r, rho, np.linspace(0.0, 0.4 * D, 5))
    sel = r < 1.5 * D
    ex = noh_profile(r[sel], t, gamma, dim, p.rho0, p.v0)[0]
    return {
        "shock_radius": D,
        "rho_post": rho_post,
        "rho_post_exact": rho_in,
        "rho_post_ratio": rho_post / rho_in,
        "wall_dip": float(prof.min() / rho_in) if len(prof) else float("nan"),
        "l1_rho": float(np.mean(np.abs(rho[sel] - ex)) / rho_in) if sel.any() else float("nan"),
        "u_min": float(u.min()),
    }


def plot(part, t: float, p: Params, gamma: float, outdir, name: str = "noh"):
    """Radial density and velocity against the exact solution; writes ``outdir/<name>.png``."""
    from pathlib import Path

    from lucy.analysis.plotting import _atomic_savefig, plt
    from lucy.analytic import noh_profile, noh_shock_radius

    dim = p.dim
    r = np.linalg.norm(part.x[:, :dim], axis=1)
    vr = np.einsum("ij,ij->i", part.v[:, :dim], part.x[:, :dim]) / np.maximum(r, 1e-300)
    D = noh_shock_radius(t, gamma, p.v0)
    rmax = min(3.0 * D, p.radius)
    rs = np.linspace(1e-4, rmax, 1000)
    ex = noh_profile(rs, t, gamma, dim, p.rho0, p.v0)
    sel = r < rmax
    step = max(1, int(sel.sum()) // 20000)
    fig, axes = plt.subplots(1, 3, figsize=(13, 4))
    eu = np.where(rs < D, 0.5 * p.v0**2, 0.0)
    for ax, val, exv, lab in zip(
        axes,
        [part.rho[sel], vr[sel], part.u[sel]],
        [ex[0], ex[1], eu],
        [r"density $\rho$", "radial velocity $v_r$", "internal energy $u$"],
        strict=True,
    ):
        ax.plot(r[sel][::step], val[::step], ".", ms=1, alpha=0.4, color="C0", label="lucy")
        ax.plot(rs, exv, "k-", lw=1.2, label="Noh (1987)")
        ax.set_xlabel("r")
        ax.set_ylabel(lab)
        ax.set_xlim(0, rmax)
    axes[0].legend(fontsize=8)
    fig.suptitle(
        f"Noh implosion (dim = {dim}, N = {part.n}, $\\gamma$ = {gamma:.4g}) at t = {t:.3g}"
    )
    fig.tight_layout()
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    return _atomic_savefig(fig, outdir / f"{name}.png")


def analyse(sim, outdir) -> dict:
    """After a run: post-shock density and wall-heating dip; ``noh.png``."""
    p = Params(**sim.config.initial_conditions.params)
    part = sim.particles
    gamma = sim.config.hydro.gamma
    res = measure(part.x, part.v, part.rho, part.u, sim.time, p, gamma)
    path = plot(part, sim.time, p, gamma, outdir)
    return {"noh": res, "plot": str(path)}
