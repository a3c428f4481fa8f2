"""Cost per particle-step from 16^3 to 128^3 (must stay flat within 30%: O(N) per step).

    python benchmarks/scaling.py [--sizes 16 24 32 48 64 96 128] [--threads 2] [--rounds 3]

Each measurement runs in a fresh process (benchmarks/throughput.py's worker): the mean full step
of a 3D jittered periodic box over --steps consecutive steps (list rebuilds included), the median
of --windows such windows, divided by N. Each round runs every size once and a box of fewer than
--equal particles ceil(equal / N) times, all in a shuffled order (seeded), and takes each size's
median; each size's figure is the median of its rounds. On this shared machine the speed of a
process drifts by up to 2x over minutes (16^3, 2 threads, fresh processes a few seconds apart,
2026-12-21 19:10-19:20: 0.90-2.36 us): a 16^3 measurement lasts ~0.2 s, a 128^3 one a minute,
so one 16^3 process charges a slow moment to its size alone, and a sweep in a fixed order always
starts the small sizes just after the largest.
"""

from __future__ import annotations

import argparse

import numpy as np
from throughput import run_worker


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[16, 24, 32, 48, 64, 96, 128])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--steps", type=int, default=12)
    ap.add_argument("--windows", type=int, default=3)
    ap.add_argument("--rounds", type=int, default=3, help="rounds over the sizes (median)")
    ap.add_argument(
        "--equal", type=int, default=32**3, help="smaller boxes run more processes a round"
    )
    args = ap.parse_args()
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
    lo, hi = min(per.values()), max(per.values())
    print(
        f"{args.threads} thread(s): max/min cost per particle-step = {hi / lo:.2f} "
        f"({'flat within 30%' if hi / lo <= 1.3 else 'NOT flat within 30%'})"
    )


if __name__ == "__main__":
    main()
