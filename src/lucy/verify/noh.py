"""Noh (1987) implosion, 2D and 3D, gamma = 5/3: post-shock density and the wall-heating dip."""

from __future__ import annotations

from functools import partial
from pathlib import Path

from lucy.setups import noh as noh_setup
from lucy.verify.base import Check, Problem, Result, fmt, order_of, remove_snapshots, run_sim

GAMMA = 5.0 / 3.0
T_END = 0.6  # shock radius 0.2; the region r < 0.3 came from r < 0.9 < radius 1.1
SIZES = {2: {"quick": [40], "full": [32, 48, 64, 96]}, 3: {"quick": [12], "full": [12, 16, 20, 24]}}
# 2D: the post-shock plateau within 10% of 16 at n >= 40 (lucy measures 0.90 at n = 32 and 0.93
# at n = 48: the smeared shock and the wall-heating deficit pull the plateau low). 3D: at the
# affordable n <= 20 the shocked ball spans only a few smoothing lengths and the plateau is far
# below 64 (0.26 at n = 12, 0.48 at n = 20), so the check is that it rises with resolution.
RHO_TOL = 0.10


def _cfg(dim: int, n: int):
    return {
        "initial_conditions": {"setup": "noh", "dim": dim, "n": n},
        "hydro": {"gamma": GAMMA},
        "time": {"t_end": T_END},
    }


def _noh(level: str, outdir: Path, scheme: list[str], dim: int) -> Result:
    key = f"noh{dim}d"
    ns = SIZES[dim][level]
    rho_ex = ((GAMMA + 1) / (GAMMA - 1)) ** dim
    res = Result(
        key=key,
        title=f"Noh implosion, {dim}D",
        columns=[
            "n",
            "N",
            "rho_post",
            "rho_post/exact",
            "wall dip",
            "L1(rho)",
            "min u",
            "steps",
            "wall [s]",
        ],
    )
    ms = []
    for n in ns:
        sim, wall = run_sim(_cfg(dim, n), scheme, outdir / f"{key}_{n}")
        remove_snapshots(outdir / f"{key}_{n}")
        p = noh_setup.Params(**sim.config.initial_conditions.params)
        q = sim.particles
        m = noh_setup.measure(q.x, q.v, q.rho, q.u, sim.time, p, GAMMA)
        ms.append(m)
        res.rows.append(
            [
                n,
                q.n,
                m["rho_post"],
                m["rho_post_ratio"],
                m["wall_dip"],
                m["l1_rho"],
                m["u_min"],
                sim.step_count,
                wall,
            ]
        )
    res.figures.append(noh_setup.plot(sim.particles, sim.time, p, GAMMA, outdir, name=key))
    m = ms[-1]
    o = order_of(ns, [x["l1_rho"] for x in ms]) if len(ns) > 1 else float("nan")
    res.data = {"measures": ms, "order": o, "ns": ns}
    res.resolutions = ", ".join(str(r[1]) for r in res.rows) + " particles"
    res.order = f"L1(rho) {fmt(o)}" if len(ns) > 1 else "-"
    res.summary = (
        f"N = {res.rows[-1][1]}: post-shock rho = {fmt(m['rho_post'])} (exact {fmt(rho_ex)}), "
        f"wall-heating dip to {fmt(m['wall_dip'])} of it"
    )
    if dim == 2:
        res.checks.append(
            Check(
                f"|rho_post / {fmt(rho_ex)} - 1|, N = {res.rows[-1][1]}",
                abs(m["rho_post_ratio"] - 1),
                "<",
                RHO_TOL,
                "strong-shock jump (Noh 1987); 10%: lucy's measured plateau at n >= 40, rounded up",
            )
        )
    elif len(ns) > 1:
        rise = min(b["rho_post"] - a["rho_post"] for a, b in zip(ms[:-1], ms[1:], strict=True))
        res.checks.append(
            Check(
                "smallest rise of rho_post between resolutions",
                rise,
                ">",
                0.0,
                "convergence towards 64 (the plateau is unresolved at these sizes)",
            )
        )
    res.checks += [
        Check(
            "min u (all resolutions)",
            min(x["u_min"] for x in ms),
            ">",
            0.0,
            "robustness: no negative internal energy (issue 3)",
        ),
        Check(
            "wall-heating dip (rho_min / rho_post_exact), reported",
            m["wall_dip"],
            ">",
            0.0,
            "reported only: the wall-heating error that Noh (1987) describes, an "
            "excess of entropy and a density deficit at the centre",
        ),
    ]
    res.notes.append(
        "rho_post: median density for 0.4 D < r < 0.8 D (D = shock radius 0.2 at t = 0.6); wall "
        "dip: minimum of the radial-bin mean density (bins D/10) within r < 0.4 D, relative to "
        "the exact post-shock value; L1(rho): particle mean over r < 1.5 D, relative to it."
    )
    return res


PROBLEMS = [
    Problem("noh2d", "Noh implosion, 2D", partial(_noh, dim=2)),
    Problem("noh3d", "Noh implosion, 3D", partial(_noh, dim=3)),
]
