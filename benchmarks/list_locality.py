"""How local the block-step list rebuilds are: the share of the lazy lists that a cell-local
validity test would keep at each rebuild (individual-step 3D Sedov).

    NUMBA_NUM_THREADS=1 python benchmarks/list_locality.py [--n 64] [--stencil 2]

A rebuild happens when support h_a + d_a + max_b d_b > R_a for some a (``nb.lists_valid``: d the
drifts since the build, the max over every particle). At each rebuild this takes, instead of
the max over every b, the max over the cells within ``--stencil`` cells of a's (the lists'
grid, cells of about R), and prints the total of the lists made since the builds, how many of
them would still be valid by the local test, and the mean share of valid particles. (Issue 34:
the estimate behind the partial-rebuild attempt in ``block_speed_patches``; a kept list with
no reserve left then trips the global test at the next event, which is what that patch met.)
"""

from __future__ import annotations

import argparse
import tempfile

import numba
import numpy as np
from scipy.ndimage import maximum_filter

from lucy.domain import neighbours as nb
from lucy.run.simulation import Simulation


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=64)
    ap.add_argument("--stencil", type=int, default=2)
    args = ap.parse_args()
    stats = []
    rebuild = Simulation.rebuild_neighbours

    def counted(self, grow=None):
        nl = self.nlist
        if nl is not None and len(nl.grid_ncell) and nl.n == self.particles.n:
            self._sync_positions()
            p = self.particles
            d = nb.drifts(p.x, nl.x0, nl.period)
            nc = nl.grid_ncell.astype(int)
            c = np.clip(np.floor((nl.x0 - nl.grid_lo) / nl.grid_width).astype(int), 0, nc - 1)
            lin = (c[:, 0] * nc[1] + c[:, 1]) * nc[2] + c[:, 2]
            dmax = np.zeros(nc.prod())
            np.maximum.at(dmax, lin, d)
            near = maximum_filter(dmax.reshape(nc), size=2 * args.stencil + 1, mode="wrap").ravel()
            valid = nl.radius - self.physics.support * p.h - d >= near[lin]
            stats.append((nl.built.sum(), (nl.built & valid).sum(), valid.mean()))
        return rebuild(self, grow)

    Simulation.rebuild_neighbours = counted
    numba.set_num_threads(1)
    over = [
        f"initial_conditions.n={args.n}",
        "time.t_end=0.1",
        "output.dt=0.1",
        "time.stepping=individual",
    ]
    sim = Simulation.from_config("sedov", overrides=over, outdir=tempfile.mkdtemp())
    sim.run(progress=False, quiet=True)
    s = np.array(stats, dtype=float).reshape(-1, 3)
    n = sim.particles.n
    print(
        f"n={args.n} N={n} events {sim.step_count} rebuilds {sim.n_rebuilds}: lists made "
        f"{s[:, 0].sum():.0f} ({s[:, 0].sum() / n:.1f} N), locally valid at the next rebuild "
        f"{s[:, 1].sum():.0f} (share {s[:, 1].sum() / max(s[:, 0].sum(), 1):.3f}); mean share "
        f"of valid particles {s[:, 2].mean():.3f} (stencil {args.stencil} cells)"
    )


if __name__ == "__main__":
    main()
