"""The grad-h density iteration (Price 2012, sec. 2.4): rho_a = m_a (hfact/h_a)^d to tolerance."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import lattice_box, sim_from_particles

from lucy.physics.kernels import KERNELS, get_kernel


def _brute_density(x, m, h, box, kernel="cubic", dim=3):
    k = get_kernel(kernel, dim)
    dx = box.minimum_image(x[:, None, :] - x[None, :, :])
    r = np.sqrt((dx**2).sum(-1))
    return (m[None, :] * k.W(r, h[:, None])).sum(axis=1)


@pytest.mark.parametrize("dim,n", [(1, 64), (2, 24), (3, 10)])
@pytest.mark.parametrize("guess", [1.0, 0.55, 1.8])
def test_h_rho_relation_holds(dim, n, guess, tmp_path):
    """From a wrong first guess of h (too small, too large), every particle converges."""
    p, box = lattice_box(dim, n, lattice="close-packed", jitter=0.3)
    p.m *= np.random.default_rng(3).uniform(0.5, 1.5, p.n)  # unequal masses
    p.h *= guess
    sim = sim_from_particles(p, box, tmp_path)
    sim.compute_density()
    p = sim.particles
    tol = sim.physics.h_tol  # relative in h: rho within d tol of m (hfact/h)^d
    rho_h = p.m * (sim.physics.hfact / p.h) ** dim
    assert np.max(np.abs(p.rho / rho_h - 1.0)) < dim * tol
    # and h itself within tol of the h that satisfies the relation exactly
    h_exact = sim.physics.hfact * (p.m / p.rho) ** (1.0 / dim)
    assert np.max(np.abs(p.h / h_exact - 1.0)) < 1.05 * tol
    # the density is the kernel sum at the converged h (brute force)
    rho_ref = _brute_density(p.x, p.m, p.h, box, dim=dim)
    np.testing.assert_allclose(p.rho, rho_ref, rtol=1e-12)
    assert np.all(np.isfinite(p.omega) & (p.omega > 0.0))


def test_omega_matches_finite_difference(tmp_path):
    """Omega_a = 1 + h/(d rho) d rho_sum/dh (Price 2012, eq. 29): check d rho/dh numerically."""
    p, box = lattice_box(3, 8, jitter=0.35)
    sim = sim_from_particles(p, box, tmp_path)
    sim.compute_density()
    p = sim.particles
    eps = 1e-6
    rp = _brute_density(p.x, p.m, p.h * (1 + eps), box)
    rm = _brute_density(p.x, p.m, p.h * (1 - eps), box)
    drho_dh = (rp - rm) / (2 * eps * p.h)
    omega = 1.0 + p.h / (3 * p.rho) * drho_dh
    np.testing.assert_allclose(p.omega, omega, atol=1e-7)


@pytest.mark.parametrize("kernel,hfact", [("cubic", 1.2), ("quintic", 1.0), ("wendland-c4", 1.3)])
def test_lattice_density_exact(kernel, hfact, tmp_path):
    """A perfect lattice of unit density: every kernel gives rho = 1 to O(lattice error)."""
    p, box = lattice_box(3, 12, lattice="cubic", hfact=hfact)
    sim = sim_from_particles(p, box, tmp_path, hydro={"kernel": kernel, "hfact": hfact})
    sim.compute_density()
    rho = sim.particles.rho
    assert np.ptp(rho) < 1e-10  # all particles are equivalent
    assert abs(rho.mean() - 1.0) < 0.02


@pytest.mark.parametrize("kernel", sorted(KERNELS))
def test_each_kernel_sums_its_own_kernel(kernel, tmp_path):
    """The density loop is compiled once per kernel (the id a constant): each copy sums its own
    W (fixed h, jittered 2D box, against a brute-force sum of ``lucy.physics.kernels``)."""
    p, box = lattice_box(2, 16, jitter=0.3)
    sim = sim_from_particles(p, box, tmp_path, hydro={"h_mode": "fixed", "kernel": kernel})
    sim.compute_density()
    q = sim.particles
    want = _brute_density(q.x, q.m, q.h, box, kernel=kernel, dim=2)
    np.testing.assert_allclose(q.rho, want, rtol=1e-12)


def test_fixed_h_sums_without_iterating(tmp_path):
    p, box = lattice_box(2, 16, jitter=0.2)
    h0 = p.h.copy()
    sim = sim_from_particles(p, box, tmp_path, hydro={"h_mode": "fixed"})
    sim.compute_density()
    q = sim.particles
    order = np.argsort(q.ids)
    np.testing.assert_array_equal(q.h[order], h0)
    np.testing.assert_allclose(q.rho, _brute_density(q.x, q.m, q.h, box, dim=2), rtol=1e-12)
    assert np.all(q.omega == 1.0)


def test_density_in_an_offset_periodic_box(tmp_path):
    """Particles far from the periodic walls sum plain differences (no minimum image): in a box
    whose corner is not the origin the walls are at lo and lo + L, and the density still
    equals the brute-force minimum-image sum, near the walls and inside."""
    from lucy.domain.box import Box

    p, box = lattice_box(3, 12, lattice="close-packed", jitter=0.3)
    lo = np.array([-0.37, 0.25, 0.2])
    p.x += lo
    box = Box(dim=3, size=box.size, periodic=box.periodic, lo=lo)
    sim = sim_from_particles(p, box, tmp_path, hydro={"h_mode": "fixed"})
    sim.compute_density()
    q = sim.particles
    np.testing.assert_allclose(q.rho, _brute_density(q.x, q.m, q.h, box), rtol=1e-12)
    # both branches ran: some particles are a kernel support from every wall, some are not
    y = q.x - lo
    r = sim.physics.support * q.h[:, None]
    inside = np.all((y >= r) & (box.size - y >= r), axis=1)
    assert 0 < inside.sum() < q.n


def test_whole_and_compacted_lists_sum_the_same(tmp_path):
    """Lists of (1 + skin)^3 = 2.20 and 1.52 times the kernel's volume are compacted to the
    pairs within the support before the sums, and summed whole
    (``lucy.physics.hydro.density.COMPACT_ABOVE``): compacted, from a first h 30% too small (several
    passes of the h iteration, past the first gather's margin, and list rebuilds), the
    brute-force density at the h-rho relation; whole, from that h, the same h, rho, Omega,
    div v and curl v to round-off."""
    from lucy.physics.hydro import density as dens

    out = {}
    h_of_id = None
    for skin in (0.3, 0.15):
        p, box = lattice_box(3, 10, lattice="close-packed", jitter=0.3)
        p.v[:] = np.random.default_rng(5).normal(size=p.v.shape)
        if h_of_id is None:
            p.h *= 0.7
        else:
            p.h[:] = h_of_id[p.ids]
        sim = sim_from_particles(p, box, tmp_path, neighbours={"skin": skin})
        assert ((1.0 + sim.physics.skin) ** 3 > dens.COMPACT_ABOVE) == (skin == 0.3)
        sim.compute_density(curl=True)
        q = sim.particles
        np.testing.assert_allclose(q.rho, _brute_density(q.x, q.m, q.h, box), rtol=1e-12)
        rho_h = q.m * (sim.physics.hfact / q.h) ** 3
        assert np.max(np.abs(q.rho / rho_h - 1.0)) < 3 * sim.physics.h_tol
        if h_of_id is None:
            h_of_id = np.empty(q.ids.max() + 1)
            h_of_id[q.ids] = q.h
        order = np.argsort(q.ids)
        out[skin] = {k: getattr(q, k)[order].copy() for k in ("h", "rho", "omega", "divv", "curlv")}
    for k, whole in out[0.15].items():
        scale = np.abs(whole).max()
        np.testing.assert_allclose(out[0.3][k], whole, rtol=1e-12, atol=1e-12 * scale, err_msg=k)
