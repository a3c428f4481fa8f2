"""Grid reference for the Kelvin-Helmholtz mode amplitude (McNally, Lyra & Passy 2012 problem).

McNally et al. (2012, ApJS 201, 18) give the problem and the diagnostic but their reference data
are not distributed with lucy, so lucy makes its own: the same initial condition on a uniform
grid, evolved with the second-order finite-volume solver :mod:`lucy.verify.fv`, at several
resolutions; the finest is the reference and the spread between the finest two is its error.

    python -m lucy.verify.kh_reference [--sizes 256 512 1024] [--t-end 2] [--dt 0.02]

writes ``src/lucy/verify/data/kh_reference.csv`` (columns t, M_<N> for each N; the header says
how it was made). :func:`load_reference` reads it.
"""

from __future__ import annotations

import argparse
import math
import platform
import time
from pathlib import Path

import numpy as np

from lucy.analytic.kh import DATA, load_reference  # noqa: F401  (the stored reference)
from lucy.setups.kh import Params, mode_amplitude, profile
from lucy.verify import fv


def initial_state(N: int, p: Params, gamma: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """U[4, N, N] at t = 0 (cell-centre values of McNally et al. 2012, eqs. 1-4) and the cell
    centre coordinates X, Y [N, N] of the unit box."""
    dx = 1.0 / N
    xc = (np.arange(N) + 0.5) * dx
    X, Y = np.meshgrid(xc, xc)
    rho = profile(Y, p.rho1, p.rho2, p.smoothing)
    vx = profile(Y, p.v1, p.v2, p.smoothing)
    vy = p.amplitude * np.sin(4.0 * math.pi * X)
    U = fv.conserved(rho, vx, vy, np.full_like(rho, p.P), gamma)
    return U, X, Y


def grid_mode_curve(
    N: int, times: np.ndarray, p: Params | None = None, gamma: float = 5.0 / 3.0
) -> np.ndarray:
    """Mode amplitude M (McNally et al. 2012, eqs. 10-13) of an N^2 grid run at ``times``."""
    p = p or Params()
    U, X, Y = initial_state(N, p, gamma)
    pos = np.column_stack([X.ravel(), Y.ravel()])
    area = np.full(N * N, 1.0 / N**2)
    out = []

    def record(t, U):
        out.append(mode_amplitude(pos, (U[2] / U[0]).ravel(), area))

    record(0.0, U)
    fv.evolve(U, 1.0 / N, 1.0 / N, gamma, [t for t in times if t > 0], record)
    return np.array(out)


def write_table(out: Path, times: np.ndarray, cols: dict, walls: dict) -> None:
    """Write the reference CSV (header lines starting with '#', then t, M_<N> columns)."""
    sizes = sorted(cols)
    header = [
        "# Kelvin-Helmholtz mode amplitude M(t) of McNally, Lyra & Passy (2012, ApJS 201, 18):",
        "# their smooth initial condition (rho1 = 1, rho2 = 2, v = +-0.5, P = 2.5, gamma = 5/3,",
        "# L = 0.025, v_y = 0.01 sin(4 pi x), periodic unit box) and their mode amplitude",
        "# M = 2 sqrt((s/d)^2 + (c/d)^2) (eqs. 10-13), on uniform N^2 grids.",
        "# Made by lucy.verify.kh_reference with lucy.verify.fv: MUSCL-Hancock, MC-limited",
        "# primitive reconstruction, HLLC, Strang-alternated dimensional splitting, CFL 0.8,",
        "# cell-centre initial values; run times: "
        + ", ".join(f"{N}^2 {walls[N]:.0f} s" for N in sizes)
        + f" ({platform.machine()}, 2 shared cores).",
        f"# The reference is the finest column (M_{sizes[-1]}); the difference to the next finest",
        "# bounds its error.",
    ]
    tmp = out.with_name(out.name + ".tmp")
    with open(tmp, "w") as fh:
        fh.write("\n".join(header) + "\n")
        fh.write(",".join(["t"] + [f"M_{N}" for N in sizes]) + "\n")
        for k, t in enumerate(times):
            fh.write(",".join([f"{t:.4f}"] + [f"{cols[N][k]:.6e}" for N in sizes]) + "\n")
    tmp.replace(out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[256, 512, 1024])
    ap.add_argument("--t-end", type=float, default=2.0)
    ap.add_argument("--dt", type=float, default=0.02)
    ap.add_argument("--out", default=str(DATA))
    ap.add_argument(
        "--add",
        action="store_true",
        help="keep the columns already in --out (same times) and add the new sizes",
    )
    args = ap.parse_args(argv)
    times = np.round(np.arange(0.0, args.t_end + 0.5 * args.dt, args.dt), 10)
    cols: dict[int, np.ndarray] = {}
    walls: dict[int, float] = {}
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    if args.add and out.is_file():
        old = load_reference(out)
        if len(old["t"]) == len(times) and np.allclose(old["t"], times):
            text = out.read_text()
            for N in old["sizes"].astype(int):
                cols[int(N)] = old[f"M_{N}"]
                tag = f"{N}^2 "
                walls[int(N)] = float(text.split(tag, 1)[1].split(" s")[0]) if tag in text else 0
    for N in sorted(set(args.sizes) - set(cols)):
        t0 = time.perf_counter()
        cols[N] = grid_mode_curve(N, times)
        walls[N] = time.perf_counter() - t0
        print(
            f"N = {N}: {walls[N]:.0f} s; M(1.5) = {np.interp(1.5, times, cols[N]):.5f}", flush=True
        )
        write_table(out, times, cols, walls)  # after every size: a long run keeps its progress
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
