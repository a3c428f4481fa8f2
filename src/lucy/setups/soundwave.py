"""Linear sound wave travelling in +x through a uniform periodic medium (equal-mass particles).

The box is x in [0, L) (L = ``wavelength``, one wave per box) and, in 2D/3D, a thin periodic slab
of ``transverse`` lattice rows across. The particles of a uniform lattice are moved along x so
that the mass to the left of each one follows the perturbed density
rho(x) = rho0 (1 + A sin(k x)), k = 2 pi / L:  their mass coordinate q (the lattice x) satisfies
q = x + (A / k) (1 - cos k x)  (integral of rho / rho0 from 0 to x), solved by Newton's method.
The velocity is v_x = cs A sin(k x) and the gas is isentropic, u = u0 (rho / rho0)^(gamma - 1),
so that this is the rightward-moving linear eigenmode (Landau & Lifshitz, Fluid Mechanics, 64);
``lucy.analytic.sound_wave`` is the exact linear solution.

Units: x [L], rho0 [M L^-d], P0 [M L^(2-d) T^-2], cs [L T^-1].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lucy.config import HydroConfig
from lucy.domain.box import Box
from lucy.setups.common import h_from_density, require
from lucy.setups.lattices import LATTICES, SQ3_2, SQ23, make_lattice, resolve
from lucy.state.particles import Particles


@dataclass(frozen=True)
class Params:
    dim: int = 1
    n: int = 64  # particles per wavelength along x
    lattice: str = "cubic"  # 2D/3D: cubic | hexagonal | hcp | close-packed
    transverse: int = 12  # 2D/3D: lattice rows across the thin slab
    wavelength: float = 1.0  # L: box length along x [L]
    rho0: float = 1.0  # background density
    P0: float = 0.6  # background pressure (cs = 1 for rho0 = 1, gamma = 5/3)
    amplitude: float = 1e-4  # A = max |delta rho| / rho0


def sound_speed(p: Params, hydro: HydroConfig) -> float:
    """cs = sqrt(gamma P0 / rho0) (ideal gas) or the isothermal cs [L T^-1]."""
    if hydro.eos == "isothermal":
        return hydro.cs
    return math.sqrt(hydro.gamma * p.P0 / p.rho0)


def mass_coordinate_to_x(q: np.ndarray, amplitude: float, wavelength: float) -> np.ndarray:
    """Invert q = x + (A/k)(1 - cos k x) for x (Newton's method, |A| < 1 keeps it monotone)."""
    k = 2.0 * math.pi / wavelength
    x = np.array(q, dtype=np.float64)
    for _ in range(50):
        f = x + amplitude / k * (1.0 - np.cos(k * x)) - q
        dx = f / (1.0 + amplitude * np.sin(k * x))
        x -= dx
        if np.max(np.abs(dx)) < 1e-15 * wavelength:
            break
    return x


def build(p: Params, hydro: HydroConfig) -> tuple[Particles, Box]:
    require(p.dim in (1, 2, 3), "dim", p.dim, "must be 1, 2 or 3")
    require(p.n >= 8, "n", p.n, "must be >= 8")
    require(p.lattice in LATTICES, "lattice", p.lattice, f"must be one of {', '.join(LATTICES)}")
    require(p.transverse >= 4, "transverse", p.transverse, "must be >= 4")
    require(p.wavelength > 0, "wavelength", p.wavelength, "must be > 0")
    require(p.rho0 > 0, "rho0", p.rho0, "must be > 0")
    require(p.P0 > 0, "P0", p.P0, "must be > 0")
    require(0 < abs(p.amplitude) < 0.5, "amplitude", p.amplitude, "must satisfy 0 < |A| < 0.5")
    dim = p.dim
    lat = resolve(p.lattice, dim)
    d = p.wavelength / p.n
    nx = p.n
    if dim == 1:
        counts, width = (nx, 1, 1), (1.0, 1.0)
    else:
        mult = 2 if lat != "cubic" else 1
        ny = max(mult, mult * int(round(p.transverse / mult)))
        wy = ny * (SQ3_2 * d if lat != "cubic" else d)
        if dim == 3:
            layer = SQ23 * d if lat != "cubic" else d
            nz = max(mult, mult * int(round(wy / layer / mult)))
            wz = nz * layer
        else:
            nz, wz = 1, 1.0
        counts, width = (nx, ny, nz), (wy, wz)
    size = np.array([p.wavelength, width[0], width[1]])
    x = make_lattice(lat, dim, counts, size)
    x[:, 0] = mass_coordinate_to_x(x[:, 0], p.amplitude, p.wavelength)
    n = len(x)
    vol = p.wavelength * (width[0] if dim >= 2 else 1.0) * (width[1] if dim == 3 else 1.0)
    m = np.full(n, p.rho0 * vol / n)
    k = 2.0 * math.pi / p.wavelength
    wave = p.amplitude * np.sin(k * x[:, 0])
    rho = p.rho0 * (1.0 + wave)
    cs = sound_speed(p, hydro)
    v = np.zeros((n, 3))
    v[:, 0] = cs * wave
    if hydro.eos == "isothermal":
        u = np.zeros(n)
    else:
        u0 = p.P0 / ((hydro.gamma - 1.0) * p.rho0)
        u = u0 * (rho / p.rho0) ** (hydro.gamma - 1.0)  # isentropic: P / rho^gamma = const
    box = Box(dim=dim, size=size, periodic=[True, True, True])
    box.wrap(x)
    part = Particles(
        dim=dim,
        x=x,
        v=v,
        m=m,
        u=u,
        h=h_from_density(m, rho, hydro.hfact, dim),
        ids=np.arange(1, n + 1),
    )
    return part, box


def l1_errors(x, v, rho, t: float, p: Params, hydro: HydroConfig) -> dict[str, float]:
    """Particle-mean L1 errors of v_x and of the density perturbation against the linear
    solution, relative to the perturbation amplitudes cs A and rho0 A (dimensionless). The
    density perturbation is rho minus its particle mean (for both the run and the exact wave):
    the SPH density of a lattice carries a small constant bias (the kernel sum is not exactly the
    lattice density), which is not part of the wave."""
    from lucy.analytic import sound_wave

    cs = sound_speed(p, hydro)
    ex_rho, ex_v, _ = sound_wave(
        x[:, 0], t, rho0=p.rho0, amplitude=p.amplitude, wavelength=p.wavelength, cs=cs
    )
    return {
        "v": float(np.mean(np.abs(v[:, 0] - ex_v)) / (cs * abs(p.amplitude))),
        "rho": float(
            np.mean(np.abs(rho - np.mean(rho) - (ex_rho - np.mean(ex_rho))))
            / (p.rho0 * abs(p.amplitude))
        ),
    }


def analyse(sim, outdir) -> dict:
    """After a run: relative L1 errors of v_x and rho against the linear wave; ``soundwave.png``."""
    from pathlib import Path

    from lucy.analysis.plotting import _atomic_savefig, plt
    from lucy.analytic import sound_wave

    p = Params(**sim.config.initial_conditions.params)
    part = sim.particles
    hydro = sim.config.hydro
    errs = l1_errors(part.x, part.v, part.rho, sim.time, p, hydro)
    cs = sound_speed(p, hydro)
    xs = np.linspace(0.0, p.wavelength, 500)
    ex_rho, ex_v, _ = sound_wave(
        xs, sim.time, rho0=p.rho0, amplitude=p.amplitude, wavelength=p.wavelength, cs=cs
    )
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    step = max(1, part.n // 5000)
    for ax, val, exv, lab, key in (
        (axes[0], part.v[::step, 0] / (cs * p.amplitude), ex_v / (cs * p.amplitude), "v_x", "v"),
        (
            axes[1],
            (part.rho[::step] / part.rho.mean() - 1) / p.amplitude,
            ex_rho / p.rho0 - 1,
            "rho",
            "rho",
        ),
    ):
        if key == "rho":
            exv = exv / p.amplitude
        ax.plot(part.x[::step, 0], val, ".", ms=2, label=f"lucy (N = {part.n})")
        ax.plot(xs, exv, "k-", lw=1, label="linear solution")
        ax.set_xlabel("x")
        ax.set_ylabel(f"perturbation of {lab} / amplitude")
        ax.set_title(f"L1 = {errs[key]:.3g}", fontsize=9)
    axes[0].legend(fontsize=8)
    fig.suptitle(f"Sound wave (dim = {p.dim}) at t = {sim.time:.4g}")
    fig.tight_layout()
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    path = _atomic_savefig(fig, outdir / "soundwave.png")
    return {"l1": errs, "plot": str(path)}
