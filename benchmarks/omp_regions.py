"""The cost of one numba parallel region with and without a second OpenMP team in the process.

    NUMBA_NUM_THREADS=2 python benchmarks/omp_regions.py [--regions 3000]

Times a trivial ``prange`` loop (2 000 elements) called back to back, and again with 0.5 ms of
serial Python work between the calls (as between the kernels of a block event), first with one
OpenMP team, then after a second Python thread has run a parallel function of its own (a second
team, idle from then on: as in ``benchmarks/sedov.py --lockstep`` without ``--processes``). libgomp
throttles its spin-wait when its teams hold more threads than there are CPUs, so that a worker
sleeps soon after a region and the next region waits for its wake-up. Prints microseconds a
region (the serial work taken off).
"""

from __future__ import annotations

import argparse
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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--regions", type=int, default=3000)
    args = ap.parse_args()
    a = np.zeros(2000)
    tiny(a)
    print(
        f"numba {numba.__version__}, threading layer {numba.threading_layer()}, "
        f"{numba.get_num_threads()} threads"
    )
    stop = threading.Event()
    for teams in (1, 2):
        if teams == 2:

            def other() -> None:
                tiny(np.zeros(100))
                stop.wait()

            th = threading.Thread(target=other)
            th.start()
            time.sleep(0.3)
        for gap in (0.0, 5e-4):
            us = 1e6 * per_region(a, args.regions, gap)
            print(
                f"{teams} team(s), {gap * 1e3:.1f} ms of serial work between: {us:6.1f} us a region"
            )
    stop.set()
    th.join()


if __name__ == "__main__":
    main()
