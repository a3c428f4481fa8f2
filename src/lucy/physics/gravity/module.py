"""Self-gravity of the gas (``[gravity]``) as a force module: the octree of ``tree`` over every
gas row, softened by each particle's smoothing length (eps = h, the SPH kernel's own softening:
Price & Monaghan 2007, sec. 2, with the pair force the mean of the two softened ones).

Each evaluation builds the tree over all gas rows at their positions of now (block steps: the
lagging ones drifted first, ``Simulation._sync_positions``) and walks it for the rows evaluated
only. Not pair-wise: with block steps each particle is kicked with its own leapfrog weights (the
tree is not symmetric, so momentum is conserved to the multipole error only, not to round-off).

Timestep: none of its own. The hydro force criterion dt = C_force sqrt(h / |a|) (Monaghan 1992)
sees the total acceleration, gravity included, and with the softening length = h it is the
criterion of a softened N-body code (dt ~ sqrt(eps/|a|); e.g. Power et al. 2003).

Energy: E_pot = 1/2 sum_a m_a phi_a over the gas (PM07; phi_a includes the particle's softened
self-energy), phi of every gas row by the direct sum (N <= ``DIRECT_MAX``) or the tree.
Not yet: the grad-h correction term of PM07 eq. 26 (zeta/Omega), symmetric near-field pairs in
the hydro neighbour loop, periodic boxes (Ewald sums).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numba import njit, prange

from lucy.physics.gravity.direct import direct_compiled
from lucy.physics.gravity.tree import build, walk
from lucy.physics.modules import ForceModule

if TYPE_CHECKING:  # (the config's type only: the physics never reads a config file)
    from lucy.config import GravityConfig
    from lucy.physics.params import Physics

#: the potential energy by the O(N^2) direct sum up to this many gas particles
DIRECT_MAX = 2000


@njit(cache=True, parallel=True)
def add_accelerations(rows, src, acc, a):
    """a[rows[k]] += acc[src[k]] (acc in the order of the tree's input)."""
    for k in prange(rows.shape[0]):
        i = rows[k]
        j = src[k]
        a[i, 0] += acc[j, 0]
        a[i, 1] += acc[j, 1]
        a[i, 2] += acc[j, 2]


@njit(cache=True)
def half_sum_m_phi(m, phi):
    """1/2 sum_a m_a phi_a (summed in order: the same total for any thread count)."""
    e = 0.0
    for i in range(m.shape[0]):
        e += m[i] * phi[i]
    return 0.5 * e


class Gravity(ForceModule):
    """Self-gravity of the gas rows (``[gravity]`` enabled)."""

    name = "gravity"

    def __init__(self, G: float, theta: float, kid: int, support: float) -> None:
        self.G = float(G)
        self.theta = float(theta)
        self.kid = int(kid)
        self.support = float(support)
        # phi of every gas row from the last evaluation of all rows, with the (x, h) it was
        # evaluated at: ``energy`` takes it while they are unchanged
        self._phi: np.ndarray | None = None
        self._at: tuple[np.ndarray, np.ndarray] | None = None

    @classmethod
    def from_config(cls, grav: GravityConfig, physics: Physics, dim: int) -> Gravity | None:
        """The module of a ``[gravity]`` config section, or None when it is not enabled."""
        if not grav.enabled:
            return None
        return cls(float(grav.G), float(grav.theta), int(physics.kid), float(physics.support))

    # -- the sources: every gas row --------------------------------------------------------
    @staticmethod
    def _sources(p) -> tuple[np.ndarray | None, np.ndarray, np.ndarray, np.ndarray]:
        """(gas rows or None when all rows are gas, their x, m, h)."""
        if p.all_gas:
            return None, p.x, p.m, p.h
        gas = p.evolved()
        return gas, p.x[gas], p.m[gas], p.h[gas]

    def _tree(self, x, m, h):
        return build(x, m, h, support=self.support)

    def add_rates(self, sim, rows: np.ndarray) -> None:
        sim._sync_positions()  # block steps: every source at the current time
        p = sim.particles
        gas, x, m, h = self._sources(p)
        if gas is None:
            tgt = rows
        else:  # rows -> their index among the gas rows (the evaluated rows are gas)
            inv = np.full(p.n, -1, dtype=np.int64)
            inv[gas] = np.arange(len(gas), dtype=np.int64)
            tgt = inv[rows]
        tree = self._tree(x, m, h)
        every = len(rows) == len(x)
        acc, phi = walk(tree, self.kid, G=self.G, theta=self.theta, targets=None if every else tgt)
        add_accelerations(rows, tgt, acc, p.a)
        if every:
            self._phi = phi
            self._at = (x.copy(), h.copy())
        else:
            self._phi = self._at = None

    def dt_limit(self, sim, rows: np.ndarray, dt: np.ndarray) -> None:
        """None of its own: the hydro force criterion C_force sqrt(h/|a|) sees the total
        acceleration, gravity's included (softening = h: a softened N-body step)."""

    def potentials(self, sim) -> np.ndarray:
        """phi of every gas row at the current positions (direct sum for N <= DIRECT_MAX)."""
        sim._sync_positions()
        _, x, m, h = self._sources(sim.particles)
        at = self._at
        if (
            len(x) > DIRECT_MAX
            and at is not None
            and at[0].shape == x.shape
            and np.array_equal(at[0], x)
            and np.array_equal(at[1], h)
        ):
            return self._phi
        if len(x) <= DIRECT_MAX:
            xc = np.ascontiguousarray(x, dtype=np.float64)
            acc = np.empty((len(x), 3))
            phi = np.empty(len(x))
            direct_compiled(self.kid)(
                xc, np.ascontiguousarray(m), np.ascontiguousarray(1.0 / h), self.G, acc, phi
            )
            return phi
        _, phi = walk(self._tree(x, m, h), self.kid, G=self.G, theta=self.theta)
        return phi

    def energy(self, sim) -> dict[str, float]:
        _, _, m, _ = self._sources(sim.particles)
        e = half_sum_m_phi(np.ascontiguousarray(m), self.potentials(sim))
        return {"e_pot": float(sim.comm.sum(np.array([e]))[0])}
