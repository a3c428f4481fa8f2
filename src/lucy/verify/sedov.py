"""Sedov-Taylor blast (2D, 3D): shock radius and radial profiles against the similarity solution.

Shock-radius estimators (the SPH shock is smeared over ~2h, so "the" radius needs a definition):

* ``R_peak``: radius of the peak of the binned density profile;
* ``R_half``: where the binned density falls to (rho_peak + rho0)/2 outside the peak
  (:func:`lucy.setups.sedov.shock_radius`);
* ``R_fit``: the radius of the exact profile that best fits the particle densities once it is
  smoothed as SPH smooths it. The model is rho_model(r) = int rho_ex(r + z; R) K_w(z) dz, where
  rho_ex(.; R) is the self-similar profile stretched to put its shock at R and K_w is the SPH
  kernel of the run projected onto a line (its 1D marginal: the profile of a radial field seen
  by a kernel of smoothing length w, exact for a plane front and good to O(h/R) for a curved
  one); (R, w) minimise the squared residual of the binned density within [0.5, 1.35] x the
  analytic radius. w absorbs the extra smearing of the viscosity, R is then unbiased by the
  smearing: for a perfect SPH run (the exact field sampled by the kernel) R_fit = R_exact,
  while R_peak < R_exact and R_half > R_exact by a fraction of h.
* ``R_mass``: the Lagrangian estimator: the particles that the shock has passed (entropy function
  P / rho^gamma above half of its strong-shock value A2 = P2 / rho2^gamma, the middle of the
  entropy jump; the shells behind have higher entropy) hold the mass rho0 V(R_mass) that the
  exact shock has swept up. It depends on the smeared front only through where along it the
  entropy is generated.
"""

from __future__ import annotations

from functools import lru_cache, partial
from pathlib import Path

import numpy as np

from lucy.analysis.plotting import _atomic_savefig, plt
from lucy.analytic import sedov_profile, sedov_radius
from lucy.physics.kernels import get_kernel
from lucy.setups import sedov as sedov_setup
from lucy.verify.base import Check, Problem, Result, fmt, order_of, remove_snapshots, run_sim

GAMMA = 5.0 / 3.0
T_END = 0.05
SIZES = {2: {"quick": [64], "full": [64, 128, 256]}, 3: {"quick": [24], "full": [16, 24, 32, 48]}}
# L1(rho) orders lucy measures (64-256 in 2D, 16-32 in 3D): 0.50 and 0.10 -- the profile error
# is pre-asymptotic at R/h ~ 10-30 (peak density, centre); bounds: measured less 0.1, and in 3D
# at least that the error falls
ORDER_BOUND = {2: 0.4, 3: 0.0}


@lru_cache(maxsize=16)
def projected_kernel(name: str, dim: int, nz: int = 201) -> tuple[np.ndarray, np.ndarray]:
    """1D marginal K(z) of the dim-dimensional kernel with h = 1 on z in [-R, R] (K integrates
    to 1): K(z) = int W(sqrt(z^2 + s^2)) d^(dim-1) s."""
    k = get_kernel(name, dim)
    R = k.support
    z = np.linspace(-R, R, nz)
    s = np.linspace(0.0, R, 2001)
    zz, ss = np.meshgrid(z, s, indexing="ij")
    w = k.W(np.sqrt(zz**2 + ss**2), 1.0)
    if dim == 1:
        K = k.W(np.abs(z), 1.0)
    elif dim == 2:
        K = 2.0 * np.trapezoid(w, s, axis=1)
    else:
        K = 2.0 * np.pi * np.trapezoid(w * ss, s, axis=1)
    K /= np.trapezoid(K, z)
    return z, K


def fit_shock_radius(r_bin, rho_bin, t, E, rho0, dim, kernel, R0, w0) -> tuple[float, float]:
    """(R_fit, w_fit): least-squares fit of the kernel-smoothed, stretched exact density profile
    to a binned density profile (see the module docstring)."""
    from scipy.optimize import least_squares

    R_ex = sedov_radius(t, E, rho0, GAMMA, dim)
    zk, K = projected_kernel(kernel, dim)

    def model(params):
        R, w = params
        rr = r_bin[:, None] + w * zk[None, :]
        prof = sedov_profile(np.abs(rr).ravel() * R_ex / R, t, E, rho0, GAMMA, dim)[0]
        return np.trapezoid(prof.reshape(rr.shape) * K[None, :], zk, axis=1)

    sol = least_squares(
        lambda q: model(q) - rho_bin,
        x0=[R0, w0],
        bounds=([0.5 * R0, 0.05 * w0], [1.5 * R0, 20 * w0]),
    )
    return float(sol.x[0]), float(sol.x[1])


def measure(sim, p, dim: int, kernel: str) -> dict[str, float]:
    part = sim.particles
    t = sim.time
    centre = np.full(3, 0.5 * p.size)
    R_ex = sedov_radius(t, p.E, p.rho, GAMMA, dim)
    dx = part.x[:, :dim] - centre[:dim]
    r = np.linalg.norm(dx, axis=1)
    vr = np.einsum("ij,ij->i", part.v[:, :dim], dx) / np.maximum(r, 1e-300)
    # binned profile, bins of ~1/3 of the mean post-shock smoothing length
    near = np.abs(r - R_ex) < 0.15 * R_ex
    h_sh = float(np.median(part.h[near]))
    nb = max(20, int(0.5 * p.size / (h_sh / 3.0)))
    edges = np.linspace(0.0, 0.5 * p.size, nb + 1)
    idx = np.clip(np.digitize(r, edges) - 1, 0, nb - 1)
    cnt = np.bincount(idx, minlength=nb)
    rb = 0.5 * (edges[1:] + edges[:-1])
    rho_b = np.bincount(idx, weights=part.rho, minlength=nb) / np.maximum(cnt, 1)
    ok = cnt > 0
    rb, rho_b = rb[ok], rho_b[ok]
    ipk = int(np.argmax(rho_b))
    R_peak = float(rb[ipk])
    R_half = sedov_setup.shock_radius(
        part.x, part.rho, centre, dim, p.rho, rmax=0.5 * p.size, nbins=nb
    )
    win = (rb > 0.5 * R_ex) & (rb < 1.35 * R_ex)
    R_fit, w_fit = fit_shock_radius(rb[win], rho_b[win], t, p.E, p.rho, dim, kernel, R_half, h_sh)
    # mass estimator: the shocked particles (entropy P / rho^gamma above half its post-shock
    # value A2, the middle of the entropy jump) hold the mass rho0 V(R_mass) swept by the shock
    A = part.P / part.rho**GAMMA
    A2 = (2.0 / (GAMMA + 1) * p.rho * (2.0 / (dim + 2.0) * R_ex / t) ** 2) / (
        p.rho * (GAMMA + 1) / (GAMMA - 1)
    ) ** GAMMA
    shocked = A > 0.5 * A2
    unit_ball = np.pi if dim == 2 else 4.0 * np.pi / 3.0
    R_mass = float((part.m[shocked].sum() / (p.rho * unit_ball)) ** (1.0 / dim))
    # profile errors inside 1.2 R: relative to the post-shock (strong-shock) values
    sel = r < 1.2 * R_ex
    ex_rho, ex_v, ex_P = sedov_profile(r[sel], t, p.E, p.rho, GAMMA, dim)
    r_dot = 2.0 / (dim + 2.0) * R_ex / t
    rho2 = p.rho * (GAMMA + 1) / (GAMMA - 1)
    v2 = 2.0 * r_dot / (GAMMA + 1)
    P2 = 2.0 * p.rho * r_dot**2 / (GAMMA + 1)
    return {
        "R_exact": R_ex,
        "R_peak": R_peak,
        "R_half": R_half,
        "R_fit": R_fit,
        "R_mass": R_mass,
        "w_fit/h": w_fit / h_sh,
        "err_peak": R_peak / R_ex - 1,
        "err_half": R_half / R_ex - 1,
        "err_fit": R_fit / R_ex - 1,
        "err_mass": R_mass / R_ex - 1,
        "h_shock": h_sh,
        "rho_max/rho2": float(part.rho.max() / rho2),
        "l1_rho": float(np.mean(np.abs(part.rho[sel] - ex_rho)) / rho2),
        "l1_v": float(np.mean(np.abs(vr[sel] - ex_v)) / v2),
        "l1_P": float(np.mean(np.abs(part.P[sel] - ex_P)) / P2),
    }


def _cfg(dim: int, n: int):
    return {
        "initial_conditions": {"setup": "sedov", "dim": dim, "n": n},
        "hydro": {"gamma": GAMMA},
        "time": {"t_end": T_END},
    }


def _plot(sim, p, dim, m, path):
    part = sim.particles
    centre = np.full(3, 0.5 * p.size)
    dx = part.x[:, :dim] - centre[:dim]
    r = np.linalg.norm(dx, axis=1)
    vr = np.einsum("ij,ij->i", part.v[:, :dim], dx) / np.maximum(r, 1e-300)
    rs = np.linspace(0.0, 0.5 * p.size, 1000)
    ex = sedov_profile(rs, sim.time, p.E, p.rho, GAMMA, dim)
    fig, axes = plt.subplots(1, 3, figsize=(14, 4))
    step = max(1, part.n // 20000)
    for ax, val, exv, lab in zip(
        axes, [part.rho, vr, part.P], ex, [r"$\rho$", "$v_r$", "$P$"], strict=True
    ):
        ax.plot(r[::step], val[::step], ".", ms=1, alpha=0.4, color="C0", label="lucy")
        ax.plot(rs, exv, "k-", lw=1.1, label="Sedov-Taylor")
        for key, ls in (("R_peak", ":"), ("R_half", "--"), ("R_fit", "-"), ("R_mass", "-.")):
            ax.axvline(m[key], color="C3", ls=ls, lw=0.8, label=key if lab == r"$\rho$" else None)
        ax.set_xlim(0, 0.5 * p.size)
        ax.set_xlabel("r")
        ax.set_ylabel(lab)
    axes[0].legend(fontsize=7)
    fig.suptitle(
        f"Sedov blast {dim}D, N = {part.n}, t = {sim.time:g}: R_fit/R = {1 + m['err_fit']:.4f}, "
        f"R_half/R = {1 + m['err_half']:.4f}, R_peak/R = {1 + m['err_peak']:.4f}"
    )
    fig.tight_layout()
    return _atomic_savefig(fig, path)


def _sedov(level: str, outdir: Path, scheme: list[str], dim: int) -> Result:
    key = f"sedov{dim}d"
    ns = SIZES[dim][level]
    res = Result(
        key=key,
        title=f"Sedov-Taylor blast, {dim}D",
        columns=[
            "n",
            "N",
            "R_peak/R-1",
            "R_half/R-1",
            "R_fit/R-1",
            "R_mass/R-1",
            "w_fit/h",
            "L1(rho)",
            "L1(v)",
            "L1(P)",
            "steps",
            "wall [s]",
        ],
    )
    ms = []
    for n in ns:
        sim, wall = run_sim(_cfg(dim, n), scheme, outdir / f"{key}_{n}")
        remove_snapshots(outdir / f"{key}_{n}")
        p = sedov_setup.Params(**sim.config.initial_conditions.params)
        m = measure(sim, p, dim, sim.config.hydro.kernel)
        ms.append(m)
        res.rows.append(
            [
                n,
                sim.particles.n,
                m["err_peak"],
                m["err_half"],
                m["err_fit"],
                m["err_mass"],
                m["w_fit/h"],
                m["l1_rho"],
                m["l1_v"],
                m["l1_P"],
                sim.step_count,
                wall,
            ]
        )
    res.figures.append(_plot(sim, p, dim, m, outdir / f"{key}.png"))
    o = order_of(ns, [m["l1_rho"] for m in ms])
    res.data = {"measures": ms, "order": o, "ns": ns}
    res.resolutions = ", ".join(str(r[1]) for r in res.rows) + " particles"
    res.order = f"L1(rho) {fmt(o)}"
    m = ms[-1]
    res.summary = (
        f"N = {res.rows[-1][1]}: R_fit/R - 1 = {100 * m['err_fit']:+.2f}% "
        f"(half-height {100 * m['err_half']:+.2f}%, peak {100 * m['err_peak']:+.2f}%); "
        f"L1(rho)/rho2 = {fmt(m['l1_rho'])}"
    )
    res.checks.append(
        Check(
            f"|R_fit - R| / h_shock, N = {res.rows[-1][1]}",
            abs(m["err_fit"]) * m["R_exact"] / m["h_shock"],
            "<",
            1.0,
            "an SPH shock is located to within its smoothing length "
            "(h_shock: median h within 15% of R); the bound shrinks with resolution",
        )
    )
    if len(ns) >= 3:
        res.checks.append(
            Check(
                "convergence order of L1(rho)",
                o,
                ">",
                ORDER_BOUND[dim],
                "first order at best (shock smeared over ~2h, Price 2012); bound: lucy's "
                "measured order (2D 0.50, 3D 0.10: pre-asymptotic) less 0.1, >= 0",
            )
        )
    res.notes.append(
        "R_fit: fit of the kernel-smoothed exact profile (see lucy/verify/sedov.py); L1 norms are "
        "particle means over r < 1.2 R relative to the strong-shock values rho2, v2, P2."
    )
    return res


def compare_sedov(outdir: Path, scheme: list[str]) -> dict[str, float]:
    """Scheme comparison: 2D Sedov at N = 128^2."""
    sim, wall = run_sim(_cfg(2, 128), scheme, outdir / "cmp_sedov")
    remove_snapshots(outdir / "cmp_sedov")
    p = sedov_setup.Params(**sim.config.initial_conditions.params)
    m = measure(sim, p, 2, sim.config.hydro.kernel)
    return {
        "Sedov2D R_fit/R-1": m["err_fit"],
        "Sedov2D L1(rho)": m["l1_rho"],
        "Sedov2D wall [s]": wall,
    }


PROBLEMS = [
    Problem("sedov2d", "Sedov-Taylor blast, 2D", partial(_sedov, dim=2), compare_sedov),
    Problem("sedov3d", "Sedov-Taylor blast, 3D", partial(_sedov, dim=3)),
]
