"""Conservation: momentum to round-off, energy (time-discrete drift and the semi-discrete sum),
and Galilean invariance of a uniform flow through periodic boundaries."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import lattice_box, sim_from_particles

from lucy.domain import neighbours as nb

SCHEMES = [
    {},
    {"hydro": {"energy": "symmetric"}},
    {"hydro": {"h_mode": "evolve"}},
    {"hydro": {"h_mode": "fixed", "energy": "symmetric"}},
    {"viscosity": {"switch": "balsara"}},
    {"viscosity": {"form": "monaghan97"}},
    {"viscosity": {"form": "gadget2", "beta": 3.0}},
    {"viscosity": {"switch": "cullen-dehnen", "indicator": "div-a-hydro", "form": "gadget2"}},
    {"conductivity": {"alpha_u": 1.0}},
    {"hydro": {"kernel": "wendland-c4", "hfact": 1.3}},
]


def _random_box(dim=3, n=10, mach=1.0, seed=7):
    p, box = lattice_box(dim, n, lattice="close-packed", jitter=0.2, seed=seed)
    rng = np.random.default_rng(seed)
    cs = np.sqrt(5.0 / 3.0 * 2.0 / 3.0 * p.u.mean())
    p.v[:, :dim] = mach * cs * rng.normal(size=(p.n, dim))
    p.u *= rng.uniform(0.5, 1.5, p.n)
    return p, box


def _scheme_id(s):
    return ",".join(f"{k}.{kk}={vv}" for k, t in s.items() for kk, vv in t.items()) or "default"


def _run_steps(sim, n):
    """At least n steps, ending when every particle is at the same time (block timesteps)."""
    while sim.step_count < n or not sim.synchronised:
        sim.step(sim.timestep())


@pytest.mark.slow
@pytest.mark.parametrize("scheme", SCHEMES, ids=_scheme_id)
@pytest.mark.parametrize("integrator", ["leapfrog", "rk2", "individual"])
def test_momentum_conserved_to_roundoff(scheme, integrator, tmp_path):
    p, box = _random_box()
    if integrator == "individual":
        if scheme.get("hydro", {}).get("h_mode") in ("evolve", "fixed"):
            pytest.skip("individual timesteps need grad-h")
        tcfg = {"stepping": "individual", "t_end": 0.16, "dt_max": 0.02}
    else:
        tcfg = {"integrator": integrator}
    sim = sim_from_particles(p, box, tmp_path, time=tcfg, output={"dt": 0.16}, **scheme)
    sim.initialise()
    q = sim.particles
    p0 = q.momentum()
    scale = float(np.sum(q.m * np.linalg.norm(q.v, axis=1)))
    _run_steps(sim, 100)
    drift = np.abs(q.momentum() - p0).max() / scale
    assert drift < 1e-12, drift
    assert sim.n_rebuilds >= 2  # particles moved, were re-sorted and lists rebuilt
    if integrator == "individual":
        steps = sim.aux["t1"] - sim.aux["t0"]
        assert len(np.unique(steps)) >= 2  # several timestep bins were in use


@pytest.mark.parametrize("scheme", SCHEMES, ids=_scheme_id)
def test_semidiscrete_energy_is_zero(scheme, tmp_path):
    """sum_a m_a (v_a . dv_a/dt + du_a/dt) = 0 to round-off for the conservative forms."""
    p, box = _random_box(mach=2.0)
    sim = sim_from_particles(p, box, tmp_path, **scheme)
    sim.initialise()
    q = sim.particles
    terms = q.m * (np.einsum("ij,ij->i", q.v, q.a) + q.du)
    scale = np.sum(np.abs(q.m * np.einsum("ij,ij->i", q.v, q.a))) + np.sum(np.abs(q.m * q.du))
    assert abs(terms.sum()) < 1e-13 * scale, terms.sum() / scale


@pytest.mark.slow
@pytest.mark.parametrize("stepping", ["global", "individual"])
@pytest.mark.parametrize("energy", ["symmetric", "benz"])
@pytest.mark.parametrize("dim", [2, 3])
def test_total_energy_drift(energy, dim, stepping, tmp_path):
    """A subsonic random flow (with viscous heating) over ~100 Courant steps."""
    p, box = _random_box(dim=dim, n=10 if dim == 3 else 24, mach=0.5)
    tcfg = {"stepping": stepping, "t_end": 0.32, "dt_max": 0.04}
    sim = sim_from_particles(
        p, box, tmp_path, hydro={"energy": energy}, time=tcfg, output={"dt": 0.32}
    )
    sim.initialise()
    e0 = sim.energies()
    _run_steps(sim, 100)
    e1 = sim.energies()
    assert abs(e1["e_total"] / e0["e_total"] - 1.0) < 1e-3, e1["e_total"] / e0["e_total"] - 1
    # the flow did something: kinetic energy went into heat and sound
    assert abs(e1["e_kin"] / e0["e_kin"] - 1.0) > 0.05


@pytest.mark.parametrize("relative", [True, False])
@pytest.mark.parametrize("stepping", ["global", "individual"])
@pytest.mark.parametrize("dim,lattice", [(1, "cubic"), (2, "hexagonal"), (3, "cubic"), (3, "hcp")])
def test_uniform_flow_through_periodic_boundaries(
    dim, lattice, stepping, relative, tmp_path, monkeypatch
):
    """Galilean invariance: a lattice in uniform motion feels no force, crossing the box.

    The hcp lattice is not a Bravais lattice: it is in equilibrium only when the box fits it
    exactly (no stretch), so its box is (12 d, 14 sqrt(3)/2 d, 14 sqrt(2/3) d). Without the
    relative test of the lists (``nb.relative_excess``) the lists are built again as the
    lattice crosses the box; with it they may hold throughout (every neighbour moves alike)."""
    monkeypatch.setattr(nb, "RELATIVE_LISTS", relative)
    n = 12 if dim == 3 else 32
    size = [1.0, 1.0, 1.0]
    if lattice == "hcp":
        size = [1.0, 14 * np.sqrt(3.0) / 2 / n, 14 * np.sqrt(2.0 / 3.0) / n]
    p, box = lattice_box(dim, n, lattice=lattice, size=size)
    v0 = np.array([1.3, -0.7, 0.45])[:dim]
    p.v[:, :dim] = v0
    sim = sim_from_particles(p, box, tmp_path, time={"stepping": stepping, "t_end": 2.0})
    sim.initialise()
    q = sim.particles
    cs = float(q.cs.max())
    scale = cs * cs / float(q.h.min())  # a typical pressure acceleration
    t = 0.0
    while t < 2.0:  # more than two box crossings
        dt = sim.timestep()
        sim.step(dt)
        t += dt
        assert np.abs(q.a).max() < 1e-11 * scale
    np.testing.assert_allclose(q.v[:, :dim], np.broadcast_to(v0, (q.n, dim)), atol=1e-12)
    assert sim.n_rebuilds >= 2 or relative
