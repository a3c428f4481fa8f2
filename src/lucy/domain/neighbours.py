"""Neighbour search: a cell-linked list, Morton-ordered particles and Verlet-style pair lists.

The list of particle a holds every b with |r_ab| < max(R_a, R_b), where R_a is a's search radius
(kernel support x h_a x (1 + skin)) at the time of the build: the gather set of a (used for the
density sum, which loops over b with r_ab < support h_a) and the scatter set (b whose own kernel
reaches a), so that symmetric pair forces see every pair from both sides.

A list stays valid while support h_a + |dx_a| + max_b |dx_b| <= R_a for all a (dx: drift since the
build), so it is reused over several steps and by every pass of a step (density iteration,
forces); where that fails, while support h_a + e_a <= R_a, e_a a bound of |dx_a - dx_b| over the
b near a (``relative_excess``): a flow that carries neighbours along together (a blast's
shell, a bulk motion) keeps its lists longer. Cells are visited in Morton (Z-curve) order and
the particles are sorted into that order at each build, so that a pair loop walks memory nearly
in order. The lists are "as of the build"
(positions x0 and radii R then): a build may make them all at once or, lazily, each when first
needed (block timesteps, where an event reads only the lists of its active particles and their
neighbours) -- the same lists, so one validity test serves both.

Cells are about as wide as nearly every search radius (the 95th percentile), so that a cell's
particles share the candidates of its 27 neighbour cells. The few particles whose radius exceeds
a cell ("big": a hot bubble's, the outskirts of a cloud) are searched on their own, each over the
cells its sphere meets, and their pairs reach the lists of the others through the transposed
result; the cells' radii (and so the cubes of cells each cell scans) are those of the rest.

Everything here is O(N) per build except a sort of the (few) cell keys.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange
from numba.cpython.unsafe.numbers import trailing_zeros

from lucy.domain.box import Box, _wrap_value
from lucy.jit import FASTMATH

INDEX = np.int32  # neighbour indices: half the memory traffic of int64, N < 2**31
BIG_RADIUS = 1.0  # a particle is "big" (searched on its own) when R > this x the cell width
SEPARATE_LISTS = 16  # lazy builds of more than N / this lists search the big ones apart
# a lazy build keeps, from its counting pass, each list's hits as bits (1 a candidate), when they
# take at most this many bytes a particle: the filling pass then reads them instead of testing
# every candidate again (a full build, whose lists set the peak memory, tests them twice)
MASK_BYTES = 64
# _lazy_cells passes
CANDIDATES, COUNT, COUNT_MASK, FILL, FILL_MASK = 0, 1, 2, 3, 4
_POW2 = 2.0 ** np.arange(32)  # bit values of a 32-bit mask word (exact as float64)


@dataclass
class Grid:
    """A regular grid of cells over the particles (unused axes have one cell)."""

    lo: np.ndarray  # (3,) lower corner
    width: np.ndarray  # (3,) cell widths
    ncell: np.ndarray  # (3,) int64 cells per axis
    period: np.ndarray  # (3,) box length on periodic axes, 0 elsewhere

    @property
    def total(self) -> int:
        return int(np.prod(self.ncell))


@dataclass
class NeighbourList:
    """Neighbour lists "as of the build": the list of a is idx[span[a, 0]:span[a, 1]] and holds
    every b with |x0_a - x0_b| < max(R_a, R_b), x0 and R the positions and search radii at the
    build. A full build makes every list at once; a lazy one (``lazy_lists``) only sorts the
    particles into cells (``order``: when they were not put in that order in memory) and keeps
    the grid of x0, and ``ensure_built`` makes the lists of the particles
    that need them, when they do, appending to ``idx``: the same lists as a full build's (up to
    order), so one validity test serves both."""

    span: np.ndarray  # (N, 2) int64 [start, end) in idx
    idx: np.ndarray  # (capacity,) int32; entries [0, used[0]) hold lists
    radius: np.ndarray  # (N,) search radius R_a at build
    x0: np.ndarray  # (N, 3) positions at build
    period: np.ndarray  # (3,) periodic lengths (0 = open axis)
    built: np.ndarray  # (N,) bool: the list of a is made
    made_apart: np.ndarray  # (N,) bool: a's list was made with the big particles apart
    used: np.ndarray  # (1,) int64
    # lazy builds: the grid of x0 (empty arrays after a full build)
    grid_lo: np.ndarray  # (3,)
    grid_width: np.ndarray  # (3,)
    grid_ncell: np.ndarray  # (3,) int64
    cell_start: np.ndarray  # (ncells + 1,) particles of each cell, by Morton rank
    cell_rank: np.ndarray  # (ncells,) Morton rank of each linear cell id
    cell_reach: np.ndarray  # (ncells,) largest small R of any cell reaching into the cell
    cell_rmax: np.ndarray  # (ncells,) largest small R in the cell
    # particles whose R exceeds a cell ("big"): searched from their own positions, not by cells
    cell_reach_all: np.ndarray  # (ncells,) cell_reach and cell_rmax counting the big R too
    cell_rmax_all: np.ndarray
    big_rank: np.ndarray  # (N,) int32: a's index in big_rows, or -1 for a small one (empty: none)
    big_rows: np.ndarray  # (nbig,) int64 the big particles
    big_ready: np.ndarray  # (1,) bool: the four below are made (when a build first needs them)
    big_start: np.ndarray  # (nbig + 1,) int64: big B's own search found big_idx[...]
    big_idx: np.ndarray  # int32
    cov_start: np.ndarray  # (N + 1,) int32: the big C whose search found a in cov_idx[...]
    cov_idx: np.ndarray  # int32
    # the particle at each place of the cells' order (cell_start counts places), when the
    # particles were not put in that order for the build (empty: they were, place = index)
    order: np.ndarray  # (N,) int64, or (0,)

    def sorted_geometry(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(x0, radius, big_rank) in the cells' order (``order``): those the cells' search reads
        by place (the arrays themselves when the particles are in that order; made once)."""
        if len(self.order) == 0:
            return self.x0, self.radius, self.big_rank
        geo = getattr(self, "_sorted", None)
        if geo is None:
            o = self.order
            bigs = self.big_rank[o] if len(self.big_rank) else self.big_rank
            geo = self._sorted = (self.x0[o], self.radius[o], bigs)
        return geo

    @property
    def n(self) -> int:
        return len(self.radius)

    @property
    def max_length(self) -> int:
        """The longest list made so far (cached while no list is added)."""
        key = int(self.used[0])
        if getattr(self, "_max_key", None) != key:
            self._max_key = key
            self._max_length = int((self.span[:, 1] - self.span[:, 0]).max()) if self.n else 0
        return self._max_length

    @property
    def max_radius(self) -> float:
        """The largest search radius R (set at the build; cached)."""
        r = getattr(self, "_max_radius", None)
        if r is None:
            r = self._max_radius = float(self.radius.max()) if self.n else 0.0
        return r

    @property
    def mean_length(self) -> float:
        nb = int(np.count_nonzero(self.built))
        return float(self.used[0]) / max(nb, 1)

    def neighbours_of(self, a: int) -> np.ndarray:
        return self.idx[self.span[a, 0] : self.span[a, 1]]


def make_grid(x: np.ndarray, box: Box, cell_size: float, max_cells: int | None = None) -> Grid:
    """Grid with cells no smaller than ``cell_size`` covering the box (periodic axes) or the
    particles' bounding box (open axes); at most ``max_cells`` (default 2 N + 64) cells."""
    n = len(x)
    if max_cells is None:
        max_cells = 2 * n + 64
    cell_size = float(cell_size)
    if not np.isfinite(cell_size) or cell_size <= 0.0:
        raise ValueError(f"cell size must be positive, got {cell_size}")
    lo = np.zeros(3)
    extent = np.ones(3)
    periodic = np.zeros(3, dtype=np.bool_)
    for k in range(box.dim):
        if box.periodic[k]:
            lo[k] = box.lo[k]
            extent[k] = box.size[k]
            periodic[k] = True
        else:
            xmin = float(x[:, k].min()) if n else 0.0
            xmax = float(x[:, k].max()) if n else 1.0
            pad = 1e-9 * max(abs(xmin), abs(xmax), 1.0)
            lo[k] = xmin - pad
            extent[k] = max(xmax - xmin + 2 * pad, 1e-300)
    while True:
        ncell = np.ones(3, dtype=np.int64)
        for k in range(box.dim):
            ncell[k] = max(1, int(math.floor(extent[k] / cell_size)))
        if int(np.prod(ncell)) <= max_cells:
            break
        cell_size *= 1.25
    width = extent / ncell
    period = np.where(periodic, extent, 0.0)
    return Grid(lo=lo, width=width, ncell=ncell, period=period)


@njit(cache=True)
def morton_spread(v):
    """The low 21 bits of v spread so that bit i lands at 3i (the Morton interleave in 3D): the
    space-filling curve of the cell order here and of the gravity tree."""
    v &= 0x1FFFFF
    v = (v | (v << 32)) & 0x1F00000000FFFF
    v = (v | (v << 16)) & 0x1F0000FF0000FF
    v = (v | (v << 8)) & 0x100F00F00F00F00F
    v = (v | (v << 4)) & 0x10C30C30C30C30C3
    v = (v | (v << 2)) & 0x1249249249249249
    return v


@njit(cache=True, inline="always")
def _cell_of(x, a, lo, width, ncell):
    # the cell (c0, c1, c2) of particle a (clamped to the grid)
    c0 = min(max(int(math.floor((x[a, 0] - lo[0]) / width[0])), 0), ncell[0] - 1)
    c1 = min(max(int(math.floor((x[a, 1] - lo[1]) / width[1])), 0), ncell[1] - 1)
    c2 = min(max(int(math.floor((x[a, 2] - lo[2]) / width[2])), 0), ncell[2] - 1)
    return c0, c1, c2


@njit(cache=True, parallel=True)
def _cell_ids(x, lo, width, ncell):
    n = x.shape[0]
    cid = np.empty(n, dtype=np.int64)
    for a in prange(n):
        c0, c1, c2 = _cell_of(x, a, lo, width, ncell)
        cid[a] = c0 + ncell[0] * (c1 + ncell[1] * c2)
    return cid


@njit(cache=True)
def _morton_rank(ncell):
    # rank of every cell (linear id c0 + n0 (c1 + n1 c2)) along the Z-order curve
    total = ncell[0] * ncell[1] * ncell[2]
    keys = np.empty(total, dtype=np.int64)
    for c in range(total):
        c0 = c % ncell[0]
        c1 = (c // ncell[0]) % ncell[1]
        c2 = c // (ncell[0] * ncell[1])
        keys[c] = morton_spread(c0) | (morton_spread(c1) << 1) | (morton_spread(c2) << 2)
    order = np.argsort(keys)
    rank = np.empty(total, dtype=np.int64)
    for r in range(total):
        rank[order[r]] = r
    return rank


@njit(cache=True)
def _counting_sort(key, nkeys):
    # stable O(N) sort of particles by integer key; returns (order, start of each key)
    n = key.shape[0]
    start = np.zeros(nkeys + 1, dtype=np.int64)
    for a in range(n):
        start[key[a] + 1] += 1
    for c in range(nkeys):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    order = np.empty(n, dtype=np.int64)
    for a in range(n):
        k = key[a]
        order[fill[k]] = a
        fill[k] += 1
    return order, start


@functools.lru_cache(maxsize=4)
def _morton_rank_of(n0: int, n1: int, n2: int) -> np.ndarray:
    # (one array a grid shape, shared by the lists made on it; never written)
    return _morton_rank(np.array([n0, n1, n2], dtype=np.int64))


def morton_rank(ncell: np.ndarray) -> np.ndarray:
    """Rank of every cell (linear id c0 + n0 (c1 + n1 c2)) along the Morton curve."""
    return _morton_rank_of(int(ncell[0]), int(ncell[1]), int(ncell[2]))


def spatial_order(x: np.ndarray, grid: Grid, starts: bool = False):
    """Permutation that sorts particles by cell along the Morton curve (stable within a cell);
    with ``starts``, (order, start of each cell's particles in that order, cell rank): what
    ``lazy_lists`` needs of particles so sorted (``cells=``), without sorting them again."""
    cid = _cell_ids(x, grid.lo, grid.width, grid.ncell)
    rank = morton_rank(grid.ncell)
    order, start = _counting_sort(rank[cid], grid.total)
    return (order, start, rank) if starts else order


@njit(cache=True, inline="always")
def _axis_range(xk, ck, rk, lo, w, n, period):
    # cells to visit along one axis: (first offset, count, visit-all flag)
    if period > 0.0 and 2 * rk + 1 >= n:
        return 0, n, True
    if period > 0.0:
        return ck - rk, 2 * rk + 1, False
    first = max(ck - rk, 0)
    last = min(ck + rk, n - 1)
    return first, last - first + 1, False


@njit(cache=True, inline="always")
def _cube(c0, c1, c2, r, lo, width, ncell, period):
    # the cells within r of cell (c0, c1, c2), an axis at a time (``_axis_range``), and the
    # periods (L, 1/L) of the axes whose every cell is visited (0 elsewhere: there each cell
    # is visited once, with its periodic shift)
    n0 = ncell[0]
    n1 = ncell[1]
    n2 = ncell[2]
    q0 = int(math.ceil(r / width[0])) if n0 > 1 else 0
    q1 = int(math.ceil(r / width[1])) if n1 > 1 else 0
    q2 = int(math.ceil(r / width[2])) if n2 > 1 else 0
    f0, m0, full0 = _axis_range(0.0, c0, q0, lo[0], width[0], n0, period[0])
    f1, m1, full1 = _axis_range(0.0, c1, q1, lo[1], width[1], n1, period[1])
    f2, m2, full2 = _axis_range(0.0, c2, q2, lo[2], width[2], n2, period[2])
    L0 = period[0] if full0 else 0.0
    L1 = period[1] if full1 else 0.0
    L2 = period[2] if full2 else 0.0
    iL0 = 1.0 / L0 if L0 > 0.0 else 0.0
    iL1 = 1.0 / L1 if L1 > 0.0 else 0.0
    iL2 = 1.0 / L2 if L2 > 0.0 else 0.0
    return f0, m0, full0, f1, m1, full1, f2, m2, full2, L0, L1, L2, iL0, iL1, iL2


@njit(cache=True, inline="always")
def min_image(dx, period):
    """Map one separation component to the nearest periodic image (period 0: open axis)."""
    if period > 0.0:
        if dx > 0.5 * period:
            dx -= period
        elif dx < -0.5 * period:
            dx += period
    return dx


def cell_starts(x: np.ndarray, grid: Grid) -> tuple[np.ndarray, np.ndarray]:
    """(start of each cell's particles in Morton rank order, cell rank) for particles that are
    already sorted by ``spatial_order``; raises AssertionError if they are not."""
    cid = _cell_ids(x, grid.lo, grid.width, grid.ncell)
    rank = morton_rank(grid.ncell)
    key = rank[cid]
    order, start = _counting_sort(key, grid.total)
    assert np.all(order == np.arange(len(x))), "particles not in spatial order"
    return start, rank


def build_lists(
    x: np.ndarray,
    radius: np.ndarray,
    grid: Grid,
    reuse: list[np.ndarray] | None = None,
    cells: tuple[np.ndarray, np.ndarray] | None = None,
) -> NeighbourList:
    """Every neighbour list of particles sorted by ``spatial_order(x, grid)``: the list of a
    holds every b with r_ab < max(R_a, R_b). The lists keep ``radius`` (not a copy). Any grid
    works, but the search is fastest with cells of about the median radius. ``reuse``: a list
    holding the entries of old lists (no longer read), whose memory the new lists take when it
    suffices; the array is popped from it, so that the caller holds no reference (it is freed
    before a larger one is made: the peak memory holds one set of lists)."""
    nl = lazy_lists(x, radius, grid, reuse=reuse, cells=cells)
    ensure_built(nl)
    return nl


def lazy_lists(
    x: np.ndarray,
    radius: np.ndarray,
    grid: Grid,
    capacity: int = 0,
    reuse: list[np.ndarray] | None = None,
    cells: tuple[np.ndarray, np.ndarray] | None = None,
    order: np.ndarray | None = None,
) -> NeighbourList:
    """Lists of particles sorted by ``spatial_order(x, grid)`` (or in any order, given that
    permutation as ``order``, with ``cells``), none made yet: each is made by
    ``ensure_built`` when first needed, from the positions and radii given here (room for
    ``capacity`` entries; ``reuse``: as for ``build_lists``, taken when it holds that many:
    fresh memory costs a page fault every 4 KiB on first touch, ~0.8 ms/MB measured here;
    ``cells``: (start, rank) from ``spatial_order(x_unsorted, grid, starts=True)``, else
    found again).

    The particles whose radius exceeds a cell ("big": a hot bubble's, or the outskirts') are
    searched each from its own position over the cells its sphere meets (``_search_big``, when
    a build first makes many lists), and kept apart from the cells' radii: else every cell they
    reach scans the cube of cells of the largest of them (measured on a 64^3 Sedov blast at
    t = 0.05, 3% of the particles big: the shocked shell's lists took 1.9x as long, all lists
    1.3x; the search and its transposition cost ~0.03 s there, so that a build of a few lists
    makes them as if no particle were big)."""
    n = len(x)
    # (``cells``: the cell starts and ranks that ``spatial_order(..., starts=True)`` gave
    # before the particles were put in that order)
    start, rank = cell_starts(x, grid) if cells is None else cells
    if order is None:
        order = np.zeros(0, dtype=np.int64)
    elif cells is None:
        raise ValueError("lazy_lists: an order needs its cells (spatial_order(..., starts=True))")
    by_place = (lambda arr: arr[order]) if len(order) else (lambda arr: arr)
    used = [float(grid.width[k]) for k in range(3) if grid.ncell[k] > 1]
    width = min(used) if used else math.inf
    big = radius > BIG_RADIUS * width
    # (in the cells' order: the lists' entries then come in the same order as if the
    # particles were sorted)
    big_rows = np.flatnonzero(by_place(big)).astype(np.int64)
    if len(order):
        big_rows = order[big_rows]
    if 1024 * len(big_rows) < n or not (n and radius.max() > 2.0 * width):
        # too few, or none more than two cells wide (a smooth flow's largest radii): then the
        # cells' cubes grow by one cell at most, and no particle counts as big (the lists need
        # no more memory than that)
        big_rows = big_rows[:0]
    big_rank = np.full(n if len(big_rows) else 0, -1, dtype=INDEX)
    big_rank[big_rows] = np.arange(len(big_rows), dtype=INDEX)
    # the cells' radii with the big particles (for a few lists, made as if none were big:
    # then the big ones' own search, ``_search_big``, is not worth its cost) and without them
    rs = by_place(radius)
    rmax_all = _cell_rmax(rs, start, rank)
    reach_all = _cell_reach(rmax_all, grid.width, grid.ncell, grid.period)
    rmax, reach = rmax_all, reach_all
    if len(big_rows):
        rmax = _cell_rmax(np.where(by_place(big), 0.0, rs), start, rank)
        reach = _cell_reach(rmax, grid.width, grid.ncell, grid.period)
    idx = reuse.pop() if reuse else None
    if idx is None or idx.dtype != INDEX or len(idx) < max(capacity, 64):
        idx = None  # (freed first)
        idx = np.empty(max(int(capacity), 64), dtype=INDEX)
    nl = NeighbourList(
        span=np.zeros((n, 2), dtype=np.int64),
        idx=idx,
        radius=radius,
        x0=x.copy(),
        period=grid.period.copy(),
        built=np.zeros(n, dtype=np.bool_),
        made_apart=np.zeros(n, dtype=np.bool_),
        used=np.zeros(1, dtype=np.int64),
        grid_lo=grid.lo.copy(),
        grid_width=grid.width.copy(),
        grid_ncell=grid.ncell.copy(),
        cell_start=start,
        cell_rank=rank,
        cell_reach=reach,
        cell_rmax=rmax,
        cell_reach_all=reach_all,
        cell_rmax_all=rmax_all,
        big_rank=big_rank,
        big_rows=big_rows,
        big_ready=np.zeros(1, dtype=np.bool_),
        big_start=np.zeros(0, dtype=np.int64),
        big_idx=np.zeros(0, dtype=INDEX),
        cov_start=np.zeros(0, dtype=INDEX),
        cov_idx=np.zeros(0, dtype=INDEX),
        order=order,
    )
    if len(order):
        nl._sorted = (x[order], rs, big_rank[order] if len(big_rank) else big_rank)
    return nl


def _search_big(nl: NeighbourList) -> None:
    """The big particles' own searches and their transposition (``big_start``, ``big_idx``,
    ``cov_start``, ``cov_idx``), as of the build."""
    xs, rs, bigs = nl.sorted_geometry()
    args = (nl.big_rows, nl.x0, nl.radius, xs, rs, bigs, nl.order, nl.grid_lo, nl.grid_width)
    args = args + (nl.grid_ncell, nl.period, nl.cell_start, nl.cell_rank)
    big_start = np.zeros(len(nl.big_rows) + 1, dtype=np.int64)
    no_idx = np.zeros(1, dtype=INDEX)
    # the mask words of each search (its hits kept as bits between the counting and filling
    # passes, as in ``_lazy_cells``), then the counts, then the entries
    woff = np.zeros(len(nl.big_rows) + 1, dtype=np.int64)
    _big_search(*args, big_start, no_idx, CANDIDATES, woff, np.zeros(0, dtype=np.uint32))
    np.cumsum(woff, out=woff)
    mask = np.empty(int(woff[-1]), dtype=np.uint32)
    _big_search(*args, big_start, no_idx, COUNT_MASK, woff, mask)
    np.cumsum(big_start, out=big_start)
    big_idx = np.empty(int(big_start[-1]), dtype=INDEX)
    _big_search(*args, big_start, big_idx, FILL_MASK, woff, mask)
    nl.cov_start, nl.cov_idx = _transpose(nl.big_rows, big_start, big_idx, nl.n)
    nl.big_start = big_start
    nl.big_idx = big_idx
    nl.big_ready[0] = True


@njit(cache=True, inline="always")
def _place(order, k):
    # the particle at place k of the cells' order (``NeighbourList.order``; empty: k)
    return order[k] if order.shape[0] else k


@njit(cache=True, inline="always")
def _found(x0, b, pb, y0, y1, y2, L0, L1, L2, iL0, iL1, iL2, radius, big_rank, B, R):
    # whether big B's search (centre y, shifted to b's image) finds b (at place b of the cells'
    # order: x0, radius, big_rank by place; pb the particle): r < R_B, and b small or a big
    # one "smaller" than B. Branch-free, so that the loop vectorises.
    dx = x0[b, 0] - y0
    dx -= L0 * np.rint(dx * iL0)
    dy = x0[b, 1] - y1
    dy -= L1 * np.rint(dy * iL1)
    dz = x0[b, 2] - y2
    dz -= L2 * np.rint(dz * iL2)
    kb = radius[b] if big_rank[b] >= 0 else -1.0
    return (dx * dx + dy * dy + dz * dz < R * R) & ((kb < R) | ((kb == R) & (pb <= B)))


@njit(cache=True, parallel=True, fastmath=FASTMATH)
def _big_search(
    rows,
    x0,
    radius,
    xs,
    rs,
    bigs,
    order,
    lo,
    width,
    ncell,
    period,
    cell_start,
    rank,
    start,
    out,
    mode,
    woff,
    mask,
):
    # The big particles' own searches: for each big B = rows[i], every small b with
    # |x0_B - x0_b| < R_B and every big b as near that is "smaller" ((R_b, b) <= (R_B, B)), so
    # that the larger decides each pair of big ones and ``_transpose`` gives the other side.
    # Each B visits the cells that its sphere meets (B's radii differ too much to share a
    # cell's candidates), each cell with its periodic shift. Modes: CANDIDATES: woff[i + 1] =
    # the mask words of B's cells (ceil(cell size / 32) each); COUNT_MASK: the hits as bits of
    # those words (from mask[woff[i]]) and their number to start[i + 1]; FILL_MASK: the
    # entries to out[start[i]:] from the bits. x0, radius by particle; xs, rs, bigs (x0, R,
    # big_rank) by place of the cells' order (``order``, empty: the same).
    n0 = ncell[0]
    n1 = ncell[1]
    n2 = ncell[2]
    for i in prange(rows.shape[0]):
        B = rows[i]
        R = radius[B]
        R2 = R * R
        xb0 = x0[B, 0]
        xb1 = x0[B, 1]
        xb2 = x0[B, 2]
        c0, c1, c2 = _cell_of(x0, B, lo, width, ncell)
        # (on an axis whose every cell is visited, the nearest image instead of a shift)
        f0, m0, full0, f1, m1, full1, f2, m2, full2, L0, L1, L2, iL0, iL1, iL2 = _cube(
            c0, c1, c2, R, lo, width, ncell, period
        )
        pos = start[i]
        wk = woff[i]
        k = 0
        for i2 in range(f2, f2 + m2):
            # the distance from B to the cell's slab (i unwrapped)
            e2 = 0.0
            if not full2:
                e2 = max(lo[2] + i2 * width[2] - xb2, xb2 - lo[2] - (i2 + 1) * width[2], 0.0)
            if e2 * e2 >= R2:
                continue
            j2 = i2 % n2
            y2 = xb2 - (0.0 if full2 else ((i2 - j2) // n2) * period[2])
            for i1 in range(f1, f1 + m1):
                e1 = 0.0
                if not full1:
                    e1 = max(lo[1] + i1 * width[1] - xb1, xb1 - lo[1] - (i1 + 1) * width[1], 0.0)
                if e2 * e2 + e1 * e1 >= R2:
                    continue
                j1 = i1 % n1
                y1 = xb1 - (0.0 if full1 else ((i1 - j1) // n1) * period[1])
                for i0 in range(f0, f0 + m0):
                    e0 = 0.0
                    if not full0:
                        e0 = max(
                            lo[0] + i0 * width[0] - xb0, xb0 - lo[0] - (i0 + 1) * width[0], 0.0
                        )
                    if e2 * e2 + e1 * e1 + e0 * e0 >= R2:
                        continue
                    j0 = i0 % n0
                    y0 = xb0 - (0.0 if full0 else ((i0 - j0) // n0) * period[0])
                    c = rank[j0 + n0 * (j1 + n1 * j2)]
                    b0 = cell_start[c]
                    nw = (cell_start[c + 1] - b0 + 31) >> 5
                    if mode == CANDIDATES:
                        k += nw
                    elif mode == COUNT_MASK:
                        # (the float sum of 2^t over a word's hits: a loop that vectorises)
                        fk = 0.0
                        for w in range(nw):
                            word = 0.0
                            for t in range(min(32, cell_start[c + 1] - b0 - 32 * w)):
                                b = b0 + 32 * w + t
                                ok = _found(
                                    xs,
                                    b,
                                    _place(order, b),
                                    y0,
                                    y1,
                                    y2,
                                    L0,
                                    L1,
                                    L2,
                                    iL0,
                                    iL1,
                                    iL2,
                                    rs,
                                    bigs,
                                    B,
                                    R,
                                )
                                hit = 1.0 if ok else 0.0
                                word += hit * _POW2[t]
                                fk += hit
                            mask[wk + w] = np.uint32(word)
                        k += int(fk)
                    else:
                        for w in range(nw):
                            bits = np.uint64(mask[wk + w])
                            while bits:
                                out[pos + k] = _place(order, b0 + 32 * w + trailing_zeros(bits))
                                k += 1
                                bits &= bits - np.uint64(1)
                    wk += nw
        if mode == CANDIDATES:
            woff[i + 1] = k
        elif mode == COUNT_MASK:
            start[i + 1] = k


@njit(cache=True)
def _transpose(rows, start, idx, n):
    # the searches of the big B = rows[i] (idx[start[i]:start[i + 1]]) turned round: for every
    # particle a, the B (other than a) whose search found a, in the order of rows (CSR)
    cs = np.zeros(n + 1, dtype=INDEX)  # (4 bytes a particle, as idx's entries)
    for i in range(rows.shape[0]):
        for t in range(start[i], start[i + 1]):
            cs[idx[t] + 1] += 1 if idx[t] != rows[i] else 0
    for a in range(n):
        cs[a + 1] += cs[a]
    out = np.empty(cs[n], dtype=INDEX)
    pos = cs[:n].copy()
    for i in range(rows.shape[0]):
        for t in range(start[i], start[i + 1]):
            b = idx[t]
            if b != rows[i]:
                out[pos[b]] = rows[i]
                pos[b] += 1
    return cs, out


@njit(cache=True, parallel=True)
def _big_pairs(members, big_rank, big_start, big_idx, cov_start, cov_idx, counts, span, out, fill):
    # the pairs with a big particle in the lists of ``members`` (empty: of every particle): a
    # big a's own search (see
    # ``_big_search``), then the big C whose search found a (r_aC < R_C; for a small a these are
    # all its pairs with big ones, as R_a < R_C). counts[a] += their number (fill=False), or
    # with fill into the end of a's list (after the entries of the cells' search)
    every = members.shape[0] == 0
    n_iter = counts.shape[0] if every else members.shape[0]
    for i in prange(n_iter):
        a = np.int64(i) if every else np.int64(members[i])
        r = big_rank[a]
        b0 = big_start[r] if r >= 0 else 0
        nb = big_start[r + 1] - b0 if r >= 0 else 0
        c0 = cov_start[a]
        k = nb + cov_start[a + 1] - c0
        if fill:
            pos = span[a, 1] - k
            for t in range(nb):
                out[pos + t] = big_idx[b0 + t]
            for t in range(k - nb):
                out[pos + nb + t] = cov_idx[c0 + t]
        else:
            counts[a] += k


def ensure_built(
    nl: NeighbourList, parts: np.ndarray | None = None, separate: bool | None = None
) -> int:
    """Make the lists of the particles ``parts`` (default: all) not made yet (as of the build);
    returns how many lists were made. Cell by cell: the candidates of a cell serve every list
    made in it. ``separate``: whether the big particles are searched apart (default: when
    worth it; the lists' sets do not depend on it, the order of a list near a big particle
    does: ``made_apart`` keeps it for ``remake``)."""
    ncells = len(nl.cell_start) - 1
    full = parts is None and not nl.built.any()
    if full:
        # every list (the particles are in cell order); no index arrays of N entries: they
        # would add to the peak memory, which the new lists set
        cells = np.arange(ncells, dtype=np.int64)
        members = np.zeros(0, dtype=np.int64)  # (all)
        nmem = nl.n
        want = np.ones(nl.n, dtype=np.bool_)
    else:
        need = np.flatnonzero(~nl.built) if parts is None else parts[~nl.built[parts]]
        if len(need) == 0:
            return 0
        want = np.zeros(nl.n, dtype=np.bool_)
        want[need] = True
        built_cell = np.zeros(ncells, dtype=np.bool_)
        cells = _cells_to_make(
            need, nl.x0, nl.grid_lo, nl.grid_width, nl.grid_ncell, nl.cell_rank, built_cell
        )
        del need
        members = _members(cells, nl.cell_start)
        if len(nl.order):
            members = nl.order[members]  # (the particles at those places)
        members = members[want[members]]  # in cell order
        nmem = len(members)
    lin_of_rank = np.empty_like(nl.cell_rank)
    lin_of_rank[nl.cell_rank] = np.arange(len(nl.cell_rank))
    # few lists: made as if no particle were big (the big ones' search costs more than it
    # saves them); else with the big ones apart (measured on the 64^3 Sedov state of
    # ``lazy_lists``: the search 0.03 s, the lists 1.1 us each cheaper near them)
    if separate is None:
        separate = bool(nl.big_ready[0]) or SEPARATE_LISTS * nmem >= nl.n
    separate = len(nl.big_rows) > 0 and separate
    if separate and not nl.big_ready[0]:
        _search_big(nl)
    xs, rs, bigs = nl.sorted_geometry()
    args = (
        cells,
        xs,
        rs,
        nl.grid_lo,
        nl.grid_width,
        nl.grid_ncell,
        nl.period,
        nl.cell_start,
        lin_of_rank,
        nl.cell_rank,
        nl.cell_reach if separate else nl.cell_reach_all,
        nl.cell_rmax if separate else nl.cell_rmax_all,
        bigs,
        separate,
        want,
    )
    counts = np.zeros(nl.n, dtype=INDEX)  # (list lengths)
    no_idx = np.zeros(1, INDEX)
    cand = np.zeros(1, dtype=np.int64)
    moff = np.zeros(len(cells) + 1, dtype=np.int64)
    mask = np.zeros(0, dtype=np.uint32)
    if not full:
        # the hits kept as bits when they fit in MASK_BYTES a particle (the candidates of each
        # cell first: a list's bits are one per candidate of its cell)
        ncand = np.zeros(len(cells), dtype=np.int64)
        nlist = np.zeros(len(cells), dtype=INDEX)
        _lazy_cells(*args, nlist, nl.span, no_idx, CANDIDATES, ncand, moff, mask, nl.order)
        np.cumsum(nlist * ((ncand + 31) >> 5), out=moff[1:])
        if 4 * moff[-1] <= MASK_BYTES * nl.n:
            mask = np.empty(int(moff[-1]), dtype=np.uint32)
            cand = ncand  # (the masks' passes take these counts)
        del ncand, nlist
    masked = len(mask) > 0
    mode = COUNT_MASK if masked else COUNT
    _lazy_cells(*args, counts, nl.span, no_idx, mode, cand, moff, mask, nl.order)
    if separate:
        big = (
            members,
            nl.big_rank,
            nl.big_start,
            nl.big_idx,
            nl.cov_start,
            nl.cov_idx,
        )
        _big_pairs(*big, counts, nl.span, np.zeros(1, INDEX), False)
    start = int(nl.used[0])
    if full:
        np.cumsum(counts, out=nl.span[:, 1])
        nl.span[:, 1] += start
        np.subtract(nl.span[:, 1], counts, out=nl.span[:, 0])
        total = int(nl.span[-1, 1]) if nl.n else start
    else:
        c = counts[members]
        ends = start + np.cumsum(c)
        total = int(ends[-1]) if len(ends) else start
        nl.span[members, 1] = ends
        nl.span[members, 0] = ends - c
    if total > len(nl.idx) or (full and len(nl.idx) > total + total // 4):
        # exactly what is needed when every list is made at once (the old entries freed
        # first; also when they took much more), else room to grow
        if full:
            nl.idx = None
            nl.idx = np.empty(total, dtype=INDEX)
        else:
            grown = np.empty(max(total, int(1.5 * len(nl.idx))), dtype=INDEX)
            grown[:start] = nl.idx[:start]
            nl.idx = grown
    fill = FILL_MASK if masked else FILL
    no_counts = np.zeros(1, dtype=INDEX)
    _lazy_cells(*args, no_counts, nl.span, nl.idx, fill, cand, moff, mask, nl.order)
    if separate:
        _big_pairs(*big, counts, nl.span, nl.idx, True)
    if full:
        nl.built[:] = True
        nl.made_apart[:] = separate
    else:
        nl.built[members] = True
        nl.made_apart[members] = separate
    nl.used[0] = total
    return nmem


def remake(nl: NeighbourList) -> None:
    """Make again the lists that ``nl.built`` marks, each as it was made (``made_apart``), from
    the positions and radii of the build (``x0``, ``radius``): the same entries in the same
    order (so the pair sums round as before), without storing them (checkpoints)."""
    built = nl.built.copy()
    apart = nl.made_apart.copy()
    nl.built[:] = False
    nl.made_apart[:] = False
    nl.span[:] = 0
    nl.used[0] = 0
    if built.all() and (apart.all() or not apart.any()):
        ensure_built(nl, None, bool(apart.any()))
        return
    for mode in (False, True):
        parts = np.flatnonzero(built & (apart == mode))
        if len(parts):
            ensure_built(nl, parts, mode)


@njit(cache=True, parallel=True)
def _cell_rmax(radius, cell_start, rank):
    # the largest radius in each cell (linear cell id; 0 if empty)
    total = rank.shape[0]
    rmax = np.zeros(total)
    for c in prange(total):
        rk = rank[c]
        for b in range(cell_start[rk], cell_start[rk + 1]):
            rmax[c] = max(rmax[c], radius[b])
    return rmax


@njit(cache=True, inline="always")
def _cell_index(j, n, period):
    # cell j along an axis of n cells: wrapped when periodic, -1 outside an open axis
    if period > 0.0:
        return j % n
    return j if 0 <= j < n else -1


@njit(cache=True)
def _cell_reach(rmax, width, ncell, period):
    # reach[c] >= R_b of every particle b whose search sphere can touch cell c (each cell's
    # largest radius spread over the cells within that radius, a cube of them; 0 if none)
    n0 = ncell[0]
    n1 = ncell[1]
    n2 = ncell[2]
    total = n0 * n1 * n2
    reach = np.zeros(total)
    for c in range(total):
        r = rmax[c]
        if r == 0.0:
            continue
        c0 = c % n0
        c1 = (c // n0) % n1
        c2 = c // (n0 * n1)
        q0 = min(int(math.ceil(r / width[0])), n0) if n0 > 1 else 0
        q1 = min(int(math.ceil(r / width[1])), n1) if n1 > 1 else 0
        q2 = min(int(math.ceil(r / width[2])), n2) if n2 > 1 else 0
        for o2 in range(-q2, q2 + 1):
            j2 = _cell_index(c2 + o2, n2, period[2])
            if j2 < 0:
                continue
            for o1 in range(-q1, q1 + 1):
                j1 = _cell_index(c1 + o1, n1, period[1])
                if j1 < 0:
                    continue
                for o0 in range(-q0, q0 + 1):
                    j0 = _cell_index(c0 + o0, n0, period[0])
                    if j0 < 0:
                        continue
                    t = j0 + n0 * (j1 + n1 * j2)
                    reach[t] = max(reach[t], r)
    return reach


@njit(cache=True, inline="always")
def _cand_r2(xa0, xa1, xa2, cx, cy, cz, j, L0, L1, L2, iL0, iL1, iL2, wrap):
    # |x_a - candidate j|^2, with the nearest image on the axes whose every cell is visited
    # (``wrap``, a constant at each call: without it the candidates carry their cells' shifts
    # and the loop skips the wrap, ~25% of the test)
    dx = xa0 - cx[j]
    dy = xa1 - cy[j]
    dz = xa2 - cz[j]
    if wrap:
        dx -= L0 * np.rint(dx * iL0)
        dy -= L1 * np.rint(dy * iL1)
        dz -= L2 * np.rint(dz * iL2)
    return dx * dx + dy * dy + dz * dz


@njit(cache=True, inline="always")
def _candidate_buffers(nc, ids_only):
    # a cell's candidates: x, y, z, r^2 (none when the filling from bits needs the ids only)
    # and their ids
    m = 0 if ids_only else nc
    return np.empty(m), np.empty(m), np.empty(m), np.empty(m), np.empty(nc, dtype=np.int64)


@njit(cache=True, inline="always")
def _mask_word(xa0, xa1, xa2, cx, cy, cz, cr2, ra2, j0, nc, L0, L1, L2, iL0, iL1, iL2, wrap):
    # the hits of candidates j0 .. j0 + 31 as the exact float sum of 2^t (a loop that
    # vectorises), and their number
    word = 0.0
    hits = 0.0
    for t in range(min(32, nc - j0)):
        j = j0 + t
        rr2 = _cand_r2(xa0, xa1, xa2, cx, cy, cz, j, L0, L1, L2, iL0, iL1, iL2, wrap)
        hit = 1.0 if rr2 < max(ra2, cr2[j]) else 0.0
        word += hit * _POW2[t]
        hits += hit
    return word, hits


@njit(cache=True, parallel=True, fastmath=FASTMATH)
def _lazy_cells(
    cells,
    x0,
    radius,
    lo,
    width,
    ncell,
    period,
    cell_start,
    lin_of_rank,
    rank,
    reach,
    rmax_cell,
    big_rank,
    separate,
    want,
    counts,
    span,
    out,
    mode,
    ncand,
    moff,
    mask,
    order,
):
    # (x0, radius, big_rank by place of the cells' order, ``order``: the particle at each
    # place, empty when the same; want, counts, span and the entries by particle)
    # For every small particle a (big_rank[a] < 0; with ``separate`` false every particle
    # counts as small) with want[a] of the cells ``cells`` (Morton ranks): counts[a] = #small b
    # with |x0_a - x0_b| < max(R_a, R_b) (mode COUNT); FILL: write them to out[span[a, 0]:].
    # CANDIDATES: ncand[ic] = the number of candidates of cell ic, counts[ic] = its particles
    # to list (COUNT_MASK and FILL_MASK read ncand: one sweep of the candidates, not two);
    # COUNT_MASK also writes the hits of each list as bits of 32-bit words (bit t of word
    # w: candidate 32 w + t), mask[moff[ic] + slot * words:] (slot: the particle's rank among
    # those of its cell, words = ceil(ncand / 32)); FILL_MASK writes the lists from those bits.
    # Cell by cell: the candidates (the particles of every cell within the largest radius of
    # the cell or of any cell reaching into it, less the cells that no radius of either side
    # reaches) are copied once, with their periodic shift, into contiguous arrays that each
    # particle of the cell then scans in a vectorisable loop.
    n0 = ncell[0]
    n1 = ncell[1]
    n2 = ncell[2]
    for ic in prange(cells.shape[0]):
        rk = cells[ic]
        s = cell_start[rk]
        e = cell_start[rk + 1]
        if e == s:
            continue
        lin = lin_of_rank[rk]
        cc0 = lin % n0
        cc1 = (lin // n0) % n1
        cc2 = lin // (n0 * n1)
        rown = rmax_cell[lin]
        sr = max(rown, reach[lin])
        f0, m0, full0, f1, m1, full1, f2, m2, full2, L0, L1, L2, iL0, iL1, iL2 = _cube(
            cc0, cc1, cc2, sr, lo, width, ncell, period
        )
        blo0 = lo[0] + cc0 * width[0]
        blo1 = lo[1] + cc1 * width[1]
        blo2 = lo[2] + cc2 * width[2]
        bhi0 = blo0 + width[0]
        bhi1 = blo1 + width[1]
        bhi2 = blo2 + width[2]
        ids_only = mode == FILL_MASK
        # (the masks' passes take the counts of the CANDIDATES pass: one sweep, not two)
        first = 1 if mode == COUNT_MASK or mode == FILL_MASK else 0
        nc = ncand[ic] if first else 0
        cx, cy, cz, cr2, cid = _candidate_buffers(nc, ids_only)
        for sweep in range(first, 1 if mode == CANDIDATES else 2):  # 0: count, 1: copy
            nc = 0
            for i2 in range(f2, f2 + m2):
                d2 = 0.0 if full2 else max(abs(i2 - cc2) - 1, 0) * width[2]
                if d2 >= sr:
                    continue
                j2 = i2 % n2
                s2 = 0.0 if full2 else ((i2 - j2) // n2) * period[2]
                for i1 in range(f1, f1 + m1):
                    d1 = 0.0 if full1 else max(abs(i1 - cc1) - 1, 0) * width[1]
                    if d2 * d2 + d1 * d1 >= sr * sr:
                        continue
                    j1 = i1 % n1
                    s1 = 0.0 if full1 else ((i1 - j1) // n1) * period[1]
                    for i0 in range(f0, f0 + m0):
                        d0 = 0.0 if full0 else max(abs(i0 - cc0) - 1, 0) * width[0]
                        j0 = i0 % n0
                        cl = j0 + n0 * (j1 + n1 * j2)
                        rc = max(rown, rmax_cell[cl])
                        if d2 * d2 + d1 * d1 + d0 * d0 >= rc * rc:
                            continue
                        s0 = 0.0 if full0 else ((i0 - j0) // n0) * period[0]
                        c = rank[cl]
                        b0 = cell_start[c]
                        b1 = cell_start[c + 1]
                        if d2 * d2 + d1 * d1 + d0 * d0 >= rown * rown:
                            # beyond every radius of this cell: only the b whose own radius
                            # reaches the cell's box can pair with it
                            for b in range(b0, b1):
                                if separate and big_rank[b] >= 0:
                                    continue
                                bx = x0[b, 0] + s0
                                by = x0[b, 1] + s1
                                bz = x0[b, 2] + s2
                                e0 = 0.0 if full0 else max(blo0 - bx, bx - bhi0, 0.0)
                                e1 = 0.0 if full1 else max(blo1 - by, by - bhi1, 0.0)
                                e2 = 0.0 if full2 else max(blo2 - bz, bz - bhi2, 0.0)
                                rb2 = radius[b] * radius[b]
                                if e0 * e0 + e1 * e1 + e2 * e2 >= rb2:
                                    continue
                                if sweep == 1:
                                    if not ids_only:
                                        cx[nc] = bx
                                        cy[nc] = by
                                        cz[nc] = bz
                                        cr2[nc] = rb2
                                    cid[nc] = _place(order, b)
                                nc += 1
                            continue
                        for b in range(b0, b1):
                            if separate and big_rank[b] >= 0:
                                continue
                            if sweep == 1:
                                if not ids_only:
                                    cx[nc] = x0[b, 0] + s0
                                    cy[nc] = x0[b, 1] + s1
                                    cz[nc] = x0[b, 2] + s2
                                    cr2[nc] = radius[b] * radius[b]
                                cid[nc] = _place(order, b)
                            nc += 1
            if sweep == 0:
                cx, cy, cz, cr2, cid = _candidate_buffers(nc, ids_only)
        if mode == CANDIDATES:
            ncand[ic] = nc
            m = 0
            for a in range(s, e):
                m += 1 if want[_place(order, a)] and not (separate and big_rank[a] >= 0) else 0
            counts[ic] = m
            continue
        words = (nc + 31) >> 5
        wb = np.empty(words if mode == FILL else 0, dtype=np.uint32)
        wrap = L0 != 0.0 or L1 != 0.0 or L2 != 0.0
        slot = 0
        for a in range(s, e):
            pa = _place(order, a)
            if not want[pa] or (separate and big_rank[a] >= 0):
                continue
            base = moff[ic] + slot * words
            slot += 1
            if mode == FILL_MASK:
                # the hits from their bits, in candidate order
                pos = span[pa, 0]
                k = 0
                for w in range(words):
                    bits = np.uint64(mask[base + w])
                    while bits:
                        out[pos + k] = cid[32 * w + trailing_zeros(bits)]
                        k += 1
                        bits &= bits - np.uint64(1)
                continue
            xa0 = x0[a, 0]
            xa1 = x0[a, 1]
            xa2 = x0[a, 2]
            ra2 = radius[a] * radius[a]
            k = 0
            # (two copies of each loop: with the wrap and without, the usual case)
            if mode == COUNT:
                fk = 0.0
                if wrap:
                    for j in range(nc):
                        rr2 = _cand_r2(
                            xa0, xa1, xa2, cx, cy, cz, j, L0, L1, L2, iL0, iL1, iL2, True
                        )
                        fk += 1.0 if rr2 < max(ra2, cr2[j]) else 0.0
                else:
                    for j in range(nc):
                        rr2 = _cand_r2(
                            xa0, xa1, xa2, cx, cy, cz, j, L0, L1, L2, iL0, iL1, iL2, False
                        )
                        fk += 1.0 if rr2 < max(ra2, cr2[j]) else 0.0
                counts[pa] = int(fk)
            else:
                # COUNT_MASK: the hits as bits of 32-bit words, a word's bits the exact float
                # sum of 2^t over its hits (a loop that vectorises, as the count's), stored;
                # FILL: the words to scratch, then the hits written out from their bits, in
                # candidate order (64^3 box, 2 threads: 0.14 s a fill, against 0.19 s with
                # each word's hits written as it is made, 0.30 s with every candidate's r^2 to
                # scratch and a branch-free compaction of them all)
                fk = 0.0
                pos = span[pa, 0]
                for w in range(words):
                    j0 = 32 * w
                    # (the wrap a constant in each call: two copies of the loop)
                    if wrap:
                        word, hits = _mask_word(
                            xa0,
                            xa1,
                            xa2,
                            cx,
                            cy,
                            cz,
                            cr2,
                            ra2,
                            j0,
                            nc,
                            L0,
                            L1,
                            L2,
                            iL0,
                            iL1,
                            iL2,
                            True,
                        )
                    else:
                        word, hits = _mask_word(
                            xa0,
                            xa1,
                            xa2,
                            cx,
                            cy,
                            cz,
                            cr2,
                            ra2,
                            j0,
                            nc,
                            L0,
                            L1,
                            L2,
                            iL0,
                            iL1,
                            iL2,
                            False,
                        )
                    fk += hits
                    if mode == COUNT_MASK:
                        mask[base + w] = np.uint32(word)
                    else:
                        wb[w] = np.uint32(word)
                if mode == COUNT_MASK:
                    counts[pa] = int(fk)
                    continue
                for w in range(words):
                    bits = np.uint64(wb[w])
                    while bits:
                        out[pos + k] = cid[32 * w + trailing_zeros(bits)]
                        k += 1
                        bits &= bits - np.uint64(1)


@njit(cache=True)
def _cells_to_make(need, x0, lo, width, ncell, rank, built_cell):
    # the Morton ranks of the cells of the particles ``need`` whose lists are not made
    # (each once); marks them in built_cell
    out = np.empty(need.shape[0], dtype=np.int64)
    m = 0
    for i in range(need.shape[0]):
        a = need[i]
        c0, c1, c2 = _cell_of(x0, a, lo, width, ncell)
        rk = rank[c0 + ncell[0] * (c1 + ncell[1] * c2)]
        if not built_cell[rk]:
            built_cell[rk] = True
            out[m] = rk
            m += 1
    return out[:m]


@njit(cache=True)
def _members(cells, cell_start):
    # the particles of the cells ``cells`` (Morton ranks), cell by cell
    m = 0
    for rk in cells:
        m += cell_start[rk + 1] - cell_start[rk]
    out = np.empty(m, dtype=np.int64)
    m = 0
    for rk in cells:
        for a in range(cell_start[rk], cell_start[rk + 1]):
            out[m] = a
            m += 1
    return out


@njit(cache=True, parallel=True)
def drifts(x, x0, period):
    """Displacement |x_a - x0_a| (minimum image) of every particle since the list was built."""
    n = x.shape[0]
    d = np.empty(n)
    for a in prange(n):
        dx = min_image(x[a, 0] - x0[a, 0], period[0])
        dy = min_image(x[a, 1] - x0[a, 1], period[1])
        dz = min_image(x[a, 2] - x0[a, 2], period[2])
        d[a] = math.sqrt(dx * dx + dy * dy + dz * dz)
    return d


@njit(cache=True, inline="always")
def _drift_one(x, v, t_x, a, t_now, tick, lo, box_period, dim):
    # particle a to tick t_now: x += (t_now - t_x) tick v, wrapped on the periodic axes
    dt = (t_now - t_x[a]) * tick
    t_x[a] = t_now
    for k in range(3):
        y = x[a, k] + dt * v[a, k]
        if k < dim and box_period[k] > 0.0:
            y = _wrap_value(y, lo[k], box_period[k])
        x[a, k] = y


@njit(cache=True, inline="always")
def _moved(x, x0, a, period):
    # |x_a - x0_a| (minimum image)
    dx = min_image(x[a, 0] - x0[a, 0], period[0])
    dy = min_image(x[a, 1] - x0[a, 1], period[1])
    dz = min_image(x[a, 2] - x0[a, 2], period[2])
    return math.sqrt(dx * dx + dy * dy + dz * dz)


@njit(cache=True, parallel=True)
def drift_check_all(x, v, t_x, t_now, tick, lo, box_period, dim, x0, period, h, support, radius, d):
    """Drift and list check in one pass (block timesteps) of particles whose positions are of
    their own times (``t_x``, ticks: an event drifts only the particles it reads, see
    ``drift_rows``): each to t_now, x += (t_now - t_x) tick v (wrapped into the box on its
    periodic axes, ``box_period``), t_x = t_now, d_a = |x_a - x0_a| (minimum image, ``period``
    of the lists). Returns (max_a d_a, min_a (R_a - support h_a - d_a), max_a |v_a|, min_a (R_a
    - support h_a)): the lists are valid (as ``lists_valid``) while the second is >= the first;
    the last two bound the drifts to come (``Simulation._drift_block``)."""
    n = x.shape[0]
    dmax = 0.0
    margin = np.inf
    vmax = 0.0
    slack = np.inf
    for a in prange(n):
        _drift_one(x, v, t_x, a, t_now, tick, lo, box_period, dim)
        da = _moved(x, x0, a, period)
        d[a] = da
        dmax = max(dmax, da)
        sa = radius[a] - support * h[a]
        margin = min(margin, sa - da)
        slack = min(slack, sa)
        vmax = max(vmax, math.sqrt(v[a, 0] ** 2 + v[a, 1] ** 2 + v[a, 2] ** 2))
    return dmax, margin, vmax, slack


@njit(cache=True, parallel=True)
def drift_rows(rows, x, v, t_x, t_now, tick, lo, box_period, dim, x0, period, d):
    """The particles ``rows`` to t_now (as ``drift_check_all``), d[rows] their drifts since
    the build (``x0``; ``period`` of the lists; no lists: x0 empty, d not written)."""
    lists = x0.shape[0] > 0
    for i in prange(rows.shape[0]):
        a = rows[i]
        _drift_one(x, v, t_x, a, t_now, tick, lo, box_period, dim)
        if lists:
            d[a] = _moved(x, x0, a, period)


@njit(cache=True, parallel=True)
def rows_speed_slack(rows, v, h, support, radius):
    """(max |v_a|, min (R_a - support h_a)) over the particles ``rows``."""
    vmax = 0.0
    slack = np.inf
    for i in prange(rows.shape[0]):
        a = rows[i]
        vmax = max(vmax, math.sqrt(v[a, 0] ** 2 + v[a, 1] ** 2 + v[a, 2] ** 2))
        slack = min(slack, radius[a] - support * h[a])
    return vmax, slack


@njit(cache=True, parallel=True)
def lists_valid_rows(rows, h, support, radius, d, dmax):
    """``lists_valid`` for the particles ``rows`` only (those whose h changed)."""
    bad = 0
    for i in prange(rows.shape[0]):
        a = rows[i]
        if support * h[a] + d[a] + dmax > radius[a]:
            bad += 1
    return bad == 0


@njit(cache=True, parallel=True)
def search_hmax(active, radius, d, dmax, support, out):
    """out[a] = (R_a - d_a - max_b d_b) / support for the active a: the largest h that the list
    of a serves now (``lists_valid``)."""
    for ia in prange(active.shape[0]):
        a = active[ia]
        out[a] = (radius[a] - d[a] - dmax) / support


@njit(cache=True, parallel=True)
def lists_valid(h, support, radius, d, dmax):
    """True while support h_a + d_a + max_b d_b <= R_a for every particle a: then every pair
    with r_ab < support max(h_a, h_b) now had r_ab < max(R_a, R_b) at the build (r changes by at
    most d_a + d_b), so it is in the lists."""
    n = h.shape[0]
    bad = 0
    for a in prange(n):
        if support * h[a] + d[a] + dmax > radius[a]:
            bad += 1
    return bad == 0


#: the lists' validity also by the relative drifts of neighbours (``relative_excess``) where
#: the plain test (``lists_valid``) fails
RELATIVE_LISTS = True
#: the relative test's cells: the lists' cells split this many times along each axis
REL_SPLIT = 2
#: and how many of them (along each axis) around a particle's it compares the drifts of (or
#: one more, for the particles that reach farther)
REL_REACH = 2


@njit(cache=True, parallel=True)
def _displacements(x, x0, period, delta):
    # delta[a] = x_a - x0_a (minimum image)
    for a in prange(x.shape[0]):
        for k in range(3):
            delta[a, k] = min_image(x[a, k] - x0[a, k], period[k])


@njit(cache=True)
def _cell_boxes(delta, cid, box):
    # box[:, c] = (lo, hi) of the displacements in cell c (empty: lo = inf, hi = -inf); box
    # (6, cells)
    for c in range(box.shape[1]):
        for k in range(3):
            box[k, c] = np.inf
            box[3 + k, c] = -np.inf
    for a in range(delta.shape[0]):
        c = cid[a]
        for k in range(3):
            box[k, c] = min(box[k, c], delta[a, k])
            box[3 + k, c] = max(box[3 + k, c], delta[a, k])


@njit(cache=True, inline="always")
def _along(i, o, n, periodic):
    # the index o cells from i along an axis of n (periodic: wrapped; else -1 beyond)
    j = i + o
    if periodic:
        j = j % n
    elif j >= n:
        j = -1
    return j


@njit(cache=True, parallel=True)
def _spread_boxes(box, out, axis, q, periodic):
    # out[k, c] = the least (k < 3) or largest (k >= 3) box[k] over the cells within q of c
    # along one axis; box and out (6, n2, n1, n0), distinct
    nk, n2, n1, n0 = box.shape
    for t in prange(nk * n2):
        k = t // n2
        i2 = t % n2
        low = k < 3
        for i1 in range(n1):
            for i0 in range(n0):
                out[k, i2, i1, i0] = box[k, i2, i1, i0]
            for o in range(-q, q + 1):
                if o == 0:
                    continue
                if axis == 2 or axis == 1:
                    j = _along(i2 if axis == 2 else i1, o, n2 if axis == 2 else n1, periodic)
                    if j < 0:
                        continue
                    j2 = j if axis == 2 else i2
                    j1 = j if axis == 1 else i1
                    if low:
                        for i0 in range(n0):
                            out[k, i2, i1, i0] = min(out[k, i2, i1, i0], box[k, j2, j1, i0])
                    else:
                        for i0 in range(n0):
                            out[k, i2, i1, i0] = max(out[k, i2, i1, i0], box[k, j2, j1, i0])
                else:
                    # the cells whose neighbour o along the axis is inside it (views, indexed
                    # from 0: the loop vectorises), then (periodic) the others, wrapped
                    f = max(0, -o)
                    e = min(n0, n0 - o)
                    dst = out[k, i2, i1, f:e]
                    src = box[k, i2, i1, f + o : e + o]
                    if low:
                        for i in range(e - f):
                            dst[i] = min(dst[i], src[i])
                    else:
                        for i in range(e - f):
                            dst[i] = max(dst[i], src[i])
                    if periodic:
                        wrap = range(n0 - o, n0) if o > 0 else range(0, -o)
                        for i0 in wrap:
                            v = box[k, i2, i1, (i0 + o) % n0]
                            w = out[k, i2, i1, i0]
                            out[k, i2, i1, i0] = min(w, v) if low else max(w, v)


@njit(cache=True, parallel=True)
def _relative_rows(delta, cid, boxes, cover, radius, h, support, d, dmax, out):
    # out[a] = the smaller of d_a + dmax and the farthest corner from delta_a of a's cell's
    # box in boxes[i] (6, cells), the first i with cover[i] >= R_a + d_a + dmax (none: d_a +
    # dmax); returns min_a (R_a - support h_a - out[a])
    margin = np.inf
    for a in prange(delta.shape[0]):
        e = d[a] + dmax
        for i in range(cover.shape[0]):
            if radius[a] + e <= cover[i]:
                c = cid[a]
                s = 0.0
                for k in range(3):
                    lo = boxes[i, k, c]
                    hi = boxes[i, 3 + k, c]
                    f = max(abs(delta[a, k] - lo), abs(delta[a, k] - hi))
                    s += f * f
                e = min(e, math.sqrt(s))
                break
        out[a] = e
        margin = min(margin, radius[a] - support * h[a] - e)
    return margin


@njit(cache=True, parallel=True)
def rows_least_margin(rows, h, support, radius, e):
    """min (R_a - support h_a - e_a) over the particles ``rows``."""
    least = np.inf
    for i in prange(rows.shape[0]):
        a = rows[i]
        least = min(least, radius[a] - support * h[a] - e[a])
    return least


def relative_excess(
    nl: NeighbourList, x, h, support, d, dmax, out, scratch: dict | None = None
) -> float:
    """The relative drift test of the lists ``nl`` (positions x now, drifts d = |x - x0| and
    their largest dmax): out[a] = e_a, a bound of |dx_a - dx_b| (dx the displacements since
    the build) over every b that may now be within support max(h_a, h_b) of a; returns min_a
    (R_a - support h_a - e_a). The lists are valid while that is >= 0, as ``lists_valid``
    with d_a + max_b d_b replaced by e_a: a pair with r_ab < support h_a (h_a the larger) now
    had r_ab + |dx_a - dx_b| < R_a at the build. On cells of the build's positions (the
    lists' split REL_SPLIT times), a b beyond the q cells around a's along some axis was at
    least q widths away: when that is >= R_a + d_a + dmax, too far to be within support h_a
    <= R_a - d_a - d_b now, and e_a is the farthest corner from dx_a of the box of the
    displacements of the particles in those cells (q = REL_REACH or one more; else e_a =
    d_a + dmax). A flow that moves its particles together (a blast's shell) keeps e_a near the
    drift, not twice the largest one. ``scratch``: a dict that keeps the work arrays from call to
    call (fresh memory costs page faults)."""
    n = len(x)
    split = REL_SPLIT
    ncell = nl.grid_ncell * np.where(nl.grid_ncell > 1, split, 1)
    width = nl.grid_width * nl.grid_ncell / ncell
    period = nl.period
    total = int(np.prod(ncell))
    scratch = {} if scratch is None else scratch

    def work(name, shape, dtype=np.float64):
        arr = scratch.get(name)
        if arr is None or arr.shape != shape or arr.dtype != dtype:
            arr = scratch[name] = np.empty(shape, dtype)
        return arr

    cid = getattr(nl, "_rel_cells", None)  # (the cell of each x0: one a build)
    if cid is None:
        cid = nl._rel_cells = _cell_ids(nl.x0, nl.grid_lo, width, ncell)
    delta = work("rel_delta", (n, 3))
    _displacements(x, nl.x0, period, delta)
    # the boxes spread over the cells within q along each axis in turn, for q = REL_REACH
    # (boxes[0]) and one more (boxes[1])
    boxes = work("rel_boxes", (2, 6, total))
    raw = work("rel_raw", (6, total))
    spare = work("rel_spare", (6, total))
    _cell_boxes(delta, cid, raw)
    shape = (6, int(ncell[2]), int(ncell[1]), int(ncell[0]))
    axes = [k for k in range(3) if ncell[k] > 1]
    cover = np.full(2, math.inf)
    plan = ((raw, boxes[0], (spare, boxes[1]), REL_REACH), (boxes[0], boxes[1], (spare, raw), 1))
    for i, (src, dst, temps, q) in enumerate(plan):
        if not axes:
            dst[:] = src
        for j, k in enumerate(axes):
            to = dst if j == len(axes) - 1 else temps[j % 2]
            periodic = bool(period[k] > 0.0)
            _spread_boxes(src.reshape(shape), to.reshape(shape), k, q, periodic)
            src = to
            if not (periodic and 2 * (REL_REACH + i) + 1 >= ncell[k]):  # (else the whole axis)
                cover[i] = min(cover[i], (REL_REACH + i) * float(width[k]))
    return float(_relative_rows(delta, cid, boxes, cover, nl.radius, h, support, d, dmax, out))


def brute_force_pairs(
    x: np.ndarray, radius: np.ndarray, period: np.ndarray, symmetric: bool = True
) -> list[np.ndarray]:
    """Reference O(N^2) search (for tests): sorted neighbour indices of every particle."""
    dx = x[:, None, :] - x[None, :, :]
    for k in range(3):
        if period[k] > 0:
            dx[..., k] -= period[k] * np.round(dx[..., k] / period[k])
    r = np.sqrt((dx**2).sum(-1))
    reach = radius[:, None]
    if symmetric:
        reach = np.maximum(reach, radius[None, :])
    within = r < reach
    return [np.flatnonzero(row) for row in within]


@njit(cache=True, parallel=True)
def pairs_within_support(x, h, span, idx, period, support):
    """Number of (a, b) list entries with r_ab < support h_a (the gather neighbours, self
    included): the pair interactions of one density pass."""
    n = x.shape[0]
    cnt = np.zeros(n, dtype=np.int64)
    for a in prange(n):
        r2max = (support * h[a]) ** 2
        c = 0
        for k in range(span[a, 0], span[a, 1]):
            b = idx[k]
            dx = min_image(x[a, 0] - x[b, 0], period[0])
            dy = min_image(x[a, 1] - x[b, 1], period[1])
            dz = min_image(x[a, 2] - x[b, 2], period[2])
            if dx * dx + dy * dy + dz * dz < r2max:
                c += 1
        cnt[a] = c
    return cnt.sum()
