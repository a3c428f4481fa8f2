"""Throughput of one full SPH step on a 3D periodic glass-like box (a jittered cubic lattice).

    python benchmarks/throughput.py [--sizes 32 64 128] [--threads 1 2] [--steps 12]

For each N = n^3 (each in a fresh process, so the peak memory is its own) it prints:
  * step: the mean wall and CPU time of a full step (kick-drift-kick: neighbour lists when
    due, density with the h iteration, EOS, forces, timestep) over --steps consecutive steps,
    rebuilds included (the median of --windows such windows), and particle-updates/s;
    "between rebuilds" is the median step;
  * step+nb: the same with the neighbour lists rebuilt (Morton sort + search) every step;
  * density: one density pass alone (h already converged), pair interactions/s counting the
    pairs with r < 2h (the mean neighbour number includes the particle itself);
  * peak RSS / N (and above the baseline of an interpreter with numba loaded and compiled);
  * the numba compile time, separately: a cold compile in an empty cache, and a warm load.
Timings are medians of several calls; CPU time is process time (all threads).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time

import numpy as np


def _rss_bytes() -> int:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def make_sim(n: int, seed: int = 1):
    from lucy.run.simulation import Simulation

    cfg = {
        "initial_conditions": {
            "setup": "uniform",
            "dim": 3,
            "n": n,
            "lattice": "cubic",
            "jitter": 0.35,
            "seed": seed,
        },
        "time": {"t_end": 1.0},
        "output": {"dir": tempfile.mkdtemp(prefix="lucy-bench-")},
    }
    sim = Simulation.from_config(cfg)
    rng = np.random.default_rng(seed)
    p = sim.particles
    cs = np.sqrt(5.0 / 3.0 * 2.0 / 3.0 * p.u.mean())
    p.v[:, :3] = 0.3 * cs * rng.normal(size=(p.n, 3))  # Mach 0.3 random flow
    return sim


def _timed(fn, repeat: int) -> tuple[float, float]:
    walls, cpus = [], []
    for _ in range(repeat):
        w0, c0 = time.perf_counter(), time.process_time()
        fn()
        walls.append(time.perf_counter() - w0)
        cpus.append(time.process_time() - c0)
    return float(np.median(walls)), float(np.median(cpus))


def warmed_sim(n: int):
    """``make_sim(n)`` initialised and two steps on (the timings start after them)."""
    sim = make_sim(n)
    sim.initialise()
    for _ in range(2):
        sim.step(sim.timestep())
    return sim


def worker(n: int, threads: int, steps: int, windows: int = 3, step_only: bool = False) -> dict:
    import numba

    from lucy.domain.neighbours import pairs_within_support

    numba.set_num_threads(threads)
    # compile (or load from cache) on a tiny box first, so that timings below exclude it
    t0 = time.perf_counter()
    tiny = make_sim(8)
    tiny.initialise()
    tiny.step(tiny.timestep())
    load = time.perf_counter() - t0
    base = _rss_bytes()
    sim = warmed_sim(n)
    p = sim.particles

    def step():
        sim.step(sim.timestep())

    def step_nb():
        sim.rebuild_neighbours()
        sim.step(sim.timestep())

    rebuilds0, steps0 = sim.n_rebuilds, sim.step_count
    # the mean step over a window of consecutive steps (rebuilds included); the median over
    # ``windows`` windows (this machine is shared: single windows vary by 10-40%)
    means, cmeans, meds = [], [], []
    for _ in range(windows):
        w0, c0 = time.perf_counter(), time.process_time()
        w_med, _ = _timed(step, steps)
        means.append((time.perf_counter() - w0) / steps)
        cmeans.append((time.process_time() - c0) / steps)
        meds.append(w_med)
    w_step, c_step, w_med = (float(np.median(v)) for v in (means, cmeans, meds))
    natural = (sim.n_rebuilds - rebuilds0) / max(sim.step_count - steps0, 1)
    out = {
        "n": n,
        "N": p.n,
        "threads": threads,
        "load_s": load,
        "step_wall": w_step,
        "step_window_means": means,
        "step_cpu": c_step,
        "step_median": w_med,
        "rebuilds_per_step": natural,
    }
    if step_only:  # (benchmarks/scaling.py)
        return out
    w_nb, c_nb = _timed(step_nb, max(3, steps // 2))
    w_den, c_den = _timed(sim.compute_density, 3 * steps)
    nl = sim.nlist
    pairs = pairs_within_support(p.x, p.h, nl.span, nl.idx, nl.period, sim.physics.support)
    peak = _rss_bytes()
    out.update(
        stepnb_wall=w_nb,
        stepnb_cpu=c_nb,
        density_wall=w_den,
        density_cpu=c_den,
        neighbours=pairs / p.n,
        list_length=nl.mean_length,
        peak_rss_per_particle=peak / p.n,
        rss_above_base_per_particle=(peak - base) / p.n,
    )
    return out


def run_worker(n: int, threads: int, steps: int, windows: int, step_only: bool = False) -> dict:
    """``worker`` in a fresh process (its peak memory and numba threads its own)."""
    cmd = [sys.executable, os.path.abspath(__file__), "--worker", str(n), str(threads)]
    cmd += ["--steps", str(steps), "--windows", str(windows)]
    if step_only:
        cmd.append("--step-only")
    out = subprocess.run(cmd, capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def cold_compile_seconds() -> float:
    """Wall time of the first tiny step in a fresh process with an empty numba cache."""
    here = os.path.dirname(os.path.abspath(__file__))
    code = (
        "import time; t=time.perf_counter(); import sys; "
        f"sys.path.insert(0, {here!r}); "
        "import throughput as t_; s=t_.make_sim(8); s.initialise(); s.step(s.timestep()); "
        "print(time.perf_counter()-t)"
    )
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        out = subprocess.run(
            [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
        )
    return float(out.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[32, 64, 128])
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--steps", type=int, default=12)
    ap.add_argument("--windows", type=int, default=3, help="windows of --steps steps (median)")
    ap.add_argument("--worker", type=int, nargs=2, help=argparse.SUPPRESS)
    ap.add_argument("--step-only", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--no-cold", action="store_true", help="skip the cold-compile measurement")
    args = ap.parse_args()
    if args.worker:
        w = worker(args.worker[0], args.worker[1], args.steps, args.windows, args.step_only)
        print(json.dumps(w))
        return
    import numba

    import lucy

    print(
        f"lucy {lucy.__version__}, numba {numba.__version__}, numpy {np.__version__}, "
        f"{os.cpu_count()} CPUs"
    )
    if not args.no_cold:
        print(
            f"numba compile, cold cache: {cold_compile_seconds():.1f} s "
            "(first tiny step in a fresh process)"
        )
    rows = []
    for threads in args.threads:
        for n in args.sizes:
            r = run_worker(n, threads, args.steps, args.windows)
            rows.append(r)
            N = r["N"]
            print(
                f"N = {n}^3 = {N:>8d}, {threads} thread(s): "
                f"step {r['step_wall']:.3f} s wall / {r['step_cpu']:.3f} s CPU "
                f"= {N / r['step_wall']:.3g} particle-updates/s "
                f"({r['rebuilds_per_step']:.2f} list rebuilds/step; between rebuilds "
                f"{r['step_median']:.3f} s); "
                f"step+nb {r['stepnb_wall']:.3f} s = {N / r['stepnb_wall']:.3g} /s; "
                f"density pass {r['density_wall']:.3f} s = "
                f"{N * r['neighbours'] / r['density_wall']:.3g} pair interactions/s; "
                f"<N_ngb> = {r['neighbours']:.1f} (list {r['list_length']:.1f}); "
                f"peak RSS {r['peak_rss_per_particle']:.0f} B/particle "
                f"({r['rss_above_base_per_particle']:.0f} above base); "
                f"cache load {r['load_s']:.1f} s",
                flush=True,
            )
    for threads in args.threads:
        sub = [r for r in rows if r["threads"] == threads]
        if len(sub) > 1:
            per = [r["step_wall"] / r["N"] for r in sub]
            print(
                f"{threads} thread(s): cost per particle-step from {sub[0]['n']}^3 to "
                f"{sub[-1]['n']}^3 changes by x{per[-1] / per[0]:.2f} (1.00 = linear in N)"
            )


if __name__ == "__main__":
    main()
