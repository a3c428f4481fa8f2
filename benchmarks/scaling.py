"""Cost per particle-step from 16^3 to 128^3 (must stay flat within 30%: O(N) per step).

    python benchmarks/scaling.py [--sizes 16 24 32 48 64 96 128] [--threads 2]

Each size runs in a fresh process (benchmarks/throughput.py's worker): the mean full step of a
3D jittered periodic box over --steps consecutive steps (list rebuilds included), divided by N.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[16, 24, 32, 48, 64, 96, 128])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--steps", type=int, default=12)
    args = ap.parse_args()
    here = os.path.dirname(os.path.abspath(__file__))
    rows = []
    for n in args.sizes:
        out = subprocess.run(
            [
                sys.executable,
                os.path.join(here, "throughput.py"),
                "--worker",
                str(n),
                str(args.threads),
                "--steps",
                str(args.steps),
            ],
            capture_output=True,
            text=True,
            check=True,
        )
        r = json.loads(out.stdout.strip().splitlines()[-1])
        per = r["step_wall"] / r["N"]
        rows.append((n, r["N"], per, r["step_cpu"] / r["N"]))
        print(
            f"{n:4d}^3  N = {r['N']:>8d}  {1e6 * per:7.3f} us wall / particle-step  "
            f"({1e6 * r['step_cpu'] / r['N']:.3f} us CPU)",
            flush=True,
        )
    pers = [row[2] for row in rows]
    lo, hi = min(pers), max(pers)
    print(
        f"{args.threads} thread(s): max/min cost per particle-step = {hi / lo:.2f} "
        f"({'flat within 30%' if hi / lo <= 1.3 else 'NOT flat within 30%'})"
    )


if __name__ == "__main__":
    main()
