"""Benchmark ``lucy.analysis.render``: column density of a jittered lattice onto a square image.

Builds an n^3 lattice in the unit periodic box (jittered by 0.2 of the spacing, m = 1/N,
rho = 1, h = hfact * (m/rho)^(1/3) with hfact = 1.2, i.e. ~58 neighbours for the cubic kernel),
renders it once to compile (or load from the numba cache), then prints the median of three timed
renders and the numba thread count.

    python benchmarks/render.py                # 64^3 and 100^3 onto 1024^2
    python benchmarks/render.py --n 64 --pixels 512 --mode slice
    python benchmarks/render.py --cli --n 64   # `lucy render` end to end on a Sedov snapshot

``--cli`` writes the initial conditions of the 3D Sedov setup at n^3 (hcp lattice, ambient
rho = 1, the blast energy in the centre) as a snapshot and times the whole command
``python -m lucy render SNAPSHOT --log --pixels P -o out.png`` in a fresh process (start-up,
imports, numba cache load, reading, rendering, the PNG), after one untimed warm-up call.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numba
import numpy as np

from lucy.analysis.render import render


def lattice(n: int, hfact: float = 1.2, jitter: float = 0.2, seed: int = 0):
    """Jittered n^3 lattice in [0, 1)^3: positions, masses, smoothing lengths, densities."""
    rng = np.random.default_rng(seed)
    dx = 1.0 / n
    g = (np.arange(n) + 0.5) * dx
    x = np.stack(np.meshgrid(g, g, g, indexing="ij"), axis=-1).reshape(-1, 3)
    x += rng.uniform(-jitter * dx, jitter * dx, x.shape)
    x %= 1.0
    N = x.shape[0]
    m = np.full(N, 1.0 / N)
    rho = np.ones(N)
    h = np.full(N, hfact * dx)
    return x, m, h, rho


def sedov_snapshot(path: Path, n: int) -> int:
    """The 3D Sedov setup at n^3 as a snapshot (t = 0, rho = ambient); returns N."""
    from lucy.config import load_config
    from lucy.io import write_snapshot
    from lucy.run.simulation import make_initial_conditions

    cfg = load_config("sedov", [f"initial_conditions.n={n}"])
    particles, box = make_initial_conditions(cfg)
    particles.rho[:] = cfg.initial_conditions.params["rho"]
    write_snapshot(path, particles, box, 0.0, parameters=cfg.to_dict())
    return particles.n


def time_cli(n: int, pixels: int, repeat: int) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        snap = Path(tmp) / "snapshot_0000.hdf5"
        npart = sedov_snapshot(snap, n)
        cmd = [sys.executable, "-m", "lucy", "render", str(snap), "--log", "--pixels",
               str(pixels), "-o", str(Path(tmp) / "out.png")]  # fmt: skip
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True)
        first = time.perf_counter() - t0
        times = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            subprocess.run(cmd, check=True, capture_output=True)
            times.append(time.perf_counter() - t0)
        size = (Path(tmp) / "out.png").stat().st_size
        print(
            f"lucy render, Sedov {n}^3 = {npart} particles -> {pixels}^2 (log column density, "
            f"PNG {size / 1e3:.0f} kB): first {first:.2f} s, median of {repeat} "
            f"{np.median(times):.2f} s end to end"
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, nargs="*", default=[64, 100], help="lattice sizes n (n^3)")
    ap.add_argument("--pixels", type=int, default=1024)
    ap.add_argument("--mode", default="projection", choices=["projection", "slice"])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--cli", action="store_true", help="time `lucy render` on a Sedov snapshot")
    args = ap.parse_args()

    print(f"numba threads: {numba.get_num_threads()}  (layer: {numba.config.THREADING_LAYER})")
    if args.cli:
        for n in args.n:
            time_cli(n, args.pixels, args.repeat)
        return
    for n in args.n:
        x, m, h, rho = lattice(n)
        kw = dict(mode=args.mode, slice_pos=0.5, pixels=args.pixels, box_size=1.0)
        t0 = time.perf_counter()
        img = render(x, m, h, rho, **kw)
        first = time.perf_counter() - t0
        times = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            img = render(x, m, h, rho, **kw)
            times.append(time.perf_counter() - t0)
        print(
            f"{n}^3 = {n**3:>8d} particles -> {args.pixels}^2 {args.mode}: "
            f"first call (compile/cache load) {first:.2f} s, median of {args.repeat} "
            f"{np.median(times):.2f} s   [image min/max {img.min():.4f}/{img.max():.4f}]"
        )


if __name__ == "__main__":
    main()
