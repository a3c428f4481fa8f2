"""Kelvin-Helmholtz instability (McNally, Lyra & Passy 2012): growth of the mode amplitude M(t)
against a converged grid reference (:mod:`lucy.verify.kh_reference`).

Kernel: quintic (M6), hfact = 1.2 -- Tricco (2019) found a high-order kernel necessary to
resolve the seeded mode. Four dissipation variants at one resolution show what the roll-ups
need (constant alpha = 1 with and without conductivity, the Cullen-Dehnen switch with and
without it), and the switch + conductivity run at the highest resolution is held to the issue's
bound: M within 20% of the reference for t <= 1.5.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lucy.analysis.plotting import _atomic_savefig, plt
from lucy.analytic.kh import DATA, load_reference
from lucy.io import load_snapshot
from lucy.setups import kh as kh_setup
from lucy.verify.base import Check, Problem, Result, fmt, remove_snapshots, run_sim

GAMMA = 5.0 / 3.0
KERNEL = ["hydro.kernel=quintic", "hydro.hfact=1.2"]
_MG = ["viscosity.form=monaghan-gingold", "viscosity.alpha=1"]
VARIANTS = {
    "alpha=1": _MG + ["viscosity.switch=none", "conductivity.alpha_u=0"],
    "alpha=1 + cond": _MG + ["viscosity.switch=none", "conductivity.alpha_u=1"],
    "CD": _MG + ["viscosity.switch=cullen-dehnen", "conductivity.alpha_u=0"],
    "CD + cond": _MG + ["viscosity.switch=cullen-dehnen", "conductivity.alpha_u=1"],
    "CD x Balsara + cond": _MG
    + ["viscosity.switch=cullen-dehnen+balsara", "conductivity.alpha_u=1"],
}
# The switch + conductivity held to the acceptance bound: with the Monaghan-Gingold form the
# Balsara factor multiplies the whole Pi_ab, its beta mu^2 term included, which the
# Cullen-Dehnen switch alone leaves on in the shear layer (see the scheme comparison)
BEST = "CD x Balsara + cond"
# level -> (resolution of the variant study, variants run there, higher resolutions, the
# variants run at those, t_end)
PLAN = {
    "quick": (48, ["alpha=1", BEST], [], [BEST], 1.0),
    "full": (64, list(VARIANTS), [128, 256], ["CD + cond", BEST], 1.5),
}
T_ACCEPT = 1.5
TOL = 0.20


def _cfg(n: int, t_end: float):
    return {
        "initial_conditions": {"setup": "kh", "n": n},
        "hydro": {"gamma": GAMMA},
        "time": {"t_end": t_end},
    }


def mode_curve(outdir: Path, scheme: list[str], n: int, t_end: float, dt: float = 0.05):
    """Run KH at n and return (times, M, sim, wall seconds); snapshots are removed after."""
    sim, wall = run_sim(_cfg(n, t_end), scheme, outdir, dt_out=dt)
    rows = []
    for path in sorted(Path(outdir).glob("snapshot_*.hdf5")):
        s = load_snapshot(path)
        rows.append((s.time, kh_setup.mode_amplitude(s.x, s.v[:, 1], s.h**2)))
    remove_snapshots(outdir)
    t, M = np.array(rows).T
    return t, M, sim, wall


def max_rel_dev(t, M, ref, t_max: float) -> float:
    """max over t <= t_max of |M / M_ref - 1| (reference interpolated to t)."""
    sel = t <= t_max + 1e-9
    Mr = np.interp(t[sel], ref["t"], ref["M"])
    return float(np.max(np.abs(M[sel] / Mr - 1.0)))


def _kh(level: str, outdir: Path, scheme: list[str]) -> Result:
    ref = load_reference()
    n_var, variants, n_more, series, t_end = PLAN[level]
    res = Result(
        key="kh",
        title="Kelvin-Helmholtz (McNally et al. 2012), 2D",
        columns=[
            "n",
            "N",
            "dissipation",
            "M(1.0)",
            "M(1.5)",
            "M_ref(1.0)",
            "M_ref(1.5)",
            "max |M/M_ref - 1| (t <= t_end)",
            "steps",
            "wall [s]",
        ],
    )
    curves = {}
    runs = [(n_var, v) for v in variants] + [(n, v) for n in n_more for v in series]
    for n, name in runs:
        tag = f"kh_{name.replace(' ', '').replace('+', '_')}_{n}"
        t, M, sim, wall = mode_curve(outdir / tag, scheme + KERNEL + VARIANTS[name], n, t_end)
        curves[(n, name)] = (t, M)
        dev = max_rel_dev(t, M, ref, min(T_ACCEPT, t_end))
        res.rows.append(
            [
                n,
                sim.particles.n,
                name,
                float(np.interp(1.0, t, M)),
                float(np.interp(1.5, t, M)) if t[-1] >= 1.5 - 1e-9 else None,
                float(np.interp(1.0, ref["t"], ref["M"])),
                float(np.interp(1.5, ref["t"], ref["M"])),
                dev,
                sim.step_count,
                wall,
            ]
        )
        last = sim
    n_hi = max([n_var] + n_more)
    t_hi, M_hi = curves[(n_hi, BEST)]
    dev_hi = max_rel_dev(t_hi, M_hi, ref, min(T_ACCEPT, t_end))
    others = [
        f"{name}: {fmt(max_rel_dev(*curves[(n_hi, name)], ref, min(T_ACCEPT, t_end)))}"
        for name in series
        if name != BEST and (n_hi, name) in curves
    ]
    t1 = min(1.0, t_end)
    m_best = float(np.interp(t1, *curves[(n_var, BEST)]))
    m_a1 = float(np.interp(t1, *curves[(n_var, "alpha=1")]))
    m_ref = float(np.interp(t1, ref["t"], ref["M"]))
    res.data = {"curves": {f"{k[1]} {k[0]}": v for k, v in curves.items()}, "dev_hi": dev_hi}
    res.resolutions = ", ".join(sorted({f"{n}^2" for n, _ in runs}))
    res.summary = (
        f"{n_hi}^2 {BEST}: max |M/M_ref - 1| = {fmt(dev_hi)} for t <= {min(T_ACCEPT, t_end)}"
        + (f" ({'; '.join(others)})" if others else "")
        + "; "
        f"M({t1:g}) at {n_var}^2: {fmt(m_best)} ({BEST}) vs {fmt(m_a1)} (alpha = 1), "
        f"reference {fmt(m_ref)}"
    )
    res.checks += [
        Check(
            f"M({t1:g}) [{BEST}] / M({t1:g}) [alpha=1], {n_var}^2",
            m_best / m_a1,
            ">",
            2.0,
            "the switch and conductivity are needed for the roll-ups (McNally et al. 2012; "
            "Tricco 2019): they must at least double the amplitude",
        ),
    ]
    if level == "full":
        res.checks.append(
            Check(
                f"max |M/M_ref - 1| for t <= {T_ACCEPT}, {n_hi}^2, {BEST}",
                dev_hi,
                "<",
                TOL,
                "issue 3 acceptance (20% of the converged grid reference)",
            )
        )
    sizes = ", ".join(f"{int(s)}^2" for s in ref["sizes"])
    res.notes += [
        f"Reference: {DATA.name}, lucy.verify.fv (MUSCL-Hancock + HLLC) at {sizes}; it is the "
        f"finest grid, and the finest two differ by at most "
        f"{fmt(float(np.max(ref['M_err'][ref['t'] <= T_ACCEPT] / ref['M'][ref['t'] <= T_ACCEPT])))}"
        f" (relative) for t <= {T_ACCEPT}.",
        "Mode amplitude: McNally et al. (2012) eqs. 10-13 with h_i^2 as the area weights "
        "(proportional to m/rho in SPH).",
        f"{BEST} (Monaghan-Gingold form) is held to the bound: the scheme comparison shows it "
        "growing the mode fastest; with the Cullen-Dehnen switch alone the beta mu^2 term of "
        "Pi_ab (not scaled by alpha) stays on in the shear layer and damps the growth.",
    ]
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.8))
    ax = axes[0]
    ax.semilogy(
        ref["t"], ref["M"], "k-", lw=1.6, label=f"grid reference ({int(ref['sizes'][-1])}^2)"
    )
    ax.fill_between(
        ref["t"], ref["M"] * (1 - TOL), ref["M"] * (1 + TOL), color="0.85", label="+-20%"
    )
    for (n, name), (t, M) in curves.items():
        ax.semilogy(t, M, "o-" if name == BEST else ".--", ms=3, label=f"{name}, {n}^2")
    ax.set_xlim(0, t_end)
    ax.set_xlabel("t")
    ax.set_ylabel("mode amplitude M")
    ax.legend(fontsize=7)
    part = last.particles
    sc = axes[1].scatter(part.x[:, 0], part.x[:, 1], c=part.rho, s=0.2, cmap="viridis")
    axes[1].set_aspect("equal")
    axes[1].set_xlim(0, 1)
    axes[1].set_ylim(0, 1)
    axes[1].set_title(f"density at t = {last.time:g}, {n_hi}^2, {BEST}", fontsize=9)
    fig.colorbar(sc, ax=axes[1])
    fig.suptitle("Kelvin-Helmholtz, McNally et al. (2012) initial condition, quintic kernel")
    fig.tight_layout()
    res.figures.append(_atomic_savefig(fig, outdir / "kh.png"))
    return res


def compare_kh(outdir: Path, scheme: list[str]) -> dict[str, float]:
    """Scheme comparison: KH at 64^2 to t = 1.5 (quintic kernel)."""
    ref = load_reference()
    t, M, _, wall = mode_curve(outdir / "cmp_kh", KERNEL + scheme, 64, 1.5)
    return {
        "KH M(1.5)/M_ref": float(np.interp(1.5, t, M) / np.interp(1.5, ref["t"], ref["M"])),
        "KH wall [s]": wall,
    }


PROBLEMS = [Problem("kh", "Kelvin-Helmholtz (McNally et al. 2012), 2D", _kh, compare_kh)]
