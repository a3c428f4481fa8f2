"""External forces (``[external]``): a constant body force and a softened point mass."""

from __future__ import annotations

import csv

import numpy as np
import pytest

from lucy.errors import InputError
from lucy.run.simulation import Simulation

G_VEC = [0.3, -1.0, 0.0]


@pytest.mark.parametrize("stepping", ["global", "individual"])
def test_momentum_grows_as_M_g_t(tmp_path, stepping):
    # a 2D Sedov blast in a periodic box (many timestep bins with individual steps) under a
    # constant body force g: hydro conserves momentum, so P(t) - P(0) = M g t
    sim = Simulation.from_config(
        "sedov2d",
        overrides=[
            "initial_conditions.n=24",
            "time.t_end=0.02",
            "output.dt=0.01",
            f"time.stepping={stepping}",
            f"external.gravity={G_VEC}",
            f"output.dir={tmp_path}",
        ],
    )
    p = sim.particles
    mass = float(p.m.sum())
    p0 = p.momentum().copy()
    sim.run(progress=False, quiet=True)
    assert sim.synchronised and sim.time == pytest.approx(0.02, rel=1e-14)
    if stepping == "individual":
        # several bins: most events evaluated only some of the particles
        assert sim.particle_updates < 0.5 * sim.step_count * p.n
    want = mass * np.array(G_VEC) * sim.time
    got = p.momentum() - p0
    err = np.abs(got - want).max() / np.abs(want).max()
    assert err < 1e-12, (got, want, err)
    # the energy rows carry the potential energy -sum m g.x
    e = sim.energies()
    assert e["e_pot"] == pytest.approx(-float(np.sum(p.m * (p.x[:, :3] @ np.array(G_VEC)))))
    assert e["e_total"] == pytest.approx(e["e_kin"] + e["e_therm"] + e["e_pot"])


@pytest.mark.slow
def test_ring_about_a_point_mass_keeps_its_energy(tmp_path):
    # the ``ring`` example: a cold gas ring in circular orbit about a point mass, 10 orbits
    sim = Simulation.from_config("ring", overrides=[f"output.dir={tmp_path}"])
    assert sim.config.time.t_end == pytest.approx(10 * 2 * np.pi)
    sim.run(progress=False, quiet=True)
    with open(tmp_path / "energy.csv") as fh:
        rows = list(csv.DictReader(fh))
    e = np.array([float(r["e_total"]) for r in rows])
    e_pot = np.array([float(r["e_pot"]) for r in rows])
    assert e_pot[0] == pytest.approx(-1e-3, rel=1e-12)  # -G M m_ring / r
    drift = np.abs(e - e[0]).max() / abs(e[0])
    assert drift < 1e-4, drift
    # still a ring about the mass after 10 orbits
    r = np.hypot(sim.particles.x[:, 0], sim.particles.x[:, 1])
    assert np.abs(r - 1.0).max() < 0.05


@pytest.mark.parametrize(
    ("key", "value"),
    [("gravity", "[0.0, 1.0]"), ("point_mass", "-1.0"), ("point_softening", "-0.1"), ("G", "0.0")],
)
def test_bad_external_input(key, value):
    from lucy.config import load_config

    with pytest.raises(InputError, match=rf"\[external\] {key}"):
        load_config("sod", overrides=[f"external.{key}={value}"])
