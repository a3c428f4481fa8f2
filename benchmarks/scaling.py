"""Cost per particle-step from 16^3 to 128^3 (must stay flat within 30%: O(N) per step).

    python benchmarks/scaling.py [--sizes 16 24 32 48 64 96 128] [--threads 2] [--rounds 12]
                                 [--slice 3] [--processes]

The full step (list rebuilds included) of a 3D jittered periodic box (benchmarks/throughput.py's
``make_sim``) at each size, divided by N. By default every size lives in one process, made and
warmed up first (two steps), and the sizes take turns: each round runs one untimed step (the
size's arrays back in the caches) and --slice timed consecutive steps of every size, in a
shuffled (seeded) order; a size's figure is its timed wall time over all rounds divided by its
particle-steps (every size makes as many steps: the same stage of its flow, list rebuilds
included). On this shared machine the speed of a process drifts by up to
2x over minutes (2026-12-21 23:58-00:07: one size's measurements in fresh processes a round
apart, 0.81-1.35 us): taking turns every few seconds, every size meets the same slow and fast
spells. ``--processes``: the former sweep instead, each measurement in a fresh process (its
peak memory its own; the mean step over --steps steps, the median of --windows windows; a box
of fewer than --equal particles run ceil(equal / N) times a round), each size's figure the
median of --rounds rounds (default 3 there).
"""

from __future__ import annotations

import argparse

import numpy as np
from throughput import run_worker


def _verdict(per: dict[int, float], threads: int) -> None:
    lo, hi = min(per.values()), max(per.values())
    print(
        f"{threads} thread(s): max/min cost per particle-step = {hi / lo:.2f} "
        f"({'flat within 30%' if hi / lo <= 1.3 else 'NOT flat within 30%'})"
    )


def interleaved(sizes: list[int], threads: int, rounds: int, steps: int) -> None:
    """Every size in this process, taking turns (see the module's docstring)."""
    import time

    import numba
    from throughput import warmed_sim

    numba.set_num_threads(threads)
    sims = {n: warmed_sim(n) for n in sizes}
    wall = {n: [] for n in sizes}
    cpu = {n: [] for n in sizes}
    for k in range(rounds):
        order = list(sizes)
        np.random.default_rng(k).shuffle(order)
        for n in order:
            sim = sims[n]
            sim.step(sim.timestep())  # (untimed: its arrays back in the caches)
            w0, c0 = time.perf_counter(), time.process_time()
            for _ in range(steps):
                sim.step(sim.timestep())
            wall[n].append(time.perf_counter() - w0)
            cpu[n].append(time.process_time() - c0)
        line = ", ".join(
            f"{n}^3 {1e6 * wall[n][-1] / (steps * sims[n].particles.n):.3f}" for n in sizes
        )
        print(f"round {k + 1}: {line} us wall / particle-step", flush=True)
    per = {}
    for n in sizes:
        N = sims[n].particles.n
        each = np.array(wall[n]) / (steps * N)
        per[n] = float(np.sum(wall[n])) / (rounds * steps * N)
        print(
            f"{n:4d}^3  N = {N:>8d}  {1e6 * per[n]:7.3f} us wall / particle-step  "
            f"({1e6 * float(np.sum(cpu[n])) / (rounds * steps * N):.3f} us CPU; {rounds} rounds "
            f"of {steps} steps, {1e6 * each.min():.3f}-{1e6 * each.max():.3f}; "
            f"{sims[n].n_rebuilds} list builds in {sims[n].step_count} steps)",
            flush=True,
        )
    _verdict(per, threads)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[16, 24, 32, 48, 64, 96, 128])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--slice", type=int, default=3, help="steps of a size a round")
    ap.add_argument("--processes", action="store_true", help="a fresh process a measurement")
    ap.add_argument("--steps", type=int, default=12, help="(--processes) steps a window")
    ap.add_argument("--windows", type=int, default=3, help="(--processes)")
    ap.add_argument("--rounds", type=int, default=None, help="rounds over the sizes")
    ap.add_argument(
        "--equal",
        type=int,
        default=32**3,
        help="(--processes) smaller boxes run more processes a round",
    )
    args = ap.parse_args()
    if not args.processes:
        interleaved(args.sizes, args.threads, args.rounds or 12, args.slice)
        return
    args.rounds = args.rounds or 3
    times = {n: max(1, -(-args.equal // n**3)) for n in args.sizes}
    wall = {n: [] for n in args.sizes}
    cpu = {n: [] for n in args.sizes}
    count = {}
    for k in range(args.rounds):
        order = [n for n in args.sizes for _ in range(times[n])]
        np.random.default_rng(k).shuffle(order)
        w = {n: [] for n in args.sizes}
        c = {n: [] for n in args.sizes}
        for n in order:
            r = run_worker(n, args.threads, args.steps, args.windows, step_only=True)
            count[n] = r["N"]
            w[n].append(r["step_wall"] / r["N"])
            c[n].append(r["step_cpu"] / r["N"])
        for n in args.sizes:
            wall[n].append(float(np.median(w[n])))
            cpu[n].append(float(np.median(c[n])))
        line = ", ".join(
            f"{n}^3 {1e6 * wall[n][-1]:.3f}"
            + (
                f" ({len(w[n])}: {1e6 * min(w[n]):.3f}-{1e6 * max(w[n]):.3f})"
                if len(w[n]) > 1
                else ""
            )
            for n in args.sizes
        )
        print(f"round {k + 1}: {line} us wall / particle-step", flush=True)
    per = {}
    for n in args.sizes:
        per[n] = float(np.median(wall[n]))
        print(
            f"{n:4d}^3  N = {count[n]:>8d}  {1e6 * per[n]:7.3f} us wall / particle-step  "
            f"({1e6 * float(np.median(cpu[n])):.3f} us CPU; median of {args.rounds} rounds of "
            f"{times[n]} process(es), {1e6 * min(wall[n]):.3f}-{1e6 * max(wall[n]):.3f})",
            flush=True,
        )
    _verdict(per, args.threads)


if __name__ == "__main__":
    main()
