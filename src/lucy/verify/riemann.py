"""Shock tubes: Sod (1D and 3D) and Toro's tests 2-5 against the exact Riemann solution."""

from __future__ import annotations

from functools import partial
from pathlib import Path

import numpy as np

from lucy.analysis.plotting import _atomic_savefig, plt
from lucy.analytic import exact_riemann
from lucy.setups import sod
from lucy.verify.base import Check, Problem, Result, fmt, order_of, remove_snapshots, run_sim

GAMMA = 1.4

# Toro (2009), Table 4.1: (rho_L, u_L, p_L, rho_R, u_R, p_R) and the output times of his
# section 4.3.3 figures; gamma = 1.4
TORO = {
    2: ("123 problem (two rarefactions, near vacuum)", (1.0, -2.0, 0.4, 1.0, 2.0, 0.4), 0.15),
    3: ("left half of the blast wave", (1.0, 0.0, 1000.0, 1.0, 0.0, 0.01), 0.012),
    4: ("right half of the blast wave", (1.0, 0.0, 0.01, 1.0, 0.0, 100.0), 0.035),
    5: (
        "collision of two strong shocks",
        (5.99924, 19.5975, 460.894, 5.99242, -6.19633, 46.0950),
        0.035,
    ),
}
WINDOW = 0.5  # half-width of the L1 window about the interface of tube 1

SOD_N = {"quick": [200, 400], "full": [200, 400, 800, 1600]}
SOD3D_N = {"quick": [32, 48], "full": [48, 70, 100]}
TORO_N = {"quick": [200], "full": [200, 400, 800]}


def _wave_extent(state, t: float) -> float:
    """Largest |x - x0| / t reached by any wave of the Riemann problem ``state`` (sampled)."""
    rl, ul, pl, rr, ur, pr = state
    s = np.linspace(-300.0, 300.0, 600001)
    rho, v, p, _ = exact_riemann(s, 1.0, rl, ul, pl, rr, ur, pr, GAMMA)
    left = (rho == rl) & (v == ul) & (p == pl)
    right = (rho == rr) & (v == ur) & (p == pr)
    moved = ~(left | right)
    return float(np.abs(s[moved]).max()) if moved.any() else 0.0


def tube_length(state, t: float, margin: float = 0.1) -> float:
    """Length L of each state's region such that no wave from the mirror interface (x = 0 of the
    doubled periodic tube, whose Riemann problem has the two states swapped) nor any product of
    its interaction with the waves of tube 1 enters the window |x - L| < 0.5 by time t:
    L = 0.5 + 1.2 S t + margin, S the fastest wave speed of either problem."""
    rl, ul, pl, rr, ur, pr = state
    s = max(_wave_extent(state, t), _wave_extent((rr, ur, pr, rl, ul, pl), t))
    return float(np.ceil((0.5 + 1.2 * s * t + margin) * 20.0) / 20.0)


def _riemann_cfg(n: int, dim: int, state, t_end: float, length: float, transverse: int = 16):
    rl, ul, pl, rr, ur, pr = state
    ic = {"setup": "sod", "dim": dim, "n": n, "length": length, "rho_l": rl, "v_l": ul}
    ic.update({"P_l": pl, "rho_r": rr, "v_r": ur, "P_r": pr})
    if dim > 1:
        ic["transverse"] = transverse
    return {"initial_conditions": ic, "hydro": {"gamma": GAMMA}, "time": {"t_end": t_end}}


def _plot_tube(ax_row, part, p, t, window=None, label=""):
    x = part.x[:, 0]
    lo, hi = (
        (0.5 * p.length, 1.5 * p.length)
        if window is None
        else (p.length - window, p.length + window)
    )
    sel = (x >= lo) & (x < hi)
    xs = np.linspace(lo, hi, 2000)
    ex = exact_riemann(xs, t, p.rho_l, p.v_l, p.P_l, p.rho_r, p.v_r, p.P_r, GAMMA, x0=p.length)
    vals = [part.rho[sel], part.v[sel, 0], part.P[sel], part.u[sel]]
    step = max(1, int(sel.sum()) // 5000)
    for ax, val, exv in zip(ax_row, vals, ex, strict=True):
        ax.plot(x[sel][::step], val[::step], ".", ms=1.5, color="C0")
        ax.plot(xs, exv, "k-", lw=0.8)
        ax.set_xlim(lo, hi)
    ax_row[0].set_ylabel(label, fontsize=8)


def _sod(level: str, outdir: Path, scheme: list[str], dim: int) -> Result:
    key = f"sod{dim}d"
    ns = SOD_N[level] if dim == 1 else SOD3D_N[level]
    state = (1.0, 0.0, 1.0, 0.125, 0.0, 0.1)
    rows, errs, sims = [], [], []
    for n in ns:
        sim, wall = run_sim(_riemann_cfg(n, dim, state, 0.2, 1.0), scheme, outdir / f"{key}_{n}")
        remove_snapshots(outdir / f"{key}_{n}")
        p = sod.Params(**sim.config.initial_conditions.params)
        q = sim.particles
        e = sod.l1_errors(q.x, q.v, q.rho, q.P, q.u, sim.time, p, GAMMA)
        errs.append(e)
        sims.append(sim)
        rows.append([n, q.n, e["rho"], e["v"], e["P"], e["u"], sim.step_count, wall])
    orders = {k: order_of(ns, [e[k] for e in errs]) for k in ("rho", "v", "P", "u")}
    res = Result(
        key=key,
        title=f"Sod shock tube, {dim}D" + (" (thin periodic box, hcp)" if dim == 3 else ""),
        columns=["n", "N", "L1(rho)", "L1(v)", "L1(P)", "L1(u)", "steps", "wall [s]"],
        rows=rows,
        resolutions=", ".join(str(r[1]) for r in rows) + " particles",
        order=", ".join(f"{k} {fmt(v)}" for k, v in orders.items()),
        data={"errors": errs, "orders": orders, "ns": ns},
    )
    e_ref = errs[ns.index(400)] if (dim == 1 and 400 in ns) else errs[-1]
    if dim == 1:
        res.summary = f"N = 450: L1(rho) = {fmt(e_ref['rho'])}, L1(P) = {fmt(e_ref['P'])}"
        res.checks += [
            Check(
                "L1(rho), N = 450",
                e_ref["rho"],
                "<",
                0.006,
                "tests/test_sod.py; SWIFT: 0.0048 (SPHENIX), 0.0038 (minimal SPH)",
            ),
            Check("L1(P), N = 450", e_ref["P"], "<", 0.007, "tests/test_sod.py"),
        ]
    else:
        n_hi = ns[-1]
        res.summary = (
            f"n = {n_hi} (N = {rows[-1][1]}): L1(rho) = {fmt(e_ref['rho'])}, "
            f"L1(P) = {fmt(e_ref['P'])}"
        )
        # the 3D tube at n particles per unit length matches the 1D one at the same n to within
        # the transverse lattice noise: bound = the 1D bound at N = 450 scaled to n by the 1D
        # first-order convergence (L1 ~ 1/n), +25% for the 3D lattice
        b = 0.006 * 400.0 / n_hi * 1.25
        res.checks.append(
            Check(
                f"L1(rho), n = {n_hi}",
                e_ref["rho"],
                "<",
                b,
                "1D bound (0.006 at n = 400) x 400/n x 1.25 (3D lattice noise)",
            )
        )
    if dim == 1:
        bound, src = (
            0.7,
            (
                "first order at discontinuities (Price 2012); lucy measures 0.88 "
                "(tests/test_sod.py: 0.8-1.0)"
            ),
        )
    else:
        bound, src = (
            0.5,
            (
                "lucy's measured 3D order (0.59, n = 48-100, hcp, 16 rows across) less 0.1: the "
                "transverse lattice noise slows it below the 1D 0.88"
            ),
        )
    if level == "quick":
        bound, src = 0.5, src + "; 0.5 for the two-point quick estimate"
    res.checks.append(Check("convergence order of L1(rho)", orders["rho"], ">", bound, src))
    fig, axes = plt.subplots(1, 4, figsize=(14, 3.4))
    p = sod.Params(**sims[-1].config.initial_conditions.params)
    _plot_tube(axes, sims[-1].particles, p, sims[-1].time, label=f"N = {rows[-1][1]}")
    for ax, lab in zip(axes, ["rho", "v_x", "P", "u"], strict=True):
        ax.set_title(lab)
    fig.suptitle(f"Sod shock tube ({dim}D) at t = 0.2 against the exact solution")
    fig.tight_layout()
    res.figures.append(_atomic_savefig(fig, outdir / f"{key}.png"))
    return res


def _toro(level: str, outdir: Path, scheme: list[str]) -> Result:
    ns = TORO_N[level]
    res = Result(
        key="toro",
        title="Toro (2009) tests 2-5, 1D",
        columns=["test", "L", "n", "N", "L1(rho)", "L1(v)", "L1(P)", "L1(u)", "min u", "steps"],
    )
    fig, axes = plt.subplots(4, 4, figsize=(14, 11))
    summary = []
    for row, (test, (text, state, t_end)) in enumerate(TORO.items()):
        length = tube_length(state, t_end)
        errs = []
        last = None
        for n in ns:
            tag = f"toro{test}_{n}"
            sim, _ = run_sim(_riemann_cfg(n, 1, state, t_end, length), scheme, outdir / tag)
            remove_snapshots(outdir / tag)
            p = sod.Params(**sim.config.initial_conditions.params)
            q = sim.particles
            e = sod.l1_errors(q.x, q.v, q.rho, q.P, q.u, sim.time, p, GAMMA, window=WINDOW)
            errs.append(e)
            umin = float(q.u.min())
            res.rows.append(
                [test, length, n, q.n, e["rho"], e["v"], e["P"], e["u"], umin, sim.step_count]
            )
            res.checks.append(
                Check(
                    f"test {test}, n = {n}: min u",
                    umin,
                    ">",
                    0.0,
                    "robustness: no negative internal energy (issue 3)",
                )
            )
            last = (sim, p)
        if len(ns) > 1:
            o = order_of(ns, [e["rho"] for e in errs])
            res.data[f"order_{test}"] = o
            summary.append(f"T{test} L1(rho) {fmt(errs[-1]['rho'])} (order {fmt(o)})")
            res.checks.append(
                Check(
                    f"test {test}: convergence order of L1(rho)",
                    o,
                    ">",
                    0.3,
                    "L1 must fall with resolution; first order is the SPH ideal at "
                    "discontinuities, the near-vacuum and wall-heating errors slow it",
                )
            )
        else:
            summary.append(f"T{test} L1(rho) {fmt(errs[-1]['rho'])}")
        sim, p = last
        _plot_tube(
            axes[row],
            sim.particles,
            p,
            sim.time,
            window=WINDOW,
            label=f"test {test}\n{text}\nt = {t_end}",
        )
    for ax, lab in zip(axes[0], ["rho", "v_x", "P", "u"], strict=True):
        ax.set_title(lab)
    fig.suptitle(f"Toro tests 2-5 (N per unit length = {ns[-1]}), window |x - L| < {WINDOW}")
    fig.tight_layout()
    res.figures.append(_atomic_savefig(fig, outdir / "toro.png"))
    res.summary = (
        "; ".join(summary) + "; all complete with u >= 0"
        if all(c.passed for c in res.checks if "min u" in c.name)
        else "; ".join(summary)
    )
    res.resolutions = ", ".join(str(n) for n in ns) + " per unit length"
    res.order = (
        ", ".join(f"T{k}: {fmt(res.data.get(f'order_{k}'))}" for k in TORO) if len(ns) > 1 else "-"
    )
    res.notes.append(
        "Each state's region has length L = 0.5 + 1.2 S t + 0.1 (S: the fastest wave of the tube "
        "and of its periodic mirror), so the window |x - L| < 0.5 sees only tube 1's own waves."
    )
    return res


def compare_sod(outdir: Path, scheme: list[str]) -> dict[str, float]:
    """Scheme comparison: 1D Sod at N = 450."""
    state = (1.0, 0.0, 1.0, 0.125, 0.0, 0.1)
    sim, wall = run_sim(_riemann_cfg(400, 1, state, 0.2, 1.0), scheme, outdir / "cmp_sod")
    remove_snapshots(outdir / "cmp_sod")
    p = sod.Params(**sim.config.initial_conditions.params)
    q = sim.particles
    e = sod.l1_errors(q.x, q.v, q.rho, q.P, q.u, sim.time, p, GAMMA)
    return {"Sod L1(rho)": e["rho"], "Sod L1(P)": e["P"], "Sod wall [s]": wall}


PROBLEMS = [
    Problem("sod1d", "Sod shock tube, 1D", partial(_sod, dim=1), compare_sod),
    Problem("sod3d", "Sod shock tube, 3D", partial(_sod, dim=3)),
    Problem("toro", "Toro (2009) tests 2-5, 1D", _toro),
]
