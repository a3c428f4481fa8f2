"""3D Sedov-Taylor blast: global against individual (block) timesteps.

    python benchmarks/sedov.py [--n 64] [--t-end 0.1] [--threads 2] [--events] [--repeat K]
                               [--stepping both|global|individual]

Runs the built-in ``sedov`` problem (gamma = 5/3, E = 1, rho = 1, hcp lattice of ~n^3 particles)
to t_end twice, with ``time.stepping = "global"`` and ``"individual"``, and prints for each the
wall and CPU time, steps, particle-updates (single-particle density + force evaluations), the
updates per second, and the shock-radius error against Sedov-Taylor (``lucy.verify.sedov``:
R_fit, the kernel-smoothed self-similar profile fitted to the particles; R_mass, the radius of
the shocked mass; also the peak- and half-height radii) and the total-energy error. The numba
compile is done on a tiny run first. ``--events``: the block events of the individual run by
their number of active particles (events, updates, wall time, time per update, list builds).
``--repeat K``: K runs of each, interleaved, and the median wall and CPU times (this machine is
shared: its speed drifts by 10-20% between runs).
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
import time

import numpy as np

#: the classes of --events: block events with active particles in [lo, hi)
EVENT_BINS = (0, 1000, 5000, 20000, 65000, 10**12)


def run(n: int, t_end: float, stepping: str, events: bool = False) -> dict:
    from lucy.setups import sedov
    from lucy.simulation import Simulation
    from lucy.verify.sedov import measure

    out = tempfile.mkdtemp(prefix="lucy-sedov-")
    sim = Simulation.from_config(
        "sedov",
        overrides=[
            f"initial_conditions.n={n}",
            f"time.t_end={t_end}",
            f"output.dt={t_end}",
            f"time.stepping={stepping}",
        ],
        outdir=out,
    )
    log = []
    if events and stepping == "individual":
        block_event = sim._block_event

        def timed() -> None:
            t, nb = time.perf_counter(), sim.n_rebuilds
            block_event()
            log.append((len(sim.active), time.perf_counter() - t, sim.n_rebuilds - nb))

        sim._block_event = timed
    w0, c0 = time.perf_counter(), time.process_time()
    try:
        summary = sim.run(progress=False, quiet=True)
    finally:
        # (the snapshots and checkpoints of a 64^3 run take ~0.6 GB)
        shutil.rmtree(out, ignore_errors=True)
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    p = sim.particles
    m = measure(
        sim, sedov.Params(**sim.config.initial_conditions.params), 3, sim.config.hydro.kernel
    )
    return {
        "stepping": stepping,
        "N": p.n,
        "wall": wall,
        "cpu": cpu,
        "steps": sim.step_count,
        "updates": sim.particle_updates,
        "rebuilds": sim.n_rebuilds,
        "woken": sim.n_woken,
        "dE": summary["energy_drift"],
        **{k.replace("err_", "R_"): v for k, v in m.items() if k.startswith("err_")},
        "events": log,
    }


def print_events(log: list) -> None:
    """Block events by active count: where the time of a block-step run goes."""
    print("  active particles   events   updates   wall (s)   us/update   with a list build")
    for lo, hi in zip(EVENT_BINS[:-1], EVENT_BINS[1:], strict=True):
        rows = [e for e in log if lo <= e[0] < hi]
        upd = sum(e[0] for e in rows)
        wall = sum(e[1] for e in rows)
        label = f"[{lo}, {hi})" if hi < EVENT_BINS[-1] else f">= {lo}"
        print(
            f"  {label:>16s} {len(rows):8d} {upd:9.3g} {wall:10.2f} "
            f"{1e6 * wall / max(upd, 1):11.2f} {sum(e[2] > 0 for e in rows):19d}"
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=64)
    ap.add_argument("--t-end", type=float, default=0.1)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--events", action="store_true", help="time the individual run's events")
    ap.add_argument(
        "--repeat", type=int, default=1, help="runs of each, interleaved (the median is reported)"
    )
    ap.add_argument("--stepping", choices=("both", "global", "individual"), default="both")
    args = ap.parse_args()
    import numba

    import lucy

    numba.set_num_threads(args.threads)
    run(8, 0.01, "global")  # compile
    run(8, 0.01, "individual")
    print(
        f"lucy {lucy.__version__}, numba {numba.__version__}, {numba.get_num_threads()} "
        f"threads; 3D Sedov n = {args.n}, t_end = {args.t_end}"
    )
    kinds = ("global", "individual") if args.stepping == "both" else (args.stepping,)
    # interleaved (g, i, g, i, ...): a shared machine's drifts hit both alike
    runs = [[run(args.n, args.t_end, s, args.events) for s in kinds] for _ in range(args.repeat)]
    rows = []
    for j, kind in enumerate(kinds):
        each = sorted((r[j] for r in runs), key=lambda r: r["wall"])
        med = dict(each[len(each) // 2])
        if len(each) > 1:
            print(f"{kind:>10s}: walls " + ", ".join(f"{r['wall']:.1f}" for r in each) + " s")
            med["wall"] = float(np.median([r["wall"] for r in each]))
            med["cpu"] = float(np.median([r["cpu"] for r in each]))
        rows.append(med)
    for r in rows:
        errs = ", ".join(f"{k} {100 * r[k]:+.2f}%" for k in r if k.startswith("R_"))
        print(
            f"{r['stepping']:>10s}: N = {r['N']}, {r['steps']} steps, wall {r['wall']:.1f} s, "
            f"CPU {r['cpu']:.1f} s, {r['updates']:.3g} particle-updates "
            f"({r['updates'] / r['wall']:.3g}/s), {r['rebuilds']} list builds, "
            f"{r['woken']} woken; shock radius: {errs}; energy error {r['dE']:+.2e}"
        )
    if args.events and kinds[-1] == "individual":
        print_events(rows[-1]["events"])
    if len(rows) < 2:
        return
    g, i = rows
    print(
        f"individual / global: wall time x{i['wall'] / g['wall']:.3f} "
        f"(speed-up {g['wall'] / i['wall']:.2f}), updates x{i['updates'] / g['updates']:.3f}"
    )
    if len(runs) > 1:
        # each pair ran back to back: its ratio is the least touched by the machine's drifts
        pairs = sorted(r[0]["wall"] / r[1]["wall"] for r in runs)
        print(
            "speed-up of each interleaved pair: "
            + ", ".join(f"{x:.2f}" for x in pairs)
            + f" (median {float(np.median(pairs)):.2f})"
        )


if __name__ == "__main__":
    main()
