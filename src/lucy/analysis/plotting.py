"""Profiles of a run against exact solutions (matplotlib, Agg backend)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def _atomic_savefig(fig, path: Path) -> Path:
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp")
    fig.savefig(tmp, dpi=120, format=path.suffix.lstrip(".") or "png")
    plt.close(fig)
    tmp.replace(path)
    return path


def plot_riemann(
    part, t: float, p, gamma: float, outdir, sel, errs: dict | None = None, name: str = "sod"
) -> Path:
    """Density, velocity, pressure and internal energy of the particles ``sel`` (tube 1 of a
    doubled shock tube) against the exact Riemann solution; writes ``outdir/<name>.png``."""
    from lucy.analytic import exact_riemann

    x = part.x[sel, 0]
    xs = np.linspace(0.5 * p.length, 1.5 * p.length, 2000)
    ex = exact_riemann(xs, t, p.rho_l, p.v_l, p.P_l, p.rho_r, p.v_r, p.P_r, gamma, x0=p.length)
    vals = [part.rho[sel], part.v[sel, 0], part.P[sel], part.u[sel]]
    labels = [r"density $\rho$", r"velocity $v_x$", "pressure $P$", "internal energy $u$"]
    keys = ["rho", "v", "P", "u"]
    fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    for ax, val, exv, lab, key in zip(axes.flat, vals, ex, labels, keys, strict=True):
        ax.plot(x, val, ".", ms=3, color="C0", label=f"lucy (N = {part.n})")
        ax.plot(xs, exv, "-", lw=1.2, color="k", label="exact")
        ax.set_ylabel(lab)
        if errs is not None:
            ax.set_title(f"L1 = {errs[key]:.3g}", fontsize=9)
    for ax in axes[1]:
        ax.set_xlabel("x")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(f"Riemann problem (dim = {part.dim}, $\\gamma$ = {gamma:.4g}) at t = {t:.4g}")
    fig.tight_layout()
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    return _atomic_savefig(fig, outdir / f"{name}.png")


def plot_sedov(
    part, t: float, p, gamma: float, centre: np.ndarray, outdir, name: str = "sedov"
) -> Path:
    """Radial density, velocity and pressure of a Sedov blast against the self-similar solution."""
    from lucy.analytic import sedov_profile

    dim = p.dim
    dx = part.x[:, :dim] - centre[:dim]
    r = np.linalg.norm(dx, axis=1)
    vr = np.einsum("ij,ij->i", part.v[:, :dim], dx) / np.maximum(r, 1e-300)
    rs = np.linspace(0.0, 0.5 * p.size, 1000)
    ex = sedov_profile(rs, t, p.E, p.rho, gamma, dim)
    fig, axes = plt.subplots(1, 3, figsize=(13, 4))
    step = max(1, part.n // 20000)
    for ax, val, exv, lab in zip(
        axes,
        [part.rho, vr, part.P],
        ex,
        [r"density $\rho$", "radial velocity $v_r$", "pressure $P$"],
        strict=True,
    ):
        ax.plot(r[::step], val[::step], ".", ms=1, alpha=0.4, color="C0", label="lucy")
        ax.plot(rs, exv, "-", color="k", lw=1.2, label="Sedov-Taylor")
        ax.set_xlabel("r")
        ax.set_ylabel(lab)
        ax.set_xlim(0, 0.5 * p.size)
    axes[0].legend(fontsize=8)
    fig.suptitle(f"Sedov blast (dim = {dim}, N = {part.n}) at t = {t:.4g}")
    fig.tight_layout()
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    return _atomic_savefig(fig, outdir / f"{name}.png")
