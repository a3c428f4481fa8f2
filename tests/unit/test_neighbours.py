"""Neighbour lists equal a brute-force search (periodic and open, variable h)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lucy.domain import neighbours as nb
from lucy.domain.box import Box


def _check(x, radius, box, cell_factor=1.0):
    grid = nb.make_grid(x, box, cell_factor * float(np.median(radius)))
    x_in, radius_in = x, radius
    order, start, rank = nb.spatial_order(x, grid, starts=True)
    x = x[order]
    radius = radius[order]
    nl = nb.build_lists(x, radius, grid)
    ref = nb.brute_force_pairs(x, radius, grid.period)
    for a in range(len(x)):
        got = np.sort(nl.neighbours_of(a))
        assert np.array_equal(got, ref[a]), a
    # lazy lists, made in three batches, equal the full build's: a few first (made as if no
    # particle were big), then a random half (the big ones apart), then the rest
    rng = np.random.default_rng(len(x))
    # and so do the lists of the particles as they were (not sorted: made in the cells' order
    # given as ``order``), in the same batches: entry for entry, the particles mapped
    nl_l = nb.lazy_lists(x, radius, grid, capacity=10)
    nl_u = nb.lazy_lists(x_in, radius_in, grid, capacity=10, cells=(start, rank), order=order)
    assert np.array_equal(nl_u.cell_start, nl_l.cell_start)
    batches = rng.permutation(len(x))
    few = batches[: len(x) // (2 * nb.SEPARATE_LISTS)]
    assert nb.ensure_built(nl_l, few) == len(few)  # those lists only
    assert not nl_l.big_ready[0]
    half = batches[: len(x) // 2]
    assert nb.ensure_built(nl_l, half) == len(half) - len(few)
    assert nl_l.big_ready[0] == (len(nl_l.big_rows) > 0)
    nb.ensure_built(nl_l, np.arange(len(x)))
    assert nb.ensure_built(nl_l, np.arange(len(x))) == 0  # nothing left to make
    for part in (few, half, np.arange(len(x))):
        nb.ensure_built(nl_u, order[part])
    assert nl_u.big_ready[0] == nl_l.big_ready[0]
    for a in range(len(x)):
        assert np.array_equal(np.sort(nl_l.neighbours_of(a)), ref[a]), a
        assert np.array_equal(nl_u.neighbours_of(order[a]), order[nl_l.neighbours_of(a)]), a
    return nl


@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("periodic", [True, False, "mixed"])
@pytest.mark.parametrize("masks", [False, True])
def test_lists_equal_brute_force(dim, periodic, masks, rng, monkeypatch):
    # the lazy builds with the hits kept as bits between their two passes, or tested twice
    monkeypatch.setattr(nb, "MASK_BYTES", 10**9 if masks else 0)
    n = 700
    x = np.zeros((n, 3))
    size = np.array([1.0, 0.7, 1.3])
    x[:, :dim] = rng.random((n, dim)) * size[:dim]
    per = [True, False, True] if periodic == "mixed" else [periodic] * 3
    box = Box(dim=dim, size=size, periodic=per)
    scale = {1: 0.01, 2: 0.05, 3: 0.12}[dim]
    radius = scale * rng.uniform(0.3, 2.5, n)  # variable h: scatter terms matter
    for cell_factor in (0.5, 1.0, 2.0):
        _check(x.copy(), radius.copy(), box, cell_factor)


@settings(max_examples=25, deadline=None)
@given(
    seed=st.integers(0, 2**31),
    dim=st.sampled_from([1, 2, 3]),
    periodic=st.booleans(),
    spread=st.floats(1.0, 6.0),
)
def test_lists_property(seed, dim, periodic, spread):
    rng = np.random.default_rng(seed)
    n = 300
    x = np.zeros((n, 3))
    x[:, :dim] = rng.random((n, dim))
    box = Box(dim=dim, size=np.ones(3), periodic=[periodic] * 3)
    base = {1: 0.004, 2: 0.03, 3: 0.08}[dim]
    radius = base * np.exp(rng.uniform(0, np.log(spread), n))
    _check(x, radius, box)


def test_clustered_open_box(rng):
    """Particles far apart in an open box (few, very unequal cells)."""
    x = np.vstack([rng.normal(0, 0.01, (200, 3)), rng.normal(5.0, 0.5, (200, 3))])
    radius = np.concatenate([np.full(200, 0.02), np.full(200, 1.0)])
    box = Box(dim=3, size=np.ones(3), periodic=[False] * 3)
    _check(x, radius, box)


def test_spatial_order_is_permutation_and_local(rng):
    n = 4000
    x = np.zeros((n, 3))
    x[:, :3] = rng.random((n, 3))
    box = Box(dim=3, size=np.ones(3), periodic=[True] * 3)
    grid = nb.make_grid(x, box, 0.05)
    order = nb.spatial_order(x, grid)
    assert np.array_equal(np.sort(order), np.arange(n))
    # consecutive particles along the curve are much closer than random pairs
    xs = x[order]
    step = np.linalg.norm(np.diff(xs, axis=0), axis=1).mean()
    rand = np.linalg.norm(x[1:] - x[:-1], axis=1).mean()
    assert step < 0.25 * rand


def test_validity_check():
    h = np.full(10, 1.0)
    radius = np.full(10, 2.0 * 1.2)
    assert nb.lists_valid(h, 2.0, radius, np.full(10, 0.1), 0.1)
    assert not nb.lists_valid(h, 2.0, radius, np.full(10, 0.25), 0.25)


@pytest.mark.parametrize("stepping", ["global", "individual"])
def test_a_rebuild_frees_the_old_lists_first(stepping, tmp_path, monkeypatch):
    # peak memory holds one set of lists: when the lists are built again, nothing may still
    # reference the old ones (a stray local or cached tuple doubles the peak at 128^3)
    import weakref

    from lucy.run.simulation import Simulation

    sim = Simulation.from_config(
        "sedov",
        overrides=["initial_conditions.n=10", f"time.stepping={stepping}", "time.t_end=0.01"],
        outdir=tmp_path,
    )
    sim.initialise()
    old = weakref.ref(sim.nlist)
    alive = []
    for name in ("build_lists", "lazy_lists"):
        real = getattr(nb, name)

        def spy(*args, _real=real, **kw):
            alive.append(old() is not None)
            return _real(*args, **kw)

        monkeypatch.setattr(nb, name, spy)
    # nor through the re-sort, which copies every array of every particle: nor the pair-loop
    # rows of a full build (packed again after it; at 128^3 the re-sort's copy of an array of
    # vectors, with both held, was the run's peak memory)
    held = []
    real_permute = Simulation._permute

    def permute_spy(self, order):
        held.append(old() is not None or (stepping == "global" and self._pack is not None))
        return real_permute(self, order)

    monkeypatch.setattr(Simulation, "_permute", permute_spy)
    # neighbours move apart by more than their skin (every other particle one way, the rest
    # the other): the next step must rebuild
    sim.particles.v[:] = 0.0
    shift = 0.6 * sim.physics.skin * sim.physics.support * sim.particles.h.max()
    sim.particles.x[::2, 0] += shift
    sim.particles.x[1::2, 0] -= shift
    if stepping == "individual":
        sim.integrator.event(sim)
    else:
        sim.compute_derivatives()
    assert alive and not any(alive)  # (build_lists calls lazy_lists)
    assert not any(held)
    assert held or stepping == "individual"  # (a lazy build may keep the particles' order)


def _moved(rng, x0, dim, flow, size):
    # displacements of a flow that moves neighbours together (and some noise)
    n = len(x0)
    dx = np.zeros((n, 3))
    centre = 0.5 * size
    if flow == "translate":
        dx[:, :dim] = 0.04 * rng.normal(size=dim)
    elif flow == "expand":
        dx[:, :dim] = 0.05 * (x0[:, :dim] - centre[:dim])
    elif flow == "shear":
        dx[:, 0] = 0.05 * np.sin(2 * np.pi * x0[:, min(1, dim - 1)])
    dx[:, :dim] += 0.002 * rng.normal(size=(n, dim))
    return dx


@settings(max_examples=30, deadline=None)
@given(
    seed=st.integers(0, 2**31),
    dim=st.sampled_from([1, 2, 3]),
    periodic=st.booleans(),
    flow=st.sampled_from(["translate", "expand", "shear", "noise"]),
)
def test_relative_excess_is_a_bound(seed, dim, periodic, flow):
    # e_a (``relative_excess``) never exceeds d_a + max d, and every pair now within R_a - e_a
    # of a was in a's list (built at x0): the lists serve every h_a <= (R_a - e_a) / support
    rng = np.random.default_rng(seed)
    n = {1: 200, 2: 500, 3: 800}[dim]
    size = np.array([1.0, 0.8, 1.2])
    x0 = np.zeros((n, 3))
    x0[:, :dim] = rng.random((n, dim)) * size[:dim]
    box = Box(dim=dim, size=size, periodic=[periodic] * 3)
    radius = {1: 0.01, 2: 0.06, 3: 0.15}[dim] * rng.uniform(0.7, 1.5, n)
    grid = nb.make_grid(x0, box, float(np.quantile(radius, 0.95)))
    order = nb.spatial_order(x0, grid)
    x0, radius = x0[order], radius[order]
    nl = nb.build_lists(x0, radius, grid)
    x = x0 + _moved(rng, x0, dim, flow, size)
    box.wrap(x)
    d = nb.drifts(x, x0, grid.period)
    e = np.empty(n)
    h = np.zeros(n)
    nb.relative_excess(nl, x, h, 2.0, d, float(d.max()), e)
    assert np.all(e <= d + d.max())
    near = nb.brute_force_pairs(x, np.maximum(radius - e, 0.0), grid.period, symmetric=False)
    for a in range(n):
        assert np.isin(near[a], nl.neighbours_of(a)).all(), a


def test_relative_excess_of_a_translation():
    # every particle moved alike, by more than the plain test allows: the relative one holds
    rng = np.random.default_rng(3)
    n = 2000
    x0 = rng.random((n, 3))
    box = Box(dim=3, size=np.ones(3), periodic=[True] * 3)
    radius = np.full(n, 0.1)
    grid = nb.make_grid(x0, box, 0.1)
    x0 = x0[nb.spatial_order(x0, grid)]
    nl = nb.build_lists(x0, radius, grid)
    x = x0 + np.array([0.01, -0.008, 0.012])
    box.wrap(x)
    d = nb.drifts(x, x0, grid.period)
    h = np.full(n, 0.08 / 2.0)  # skin 0.02 < d_a + max d = 0.035
    assert not nb.lists_valid(h, 2.0, radius, d, d.max())
    e = np.empty(n)
    least = nb.relative_excess(nl, x, h, 2.0, d, float(d.max()), e)
    assert least >= 0.02 - 1e-12 and np.all(e < 1e-12)
