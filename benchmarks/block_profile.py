"""Where the CPU time of a block-step (individual) Sedov run goes: cProfile on the CPU clock.

    NUMBA_NUM_THREADS=1 python benchmarks/block_profile.py [--n 64] [--t-end 0.1] [--top 30]
    NUMBA_NUM_THREADS=1 python benchmarks/block_profile.py --rows-stats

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
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import tempfile
import time

import numpy as np


def profile(n: int, t_end: float, top: int) -> None:
    import numba

    from lucy.run.simulation import Simulation

    numba.set_num_threads(1)

    def make(n: int, t: float) -> Simulation:
        over = [
            f"initial_conditions.n={n}",
            f"time.t_end={t}",
            f"output.dt={t}",
            "time.stepping=individual",
        ]
        return Simulation.from_config("sedov", overrides=over, outdir=tempfile.mkdtemp())

    make(8, 0.01).run(progress=False, quiet=True)  # compile
    sim = make(n, t_end)
    prof = cProfile.Profile(time.process_time)
    c0 = time.process_time()
    prof.enable()
    summary = sim.run(progress=False, quiet=True)
    prof.disable()
    print(
        f"N = {sim.particles.n}: CPU {time.process_time() - c0:.2f} s, {sim.step_count} events, "
        f"{sim.n_rebuilds} list builds, energy error {summary['energy_drift']:+.3e}"
    )
    pstats.Stats(prof).sort_stats("tottime").print_stats(top)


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
    args = ap.parse_args()
    if args.rows_stats:
        rows_stats_bench()
    else:
        profile(args.n, args.t_end, args.top)


if __name__ == "__main__":
    main()
