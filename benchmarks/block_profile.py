"""Where the CPU time of a block-step (individual) Sedov run goes: cProfile on the CPU clock.

    NUMBA_NUM_THREADS=1 python benchmarks/block_profile.py [--n 64] [--t-end 0.1] [--top 30]
    NUMBA_NUM_THREADS=1 python benchmarks/block_profile.py --rows-stats
    NUMBA_NUM_THREADS=1 python benchmarks/block_profile.py --per-update [--stepping global]
    NUMBA_NUM_THREADS=1 python benchmarks/block_profile.py --subsets

Runs the built-in ``sedov`` problem with ``time.stepping = "individual"`` on one thread
(the numba compile on a tiny run first, untimed) under ``cProfile`` with ``time.process_time``
as its clock, and prints the CPU time, steps and energy error, then the functions by their own
time (each numba kernel is one entry: pairs_kernel, block_impulses_kernel, _lazy_cells, ...).
Compare two trees by their PYTHONPATH; on a loaded machine the kernels' shares are steadier
than the totals (normalise by a kernel neither tree changed, e.g. density_kernel).

Tried and not kept (issue 34, 2026-12-24): the inactive pairs' records written by the first
pair pass, so that ``block_impulses`` evaluates only the active pairs with other weights again
(``block_speed_patches/inactive-records-in-pass1-bffdc90.patch``; 32^3, 1 thread: the pass
+25%, ``scatter_impulses`` +67% on 8-column records, ``block_impulses`` no faster, the run
x1.10 by ``ab.py``); the step records (t0, t1, t_wake, t1_prev) packed in one array for the
pair loops (dd62c84; 64^3: block_impulses and scatter_impulses unchanged); partial rebuilds
that keep, in a new frame, the lists still valid by a cell-local drift test and reset only the
radii and lists near the particles that outran theirs
(``block_speed_patches/partial-rebuilds-2cf100b.patch``, its RESERVE set to 0.1; 64^3, 1
thread, ``ab.py --stepping individual``: 41.5 s against 31.5 s, b / a 1.32: at 20 cells across,
the shell and the cells within reach of it are most of the box, so few lists are kept while
the rebuilds double, 201 against 99; ``list_locality.py`` gives the share a local test would
keep with no reserve).

``--rows-stats``: the block events' health check alone (``particles.rows_stats``: sum, min,
max of 24 arrays, 6 of them vectors, of 263 340 rows, over 50 to 263 340 random rows):
microseconds a call.

``--per-update``: the same profile, with ``--stepping`` individual or global, as microseconds
of each main kernel per particle-update, and the list entries (candidates) and the pairs within
either kernel that the pair loop meets per update (the pair loops wrapped, not changed).

``--subsets``: one set of lists (64^3 Sedov at t = 0.004 with global steps, skin 0.3) and the
pair loop of block events (``forces.block_pairs``) over every particle, over random subsets and
over shells: microseconds a particle (sparse active sets reuse fewer cached rows); and the
candidate scan alone (``forces._near``, the packed rows) against the same scan over a float32
copy of x and h (a smaller footprint a candidate): nanoseconds a candidate.
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import tempfile
import time

import numpy as np


def sedov(n: int, t_end: float, stepping: str = "individual"):
    """The built-in Sedov run (n^3, to t_end), after an untimed compile on a tiny one."""
    from lucy.run.simulation import Simulation

    def make(k: int, t: float) -> Simulation:
        over = [f"initial_conditions.n={k}", f"time.t_end={t}", f"output.dt={t}"]
        over.append(f"time.stepping={stepping}")
        return Simulation.from_config("sedov", overrides=over, outdir=tempfile.mkdtemp())

    make(8, 0.01).run(progress=False, quiet=True)
    return make(n, t_end)


def profiled_run(sim) -> tuple[cProfile.Profile, float, dict]:
    """``sim.run()`` under cProfile on the CPU clock: the profile, CPU seconds, the summary."""
    prof = cProfile.Profile(time.process_time)
    c0 = time.process_time()
    prof.enable()
    summary = sim.run(progress=False, quiet=True)
    prof.disable()
    return prof, time.process_time() - c0, summary


def profile(n: int, t_end: float, top: int) -> None:
    import numba

    numba.set_num_threads(1)
    sim = sedov(n, t_end)
    prof, cpu, summary = profiled_run(sim)
    print(
        f"N = {sim.particles.n}: CPU {cpu:.2f} s, {sim.step_count} events, "
        f"{sim.n_rebuilds} list builds, energy error {summary['energy_drift']:+.3e}"
    )
    pstats.Stats(prof).sort_stats("tottime").print_stats(top)


KERNELS = (
    "pairs_kernel",
    "density_kernel",
    "block_impulses_kernel",
    "scatter_impulses",
    "_lazy_cells",
    "_big_search",
)


def per_update(n: int, t_end: float, stepping: str) -> None:
    import numba

    from lucy.physics.hydro import forces as frc

    numba.set_num_threads(1)
    counts = {"updates": 0, "candidates": 0, "pairs": 0}
    block_pairs, forces = frc.block_pairs, frc.forces

    def counted_block_pairs(active, is_active, q, a, du, mm, vs, ub, near, nn, *rest):
        block_pairs(active, is_active, q, a, du, mm, vs, ub, near, nn, *rest)
        counts["updates"] += len(active)
        counts["candidates"] += int(ub[-1])
        counts["pairs"] += int(nn.sum())

    def counted_forces(active, q, a, du, mm, vs, span, *rest):
        forces(active, q, a, du, mm, vs, span, *rest)
        counts["updates"] += len(active)
        counts["candidates"] += int((span[active, 1] - span[active, 0]).sum())

    frc.block_pairs, frc.forces = counted_block_pairs, counted_forces
    sim = sedov(n, t_end, stepping)
    counts.update(updates=0, candidates=0, pairs=0)  # (the compile's run not counted)
    prof, cpu, _ = profiled_run(sim)
    own: dict[str, float] = {}
    for (_, _, name), (_, _, tt, _, _) in pstats.Stats(prof).stats.items():
        own[name] = own.get(name, 0.0) + tt
    u = sim.particle_updates
    pairs = f"{counts['pairs'] / u:.1f}" if counts["pairs"] else "-"
    print(
        f"{stepping}: N = {sim.particles.n}, CPU {cpu:.2f} s, {u:.4g} updates, "
        f"{sim.n_rebuilds} list builds; per update: {counts['candidates'] / u:.1f} list "
        f"entries, {pairs} pairs within either kernel"
    )
    for name in KERNELS:
        print(f"  {name:24s} {own.get(name, 0.0):8.2f} s  {1e6 * own.get(name, 0.0) / u:6.3f} us")


def subsets() -> None:
    import numba
    from numba import njit, prange

    from lucy.physics.hydro import forces as frc
    from lucy.run.simulation import Simulation

    numba.set_num_threads(1)
    over = ["initial_conditions.n=64", "time.t_end=0.004", "output.dt=0.004"]
    over += ["time.stepping=global", "neighbours.skin=0.3"]
    sim = Simulation.from_config("sedov", overrides=over, outdir=tempfile.mkdtemp())
    sim.run(progress=False, quiet=True)
    sim.ensure_neighbours()
    nl, p, ph = sim.nlist, sim.particles, sim.physics
    q = sim.hydro.pack(sim)
    xh = np.empty((p.n, 4), np.float32)
    xh[:, :3] = p.x
    xh[:, 3] = p.h
    idx = nl.idx.view(np.uint32)

    @njit(parallel=True)
    def scan_packed(active, q, span, idx, period, support, maxlen):
        kept = 0
        for ic in prange((active.shape[0] + 63) // 64):
            bx = np.empty(maxlen)
            by = np.empty(maxlen)
            bz = np.empty(maxlen)
            bb = np.empty(maxlen, dtype=np.int64)
            for ia in range(ic * 64, min(active.shape[0], ic * 64 + 64)):
                a = active[ia]
                ra2 = (support * q[a, frc.H]) ** 2
                kept += frc._near(q, a, ra2, span, idx, period, support, False, bx, by, bz, bb)
        return kept

    @njit(parallel=True)
    def scan_f32(active, xh, span, idx, support, maxlen):
        kept = 0
        s2 = np.float32(support * support)
        for ic in prange((active.shape[0] + 63) // 64):
            bb = np.empty(maxlen, dtype=np.int64)
            for ia in range(ic * 64, min(active.shape[0], ic * 64 + 64)):
                a = active[ia]
                ra2 = s2 * xh[a, 3] * xh[a, 3]
                k0 = span[a, 0]
                nc = 0
                for t in range(span[a, 1] - k0):
                    b = idx[k0 + t]
                    dx = xh[a, 0] - xh[b, 0]
                    dy = xh[a, 1] - xh[b, 1]
                    dz = xh[a, 2] - xh[b, 2]
                    bb[nc] = b
                    keep = (dx * dx + dy * dy + dz * dz < max(ra2, s2 * xh[b, 3] ** 2)) & (b != a)
                    nc += 1 if keep else 0
                kept += nc
        return kept

    def best(f, *args) -> float:
        f(*args)
        t = []
        for _ in range(3):
            t0 = time.perf_counter()
            f(*args)
            t.append(time.perf_counter() - t0)
        return min(t)

    def pair_pass(active):
        is_act = np.zeros(p.n, dtype=np.bool_)
        is_act[active] = True
        ub = np.zeros(len(active) + 1, dtype=np.int64)
        np.cumsum(nl.span[active, 1] - nl.span[active, 0], out=ub[1:])
        near = np.empty(int(ub[-1]), dtype=np.int32)
        cross = np.empty_like(near)
        nn = np.empty(len(active), dtype=np.int64)
        cnt = np.empty_like(nn)
        a, du, mm, vs = p.a.copy(), p.du.copy(), p.maxmu.copy(), p.vsmax.copy()
        args = (active, is_act, q, a, du, mm, vs, ub, near, nn, cross, cnt)
        return best(frc.block_pairs, *args, *sim.hydro._lists_and_law(sim))

    rng = np.random.default_rng(0)
    r = np.sqrt(((p.x - 0.5 * (sim.box.lo + sim.box.hi)) ** 2).sum(axis=1))
    sets = {"every particle": np.arange(p.n, dtype=np.int64)}
    for frac in (0.3, 0.1):
        pick = rng.choice(p.n, int(frac * p.n), replace=False)
        sets[f"random {frac:.0%}"] = np.sort(pick).astype(np.int64)
    for lo, hi in ((0.1, 0.2), (0.2, 0.25)):
        sets[f"shell {lo}-{hi}"] = np.flatnonzero((r >= lo) & (r < hi)).astype(np.int64)
    print(
        f"N = {p.n}, 1 thread; list entries a particle {(nl.span[:, 1] - nl.span[:, 0]).mean():.1f}"
    )
    for name, act in sets.items():
        c = int((nl.span[act, 1] - nl.span[act, 0]).sum())
        tp = pair_pass(act)
        ts = best(scan_packed, act, q, nl.span, idx, nl.period, ph.support, nl.max_length)
        tf = best(scan_f32, act, xh, nl.span, idx, ph.support, nl.max_length)
        print(
            f"  {name:15s} {len(act):7d} active: block_pairs {1e6 * tp / len(act):.3f} us a "
            f"particle; scan {1e9 * ts / c:.2f} ns a candidate (packed rows), "
            f"{1e9 * tf / c:.2f} ns (float32 x, h)"
        )


def rows_stats_bench() -> None:
    import numba

    from lucy.state.particles import _rows_stats_parallel

    numba.set_num_threads(1)
    rng = np.random.default_rng(1)
    n = 263340
    arrays = [rng.normal(size=(n, 3)) for _ in range(6)] + [rng.normal(size=n) for _ in range(18)]
    flats = tuple(a.reshape(n, -1) for a in arrays)
    for nr in (50, 3000, 20000, n):
        rows = np.sort(rng.choice(n, nr, replace=False)).astype(np.int64)
        _rows_stats_parallel(flats, rows)
        k = max(3, 200000 // nr)
        t = time.process_time()
        for _ in range(k):
            _rows_stats_parallel(flats, rows)
        print(f"{nr:7d} rows: {1e6 * (time.process_time() - t) / k:9.1f} us a call")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=64)
    ap.add_argument("--t-end", type=float, default=0.1)
    ap.add_argument("--top", type=int, default=30)
    ap.add_argument("--rows-stats", action="store_true", help="the health check's pass alone")
    ap.add_argument("--per-update", action="store_true", help="kernel microseconds an update")
    ap.add_argument("--stepping", choices=("individual", "global"), default="individual")
    ap.add_argument("--subsets", action="store_true", help="the pair loop over active subsets")
    args = ap.parse_args()
    if args.rows_stats:
        rows_stats_bench()
    elif args.per_update:
        per_update(args.n, args.t_end, args.stepping)
    elif args.subsets:
        subsets()
    else:
        profile(args.n, args.t_end, args.top)


if __name__ == "__main__":
    main()
