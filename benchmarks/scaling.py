"""Cost per particle-step from 16^3 to 128^3 (must stay flat within 30%: O(N) per step).

    python benchmarks/scaling.py [--sizes 16 24 32 48 64 96 128] [--threads 2] [--rounds 3]

Each size runs in a fresh process (benchmarks/throughput.py's worker): the mean full step of a
3D jittered periodic box over --steps consecutive steps (list rebuilds included), the median of
--windows such windows, divided by N. The sweep over the sizes is repeated --rounds times and
each size's figure is the median of its rounds: on a shared machine whose speed drifts by tens
of percent over minutes, one sweep charges a slow spell to whichever size ran in it.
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
    ap.add_argument("--rounds", type=int, default=3, help="sweeps over the sizes (median)")
    args = ap.parse_args()
    wall = {n: [] for n in args.sizes}
    cpu = {n: [] for n in args.sizes}
    count = {}
    for k in range(args.rounds):
        line = []
        for n in args.sizes:
            r = run_worker(n, args.threads, args.steps, args.windows, step_only=True)
            count[n] = r["N"]
            wall[n].append(r["step_wall"] / r["N"])
            cpu[n].append(r["step_cpu"] / r["N"])
            line.append(f"{n}^3 {1e6 * wall[n][-1]:.3f}")
        print(f"round {k + 1}: " + ", ".join(line) + " us wall / particle-step", flush=True)
    per = {}
    for n in args.sizes:
        per[n] = float(np.median(wall[n]))
        print(
            f"{n:4d}^3  N = {count[n]:>8d}  {1e6 * per[n]:7.3f} us wall / particle-step  "
            f"({1e6 * float(np.median(cpu[n])):.3f} us CPU; median of {args.rounds} rounds, "
            f"{1e6 * min(wall[n]):.3f}-{1e6 * max(wall[n]):.3f})",
            flush=True,
        )
    lo, hi = min(per.values()), max(per.values())
    print(
        f"{args.threads} thread(s): max/min cost per particle-step = {hi / lo:.2f} "
        f"({'flat within 30%' if hi / lo <= 1.3 else 'NOT flat within 30%'})"
    )


if __name__ == "__main__":
    main()
