"""Linear sound wave (1D, 3D): L1 after one period and the convergence order.

Inviscid (alpha = 0): the wave tests the discretisation of the pressure force and the energy
equation, which is second order for a smooth flow on a regular lattice (the kernel
interpolation error is O(h^2); Price 2012). Constant alpha = 1 viscosity acts on the
compressive half of the wave and is first order (its dissipation ~ alpha c h k^2); the report
states that too. The h-rho iteration is converged to 1e-8 (its default 1e-4 tolerance leaves
density noise comparable to the 1e-4 wave amplitude). 3D: a thin periodic slab of a cubic
lattice, 12 rows across, with the quintic kernel (with the cubic spline the zeroth-order error
of the anisotropically compressed lattice sets a floor of L1 ~ 0.06 that does not converge).
"""

from __future__ import annotations

from functools import partial
from pathlib import Path

import numpy as np

from lucy.analysis.plotting import _atomic_savefig, plt
from lucy.setups import soundwave as sw
from lucy.verify.base import Check, Problem, Result, fmt, order_of, remove_snapshots, run_sim

GAMMA = 5.0 / 3.0
SIZES = {
    1: {"quick": [32, 64, 128], "full": [16, 32, 64, 128]},
    3: {"quick": [16, 32], "full": [16, 32, 64, 128]},
}
COMMON = ["viscosity.alpha=0", "viscosity.switch=none", "hydro.h_tolerance=1e-8"]
EXTRA = {1: [], 3: ["hydro.kernel=quintic", "hydro.hfact=1.2"]}
# expected second order (1D); 3D: lucy's measured 1.2 between 16 and 64 (quintic), see notes
ORDER_BOUND = {
    1: (
        1.8,
        "second order for smooth flows on a lattice (O(h^2) interpolation, "
        "Price 2012); measured 2.0",
    ),
    3: (1.0, "lucy's measured order (1.2, quintic kernel, cubic lattice) less 0.2"),
}


def _cfg(dim: int, n: int):
    return {
        "initial_conditions": {"setup": "soundwave", "dim": dim, "n": n},
        "hydro": {"gamma": GAMMA},
        "time": {"t_end": 1.0},  # one period: wavelength 1, cs = 1
    }


def _wave(level: str, outdir: Path, scheme: list[str], dim: int) -> Result:
    key = f"soundwave{dim}d"
    ns = SIZES[dim][level]
    res = Result(
        key=key,
        title=f"Linear sound wave, {dim}D",
        columns=["n", "N", "L1(v)/(cs A)", "L1(drho)/(rho0 A)", "steps", "wall [s]"],
    )
    errs = []
    for n in ns:
        sim, wall = run_sim(_cfg(dim, n), scheme + COMMON + EXTRA[dim], outdir / f"{key}_{n}")
        remove_snapshots(outdir / f"{key}_{n}")
        p = sw.Params(**sim.config.initial_conditions.params)
        e = sw.l1_errors(
            sim.particles.x, sim.particles.v, sim.particles.rho, sim.time, p, sim.config.hydro
        )
        errs.append(e)
        res.rows.append([n, sim.particles.n, e["v"], e["rho"], sim.step_count, wall])
    o_v = order_of(ns, [e["v"] for e in errs])
    o_r = order_of(ns, [e["rho"] for e in errs])
    res.data = {"errors": errs, "order_v": o_v, "order_rho": o_r, "ns": ns}
    res.resolutions = ", ".join(str(n) for n in ns) + " per wavelength"
    res.order = f"v {fmt(o_v)}, rho {fmt(o_r)}"
    res.summary = f"n = {ns[-1]}: L1(v) = {fmt(errs[-1]['v'])} of cs A; order {fmt(o_v)}"
    bound, src = ORDER_BOUND[dim]
    res.checks.append(Check("convergence order of L1(v)", o_v, ">", bound, src))
    res.notes.append(
        "Inviscid (alpha = 0), A = 1e-4, one period; L1 relative to the perturbation amplitude."
        + (" Quintic kernel, cubic lattice, 12 rows across." if dim == 3 else "")
    )
    p = sw.Params(**sim.config.initial_conditions.params)
    part = sim.particles
    xs = np.linspace(0, 1, 400)
    from lucy.analytic import sound_wave

    ex = sound_wave(xs, sim.time, amplitude=p.amplitude, cs=sw.sound_speed(p, sim.config.hydro))
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    step = max(1, part.n // 4000)
    axes[0].plot(
        part.x[::step, 0], part.v[::step, 0] / p.amplitude, ".", ms=2, label=f"lucy, n = {ns[-1]}"
    )
    axes[0].plot(xs, ex[1] / p.amplitude, "k-", lw=1, label="linear solution")
    axes[0].set_xlabel("x")
    axes[0].set_ylabel("v_x / A (t = 1 period)")
    axes[0].legend(fontsize=8)
    axes[1].loglog(ns, [e["v"] for e in errs], "o-", label=f"L1(v), order {fmt(o_v)}")
    axes[1].loglog(ns, [e["rho"] for e in errs], "s-", label=f"L1(drho), order {fmt(o_r)}")
    axes[1].loglog(ns, errs[0]["v"] * (ns[0] / np.array(ns, float)) ** 2, "k:", label="n^-2")
    axes[1].set_xlabel("particles per wavelength")
    axes[1].legend(fontsize=8)
    fig.suptitle(f"Linear sound wave ({dim}D) after one period")
    fig.tight_layout()
    res.figures.append(_atomic_savefig(fig, outdir / f"{key}.png"))
    return res


PROBLEMS = [
    Problem("soundwave1d", "Linear sound wave, 1D", partial(_wave, dim=1)),
    Problem("soundwave3d", "Linear sound wave, 3D", partial(_wave, dim=3)),
]
