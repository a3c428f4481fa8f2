"""Kelvin-Helmholtz instability with the smooth initial condition of McNally, Lyra & Passy (2012,
ApJS 201, 18, eqs. 1-4), 2D, periodic unit box.

    rho  = rho1 - rho_m e^((y - 1/4)/L)     0   <= y < 1/4     rho_m = (rho1 - rho2)/2
           rho2 + rho_m e^((1/4 - y)/L)     1/4 <= y < 1/2
           rho2 + rho_m e^((y - 3/4)/L)     1/2 <= y < 3/4
           rho1 - rho_m e^((3/4 - y)/L)     3/4 <= y < 1
    v_x  = the same with (v1, v2) in place of (rho1, rho2);  v_y = delta sin(4 pi x);  P = P0
with rho1 = 1, rho2 = 2, v1 = 0.5, v2 = -0.5, P0 = 2.5, gamma = 5/3, L = 0.025, delta = 0.01.

Equal-mass particles: rows of particles are laid along x, each row with its own count
n_row ~ 1/a(y), where a(y) is the spacing of a hexagonal lattice with n^2 rho(y)/rho1 points per
unit area, and successive rows are staggered by half a spacing. Each row owns a
band of the cumulative mass M(y) = int_0^y rho dy' holding exactly n_row particle masses and sits
at the inverse image of the middle of its band, y = M^-1(...). The number density then follows
rho(y) and the local lattice stays (nearly) isotropic on both sides of the interfaces; a plain
stretch of one lattice in y would leave a 2:1 anisotropic lattice in the dense layer.

The mode amplitude of McNally et al. (2012, eqs. 10-13) measures the growth of the instability.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lucy.config import HydroConfig
from lucy.domain.box import Box
from lucy.errors import InputError
from lucy.setups.common import h_from_density, require, u_from_pressure
from lucy.state.particles import Particles


@dataclass(frozen=True)
class Params:
    n: int = 128  # the rho1 layers hold n^2 particles per unit area (N ~ 1.5 n^2 in all)
    rho1: float = 1.0  # density of the outer layers (y < 1/4, y > 3/4)
    rho2: float = 2.0  # density of the middle layer
    v1: float = 0.5  # x velocity of the outer layers
    v2: float = -0.5  # x velocity of the middle layer
    P: float = 2.5  # uniform pressure
    smoothing: float = 0.025  # L: e-folding length of the transitions
    amplitude: float = 0.01  # delta: v_y = delta sin(4 pi x)


def profile(y: np.ndarray, a1: float, a2: float, L: float) -> np.ndarray:
    """McNally et al. (2012) eqs. 1-4 for a quantity with outer value a1 and middle value a2."""
    y = np.mod(np.asarray(y, dtype=np.float64), 1.0)
    am = 0.5 * (a1 - a2)
    return np.where(
        y < 0.25,
        a1 - am * np.exp((y - 0.25) / L),
        np.where(
            y < 0.5,
            a2 + am * np.exp((0.25 - y) / L),
            np.where(y < 0.75, a2 + am * np.exp((y - 0.75) / L), a1 - am * np.exp((0.75 - y) / L)),
        ),
    )


def density(y, p: Params) -> np.ndarray:
    return profile(y, p.rho1, p.rho2, p.smoothing)


def _rows(p: Params) -> tuple[np.ndarray, np.ndarray, float]:
    """Row positions y_j, row counts n_j and the particle mass (equal masses)."""
    yy = np.linspace(0.0, 1.0, 200001)
    rr = density(yy, p)
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (rr[1:] + rr[:-1]) * np.diff(yy))])
    total = cum[-1]
    m = p.rho1 / p.n**2  # n^2 particles per unit area at rho1
    # points per unit length along a row of a hexagonal lattice with n^2 (rho / rho1) points
    # per unit area: 1/a with (sqrt(3)/2) a^2 = 1 / (n^2 rho / rho1)
    per_len = p.n * math.sqrt(math.sqrt(3.0) / 2.0)
    counts = []
    mlo = 0.0
    while mlo < total - 1e-12:
        y0 = float(np.interp(mlo, cum, yy))
        nrow = max(4, int(round(math.sqrt(float(density(y0, p)) / p.rho1) * per_len)))
        # refine the count at the middle of the band it would occupy
        ymid = float(np.interp(min(mlo + 0.5 * nrow * m, total), cum, yy))
        nrow = max(4, int(round(math.sqrt(float(density(ymid, p)) / p.rho1) * per_len)))
        counts.append(nrow)
        mlo += nrow * m
    counts = np.array(counts)
    m = total / counts.sum()  # rescale the mass so the rows fill the box exactly
    edges = np.concatenate([[0.0], np.cumsum(counts) * m])
    ymid = np.interp(0.5 * (edges[1:] + edges[:-1]), cum, yy)
    return ymid, counts, m


def build(p: Params, hydro: HydroConfig) -> tuple[Particles, Box]:
    require(p.n >= 16, "n", p.n, "must be >= 16")
    require(p.rho1 > 0 and p.rho2 > 0, "rho1", (p.rho1, p.rho2), "densities must be > 0")
    require(p.P > 0, "P", p.P, "must be > 0")
    require(0 < p.smoothing < 0.1, "smoothing", p.smoothing, "must lie in (0, 0.1)")
    if hydro.eos != "ideal":
        raise InputError("the KH test needs an ideal gas", key="[hydro] eos", value=hydro.eos)
    ys, counts, mass = _rows(p)
    xs = []
    for j, (y, nrow) in enumerate(zip(ys, counts, strict=True)):
        off = 0.25 + 0.5 * (j % 2)
        xr = np.zeros((nrow, 3))
        xr[:, 0] = (np.arange(nrow) + off) / nrow
        xr[:, 1] = y
        xs.append(xr)
    x = np.vstack(xs)
    n = len(x)
    rho = density(x[:, 1], p)
    v = np.zeros((n, 3))
    v[:, 0] = profile(x[:, 1], p.v1, p.v2, p.smoothing)
    v[:, 1] = p.amplitude * np.sin(4.0 * math.pi * x[:, 0])
    m = np.full(n, mass)
    part = Particles(
        dim=2,
        x=x,
        v=v,
        m=m,
        u=u_from_pressure(np.full(n, p.P), rho, hydro),
        h=h_from_density(m, rho, hydro.hfact, 2),
        ids=np.arange(1, n + 1),
    )
    return part, Box(dim=2, size=np.ones(3), periodic=[True, True, True])


def mode_amplitude(x: np.ndarray, vy: np.ndarray, area: np.ndarray) -> float:
    """McNally et al. (2012) eqs. 10-13: M = 2 sqrt((s/d)^2 + (c/d)^2) with
    s = sum vy_i A_i sin(4 pi x_i) E_i, c = same with cos, d = sum A_i E_i,
    E_i = exp(-4 pi |y_i - 1/4|) for y_i < 1/2 and exp(-4 pi |(1 - y_i) - 1/4|) otherwise.
    A_i is the area element (h_i^2 in the paper: the cell area of a grid code; for SPH h_i^2 is
    proportional to m_i / rho_i since h = hfact (m / rho)^(1/2)) [dimensionless weights]."""
    y = np.mod(x[:, 1], 1.0)
    e = np.where(
        y < 0.5, np.exp(-4 * np.pi * np.abs(y - 0.25)), np.exp(-4 * np.pi * np.abs(0.75 - y))
    )
    w = area * e
    d = w.sum()
    s = np.sum(vy * w * np.sin(4 * np.pi * x[:, 0]))
    c = np.sum(vy * w * np.cos(4 * np.pi * x[:, 0]))
    return float(2.0 * math.hypot(s / d, c / d))


def analyse(sim, outdir) -> dict:
    """After a run: the mode amplitude of every snapshot in ``outdir`` (kh_mode.csv, kh.png)."""
    from pathlib import Path

    from lucy.analysis.plotting import _atomic_savefig, plt
    from lucy.io import load_snapshot

    outdir = Path(outdir)
    rows = []
    for path in sorted(outdir.glob("snapshot_*.hdf5")):
        s = load_snapshot(path)
        rows.append((s.time, mode_amplitude(s.x, s.v[:, 1], s.h**2)))
    t, M = np.array(rows).T if rows else (np.zeros(0), np.zeros(0))
    np.savetxt(outdir / "kh_mode.csv", np.column_stack([t, M]), delimiter=",", header="t,M")
    part = sim.particles
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    axes[0].semilogy(t, M, "o-", ms=3, label=f"lucy (N = {part.n})")
    try:
        from lucy.analytic.kh import load_reference

        ref = load_reference()
        axes[0].semilogy(ref["t"], ref["M"], "k-", lw=1.2, label="grid reference")
    except (ImportError, OSError):
        pass
    axes[0].set_xlabel("t")
    axes[0].set_ylabel("mode amplitude M")
    axes[0].legend(fontsize=8)
    sc = axes[1].scatter(part.x[:, 0], part.x[:, 1], c=part.rho, s=0.3, cmap="viridis")
    axes[1].set_aspect("equal")
    axes[1].set_xlim(0, 1)
    axes[1].set_ylim(0, 1)
    fig.colorbar(sc, ax=axes[1], label=r"$\rho$")
    fig.suptitle(f"Kelvin-Helmholtz (McNally et al. 2012) at t = {sim.time:.3g}")
    fig.tight_layout()
    path = _atomic_savefig(fig, outdir / "kh.png")
    return {"mode_amplitude": float(M[-1]) if len(M) else float("nan"), "plot": str(path)}
