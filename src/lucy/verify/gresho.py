"""Gresho-Chan vortex (2D): L1(v_phi) at t = 1 against the steady solution, constant alpha = 1
against the Cullen-Dehnen switch, and the convergence order.

The runs use the quintic (M6) kernel with hfact = 1.2 (~41 neighbours in 2D): with the cubic
spline (~18 neighbours) the zeroth-order error of SPH on the sheared lattice dominates
(inviscid runs at 64^2 reach L1 = 0.11, no better than the switch; see the report notes), as
Dehnen & Aly (2012) found when they ran this test against the kernel and neighbour number.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lucy.analysis.plotting import _atomic_savefig, plt
from lucy.analytic import gresho_vphi
from lucy.setups import gresho as gresho_setup
from lucy.verify.base import Check, Problem, Result, fmt, order_of, remove_snapshots, run_sim

GAMMA = 5.0 / 3.0
KERNEL = ["hydro.kernel=quintic", "hydro.hfact=1.2"]
VARIANTS = {
    "alpha=1": ["viscosity.switch=none", "viscosity.alpha=1"],
    "cullen-dehnen": ["viscosity.switch=cullen-dehnen"],
}
SIZES = {"quick": [64], "full": [32, 64, 128]}
N_ACCEPT = 64  # the acceptance resolution


def _cfg(n: int):
    return {
        "initial_conditions": {"setup": "gresho", "n": n},
        "hydro": {"gamma": GAMMA},
        "time": {"t_end": 1.0},
    }


def _gresho(level: str, outdir: Path, scheme: list[str]) -> Result:
    ns = SIZES[level]
    res = Result(
        key="gresho",
        title="Gresho-Chan vortex, 2D",
        columns=["n", "N", "viscosity", "L1(v_phi)", "steps", "wall [s]"],
    )
    l1 = {v: [] for v in VARIANTS}
    finals = {}
    for n in ns:
        for name, ov in VARIANTS.items():
            tag = f"gresho_{name}_{n}"
            sim, wall = run_sim(_cfg(n), scheme + KERNEL + ov, outdir / tag)
            remove_snapshots(outdir / tag)
            e = gresho_setup.l1_vphi(sim.particles.x, sim.particles.v)
            l1[name].append(e)
            res.rows.append([n, sim.particles.n, name, e, sim.step_count, wall])
            finals[name] = sim
    orders = {v: order_of(ns, l1[v]) for v in VARIANTS}
    k = ns.index(N_ACCEPT)
    ratio = l1["alpha=1"][k] / l1["cullen-dehnen"][k]
    res.data = {"l1": l1, "orders": orders, "ratio": ratio, "ns": ns}
    res.resolutions = ", ".join(f"{n}^2" for n in ns)
    res.order = ", ".join(f"{v}: {fmt(o)}" for v, o in orders.items()) if len(ns) > 1 else "-"
    res.summary = (
        f"{N_ACCEPT}^2: L1(v_phi) = {fmt(l1['alpha=1'][k])} (alpha = 1) vs "
        f"{fmt(l1['cullen-dehnen'][k])} (Cullen-Dehnen), ratio {fmt(ratio)}"
    )
    res.checks += [
        Check(
            f"L1(alpha=1) / L1(cullen-dehnen) at {N_ACCEPT}^2",
            ratio,
            ">",
            2.0,
            "issue 3 acceptance (the switch must at least halve the error)",
        ),
    ]
    if len(ns) >= 3:
        res.checks.append(
            Check(
                "convergence order, cullen-dehnen",
                orders["cullen-dehnen"],
                ">",
                0.5,
                "L1 must fall with resolution; SPH at fixed neighbour number converges slower "
                "than first order on this test (Dehnen & Aly 2012)",
            )
        )
    res.notes.append(
        "Kernel: quintic (M6), hfact = 1.2; L1 = particle mean |v_phi - v_phi,exact| over r < 0.5 "
        "(equal masses, rho = 1: the area-weighted L1 of Springel 2010)."
    )
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.2))
    rs = np.linspace(0, 0.5, 400)
    for name, sim in finals.items():
        r, vphi = gresho_setup.vphi_of(sim.particles.x, sim.particles.v)
        axes[0].plot(r, vphi, ".", ms=0.6, alpha=0.4, label=f"{name} ({ns[-1]}^2)")
    axes[0].plot(rs, gresho_vphi(rs), "k-", lw=1.1, label="steady solution")
    axes[0].set_xlim(0, 0.5)
    axes[0].set_xlabel("r")
    axes[0].set_ylabel(r"$v_\phi$ at t = 1")
    axes[0].legend(fontsize=8, markerscale=10)
    for name in VARIANTS:
        axes[1].loglog(ns, l1[name], "o-", label=f"{name} (order {fmt(orders[name])})")
    axes[1].set_xlabel("n (N = n^2)")
    axes[1].set_ylabel(r"L1($v_\phi$)")
    axes[1].legend(fontsize=8)
    fig.suptitle("Gresho-Chan vortex at t = 1 (quintic kernel)")
    fig.tight_layout()
    res.figures.append(_atomic_savefig(fig, outdir / "gresho.png"))
    return res


def compare_gresho(outdir: Path, scheme: list[str]) -> dict[str, float]:
    """Scheme comparison: Gresho at 64^2 (quintic kernel)."""
    sim, wall = run_sim(_cfg(64), KERNEL + scheme, outdir / "cmp_gresho")
    remove_snapshots(outdir / "cmp_gresho")
    return {
        "Gresho L1(v_phi)": gresho_setup.l1_vphi(sim.particles.x, sim.particles.v),
        "Gresho wall [s]": wall,
    }


PROBLEMS = [Problem("gresho", "Gresho-Chan vortex, 2D", _gresho, compare_gresho)]
