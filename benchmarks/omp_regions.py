"""The cost of one numba parallel region with and without a second OpenMP team in the process.

    NUMBA_NUM_THREADS=2 python benchmarks/omp_regions.py [--regions 3000]
    NUMBA_NUM_THREADS=2 python benchmarks/omp_regions.py --sedov 64 [--rounds 3]

Times a trivial ``prange`` loop (2 000 elements) called back to back, and again with 0.5 ms of
serial Python work between the calls (as between the kernels of a block event), first with one
OpenMP team, then after a second Python thread has run a parallel function of its own (a second
team, idle from then on: as in ``benchmarks/sedov.py --lockstep`` without ``--processes``). libgomp
throttles its spin-wait when its teams hold more threads than there are CPUs, so that a worker
sleeps soon after a region and the next region waits for its wake-up. Prints microseconds a
region (the serial work taken off).

``--sedov N``: the whole block-step Sedov run (n = N, to t = 0.1, as ``benchmarks/sedov.py``)
alone in a fresh process, with one team and with that idle second team, in turn (--rounds
pairs): its wall times. Whether the throttled regions cost the one-process lockstep's block-step
run anything in all.
"""

from __future__ import annotations

import argparse
import contextlib
import subprocess
import sys
import tempfile
import threading
import time

import numba
import numpy as np
from numba import njit, prange


@njit(parallel=True)
def tiny(a):
    for i in prange(a.shape[0]):
        a[i] += 1.0


def per_region(a: np.ndarray, k: int, gap: float) -> float:
    t = time.perf_counter()
    for _ in range(k):
        tiny(a)
        if gap:
            s = time.perf_counter()
            while time.perf_counter() - s < gap:
                pass
    return (time.perf_counter() - t) / k - gap


@contextlib.contextmanager
def second_team(on: bool = True):
    """While open (and ``on``): a second Python thread that has run a parallel function of its
    own, so that a second OpenMP team, idle, stays in the process."""
    if not on:
        yield
        return
    stop = threading.Event()

    def other() -> None:
        tiny(np.zeros(100))
        stop.wait()

    th = threading.Thread(target=other)
    th.start()
    time.sleep(0.3)
    try:
        yield
    finally:
        stop.set()
        th.join()


def sedov_run(n: int, teams: int) -> float:
    """Wall time of the individual-step Sedov run (compiled first), with ``teams`` teams."""
    from lucy.run.simulation import Simulation

    def make(k: int, out: str, t: float = 0.1) -> Simulation:
        over = [f"initial_conditions.n={k}", f"time.t_end={t}", f"output.dt={t}"]
        return Simulation.from_config(
            "sedov", overrides=[*over, "time.stepping=individual"], outdir=out
        )

    with tempfile.TemporaryDirectory() as tmp:
        make(8, tmp + "/warm", 0.01).run(progress=False, quiet=True)
        with second_team(teams == 2):
            sim = make(n, tmp + "/run")
            t = time.perf_counter()
            sim.run(progress=False, quiet=True)
            return time.perf_counter() - t


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--regions", type=int, default=3000)
    ap.add_argument("--sedov", type=int, default=0, metavar="N")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--teams", type=int, choices=(1, 2), help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.sedov and args.teams:
        print(sedov_run(args.sedov, args.teams))
        return
    if args.sedov:
        print(f"3D Sedov n = {args.sedov}, individual steps, {numba.get_num_threads()} threads")
        walls: dict[int, list[float]] = {1: [], 2: []}
        for _ in range(args.rounds):
            for teams in (1, 2):
                cmd = [sys.executable, __file__, "--sedov", str(args.sedov), "--teams", str(teams)]
                out = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout
                walls[teams].append(float(out.split()[-1]))
                print(f"  {teams} team(s): wall {walls[teams][-1]:.2f} s", flush=True)
        for teams in (1, 2):
            print(f"{teams} team(s): median {np.median(walls[teams]):.2f} s")
        return
    a = np.zeros(2000)
    tiny(a)
    print(
        f"numba {numba.__version__}, threading layer {numba.threading_layer()}, "
        f"{numba.get_num_threads()} threads"
    )
    for teams in (1, 2):
        with second_team(teams == 2):
            for gap in (0.0, 5e-4):
                us = 1e6 * per_region(a, args.regions, gap)
                print(
                    f"{teams} team(s), {gap * 1e3:.1f} ms of serial work between: "
                    f"{us:6.1f} us a region"
                )


if __name__ == "__main__":
    main()
